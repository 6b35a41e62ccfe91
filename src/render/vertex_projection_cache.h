// VertexProjectionCache: what TriangleSetup::bounds computes per vertex (its depth, its projection and the
// bound on the projection's rounding), kept for the other faces of the same vertex. A vertex is shared by
// about 17 faces of a tetrahedral mesh, and the face table lists the faces of one vertex together (faces in
// order of their vertex triples), so most of a frame's vertex projections are repeats of a recent one.
//
// A pure memo: an entry is the same bits TriangleSetup::projectedVertex gives for its key (the vertex's exact
// coordinate bits), so bounds() decides the same with or without the cache. Direct-mapped, a fixed size; one
// per thread (not shared), for one TriangleSetup.
#pragma once

#include "core/vec3.h"
#include "render/screen_triangle.h"

#include <cstdint>
#include <cstring>
#include <vector>

namespace tetscan {

class VertexProjectionCache {
  public:
    // `setup` must outlive the cache; every entry is computed by it.
    explicit VertexProjectionCache(const TriangleSetup &setup);
    // setup.projectedVertex(p), from the cache when the same coordinate bits were asked for last in this slot.
    const ProjectedVertex &get(Vec3 p) {
        ProjectedVertex &e = slots_[slotOf(p)];
        if (bits(e.p.x) == bits(p.x) && bits(e.p.y) == bits(p.y) && bits(e.p.z) == bits(p.z)) {
            ++hits_;
            return e;
        }
        ++misses_;
        e = setup_.projectedVertex(p);
        return e;
    }
    const TriangleSetup &setup() const { return setup_; }
    // The slot a vertex maps to (a hash of its coordinate bits).
    static size_t slotOf(Vec3 p) {
        const uint64_t h = (bits(p.x) * 0x9E3779B97F4A7C15ull) ^ (bits(p.y) * 0xC2B2AE3D27D4EB4Full) ^
                           (bits(p.z) * 0x165667B19E3779F9ull);
        return size_t(h >> (64 - kSlotBits));
    }
    uint64_t hits() const { return hits_; }
    uint64_t misses() const { return misses_; }

  private:
    static constexpr int kSlotBits = 12; // 4096 entries, 256 KB: the vertices of some 10,000 recent faces
    static uint64_t bits(double x) {
        uint64_t b;
        std::memcpy(&b, &x, sizeof b);
        return b;
    }
    const TriangleSetup &setup_;
    std::vector<ProjectedVertex> slots_;
    uint64_t hits_ = 0, misses_ = 0;
};

} // namespace tetscan
