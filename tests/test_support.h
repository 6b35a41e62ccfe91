// Helpers shared by the tests: paths, the shared-data skip rule, running the tetscan executable.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace tetscan::test {

// A file under tests/data/.
std::string testData(const std::string &relative);
// A file under ../shared/data/; empty if that folder is absent (see TETSCAN_SKIP_WITHOUT_SHARED_DATA).
std::string sharedData(const std::string &relative);
bool haveSharedData();
// A fresh temporary directory for this test (removed at exit).
std::string tempDir();
std::string writeTempFile(const std::string &name, const std::string &content);
// The whole file as bytes; throws InputError if it cannot be opened.
std::string readFile(const std::string &path);
// `s` with the first occurrence of `from` replaced by `to` (a test failure if there is none).
std::string replaced(std::string s, const std::string &from, const std::string &to);
// Expects `read` to throw an InputError whose message contains `location` (e.g. "bad.msh:line 3") and
// `what`, with exit code 1.
void expectInputError(const std::function<void()> &read, const std::string &location, const std::string &what);

struct CommandResult {
    int exitCode = -1;
    std::string out; // stdout
    std::string err; // stderr
};
// Runs the tetscan executable with `args` (a shell-quoted string), capturing stdout and stderr.
CommandResult runTetscan(const std::string &args);
// Runs a shell command line (sh -c), capturing stdout and stderr.
CommandResult runCommand(const std::string &shellCommand);

} // namespace tetscan::test

// A fresh clone has no ../shared; tests that need the real datasets skip with a message then.
#define TETSCAN_SKIP_WITHOUT_SHARED_DATA()                                                                  \
    do {                                                                                                   \
        if (!::tetscan::test::haveSharedData())                                                            \
            GTEST_SKIP() << "../shared/data is absent (fresh clone); this test needs the real datasets";   \
    } while (0)
