// VertexProjectionCache is a pure memo of TriangleSetup::projectedVertex: TriangleSetup::bounds with it
// decides exactly what it decides without it, for any sequence of faces, including faces whose vertices
// share a cache slot (the first version kept a pointer into the slot and read the face's second vertex
// in place of its first: Blunt Fin's front image changed).
#include "property_support.h"
#include "render/vertex_projection_cache.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cstring>
#include <random>

namespace tetscan {
namespace {

using test::drawScreenCase;
using test::drawTriangle;

// A 32 x 32 perspective view down -z from z = 5, for the hand-made cases.
const ViewSpec kView = perspectiveView({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 30);

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// bounds() with and without the cache: the same answer and the same fields, bit for bit.
void expectSameBounds(const TriangleSetup &setup, const RenderTriangle &tri, VertexProjectionCache &cache) {
    ScreenTriangle plain, cached;
    ProjectedExtent plainExtent, cachedExtent;
    const bool a = setup.bounds(tri, plain, nullptr, &plainExtent), b = setup.bounds(tri, cached, &cache, &cachedExtent);
    RC_ASSERT(a == b);
    if (!a) return;
    RC_ASSERT(plain.orientation == cached.orientation);
    RC_ASSERT(plain.rowBegin == cached.rowBegin);
    RC_ASSERT(plain.rowEnd == cached.rowEnd);
    RC_ASSERT(plain.colBegin == cached.colBegin);
    RC_ASSERT(plain.colEnd == cached.colEnd);
    RC_ASSERT(sameBits(plainExtent.xMin, cachedExtent.xMin) && sameBits(plainExtent.xMax, cachedExtent.xMax));
    RC_ASSERT(sameBits(plainExtent.yMin, cachedExtent.yMin) && sameBits(plainExtent.yMax, cachedExtent.yMax));
    for (int k = 0; k < 3; ++k) RC_ASSERT(sameBits(plain.depth[k], cached.depth[k]));
}

// Faces drawn from a small pool of vertices (so that later faces reuse earlier vertices, as a mesh's do),
// near-plane and sub-pixel faces included, each checked against the cache-free bounds.
RC_GTEST_PROP(VertexProjectionCache, BoundsAreTheSameWithAndWithoutIt, ()) {
    const test::ScreenCase c = drawScreenCase(64, 64);
    const Camera camera(c.view, c.width, c.height);
    const TriangleSetup setup(camera, c.sceneRadius);
    VertexProjectionCache cache(setup);
    std::vector<Vec3> pool;
    const int faces = *rc::gen::inRange(1, 40);
    for (int f = 0; f < faces; ++f) {
        RenderTriangle tri = drawTriangle(c, camera, uint32_t(f));
        for (Vec3 &p : tri.p) {
            if (!pool.empty() && *rc::gen::inRange(0, 3) == 0) p = pool[size_t(*rc::gen::inRange(0, int(pool.size())))];
            pool.push_back(p);
        }
        expectSameBounds(setup, tri, cache);
    }
    RC_ASSERT(cache.hits() + cache.misses() == uint64_t(3 * faces));
}

// Three vertices in one slot: each get() replaces the entry the previous one returned.
TEST(VertexProjectionCache, VerticesOfOneFaceInOneSlot) {
    const Camera camera(kView, 32, 32);
    const TriangleSetup setup(camera, 4);
    const Vec3 first{-0.5, -0.4, 0.1};
    const size_t slot = VertexProjectionCache::slotOf(first);
    std::vector<Vec3> same{first};
    std::mt19937_64 random(7);
    std::uniform_real_distribution<double> coordinate(-0.9, 0.9);
    while (same.size() < 3) {
        const Vec3 p{coordinate(random), coordinate(random), coordinate(random) * 0.1};
        if (VertexProjectionCache::slotOf(p) == slot) same.push_back(p);
    }
    RenderTriangle tri{};
    for (int k = 0; k < 3; ++k) tri.p[k] = same[size_t(k)];
    VertexProjectionCache cache(setup);
    ScreenTriangle plain, cached;
    ProjectedExtent plainExtent, cachedExtent;
    ASSERT_TRUE(setup.bounds(tri, plain, nullptr, &plainExtent));
    ASSERT_TRUE(setup.bounds(tri, cached, &cache, &cachedExtent));
    EXPECT_EQ(plain.colBegin, cached.colBegin);
    EXPECT_EQ(plain.colEnd, cached.colEnd);
    EXPECT_EQ(plain.rowBegin, cached.rowBegin);
    EXPECT_EQ(plain.rowEnd, cached.rowEnd);
    EXPECT_EQ(plainExtent.xMin, cachedExtent.xMin);
    EXPECT_EQ(plainExtent.xMax, cachedExtent.xMax);
    EXPECT_EQ(plainExtent.yMin, cachedExtent.yMin);
    EXPECT_EQ(plainExtent.yMax, cachedExtent.yMax);
    EXPECT_EQ(cache.misses(), 3u);
    // The face again: each vertex finds the previous one in the slot, so all three are computed again
    // (and still give the same bounds); the last one stays.
    ASSERT_TRUE(setup.bounds(tri, cached, &cache, &cachedExtent));
    EXPECT_EQ(cache.hits(), 0u);
    EXPECT_EQ(cache.misses(), 6u);
    EXPECT_EQ(plain.colBegin, cached.colBegin);
    EXPECT_EQ(plainExtent.xMin, cachedExtent.xMin);
    cache.get(same[2]);
    EXPECT_EQ(cache.hits(), 1u);
}

// A vertex asked for twice is computed once, and the entry is projectedVertex's.
TEST(VertexProjectionCache, RepeatsAreHits) {
    const Camera camera(kView, 32, 32);
    const TriangleSetup setup(camera, 4);
    VertexProjectionCache cache(setup);
    const Vec3 p{0.25, -0.125, 0.5};
    const ProjectedVertex direct = setup.projectedVertex(p);
    const ProjectedVertex once = cache.get(p);
    const ProjectedVertex twice = cache.get(p);
    EXPECT_EQ(cache.misses(), 1u);
    EXPECT_EQ(cache.hits(), 1u);
    EXPECT_EQ(std::memcmp(&direct, &once, sizeof direct), 0);
    EXPECT_EQ(std::memcmp(&direct, &twice, sizeof direct), 0);
    EXPECT_TRUE(std::isfinite(direct.marginX));
    // A vertex behind the eye: no projection.
    const ProjectedVertex behind = cache.get(Vec3{0, 0, 9});
    EXPECT_TRUE(std::isnan(behind.px));
}

// A cache belongs to the set-up that fills it: another camera's set-up refuses it rather than reading
// projections made for the first camera.
TEST(VertexProjectionCacheDeathTest, AnotherSetUpRefusesTheCache) {
    const Camera camera(kView, 32, 32);
    const TriangleSetup setup(camera, 4), other(camera, 4);
    VertexProjectionCache cache(setup);
    RenderTriangle tri{};
    tri.p[0] = {-0.5, -0.4, 0.1}, tri.p[1] = {0.5, -0.4, 0.1}, tri.p[2] = {0, 0.5, 0.1};
    ScreenTriangle st;
    EXPECT_TRUE(setup.bounds(tri, st, &cache));
    EXPECT_DEATH(other.bounds(tri, st, &cache), "internal check failed");
}

} // namespace
} // namespace tetscan
