#include "parallel/triangle_routing.h"

#include "core/error.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

namespace tetscan {

static_assert(std::is_trivially_copyable<RenderTriangle>::value, "triangles travel as bytes");

namespace {

// Pixel centres i + 0.5 in [lo, hi], clamped to [0, n): [first, last] (first > last if none).
void centres(double lo, double hi, int n, int &first, int &last) {
    int end;
    if (!pixelCentresIn(lo, hi, n, first, end)) {
        first = 1;
        last = 0;
        return;
    }
    last = end - 1;
}

} // namespace

bool screenBoxes(const TriangleSetup &setup, const RenderTriangle &tri, int width, int height, FaceBoxes &boxes,
                 VertexProjectionCache *cache) {
    ScreenTriangle st;
    ProjectedExtent extent;
    if (!setup.bounds(tri, st, cache, &extent)) return false;
    // The renderer's own candidate pixels (coverage is exact inside them and empty outside), so a rank
    // holds every face that can cover a centre of its region; they include a margin for the projection's
    // rounding (TriangleSetup::projectVertex, or one pixel for a face cut by the near plane).
    FaceBoxes b;
    b.route = {st.colBegin, st.rowBegin, st.colEnd - 1, st.rowEnd - 1};
    if (b.route.x0 > b.route.x1 || b.route.y0 > b.route.y1) return false;
    centres(extent.xMin, extent.xMax, width, b.estimate.x0, b.estimate.x1);
    centres(extent.yMin, extent.yMax, height, b.estimate.y0, b.estimate.y1);
    // No centre inside: the nearest pixel of the routing box (its middle).
    if (b.estimate.x0 > b.estimate.x1) b.estimate.x0 = b.estimate.x1 = (b.route.x0 + b.route.x1) / 2;
    if (b.estimate.y0 > b.estimate.y1) b.estimate.y0 = b.estimate.y1 = (b.route.y0 + b.route.y1) / 2;
    b.orientation = st.orientation;
    boxes = b;
    return true;
}

bool screenBox(const TriangleSetup &setup, const RenderTriangle &tri, int width, int height, PixelBox &box) {
    FaceBoxes b;
    if (!screenBoxes(setup, tri, width, height, b)) return false;
    box = b.route;
    return true;
}

std::array<double, 3> regionCounts(const std::vector<PixelBox> &boxes, const Region &r) {
    std::array<double, 3> n{0, 0, 0};
    for (const PixelBox &b : boxes) {
        if (!boxMeets(b, r)) continue;
        const double rows = double(std::min(b.y1, r.y1 - 1) - std::max(b.y0, r.y0) + 1);
        const double cols = double(std::min(b.x1, r.x1 - 1) - std::max(b.x0, r.x0) + 1);
        n[0] += 1;
        n[1] += rows;
        n[2] += rows * cols;
    }
    return n;
}

BandRouter::BandRouter(const std::vector<Region> &bands, int height) : rankOfRow_(size_t(std::max(height, 0)), -1) {
    for (size_t k = 0; k < bands.size(); ++k)
        for (int y = std::max(bands[k].y0, 0); y < std::min(bands[k].y1, height); ++y)
            if (!bands[k].empty()) rankOfRow_[size_t(y)] = int(k);
}

bool BandRouter::ranksOf(const PixelBox &b, int &first, int &last) const {
    const int y0 = std::max(b.y0, 0), y1 = std::min(b.y1, int(rankOfRow_.size()) - 1);
    if (y0 > y1) return false;
    first = rankOfRow_[size_t(y0)];
    last = rankOfRow_[size_t(y1)];
    return first >= 0 && last >= first;
}

ForwardPlan forwardPlan(int groupSize, int groupRank) {
    ForwardPlan plan;
    const int p0 = groupSize / 2;
    plan.firstHalf = groupRank < p0;
    if (groupSize < 2) return plan;
    if (plan.firstHalf) {
        plan.sendTo.push_back(p0 + groupRank);
    } else if (groupRank - p0 < p0) {
        plan.sendTo.push_back(groupRank - p0);
    } else {
        for (int k = 0; k < p0; ++k)
            plan.sendTo.push_back(k);
    }
    return plan;
}

ForwardRoute routeForward(const ForwardPlan &plan, const std::vector<FaceBoxes> &boxes, const Region &mine,
                          const Region &other) {
    ForwardRoute route;
    route.stays.assign(boxes.size(), 0);
    route.sendTo.assign(boxes.size(), -1);
    size_t turn = 0;
    for (size_t i = 0; i < boxes.size(); ++i) {
        route.stays[i] = boxMeets(boxes[i].route, mine) ? 1 : 0;
        if (boxMeets(boxes[i].route, other) && !plan.sendTo.empty()) {
            route.sendTo[i] = plan.sendTo[turn];
            turn = (turn + 1) % plan.sendTo.size();
        }
    }
    return route;
}

void appendTriangle(std::vector<char> &bytes, const RenderTriangle &tri) {
    const size_t at = bytes.size();
    bytes.resize(at + sizeof(RenderTriangle));
    std::memcpy(bytes.data() + at, &tri, sizeof(RenderTriangle));
}

void appendTriangles(const std::vector<char> &bytes, std::vector<RenderTriangle> &out) {
    if (bytes.size() % sizeof(RenderTriangle) != 0)
        throw Error(kExitInvalidInput, "triangle message of " + std::to_string(bytes.size()) +
                                           " bytes is not a whole number of " + std::to_string(sizeof(RenderTriangle)) +
                                           "-byte triangles");
    const size_t n = bytes.size() / sizeof(RenderTriangle), at = out.size();
    out.resize(at + n);
    if (n) std::memcpy(static_cast<void *>(out.data() + at), bytes.data(), bytes.size());
}

double loadBalancePct(const std::vector<double> &times) {
    if (times.empty()) return 100.0;
    const double tMax = *std::max_element(times.begin(), times.end());
    const double tMin = *std::min_element(times.begin(), times.end());
    if (!(tMax > 0)) return 100.0;
    return 100.0 * (1.0 - (tMax - tMin) / tMax);
}

} // namespace tetscan
