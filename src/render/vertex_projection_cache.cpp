#include "render/vertex_projection_cache.h"

#include <limits>

namespace tetscan {

// Every slot starts as the genuine entry of one vertex (a NaN, which no mesh vertex is), so that a slot never
// holds anything but what projectedVertex gives for its key.
VertexProjectionCache::VertexProjectionCache(const TriangleSetup &setup)
    : setup_(setup),
      slots_(size_t(1) << kSlotBits, setup.projectedVertex(Vec3(std::numeric_limits<double>::quiet_NaN(),
                                                                std::numeric_limits<double>::quiet_NaN(),
                                                                std::numeric_limits<double>::quiet_NaN()))) {}

} // namespace tetscan
