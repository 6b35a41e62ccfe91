// Golden images (issue 6, "Golden images"; docs/golden.md): every scene of golden/manifest.json is rendered
// afresh with the tetscan executable and compared bit for bit with its committed EXR. The renderer is
// deterministic (SPEC section 5), so any difference is a change of behaviour; on one the test prints the
// rule and the figures of `tetscan diff`, says why the images differ, writes actual, expected, oracle and
// heat map to the artifacts folder that CI keeps, and records one line per scene in its summary.md.
// A second test checks the manifest itself: files, mesh hashes, commands, oracle errors within the bounds.
#include "core/image.h"
#include "io/image_io.h"
#include "test_support.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace tetscan {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The accurate integrator's promise against the oracle, per channel on every pixel (SPEC section 4,
// docs/integrators.md). tools/update-golden refuses goldens beyond it; midpoint has no bound.
constexpr double kAccurateOracleBound = 1e-4;
// "Only the last bits": 8 ulps of 1.0 in float (8 * 2^-23 = 9.5e-7). Re-associating a few float sums or
// swapping an exp/log implementation moves a pixel value in [0, 1] by a handful of ulps; a real change of
// what is computed (a face missed, a wrong sample) moves it by orders of magnitude more.
constexpr double kLastBitsError = 8 * double(std::numeric_limits<float>::epsilon());
const char *const kChannels[] = {"R", "G", "B", "A"};
// `tetscan render` options a golden scene may use, and which of them take a repository-relative file.
const std::set<std::string> kSceneOptions = {"--size", "--view", "--azimuth", "--elevation", "--zoom",
                                             "--tf",   "--field", "--integrator", "--scheme"};
const std::set<std::string> kPathOptions = {"--view", "--tf"};
const std::set<std::string> kRenderOnlyOptions = {"--integrator", "--scheme"};

std::string repoPath(const std::string &relative) { return std::string(TETSCAN_SOURCE_DIR) + "/" + relative; }

// TETSCAN_BIN is <build>/src/cli/tetscan; make_golden_mesh is built beside it, in <build>/tools/.
fs::path buildDir() { return fs::path(TETSCAN_BIN).parent_path().parent_path().parent_path(); }
std::string makeGoldenMeshBin() { return (buildDir() / "tools" / "make_golden_mesh").string(); }

fs::path artifactsRoot() {
    const char *env = std::getenv("TETSCAN_ARTIFACTS_DIR");
    return (env && *env) ? fs::path(env) : buildDir() / "test-artifacts";
}

