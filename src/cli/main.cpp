// tetscan: direct volume rendering of tetrahedral meshes (see README.md and docs/cli.md).
#include "cli/commands.h"
#include "core/error.h"

#include <cstdio>
#include <exception>
#include <new>

int main(int argc, char **argv) {
    using namespace tetscan;
    CLI::App app{"tetscan: Scanline Z-buffer volume renderer for tetrahedral meshes, with a reference oracle"};
    app.require_subcommand(1);
    CommandAction run;
    addRenderCommand(app, run);
    addOracleCommand(app, run);
    addValidateCommand(app, run);
    addInfoCommand(app, run);
    addDiffCommand(app, run);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp &e) {
        return app.exit(e);
    } catch (const CLI::ParseError &e) {
        app.exit(e);
        return kExitUsage;
    }
    try {
        return run ? run() : kExitUsage;
    } catch (const Error &e) {
        std::fprintf(stderr, "tetscan: %s\n", e.what());
        return e.exitCode();
    } catch (const std::bad_alloc &) {
        std::fprintf(stderr, "tetscan: out of memory\n");
        return kExitInvalidInput;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "tetscan: %s\n", e.what());
        return kExitInvalidInput;
    }
}
