// `tetscan validate MESH [--json]`: the CGAL-based mesh report (docs/validate.md).
// Exit codes (SPEC section 2): 0 valid (possibly after the renderer's repairs), 1 invalid, 2 unreadable.
#include "cli/commands.h"
#include "core/error.h"
#include "mesh/mesh_reader.h"
#include "mesh/validation/mesh_validator.h"

#include <cstdio>
#include <memory>
#include <string>

namespace tetscan {

namespace {
// For validate, a file that cannot be read is "unreadable" (exit 2), distinct from "read but invalid" (1).
constexpr int kExitUnreadable = 2;
} // namespace

void addValidateCommand(CLI::App &app, CommandAction &run) {
    struct Options {
        std::string meshPath;
        bool json = false;
    };
    auto options = std::make_shared<Options>();
    CLI::App *cmd = app.add_subcommand("validate", "Check a mesh with exact predicates (exit 0 valid, 1 invalid, "
                                                   "2 unreadable); see docs/validate.md");
    cmd->add_option("MESH", options->meshPath, "mesh file")->required();
    cmd->add_flag("--json", options->json, "print the report as JSON on stdout");
    cmd->callback([&run, options] {
        run = [options]() -> int {
            TetMesh mesh;
            try {
                mesh = readMesh(options->meshPath);
            } catch (const InputError &e) {
                std::fprintf(stderr, "tetscan: %s\n", e.what());
                return kExitUnreadable;
            }
            const ValidationReport report = validateMesh(mesh);
            const std::string text = options->json ? report.toJson() : options->meshPath + "\n" + report.toText();
            std::fwrite(text.data(), 1, text.size(), stdout);
            if (!report.valid()) {
                for (const std::string &problem : report.problems())
                    std::fprintf(stderr, "tetscan: %s: invalid mesh: %s\n", options->meshPath.c_str(),
                                 problem.c_str());
                return kExitInvalidInput;
            }
            return kExitSuccess;
        };
    });
}

} // namespace tetscan