std::string shellQuote(const std::string &s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

struct ProgramResult {
    int exitCode = -1;
    std::string out, err;
};

// Runs a shell command line (arguments already quoted), capturing stdout and stderr.
ProgramResult runProgram(const std::string &commandLine) {
    const std::string dir = test::tempDir();
    const std::string cmd = commandLine + " >" + shellQuote(dir + "/out") + " 2>" + shellQuote(dir + "/err");
    const int status = std::system(cmd.c_str());
    ProgramResult r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = test::readFile(dir + "/out");
    r.err = test::readFile(dir + "/err");
    return r;
}

std::string sha256(const std::string &path) {
    const ProgramResult r = runProgram("sha256sum " + shellQuote(path));
    if (r.exitCode != 0 || r.out.size() < 64) return "sha256sum failed: " + r.err;
    return r.out.substr(0, 64);
}

std::string format(double v) {
    if (!std::isfinite(v)) return "NaN/inf";
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
}

struct Scene {
    std::string name;
    json mesh, provenance;
    std::vector<std::string> options; // name, value pairs
    std::string option(const std::string &key) const {
        for (size_t i = 0; i + 1 < options.size(); i += 2)
            if (options[i] == key) return options[i + 1];
        return {};
    }
    std::string integrator() const { return option("--integrator"); }
    std::string image() const { return repoPath("golden/images/" + name + ".exr"); }
};

struct Manifest {
    std::string error; // why it could not be read; empty when fine
    json raw;
    std::vector<Scene> scenes;
    const Scene *find(const std::string &name) const {
        for (const Scene &s : scenes)
            if (s.name == name) return &s;
        return nullptr;
    }
};

const Manifest &manifest() {
    static const Manifest m = [] {
        Manifest out;
        const std::string path = repoPath("golden/manifest.json");
        try {
            out.raw = json::parse(test::readFile(path));
            for (const json &s : out.raw.at("scenes")) {
                Scene scene;
                scene.name = s.at("name").get<std::string>();
                scene.mesh = s.at("mesh");
                scene.options = s.at("options").get<std::vector<std::string>>();
                scene.provenance = s.value("provenance", json());
                out.scenes.push_back(std::move(scene));
            }
        } catch (const std::exception &e) {
            out.error = path + ": " + e.what();
            out.scenes.clear();
        }
        return out;
    }();
    return m;
}

// The provenance command, as tools/update-golden records it (mesh_label, recorded_command there).
std::string recordedCommand(const Scene &s) {
    std::string mesh = s.mesh.contains("file")     ? s.mesh["file"].get<std::string>()
                       : s.mesh.contains("shared") ? "../shared/data/" + s.mesh["shared"].get<std::string>()
                                                   : "GENERATED.vtk";
    std::string cmd = "tetscan render " + mesh;
    for (const std::string &o : s.options) cmd += " " + o;
    return cmd + " -o golden/images/" + s.name + ".exr";
}

// The scene's mesh file, generating it into `folder` when the manifest names a generator. Empty, with
// `why` set, when it cannot be had: a shared dataset absent (a skip) or a generator failure (an error).
std::string meshPath(const Scene &s, const std::string &folder, std::string *why, bool *skip) {
    *skip = false;
    if (s.mesh.contains("file")) return repoPath(s.mesh["file"].get<std::string>());
    if (s.mesh.contains("shared")) {
        if (!test::haveSharedData()) {
            *skip = true;
            *why = "../shared/data is absent (fresh clone); scene " + s.name + " needs " + s.mesh["shared"].dump();
            return {};
        }
        return test::sharedData(s.mesh["shared"].get<std::string>());
    }
    if (s.mesh.contains("generator")) {
        const std::string out = folder + "/" + s.name + ".vtk";
        const ProgramResult r = runProgram(shellQuote(makeGoldenMeshBin()) + " " + shellQuote(s.mesh["generator"].dump()) +
                                           " " + shellQuote(out));
        if (r.exitCode != 0) {
            *why = "make_golden_mesh exited " + std::to_string(r.exitCode) + ": " + r.err +
                   (fs::exists(makeGoldenMeshBin()) ? "" : " (build the make_golden_mesh target)");
            return {};
        }
        return out;
    }
    *why = "mesh must be {\"file\"}, {\"generator\"} or {\"shared\"}: " + s.mesh.dump();
    return {};
}

std::string sceneArguments(const Scene &s, bool renderOnly) {
    std::string args;
    for (size_t i = 0; i + 1 < s.options.size(); i += 2) {
        if (!renderOnly && kRenderOnlyOptions.count(s.options[i])) continue;
        const std::string &value = s.options[i + 1];
        args += " " + s.options[i] + " " + shellQuote(kPathOptions.count(s.options[i]) ? repoPath(value) : value);
    }
    return args;
}

// `tetscan diff A B --json [extra]`; exit 0 and 1 are pass and fail, anything else is unusable input.
json diffJson(const std::string &a, const std::string &b, const std::string &extra, std::string *error) {
    const auto r = test::runTetscan("diff " + shellQuote(a) + " " + shellQuote(b) + " --json" + extra);
    if (r.exitCode != 0 && r.exitCode != 1) {
        *error = "tetscan diff exited " + std::to_string(r.exitCode) + ": " + r.err;
        return json();
    }
    return json::parse(r.out);
}

double maxError(const json &diff) { return diff["max_error"].is_null() ? INFINITY : diff["max_error"].get<double>(); }

double recordedMaxError(const Scene &s) {
    double worst = 0;
    for (const char *c : kChannels) {
        const json &v = s.provenance["oracle_error"]["max"][c];
        worst = std::max(worst, v.is_number() ? v.get<double>() : INFINITY);
    }
    return worst;
}

// Replaces (or adds) this scene's row of <root>/golden/summary.md. Test processes run in parallel under
// `ctest -j`, so the read-modify-write holds an flock and the file is replaced by a rename.
void recordSummary(const fs::path &root, const std::string &scene, const std::string &verdict, const std::string &figures,
                   const std::string &why) {
    const fs::path folder = root / "golden";
    fs::create_directories(folder);
    const std::string lockPath = (folder / ".summary.lock").string();
    const int lock = ::open(lockPath.c_str(), O_CREAT | O_RDWR, 0644);
    if (lock >= 0) ::flock(lock, LOCK_EX);
    std::map<std::string, std::string> rows;
    std::ifstream in(folder / "summary.md");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("| `", 0) == 0) rows[line.substr(3, line.find('`', 3) - 3)] = line;
    in.close();
    auto cell = [](std::string s) {
        std::replace(s.begin(), s.end(), '|', '/');
        std::replace(s.begin(), s.end(), '\n', ' ');
        return s;
    };
    rows[scene] = "| `" + scene + "` | " + verdict + " | " + cell(figures) + " | " + cell(why) + " |";
    std::ostringstream out;
    out << "# Golden images: latest result per scene\n\n"
        << "Written by golden_test (docs/golden.md). A failing scene's folder beside this file holds actual.exr,\n"
        << "expected.exr, oracle.exr, heatmap.png (actual against expected) and diff.txt.\n\n"
        << "| scene | verdict | figures | why they differ |\n|---|---|---|---|\n";
    for (const auto &row : rows) out << row.second << "\n";
    const fs::path temp = folder / ("summary.md." + std::to_string(::getpid()));
    std::ofstream(temp) << out.str();
    fs::rename(temp, folder / "summary.md");
    if (lock >= 0) ::close(lock);
}

