// Which rank needs which triangle (paper section 3, step 3: "each processor finds the image plane region
// a triangle belongs to by performing projection and clipping operations"), as pure functions.
//
// Replication rule: a face is sent to every rank whose region its screen bounding box meets. The box
// holds every pixel centre the face can cover (TriangleSetup's conservative candidate rows, and columns
// widened by one pixel beyond the projected x extent), so a rank always holds every face covering a pixel
// centre of its region; the renderer's result for a pixel depends only on those faces, hence the image is
// the same bits for any partition (SPEC section 5). Faces straddling a border are replicated.
#pragma once

#include "parallel/workload.h"
#include "render/render_triangle.h"
#include "render/scanline_renderer.h"
#include "render/screen_triangle.h"

#include <cstddef>
#include <vector>

namespace tetscan {

// The screen bounding box of a face: the union of the boxes of its (0..2, after near-plane clipping)
// screen triangles, clamped to the width x height image. Screen triangle box: columns
// ceil(min x - 0.5) - 1 .. floor(max x - 0.5) + 1, rows rowBegin .. rowEnd - 1. False if the face can cover
// no pixel centre of the image (behind the eye, off-screen, or projected edge-on).
bool screenBox(const TriangleSetup &setup, const RenderTriangle &tri, int width, int height, PixelBox &box);

// The routing box above and the box the work estimate uses (paper section 3.1's bounding box): the pixel
// centres inside the projected extent, without the routing margin, which for the many faces smaller than a
// pixel would count 9 pixels where they cover 0 or 1. A face between pixel centres gets the one pixel
// nearest to it (it still costs a triangle and a span test).
struct FaceBoxes {
    PixelBox route, estimate;
    int orientation; // of TriangleSetup::bounds: with `route`, the face's ScreenBounds for the renderer
};
// The renderer's ScreenBounds of a face from its boxes (computed once per frame, by screenBoxes).
inline ScreenBounds boundsOf(const FaceBoxes &b) {
    return {b.orientation, b.route.y0, b.route.y1 + 1, b.route.x0, b.route.x1 + 1};
}
// `cache` (optional, made for `setup`) holds the vertices' projections for the faces that share them.
bool screenBoxes(const TriangleSetup &setup, const RenderTriangle &tri, int width, int height, FaceBoxes &boxes,
                 VertexProjectionCache *cache = nullptr);

inline bool boxMeets(const PixelBox &b, const Region &r) {
    return !r.empty() && b.x0 < r.x1 && b.x1 >= r.x0 && b.y0 < r.y1 && b.y1 >= r.y0;
}

// The bounding-box estimate (paper section 3.1) of one region: NT, NS, NP of the boxes meeting it.
std::array<double, 3> regionCounts(const std::vector<PixelBox> &boxes, const Region &r);

// Horizontal scheme: the band of each scanline, from horizontalPartition's regions (rank k holds
// bands[k], top to bottom). ranksOf gives the consecutive ranks [first, last] whose bands a box's rows meet.
class BandRouter {
  public:
    BandRouter(const std::vector<Region> &bands, int height);
    // False if no band meets the rows (cannot happen for a box inside the image).
    bool ranksOf(const PixelBox &b, int &first, int &last) const;

  private:
    std::vector<int> rankOfRow_;
};

// Recursive scheme, one level of store-and-forward: a group of p ranks splits into a first half of
// floor(p/2) and a second of ceil(p/2). Rank i < p0 of the first half trades with p0 + i of the second;
// when p is odd the last rank has no partner and deals its first-half triangles out to all of the first
// half in turn (so no first-half rank gets more than one extra share). `sendTo` lists the group ranks
// that receive this rank's triangles of the other part, in turn.
struct ForwardPlan {
    bool firstHalf = false;
    std::vector<int> sendTo;
};
ForwardPlan forwardPlan(int groupSize, int groupRank);

// One level of store-and-forward on one rank, as a pure function (renderParallel applies it, the property
// tests simulate whole exchanges with it): a face whose routing box meets `mine` stays, a face whose box
// meets `other` goes to the next rank of plan.sendTo in turn (a face meeting both does both, one meeting
// neither is dropped). The same faces in the same order give the same decision on any machine.
struct ForwardRoute {
    std::vector<char> stays; // per face: 1 if it stays on this rank
    std::vector<int> sendTo; // per face: the group rank it goes to, or -1
};
ForwardRoute routeForward(const ForwardPlan &plan, const std::vector<FaceBoxes> &boxes, const Region &mine,
                          const Region &other);

// RenderTriangle is trivially copyable: messages carry its bytes.
void appendTriangle(std::vector<char> &bytes, const RenderTriangle &tri);
// Appends the triangles of a message; throws Error if its size is not a whole number of triangles.
void appendTriangles(const std::vector<char> &bytes, std::vector<RenderTriangle> &out);

// The paper's load balance, 100 (1 - (t_max - t_min) / t_max); 100 when every t is 0.
double loadBalancePct(const std::vector<double> &times);

} // namespace tetscan
