// The MPI image-space parallel renderer (paper section 3; SPEC sections 2, 5, 6): the pure parts (screen
// boxes and the replication rule, band routing, store-and-forward pairing, frame messages, load balance,
// work model file) in-process, and `mpirun -np P tetscan render` end to end: the image is the same bits as
// P = 1 for P in {1, 2, 3, 4, 5, 8} and both schemes, with P above the scanline count, ranks without
// triangles and chunked messages; a failure on any rank is one clean exit with one message.
#include "core/error.h"
#include "io/image_io.h"
#include "parallel/parallel_render.h"
#include "parallel/partition.h"
#include "parallel/triangle_routing.h"
#include "parallel/work_model.h"
#include "test_support.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <rapidcheck/gtest.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <sys/wait.h>

namespace tetscan {
namespace {

// ---------------------------------------------------------------------------------------------------
// Pure parts.

RenderTriangle triangleAt(Vec3 a, Vec3 b, Vec3 c) {
    RenderTriangle t{};
    t.p[0] = a;
    t.p[1] = b;
    t.p[2] = c;
    t.tetAbove = 0;
    t.tetBelow = kOutside;
    t.faceId = 7;
    return t;
}

RC_GTEST_PROP(TriangleRouting, ScreenBoxHoldsEveryCoveredPixelCentre, ()) {
    const int width = *rc::gen::inRange(1, 28), height = *rc::gen::inRange(1, 20);
    ViewSpec view;
    view.eye = {0, 0, 3};
    view.projection = *rc::gen::element(Projection::Perspective, Projection::Orthographic);
    const Camera camera(view, width, height);
    const TriangleSetup setup(camera, 2.0);
    // Vertices on a coarse lattice (exact edge and vertex hits on pixel centres happen), some behind the
    // eye or beside the image so that near-plane clipping and clamping are exercised.
    auto coord = [] { return *rc::gen::inRange(-24, 25) / 8.0; };
    const RenderTriangle tri =
        triangleAt({coord(), coord(), coord() + 1}, {coord(), coord(), coord() + 1}, {coord(), coord(), coord() + 1});
    ScreenTriangle st;
    const bool setUp = setup.setup(tri, st);
    PixelBox box{};
    const bool visible = screenBox(setup, tri, width, height, box);
    for (int j = 0; j < height; ++j)
        for (int i = 0; i < width; ++i)
            if (setUp && st.covers(i + 0.5, j + 0.5)) {
                    RC_ASSERT(visible);
                    RC_ASSERT(box.x0 <= i && i <= box.x1 && box.y0 <= j && j <= box.y1);
                    RC_ASSERT(boxMeets(box, Region{i, j, i + 1, j + 1}));
                }
    if (visible) RC_ASSERT(box.x0 >= 0 && box.y0 >= 0 && box.x1 < width && box.y1 < height);
    // The work estimate's tighter box lies inside the routing box, so every face a rank's estimate counts
    // is one the rank holds.
    FaceBoxes both{};
    RC_ASSERT(screenBoxes(setup, tri, width, height, both) == visible);
    if (visible) {
        RC_ASSERT(both.route.x0 == box.x0 && both.route.x1 == box.x1 && both.route.y0 == box.y0 && both.route.y1 == box.y1);
        RC_ASSERT(both.estimate.x0 >= box.x0 && both.estimate.x1 <= box.x1 && both.estimate.x0 <= both.estimate.x1);
        RC_ASSERT(both.estimate.y0 >= box.y0 && both.estimate.y1 <= box.y1 && both.estimate.y0 <= both.estimate.y1);
    }
    RC_CLASSIFY(visible);
}

TEST(TriangleRouting, BandRouterGivesTheConsecutiveRanksABoxMeets) {
    // Bands of rows [0,3) [3,4) [4,9), then two empty bands at the bottom (more ranks than needed).
    const std::vector<Region> bands = {{0, 0, 5, 3}, {0, 3, 5, 4}, {0, 4, 5, 9}, {0, 9, 5, 9}, {0, 9, 5, 9}};
    const BandRouter router(bands, 9);
    int first = -1, last = -1;
    ASSERT_TRUE(router.ranksOf(PixelBox{0, 2, 4, 4}, first, last));
    EXPECT_EQ(first, 0);
    EXPECT_EQ(last, 2);
    ASSERT_TRUE(router.ranksOf(PixelBox{1, 8, 1, 8}, first, last));
    EXPECT_EQ(first, 2);
    EXPECT_EQ(last, 2);
    EXPECT_FALSE(router.ranksOf(PixelBox{1, 9, 1, 12}, first, last)); // below the image
}

TEST(TriangleRouting, RegionCountsAreTheClippedBoxes) {
    const std::vector<PixelBox> boxes = {{0, 0, 9, 1}, {4, 4, 5, 5}, {20, 20, 21, 21}};
    // Region [3, 8) x [1, 5): box 0 gives 1 row x 5 columns, box 1 gives 1 row x 2 columns, box 2 misses.
    EXPECT_EQ(regionCounts(boxes, Region{3, 1, 8, 5}), (std::array<double, 3>{2, 2, 7}));
    EXPECT_EQ(regionCounts(boxes, Region{3, 1, 3, 5}), (std::array<double, 3>{0, 0, 0}));
}

TEST(ForwardPlan, EveryRankOfEachHalfIsReachedAndPairsAreMutual) {
    for (int p = 1; p <= 17; ++p) {
        const int p0 = firstHalf(p);
        std::vector<std::set<int>> receivesFrom(static_cast<size_t>(p));
        for (int r = 0; r < p; ++r) {
            const ForwardPlan plan = forwardPlan(p, r);
            EXPECT_EQ(plan.firstHalf, r < p0);
            for (int to : plan.sendTo) {
                EXPECT_NE(to < p0, r < p0) << "p=" << p << " rank " << r << " sends within its own half";
                receivesFrom[size_t(to)].insert(r);
            }
            if (p >= 2) {
                EXPECT_FALSE(plan.sendTo.empty()) << "p=" << p << " rank " << r;
            }
        }
        // Every rank of the first half hears from the second half; a second-half rank hears from its partner
        // (the unpaired last rank of an odd group hears from nobody: its half gets the first half's faces
        // through the partners).
        for (int r = 0; r < p0; ++r)
            EXPECT_TRUE(receivesFrom[size_t(r)].count(p0 + r)) << "p=" << p;
        for (int r = p0; r < p0 + p0; ++r)
            EXPECT_EQ(receivesFrom[size_t(r)], std::set<int>{r - p0}) << "p=" << p;
    }
}

TEST(ParallelRender, FrameDescriptionSurvivesItsMessage) {
    FrameDescription f;
    f.view.eye = {1, 2, 3};
    f.view.projection = Projection::Orthographic;
    f.view.orthoHeight = 4.5;
    f.width = 33;
    f.height = 17;
    f.colors = {{0, 0.1, 0.2, 0.3}, {1, 1, 0.5, 0}};
    f.opacities = {{0, 0}, {0.5, 0.25}, {1, 1}};
    f.unitDistance = 0.125;
    f.cellData = true;
    f.sceneRadius = 9.75;
    f.integrator = "midpoint";
    f.scheme = Scheme::Recursive;
    f.coefficients = {1e-6, 2e-7, 3e-8};
    const std::vector<char> bytes = packFrame(f);
    const FrameDescription g = unpackFrame(bytes);
    EXPECT_EQ(g.view.eye.z, 3);
    EXPECT_EQ(g.view.projection, Projection::Orthographic);
    EXPECT_EQ(g.view.orthoHeight, 4.5);
    EXPECT_EQ(g.width, 33);
    EXPECT_EQ(g.height, 17);
    ASSERT_EQ(g.colors.size(), 2u);
    EXPECT_EQ(g.colors[1].g, 0.5);
    ASSERT_EQ(g.opacities.size(), 3u);
    EXPECT_EQ(g.opacities[1].alpha, 0.25);
    EXPECT_EQ(g.unitDistance, 0.125);
    EXPECT_TRUE(g.cellData);
    EXPECT_EQ(g.sceneRadius, 9.75);
    EXPECT_EQ(g.integrator, "midpoint");
    EXPECT_EQ(g.scheme, Scheme::Recursive);
    EXPECT_EQ(g.coefficients.b, 2e-7);
    std::vector<char> cut(bytes.begin(), bytes.end() - 3);
    try {
        unpackFrame(cut);
        FAIL() << "a truncated frame message was accepted";
    } catch (const Error &e) {
        EXPECT_STREQ(e.what(), "truncated frame description message");
        EXPECT_EQ(e.exitCode(), kExitInvalidInput);
    }
}

TEST(ParallelRender, TriangleMessagesMustHoldWholeTriangles) {
    std::vector<char> bytes;
    appendTriangle(bytes, triangleAt({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
    std::vector<RenderTriangle> out;
    appendTriangles(bytes, out);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].p[1].x, 1);
    bytes.pop_back();
    try {
        appendTriangles(bytes, out);
        FAIL() << "a partial triangle was accepted";
    } catch (const Error &e) {
        EXPECT_NE(std::string(e.what()).find("not a whole number"), std::string::npos) << e.what();
    }
}

TEST(ParallelRender, LoadBalanceIsThePapersFormula) {
    EXPECT_DOUBLE_EQ(loadBalancePct({2.0, 4.0, 3.0}), 50.0); // 100 (1 - (4 - 2) / 4)
    EXPECT_DOUBLE_EQ(loadBalancePct({1.0, 1.0}), 100.0);
    EXPECT_DOUBLE_EQ(loadBalancePct({0.0, 5.0}), 0.0);
    EXPECT_DOUBLE_EQ(loadBalancePct({0.0, 0.0}), 100.0);
}

TEST(ParallelRender, UnknownSchemeIsAUsageError) {
    EXPECT_EQ(parseScheme("recursive"), Scheme::Recursive);
    try {
        parseScheme("diagonal");
        FAIL();
    } catch (const UsageError &e) {
        EXPECT_STREQ(e.what(), "--scheme must be horizontal or recursive, got \"diagonal\"");
    }
}

void expectWorkModelError(const std::string &content, const std::string &message) {
    const std::string path = test::writeTempFile("model.json", content);
    try {
        readWorkModel(path);
        FAIL() << "accepted " << content;
    } catch (const InputError &e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_EQ(e.detail(), message) << content;
        EXPECT_EQ(e.exitCode(), kExitInvalidInput);
    }
}

TEST(WorkModel, ReadsCoefficientsAndRejectsBadFiles) {
    const WorkCoefficients k = readWorkModel(test::writeTempFile("m.json", R"({"a":1e-6,"b":2e-8,"c":3e-9,"fit":{}})"));
    EXPECT_EQ(k.a, 1e-6);
    EXPECT_EQ(k.b, 2e-8);
    EXPECT_EQ(k.c, 3e-9);
    expectWorkModelError(R"({"a":1,"b":2})", "coefficient \"c\" is missing or not a number");
    expectWorkModelError(R"({"a":1,"b":"x","c":1})", "coefficient \"b\" is missing or not a number");
    expectWorkModelError(R"({"a":-1,"b":1,"c":1})", "coefficient \"a\" must be finite and >= 0");
    expectWorkModelError(R"({"a":0,"b":0,"c":0})", "coefficients a, b, c are all 0");
    expectWorkModelError(R"([1,2,3])", "the work model must be a JSON object with keys a, b, c");
    expectWorkModelError(R"({"a":1,)", "not valid JSON");
    try {
        readWorkModel("/nonexistent/work-model.json");
        FAIL();
    } catch (const InputError &e) {
        EXPECT_EQ(e.detail(), "cannot open the work model file");
    }
}

TEST(WorkModel, ShippedFileHoldsTheCompiledInDefaults) {
    const WorkCoefficients k = readWorkModel(std::string(TETSCAN_SOURCE_DIR) + "/data/work-model.json");
    EXPECT_EQ(k.a, kDefaultWorkCoefficients.a);
    EXPECT_EQ(k.b, kDefaultWorkCoefficients.b);
    EXPECT_EQ(k.c, kDefaultWorkCoefficients.c);
}

// ---------------------------------------------------------------------------------------------------
// End to end under mpirun.

std::string q(const std::string &s) { return "'" + s + "'"; }

std::string slurp(const std::string &p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// Runs `mpirun -np ranks tetscan ARGS` (as root, oversubscribed), killed after 120 s so that a hang is a
// failure (exit code 124) rather than a stuck test. `prefix` goes before the tetscan command (a wrapper).
test::CommandResult runMpi(int ranks, const std::string &args, const std::string &env = "",
                           const std::string &prefix = "") {
    const std::string dir = test::tempDir();
    const std::string cmd =
        "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 " + env +
        " timeout 120 mpirun --oversubscribe -np " + std::to_string(ranks) + " " + prefix + " " + q(TETSCAN_BIN) + " " +
        args + " >" + q(dir + "/out") + " 2>" + q(dir + "/err");
    const int status = std::system(cmd.c_str());
    test::CommandResult r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = slurp(dir + "/out");
    r.err = slurp(dir + "/err");
    return r;
}

const std::string &sceneMesh() {
    static const std::string path = std::string(TETSCAN_SOURCE_DIR) + "/data/default-scene.vtk";
    return path;
}

// The one-rank image (no mpirun) of the default scene with `options`, cached per options.
const Image &serialImage(const std::string &options) {
    static std::map<std::string, Image> cache;
    auto it = cache.find(options);
    if (it != cache.end()) return it->second;
    const std::string out = test::tempDir() + "/serial.exr";
    const test::CommandResult r =
        test::runTetscan("render " + q(sceneMesh()) + " " + options + " -o " + q(out) + " --quiet");
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return cache[options] = readImage(out);
}

void expectSameBits(const Image &a, const Image &b) {
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.height, b.height);
    ASSERT_EQ(a.rgba.size(), b.rgba.size());
    size_t differing = 0;
    for (size_t k = 0; k < a.rgba.size(); ++k)
        differing += std::memcmp(&a.rgba[k], &b.rgba[k], sizeof(float)) != 0;
    EXPECT_EQ(differing, 0u) << "of " << a.rgba.size() << " channel values";
}

struct ParallelRun {
    Image image;
    nlohmann::json stats;
};

ParallelRun renderWithRanks(int ranks, const std::string &scheme, const std::string &options,
                            const std::string &env = "") {
    const std::string dir = test::tempDir();
    const test::CommandResult r = runMpi(ranks,
                                         "render " + q(sceneMesh()) + " " + options + " --scheme " + scheme + " -o " +
                                             q(dir + "/p.exr") + " --stats " + q(dir + "/s.json") + " --quiet",
                                         env);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "");
    ParallelRun run;
    run.image = readImage(dir + "/p.exr");
    std::ifstream in(dir + "/s.json");
    run.stats = nlohmann::json::parse(in);
    return run;
}

// The statistics of a run are consistent: P ranks whose regions tile the image exactly, every pixel and
// fragment counted once, no broken chains, and the paper's load balance in [0, 100].
void expectConsistentStats(const nlohmann::json &s, int ranks, int width, int height) {
    ASSERT_EQ(s["ranks"], ranks);
    ASSERT_EQ(s["per_rank"].size(), size_t(ranks));
    std::vector<int> hits(size_t(width) * size_t(height), 0);
    for (const auto &r : s["per_rank"]) {
        const auto &g = r["region"][0];
        for (int y = g[1].get<int>(); y < g[3].get<int>(); ++y)
            for (int x = g[0].get<int>(); x < g[2].get<int>(); ++x)
                ++hits[size_t(y) * size_t(width) + size_t(x)];
        EXPECT_EQ(r["broken_chains"], 0);
        EXPECT_GE(r["render_cpu_s"].get<double>(), 0.0);
    }
    for (int h : hits)
        ASSERT_EQ(h, 1);
    for (const char *key : {"load_balance_estimated_pct", "load_balance_actual_pct"}) {
        EXPECT_GE(s[key].get<double>(), 0.0);
        EXPECT_LE(s[key].get<double>(), 100.0);
    }
    for (const char *phase : {"read", "distribute", "estimate", "partition", "exchange", "render", "gather", "total"})
        EXPECT_TRUE(s["phases_s"].contains(phase)) << phase;
    EXPECT_GT(s["coefficients"]["c"].get<double>(), 0.0);
}

uint64_t sumOver(const nlohmann::json &s, const char *key) {
    uint64_t n = 0;
    for (const auto &r : s["per_rank"])
        n += r[key].get<uint64_t>();
    return n;
}

class MpiRender : public ::testing::TestWithParam<std::tuple<int, std::string>> {};

TEST_P(MpiRender, ImageIsBitIdenticalToOneRank) {
    const auto [ranks, scheme] = GetParam();
    const std::string options = "--size 72x54 --azimuth 30 --elevation 20";
    const Image &serial = serialImage(options);
    const ParallelRun run = renderWithRanks(ranks, scheme, options);
    expectSameBits(serial, run.image);
    expectConsistentStats(run.stats, ranks, 72, 54);
    EXPECT_EQ(run.stats["scheme"], scheme);
    // Every pixel is rendered by exactly one rank, so pixel and fragment counts add up to the serial ones.
    const ParallelRun one = renderWithRanks(1, scheme, options);
    EXPECT_EQ(sumOver(run.stats, "pixels"), sumOver(one.stats, "pixels"));
    EXPECT_EQ(sumOver(run.stats, "fragments"), sumOver(one.stats, "fragments"));
    // A distinct NT/P of the faces per rank after step 1.
    const uint64_t total = run.stats["triangles"].get<uint64_t>();
    EXPECT_EQ(sumOver(run.stats, "triangles_distributed"), total);
    for (const auto &r : run.stats["per_rank"])
        EXPECT_LE(r["triangles_distributed"].get<uint64_t>(), total / ranks + 1);
    if (ranks > 1) {
        EXPECT_GT(sumOver(run.stats, "bytes_sent"), 0u);
    }
}

INSTANTIATE_TEST_SUITE_P(RanksAndSchemes, MpiRender,
                         ::testing::Combine(::testing::Values(1, 2, 3, 4, 5, 8),
                                            ::testing::Values(std::string("horizontal"), std::string("recursive"))),
                         [](const auto &info) {
                             return std::get<1>(info.param) + std::to_string(std::get<0>(info.param));
                         });

TEST(MpiRenderEdgeCases, MoreRanksThanScanlines) {
    const std::string options = "--size 40x3 --zoom 2";
    const Image &serial = serialImage(options);
    for (const std::string scheme : {"horizontal", "recursive"}) {
        const ParallelRun run = renderWithRanks(8, scheme, options);
        expectSameBits(serial, run.image);
        expectConsistentStats(run.stats, 8, 40, 3);
        int empty = 0;
        for (const auto &r : run.stats["per_rank"]) {
            const auto &g = r["region"][0];
            empty += (g[2].get<int>() <= g[0].get<int>() || g[3].get<int>() <= g[1].get<int>()) ? 1 : 0;
        }
        if (scheme == "horizontal")
            EXPECT_EQ(empty, 5); // 3 bands of one scanline, 5 empty regions
        else
            EXPECT_EQ(empty, 0); // the recursive scheme cuts columns too
    }
}

// An orthographic view 1e4 scene sizes tall: the whole mesh projects inside one pixel.
// The whole mesh within a few thousandths of a pixel: aimed at a point of the torus's ring, so that in an odd
// image (49x49) the centre pixel's ray crosses it and that one pixel is not empty.
std::string farView() {
    static const std::string path = test::writeTempFile(
        "far.json",
        R"({"eye":[1.0,0.0,50], "target":[1.0,0.0,0], "up":[0,1,0], "projection":"orthographic", "height":20000})");
    return path;
}

TEST(MpiRenderEdgeCases, RanksWithoutTriangles) {
    // With 7 ranks (a prime) most regions hold no face at all.
    const std::string options = "--size 49x49 --view " + q(farView());
    const Image &serial = serialImage(options);
    for (const std::string scheme : {"horizontal", "recursive"}) {
        const ParallelRun run = renderWithRanks(7, scheme, options);
        expectSameBits(serial, run.image);
        expectConsistentStats(run.stats, 7, 49, 49);
        int without = 0;
        for (const auto &r : run.stats["per_rank"])
            without += r["triangles_received"] == 0 ? 1 : 0;
        EXPECT_GE(without, 3) << run.stats["per_rank"].dump();
    }
}

TEST(MpiRenderEdgeCases, AllTrianglesInOneBand) {
    // Every face that can cover a pixel centre covers the centre pixel: it lies in the band holding that row.
    const std::string options = "--size 49x49 --view " + q(farView());
    const Image &serial = serialImage(options);
    EXPECT_GT(serial.pixel(24, 24)[3], 0.0f); // the mesh is seen
    const ParallelRun run = renderWithRanks(4, "horizontal", options);
    expectSameBits(serial, run.image);
    expectConsistentStats(run.stats, 4, 49, 49);
    int holding = 0;
    for (const auto &r : run.stats["per_rank"])
        holding += r["triangles_received"].get<uint64_t>() > 0 ? 1 : 0;
    EXPECT_GE(holding, 1);
    EXPECT_LE(holding, 2) << run.stats["per_rank"].dump();
}

TEST(MpiRenderEdgeCases, MessagesSplitIntoManySmallChunks) {
    // A 1000-byte message limit splits every triangle exchange, image tile and broadcast into many
    // chunks: the same code path that carries transfers over 2 GiB in 1 GiB chunks.
    const std::string options = "--size 50x40";
    const Image &serial = serialImage(options);
    for (const std::string scheme : {"horizontal", "recursive"}) {
        const ParallelRun run = renderWithRanks(3, scheme, options, "TETSCAN_MPI_MAX_MESSAGE_BYTES=1000");
        expectSameBits(serial, run.image);
    }
}

// A failure: every rank exits with the same code (mpirun reports it), the message appears once, in time.
void expectCleanFailure(const test::CommandResult &r, int code, const std::string &message) {
    EXPECT_EQ(r.exitCode, code) << r.err;
    const size_t at = r.err.find("tetscan: " + message);
    EXPECT_NE(at, std::string::npos) << r.err;
    if (at != std::string::npos) {
        EXPECT_EQ(r.err.find("tetscan: " + message, at + 1), std::string::npos) << r.err;
    }
}

TEST(MpiRenderFailures, MissingMeshFailsOnEveryRank) {
    const std::string out = test::tempDir() + "/x.exr";
    const auto r = runMpi(3, "render /nonexistent/mesh.vtk -o " + q(out));
    expectCleanFailure(r, 1, "/nonexistent/mesh.vtk");
    EXPECT_FALSE(std::ifstream(out).good());
}

TEST(MpiRenderFailures, BadViewFileFailsOnEveryRank) {
    const std::string view = test::writeTempFile("bad.json", R"({"eye":[0,0,1], "target":[0,0,1], "up":[0,1,0]})");
    const auto r =
        runMpi(4, "render " + q(sceneMesh()) + " --view " + q(view) + " -o " + q(test::tempDir() + "/x.exr"));
    expectCleanFailure(r, 1, view);
}

TEST(MpiRenderFailures, BadWorkModelFailsOnEveryRank) {
    const std::string model = test::writeTempFile("model.json", R"({"a":1,"b":1})");
    const auto r = runMpi(2, "render " + q(sceneMesh()) + " --size 16x16 --work-model " + q(model) + " -o " +
                                 q(test::tempDir() + "/x.exr"));
    expectCleanFailure(r, 1, model + ": coefficient \"c\" is missing or not a number");
}

TEST(MpiRenderFailures, UnwritableOutputFailsOnEveryRank) {
    const std::string blocker = test::writeTempFile("file", "x"); // a file where a folder is needed
    const auto r = runMpi(3, "render " + q(sceneMesh()) + " --size 16x16 --quiet -o " + q(blocker + "/x.exr"));
    expectCleanFailure(r, 1, blocker + "/x.exr");
}

TEST(MpiRenderFailures, BadSchemeIsAUsageErrorOnEveryRank) {
    const auto r = runMpi(2, "render " + q(sceneMesh()) + " --scheme diagonal -o " + q(test::tempDir() + "/x.exr"));
    expectCleanFailure(r, 2, "--scheme must be horizontal or recursive, got \"diagonal\"");
}

TEST(MpiRenderFailures, OutOfMemoryOnOneRankFailsOnEveryRank) {
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space: ulimit -v cannot limit one rank";
#endif
    // Rank 0 alone gets a 1 GB address-space limit. A 6000x6000 frame is 576 MB of RGBA floats: rank 0
    // needs its 288 MB tile, a copy to send, the other rank's tile and the whole image (1.15 GB in all),
    // which exceeds the limit, so an allocation on rank 0 fails while rank 1 is fine. (1.5 GB sufficed while
    // the executable linked OpenImageIO's 260 libraries; they are now loaded only to write the image.)
    const std::string wrapper =
        "sh -c 'if [ \"$OMPI_COMM_WORLD_RANK\" = 0 ]; then ulimit -v 1000000; fi; exec \"$0\" \"$@\"'";
    const std::string out = test::tempDir() + "/x.exr";
    const auto r =
        runMpi(2, "render " + q(sceneMesh()) + " --size 6000x6000 --zoom 0.02 --quiet -o " + q(out), "", wrapper);
    expectCleanFailure(r, 1, "out of memory while");
    EXPECT_FALSE(std::ifstream(out).good());
}

} // namespace
} // namespace tetscan