struct Outcome {
    bool identical = false;
    std::string verdict; // PASS, FAIL, ERROR
    std::string figures, why, details;
};

bool sameBits(const Image &a, const Image &b) {
    return a.width == b.width && a.height == b.height &&
           std::memcmp(a.rgba.data(), b.rgba.data(), a.rgba.size() * sizeof(float)) == 0;
}

// Compares a render with the golden `expected`; on a difference writes the artifacts to
// <root>/golden/<scene>/, classifies the difference against the oracle, and records the summary row.
Outcome compareWithGolden(const Scene &scene, const std::string &meshFile, const std::string &actual,
                          const std::string &expected, const fs::path &root) {
    Outcome o;
    const fs::path folder = root / "golden" / scene.name;
    std::error_code ec;
    fs::remove_all(folder, ec); // artifacts of an earlier failure would mislead
    const Image a = readImage(actual), e = readImage(expected);
    if (sameBits(a, e)) {
        o.identical = true, o.verdict = "PASS", o.figures = "bit-exact";
        recordSummary(root, scene.name, o.verdict, o.figures, "");
        return o;
    }
    o.verdict = "FAIL";
    fs::create_directories(folder);
    fs::copy_file(actual, folder / "actual.exr", fs::copy_options::overwrite_existing);
    fs::copy_file(expected, folder / "expected.exr", fs::copy_options::overwrite_existing);
    const std::string heatmap = (folder / "heatmap.png").string();
    // The rule: bit-exact, i.e. tetscan diff with --fail 0 (every value must be equal).
    const auto text = test::runTetscan("diff " + shellQuote(folder / "actual.exr") + " " +
                                       shellQuote(folder / "expected.exr") + " --fail 0 --heatmap " + shellQuote(heatmap));
    std::ofstream(folder / "diff.txt") << text.out << text.err;
    std::string error;
    const json d = diffJson(actual, expected, " --fail 0", &error);
    if (d.is_null()) {
        o.verdict = "ERROR", o.why = error;
        recordSummary(root, scene.name, o.verdict, "", o.why);
        return o;
    }
    const double change = maxError(d);
    o.figures = "max " + format(change) + " at (" + std::to_string(d["max_pixel"][0].get<int>()) + ", " +
                std::to_string(d["max_pixel"][1].get<int>()) + ") " + d["max_channel"].get<std::string>() + ", " +
                std::to_string(d["over_threshold"].get<long long>()) + " of " + std::to_string(d["values"].get<long long>()) +
                " values differ (" + format(d["over_threshold_percent"].get<double>()) + "%), RMS " +
                format(d["rms_error"].get<double>());
    const std::string update = "run tools/update-golden " + scene.name + " after checking the heat map";
    if (change == 0) {
        o.why = "equal values, different bits (signed zeros or NaN payloads): " + update;
    } else if (change <= kLastBitsError) {
        o.why = "differs only in the last bits (max " + format(change) + " <= " + format(kLastBitsError) +
                "): arithmetic changed; " + update;
    } else {
        // Beyond the last bits: the oracle decides whether the fresh render is still right.
        const std::string oracle = (folder / "oracle.exr").string();
        const auto r = test::runTetscan("oracle " + shellQuote(meshFile) + sceneArguments(scene, false) + " -o " +
                                        shellQuote(oracle) + " --quiet");
        const json vo = r.exitCode == 0 ? diffJson(actual, oracle, "", &error) : json();
        const double vsOracle = vo.is_null() ? INFINITY : maxError(vo);
        if (vo.is_null()) {
            o.why = "differs by max " + format(change) + "; the oracle could not be rendered to classify it: " + r.err + error;
        } else if (scene.integrator() == "accurate") {
            o.why = vsOracle <= kAccurateOracleBound
                        ? "differs beyond the last bits, but the fresh render is within the accurate bound of the "
                          "oracle (max " + format(vsOracle) + " <= 1e-4): a deliberate change? " + update
                        : "differs beyond the oracle bound (fresh render vs oracle max " + format(vsOracle) +
                              " > 1e-4): likely a regression";
        } else {
            const double recorded = recordedMaxError(scene);
            o.why = vsOracle <= recorded + kLastBitsError
                        ? "differs beyond the last bits; " + scene.integrator() + " has no oracle bound and its error "
                          "against the oracle did not grow (max " + format(vsOracle) + ", recorded " +
                          format(recorded) + "): " + update
                        : scene.integrator() + " error against the oracle grew from " + format(recorded) + " to " +
                              format(vsOracle) + ": likely a regression";
        }
    }
    o.details = "rule: bit-exact (tetscan diff --fail 0 --failpercent 0: fail if any value differs)\n" + text.out +
                "why: " + o.why + "\nartifacts: " + folder.string() + " (actual.exr, expected.exr, heatmap.png" +
                (fs::exists(folder / "oracle.exr") ? ", oracle.exr" : "") + ", diff.txt)";
    recordSummary(root, scene.name, o.verdict, o.figures, o.why);
    return o;
}

