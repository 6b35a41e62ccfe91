// tetscan: direct volume rendering of tetrahedral meshes (see README.md and docs/cli.md).
#include "cli/commands.h"
#include "core/error.h"
#include "parallel/communicator.h"

#include <cstdio>
#include <exception>
#include <new>

int main(int argc, char **argv) {
    using namespace tetscan;
    // MPI only under mpirun (Open MPI's singleton start refuses root); finalised when main returns.
    MpiSession mpi(argc, argv);
    // In an MPI run every rank fails alike (errors are agreed), so rank 0 alone reports.
    const bool report = MpiSession::worldRank() == 0;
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
        return report ? app.exit(e) : kExitSuccess;
    } catch (const CLI::ParseError &e) {
        if (report) app.exit(e);
        return kExitUsage;
    }
    try {
        return run ? run() : kExitUsage;
    } catch (const Error &e) {
        if (report) std::fprintf(stderr, "tetscan: %s\n", e.what());
        return e.exitCode();
    } catch (const std::bad_alloc &) {
        if (report) std::fprintf(stderr, "tetscan: out of memory\n");
        return kExitInvalidInput;
    } catch (const std::exception &e) {
        if (report) std::fprintf(stderr, "tetscan: %s\n", e.what());
        return kExitInvalidInput;
    }
}
