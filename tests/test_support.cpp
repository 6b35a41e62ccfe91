#include "test_support.h"

#include "core/error.h"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;

namespace tetscan::test {

std::string testData(const std::string &relative) { return std::string(TETSCAN_TEST_DATA) + "/" + relative; }

bool haveSharedData() { return fs::is_directory(TETSCAN_SHARED_DATA); }

std::string sharedData(const std::string &relative) {
    if (!haveSharedData()) return {};
    return std::string(TETSCAN_SHARED_DATA) + "/" + relative;
}

namespace {
struct TempRoot {
    std::string path;
    TempRoot() {
        std::string pattern = (fs::temp_directory_path() / "tetscan-test-XXXXXX").string();
        std::vector<char> buf(pattern.begin(), pattern.end());
        buf.push_back('\0');
        if (!mkdtemp(buf.data())) std::abort();
        path = buf.data();
    }
    ~TempRoot() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};
TempRoot &tempRoot() {
    static TempRoot root;
    return root;
}
} // namespace

std::string tempDir() {
    static int counter = 0;
    std::string dir = tempRoot().path + "/" + std::to_string(counter++);
    fs::create_directories(dir);
    return dir;
}

std::string writeTempFile(const std::string &name, const std::string &content) {
    std::string path = tempDir() + "/" + name;
    std::ofstream(path, std::ios::binary) << content;
    return path;
}

std::string readFile(const std::string &path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, "", "cannot open");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string replaced(std::string s, const std::string &from, const std::string &to) {
    const size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) s.replace(at, from.size(), to);
    return s;
}

void expectInputError(const std::function<void()> &read, const std::string &location, const std::string &what) {
    try {
        read();
        ADD_FAILURE() << "no InputError; expected " << what;
    } catch (const InputError &e) {
        EXPECT_NE(std::string(e.what()).find(location), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        EXPECT_EQ(e.exitCode(), kExitInvalidInput);
    }
}

CommandResult runTetscan(const std::string &args) { return runCommand(std::string("'") + TETSCAN_BIN + "' " + args); }

CommandResult runCommand(const std::string &shellCommand) {
    std::string dir = tempDir();
    std::string outPath = dir + "/stdout", errPath = dir + "/stderr";
    std::string cmd = "{ " + shellCommand + "; } >'" + outPath + "' 2>'" + errPath + "'";
    int status = std::system(cmd.c_str());
    CommandResult r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = readFile(outPath);
    r.err = readFile(errPath);
    return r;
}

} // namespace tetscan::test