// ---------------------------------------------------------------------------------------------------------

class GoldenImage : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenImage, FreshRenderIsBitExact) {
    const Manifest &m = manifest();
    ASSERT_TRUE(m.error.empty()) << m.error;
    const Scene *scene = m.find(GetParam());
    ASSERT_NE(scene, nullptr) << GetParam();
    const std::string dir = test::tempDir();
    std::string why;
    bool skip = false;
    const std::string mesh = meshPath(*scene, dir, &why, &skip);
    if (skip) {
        recordSummary(artifactsRoot(), scene->name, "SKIPPED", "", why);
        GTEST_SKIP() << why;
    }
    ASSERT_FALSE(mesh.empty()) << why;
    const std::string actual = dir + "/actual.exr";
    const auto r = test::runTetscan("render " + shellQuote(mesh) + sceneArguments(*scene, true) + " -o " +
                                    shellQuote(actual) + " --quiet");
    if (r.exitCode != 0) {
        recordSummary(artifactsRoot(), scene->name, "ERROR", "", "tetscan render exited " + std::to_string(r.exitCode));
        FAIL() << scene->name << ": tetscan render exited " << r.exitCode << ": " << r.err;
    }
    ASSERT_TRUE(fs::exists(scene->image())) << scene->image() << " is missing: run tools/update-golden " << scene->name;
    const Outcome o = compareWithGolden(*scene, mesh, actual, scene->image(), artifactsRoot());
    EXPECT_TRUE(o.identical) << scene->name << ": the fresh render differs from " << scene->image() << "\n" << o.details;
}

std::vector<std::string> sceneNames() {
    std::vector<std::string> names;
    for (const Scene &s : manifest().scenes) names.push_back(s.name);
    // An unreadable manifest still yields one test, which fails with the parse error.
    if (names.empty()) names.push_back("unreadable-manifest");
    return names;
}

INSTANTIATE_TEST_SUITE_P(Golden, GoldenImage, ::testing::ValuesIn(sceneNames()),
                         [](const ::testing::TestParamInfo<std::string> &info) {
                             std::string n = info.param;
                             for (char &c : n)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return n;
                         });

