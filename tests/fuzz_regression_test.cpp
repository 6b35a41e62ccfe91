// The fuzzers' inputs as ordinary tests (docs/fuzzing.md), so that they stay tested in the gcc build
// without clang: every seed under fuzz/corpus/<target>/ and every minimised crasher under
// fuzz/regressions/<target>/ goes through the same entry code as the libFuzzer target (fuzz/fuzz_checks.h,
// fuzz/fuzz_render_check.h) and must yield either a mesh that passes the consistency checks or an InputError
// that names the file and says what is wrong; any failed property is reported with the file's name.
#include "fuzz/fuzz_checks.h"
#include "fuzz/fuzz_render_check.h"
#include "test_support.h"

#include <filesystem>
#include <cstdio>
#include <map>

namespace tetscan {
namespace {

namespace fs = std::filesystem;

using FuzzEntry = std::function<FuzzResult(std::string_view)>;

FuzzEntry readerEntry(FuzzFormat format, const std::string &target) {
    return [format, target](std::string_view input) { return readFuzzInput(format, input, target); };
}

// The entry of every target, by the name of its folders under fuzz/corpus and fuzz/regressions.
const std::map<std::string, FuzzEntry> &fuzzEntries() {
    static const std::map<std::string, FuzzEntry> entries = {
        {"vtk_legacy", readerEntry(FuzzFormat::VtkLegacy, "vtk_legacy")},
        {"vtu", readerEntry(FuzzFormat::Vtu, "vtu")},
        {"zsweep_off", readerEntry(FuzzFormat::ZSweepOff, "zsweep_off")},
        {"tetgen", readerEntry(FuzzFormat::TetGen, "tetgen")},
        {"gmsh", readerEntry(FuzzFormat::Gmsh, "gmsh")},
        {"plot3d", readerEntry(FuzzFormat::Plot3d, "plot3d")},
        {"gunzip", fuzzGunzip},
        {"vtk_round_trip", fuzzVtkRoundTrip},
        {"validate", fuzzValidate},
        {"render", fuzzRender},
    };
    return entries;
}

std::string fuzzDir(const std::string &kind) { return std::string(TETSCAN_SOURCE_DIR) + "/fuzz/" + kind; }

// The files of fuzz/<kind>/<target>/, sorted (an absent folder has none).
std::vector<fs::path> filesOf(const std::string &kind, const std::string &target) {
    std::vector<fs::path> files;
    std::error_code ec;
    for (const fs::directory_entry &e : fs::directory_iterator(fuzzDir(kind) + "/" + target, ec))
        if (e.is_regular_file()) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

struct Tally {
    int accepted = 0, rejected = 0;
};

// Runs every file of fuzz/<kind>/<target>/ and expects a clean outcome.
Tally runAll(const std::string &kind, const std::string &target) {
    Tally tally;
    const FuzzEntry &entry = fuzzEntries().at(target);
    for (const fs::path &file : filesOf(kind, target)) {
        const std::string bytes = test::readFile(file.string());
        try {
            const FuzzResult r = entry(bytes);
            if (r.outcome == FuzzOutcome::Accepted) {
                ++tally.accepted;
            } else {
                ++tally.rejected;
                EXPECT_FALSE(r.message.empty()) << file;
            }
        } catch (const FuzzCheckFailure &e) {
            ADD_FAILURE() << file << ": " << e.what();
        } catch (const std::exception &e) {
            ADD_FAILURE() << file << ": escaped the harness: " << e.what();
        }
    }
    return tally;
}

TEST(FuzzRegression, EveryTargetHasSeedsAndAnEntry) {
    std::error_code ec;
    for (const fs::directory_entry &e : fs::directory_iterator(fuzzDir("corpus"), ec))
        EXPECT_TRUE(fuzzEntries().count(e.path().filename().string())) << "no entry for corpus " << e.path();
    for (const fs::directory_entry &e : fs::directory_iterator(fuzzDir("regressions"), ec))
        EXPECT_TRUE(fuzzEntries().count(e.path().filename().string())) << "no entry for regressions " << e.path();
    for (const auto &[target, entry] : fuzzEntries()) {
        EXPECT_FALSE(filesOf("corpus", target).empty()) << "fuzz/corpus/" << target << " has no seeds";
        EXPECT_TRUE(fs::exists(fuzzDir("") + target + "_fuzzer.cpp")) << target;
    }
}

// The seeds are valid files (from tests/data and the generated PLOT3D grids): every reader must accept
// them, so the fuzzers start from inputs that reach deep into each reader. Exceptions: the TetGen seed
// without its .ele part and tests/data/validate/truncated.vtk, which are rejections by design.
TEST(FuzzRegression, ReaderSeedsAreAccepted) {
    for (const char *target : {"vtk_legacy", "vtu", "zsweep_off", "tetgen", "gmsh", "plot3d", "vtk_round_trip"}) {
        const Tally t = runAll("corpus", target);
        SCOPED_TRACE(target);
        EXPECT_GT(t.accepted, 0);
        const int expectedRejections =
            std::string(target) == "tetgen" ? 1 : (std::string(target).rfind("vtk", 0) == 0 ? 1 : 0);
        EXPECT_EQ(t.rejected, expectedRejections);
    }
}

TEST(FuzzRegression, GunzipAndValidatorSeeds) {
    const Tally g = runAll("corpus", "gunzip");
    EXPECT_EQ(g.accepted, int(filesOf("corpus", "gunzip").size()));
    const Tally v = runAll("corpus", "validate");
    EXPECT_GT(v.accepted, 10);
}

TEST(FuzzRegression, RenderSeedsMatchTheOracle) {
    const Tally t = runAll("corpus", "render");
    EXPECT_EQ(t.accepted, int(filesOf("corpus", "render").size()));
}

// Every minimised crasher of every target (docs/fuzzing.md: how a crash becomes a regression file).
TEST(FuzzRegression, MinimisedCrashersStayFixed) {
    for (const auto &[target, entry] : fuzzEntries()) {
        SCOPED_TRACE(target);
        runAll("regressions", target);
    }
}

// The harness's own rules, so that a target cannot pass by accident.
TEST(FuzzRegression, HarnessRejectsWhatItShould) {
    // Not gzip: a clean InputError naming the file.
    const FuzzResult notGzip = fuzzGunzip("plain text");
    EXPECT_EQ(notGzip.outcome, FuzzOutcome::Rejected);
    EXPECT_NE(notGzip.message.find("fuzz.gz"), std::string::npos) << notGzip.message;
    // A TetGen .node without its .ele: the missing companion is named.
    const FuzzResult noEle = readFuzzInput(FuzzFormat::TetGen, "1 3 0 0\n0 0 0 0\n", "tetgen");
    EXPECT_EQ(noEle.outcome, FuzzOutcome::Rejected);
    EXPECT_NE(noEle.message.find("fuzz.ele"), std::string::npos) << noEle.message;
    // The separator splits node from ele: this pair is one tetrahedron.
    const std::string node = "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n", ele = "1 4 0\n0 0 1 2 3\n";
    TetMesh mesh;
    EXPECT_EQ(readFuzzInput(FuzzFormat::TetGen, joinCompanion(node, ele), "tetgen", &mesh).outcome,
              FuzzOutcome::Accepted);
    EXPECT_EQ(mesh.tetCount(), 1u);
    // An inconsistent mesh is a check failure, not a pass.
    mesh.tets[0][3] = 7;
    EXPECT_THROW(checkMeshConsistent(mesh, fuzzReadLimits(), "test"), FuzzCheckFailure);
    // An InputError naming another file is a check failure.
    EXPECT_THROW(checkInputError(InputError("other.vtk", "line 1", "bad"), {"fuzz.vtk"}, "test"), FuzzCheckFailure);
    // Every byte string decodes to a renderable scene, the empty one included.
    const FuzzRenderCase c = decodeFuzzRenderCase("");
    EXPECT_GE(c.scene.camera->width(), 4);
    EXPECT_LE(c.scene.camera->width(), 12);
    EXPECT_GT(c.scene.mesh.tetCount(), 0u);
}

} // namespace
} // namespace tetscan