TEST(GoldenManifest, IsSane) {
    const Manifest &m = manifest();
    ASSERT_TRUE(m.error.empty()) << m.error;
    EXPECT_EQ(m.raw.value("format", 0), 1);
    ASSERT_FALSE(m.scenes.empty());
    const std::regex namePattern("[a-z0-9]+(-[a-z0-9]+)*");
    const std::regex commitPattern("[0-9a-f]{40}(-dirty)?");
    const std::regex sizePattern("([0-9]+)x([0-9]+)");
    std::set<std::string> names, images;
    int accurate = 0, midpoint = 0;
    for (const Scene &s : m.scenes) {
        SCOPED_TRACE("scene " + s.name);
        EXPECT_TRUE(std::regex_match(s.name, namePattern)) << "names are lower-case words joined by '-'";
        EXPECT_TRUE(names.insert(s.name).second) << "duplicate name";
        ASSERT_EQ(s.options.size() % 2, 0u) << "options are name, value pairs";
        for (size_t i = 0; i < s.options.size(); i += 2) {
            EXPECT_TRUE(kSceneOptions.count(s.options[i])) << "unexpected option " << s.options[i];
            if (kPathOptions.count(s.options[i])) {
                EXPECT_TRUE(fs::is_regular_file(repoPath(s.options[i + 1]))) << s.options[i + 1] << " is missing";
            }
        }
        const std::string integrator = s.integrator();
        EXPECT_TRUE(integrator == "accurate" || integrator == "midpoint") << "--integrator must be explicit";
        accurate += integrator == "accurate", midpoint += integrator == "midpoint";
        std::smatch size;
        const std::string sizeText = s.option("--size");
        ASSERT_TRUE(std::regex_match(sizeText, size, sizePattern)) << "--size WxH must be explicit";
        images.insert(s.name + ".exr");

        // The image: present, readable, of the scene's size, finite, premultiplied alpha in [0, 1].
        ASSERT_TRUE(fs::is_regular_file(s.image())) << s.image() << " is missing";
        const Image img = readImage(s.image());
        EXPECT_EQ(img.width, std::stoi(size[1])) << s.image();
        EXPECT_EQ(img.height, std::stoi(size[2])) << s.image();
        float maxAlpha = 0;
        bool finite = true;
        for (size_t k = 0; k < img.rgba.size(); ++k) finite = finite && std::isfinite(img.rgba[k]);
        for (size_t k = 3; k < img.rgba.size(); k += 4) maxAlpha = std::max(maxAlpha, img.rgba[k]);
        EXPECT_TRUE(finite) << s.image();
        EXPECT_GT(maxAlpha, 0.05f) << s.image() << " shows nothing: a golden of an empty image tests little";
        EXPECT_LE(maxAlpha, 1.0f) << s.image();

        // Provenance as tools/update-golden writes it.
        const json &p = s.provenance;
        ASSERT_TRUE(p.is_object()) << "no provenance: run tools/update-golden " << s.name;
        EXPECT_EQ(p.value("command", ""), recordedCommand(s)) << "options changed since the golden was rendered";
        EXPECT_TRUE(std::regex_match(p.value("commit", ""), commitPattern)) << p.value("commit", "");
        EXPECT_FALSE(p.value("date", "").empty());
        EXPECT_TRUE(p.contains("tetscan_version"));
        const json &oe = p["oracle_error"];
        for (const char *c : kChannels) {
            ASSERT_TRUE(oe["max"][c].is_number() && oe["rms"][c].is_number()) << "oracle error of channel " << c;
            EXPECT_LE(oe["rms"][c].get<double>(), oe["max"][c].get<double>()) << c;
            if (integrator == "accurate") {
                EXPECT_LE(oe["max"][c].get<double>(), kAccurateOracleBound)
                    << "channel " << c << ": the accurate integrator's golden is outside its bound against the oracle";
            }
        }
        if (integrator == "accurate") {
            EXPECT_EQ(oe["bound"], kAccurateOracleBound);
        } else {
            EXPECT_TRUE(oe["bound"].is_null());
        }

        // The mesh hash: of the bundled file, of make_golden_mesh's output now, or of the shared dataset.
        std::string why;
        bool skip = false;
        const std::string mesh = meshPath(s, test::tempDir(), &why, &skip);
        if (skip) {
            std::printf("GoldenManifest: %s: mesh hash not checked: %s\n", s.name.c_str(), why.c_str());
            continue;
        }
        ASSERT_FALSE(mesh.empty()) << why;
        EXPECT_EQ(sha256(mesh), p.value("mesh_sha256", ""))
            << mesh << " is not the mesh the golden was rendered from (generator, file or dataset changed)";
    }
    EXPECT_GT(accurate, 0) << "the goldens must cover the accurate integrator";
    EXPECT_GT(midpoint, 0) << "the goldens must cover the midpoint integrator";
    for (const auto &entry : fs::directory_iterator(repoPath("golden/images")))
        EXPECT_TRUE(images.count(entry.path().filename().string()))
            << entry.path() << " is in no scene of the manifest (remove it, or add its scene)";
}

// The failure path, on a committed golden perturbed on purpose: a few ulps must be reported as "last bits",
// a large change of an accurate scene as a likely regression, each with figures, artifacts and summary row.
TEST(GoldenReport, ExplainsDifferencesWithFiguresArtifactsAndSummary) {
    const Manifest &m = manifest();
    ASSERT_TRUE(m.error.empty()) << m.error;
    const Scene *scene = nullptr;
    for (const Scene &s : m.scenes)
        if (!scene && s.mesh.contains("file") && s.integrator() == "accurate") scene = &s;
    ASSERT_NE(scene, nullptr) << "the manifest needs an accurate scene of a bundled mesh";
    const Image golden = readImage(scene->image());
    // The brightest pixel's red value, so that the changes below are far from zero.
    size_t at = 0;
    for (size_t k = 0; k < golden.rgba.size(); k += 4)
        if (golden.rgba[k] > golden.rgba[at]) at = k;
    ASSERT_GT(golden.rgba[at], 0.1f);
    const int px = int(at / 4 % size_t(golden.width)), py = int(at / 4 / size_t(golden.width));
    const std::string dir = test::tempDir();
    const fs::path root = dir + "/artifacts";
    std::string why;
    bool skip = false;
    const std::string mesh = meshPath(*scene, dir, &why, &skip);
    ASSERT_FALSE(mesh.empty()) << why;

    Image ulps = golden;
    for (int i = 0; i < 3; ++i) ulps.rgba[at] = std::nextafter(ulps.rgba[at], 2.0f);
    writeImage(ulps, dir + "/ulps.exr");
    const Outcome small = compareWithGolden(*scene, mesh, dir + "/ulps.exr", scene->image(), root);
    EXPECT_FALSE(small.identical);
    EXPECT_EQ(small.verdict, "FAIL");
    EXPECT_NE(small.why.find("differs only in the last bits"), std::string::npos) << small.why;
    EXPECT_NE(small.why.find("tools/update-golden " + scene->name), std::string::npos) << small.why;
    EXPECT_NE(small.figures.find("1 of " + std::to_string(golden.rgba.size()) + " values differ"), std::string::npos)
        << small.figures;
    EXPECT_NE(small.figures.find("at (" + std::to_string(px) + ", " + std::to_string(py) + ") R"), std::string::npos)
        << small.figures;
    EXPECT_NE(small.details.find("rule: bit-exact"), std::string::npos) << small.details;
    EXPECT_NE(small.details.find("FAIL"), std::string::npos) << small.details; // tetscan diff's own verdict
    for (const char *f : {"actual.exr", "expected.exr", "heatmap.png", "diff.txt"})
        EXPECT_TRUE(fs::exists(root / "golden" / scene->name / f)) << f;
    EXPECT_FALSE(fs::exists(root / "golden" / scene->name / "oracle.exr")) << "last bits need no oracle";

    Image broken = golden;
    broken.rgba[at] += golden.rgba[at] > 0.5f ? -0.01f : 0.01f; // stays in [0, 1]
    writeImage(broken, dir + "/broken.exr");
    const Outcome large = compareWithGolden(*scene, mesh, dir + "/broken.exr", scene->image(), root);
    EXPECT_EQ(large.verdict, "FAIL");
    EXPECT_NE(large.why.find("beyond the oracle bound"), std::string::npos) << large.why;
    EXPECT_NE(large.why.find("likely a regression"), std::string::npos) << large.why;
    EXPECT_TRUE(fs::exists(root / "golden" / scene->name / "oracle.exr"));

    // One row per scene, the latest: the regression replaced the last-bits row.
    const std::string summary = test::readFile((root / "golden" / "summary.md").string());
    EXPECT_NE(summary.find("| `" + scene->name + "` | FAIL |"), std::string::npos) << summary;
    EXPECT_NE(summary.find("likely a regression"), std::string::npos) << summary;
    EXPECT_EQ(summary.find("last bits"), std::string::npos) << summary;

    // Identical images pass, clear the scene's stale artifacts and say so in the summary.
    const Outcome same = compareWithGolden(*scene, mesh, scene->image(), scene->image(), root);
    EXPECT_TRUE(same.identical);
    EXPECT_FALSE(fs::exists(root / "golden" / scene->name));
    EXPECT_NE(test::readFile((root / "golden" / "summary.md").string()).find("| `" + scene->name + "` | PASS | bit-exact"),
              std::string::npos);
}

} // namespace
} // namespace tetscan
