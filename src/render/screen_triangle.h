// ScreenTriangle: a face set up for one camera, with its exact coverage rule and the linear forms that
// give, per pixel, the ray's depth and scalar at the crossing (paper, section 2: "the intersection of the
// ray shot from the pixel and spans that cover that pixel").
//
// Coverage is decided in 3D on the face's own vertices and the pixel's ray (pixel_rays.h): exact signs of
// the three edge functions with the perturbed (top-left) rule, so neighbouring faces are watertight at
// edges and vertices whatever the rounding of their projections, and a face whose plane contains a ray
// does not cover it. Depth and scalar are interpolated with the same edge functions as barycentric weights
// (perspective-correct: they are signed volumes with the ray), evaluated per pixel from fixed origins, so a
// crossing always lies on its face even for faces seen nearly edge-on, and a pixel's values do not depend
// on where a scanline or region starts.
#pragma once

#include "render/pixel_rays.h"
#include "render/render_triangle.h"
#include "scene/camera.h"

#include <cstdint>

namespace tetscan {

// c + cu * u + cv * v, with u = 2 (i + 0.5) / W - 1 and v = 1 - 2 (j + 0.5) / H (SPEC section 3).
struct LinearForm {
    double c = 0, cu = 0, cv = 0;
    double at(double u, double v) const { return c + cu * u + cv * v; }
};

// Six cache lines, aligned to them: the renderer reads every active face's slot on every row (prefetched a few
// faces ahead, scanline_renderer.cpp), so its size is the row loop's memory traffic.
struct alignas(64) ScreenTriangle {
    // Edge function k belongs to the edge opposite vertex k (from vertex k + 1 to k + 2), signed so that it
    // is positive inside: its value at a covered pixel is the (unnormalised) barycentric weight of vertex k.
    EdgeFunction edge[3];
    double negInverseB[3]; // -1 / edge[k].b: x_e = row * negInverseB, the double guess of an edge's crossing
    // A bound on edge k's rounding at every candidate centre: its bound (EdgeFunction) at the farthest one,
    // (colEnd - 0.5, rowEnd - 0.5), which is at least the bound at any other (px, py > 0, rounding monotone).
    double edgeBound[3];
    // 0.5 minus a bound on the distance between edge k's crossing of a row in double (row * negInverseB) and
    // the exact one, valid on every candidate row; not above 0, or NaN, where no bound below 1/2 is derived
    // (b's sign not certain, b = 0).
    // A crossing farther than that bound from every centre decides the edge's columns on that row (rowSpan).
    double crossingMargin[3];
    double depth[3];        // depth of each vertex along the forward axis (the ray parameter of a crossing)
    int orientation = 0;    // exact orientation sign (PixelRays::orientation); 0 covers nothing
    // Candidate pixels: rows [rowBegin, rowEnd) and columns [colBegin, colEnd) whose centres lie in the
    // projection of the face's part in front of the near plane, widened by a bound on the projection's
    // rounding (a face wholly in front), or by one pixel (a clipped face); coverage is exact inside, nothing
    // outside (what is cut off there lies nearer than the near plane, or behind the orthographic eye plane).
    int rowBegin = 0, rowEnd = 0, colBegin = 0, colEnd = 0;
    // Whether the crossings' depth error must be tested column by column (span_crossings.h,
    // needsDepthAccuracyTest: a face deep for its distance from the eye plane). In the struct's padding.
    bool checkDepthAccuracy = false;
    LinearForm fromSlope;   // ds/dt inside the tet the ray comes from (extrapolation to the eye)
    // The face's linear field along the pixel ray, scalar at depth t: s = sBase + t * sPerT. For a face seen
    // nearly edge-on, whose weights the rounding does not determine, the depth lands anywhere along the face
    // but the scalar is still the field on the ray at that depth.
    LinearForm sBase, sPerT;
    int32_t fromTet = kOutside, toTet = kOutside;
    double cellFrom = 0, cellTo = 0;
    uint32_t faceId = 0;
    const RenderTriangle *source = nullptr; // the face's vertices, for the exact predicates
    const PixelRays *rays = nullptr;

    // Whether the pixel centre (px, py) is covered, by the exact perturbed rule within the candidate pixels.
    bool covers(double px, double py) const;
    // The covered pixels [first, last] of row j within columns [colBegin, colEnd); false if none.
    bool rowSpan(int j, int colBegin, int colEnd, int &first, int &last) const;

  private:
    // Perturbed sign of edge k at (px, py) is positive: the double value when its bound decides, else exact.
    bool insideEdge(int k, double value, double px, double py) const {
        const EdgeFunction &e = edge[k];
        return insideEdge(k, value, e.boundA + e.boundB * (px < 0 ? -px : px) + e.boundC * (py < 0 ? -py : py), px, py);
    }
    // The same with the value's rounding bound already at hand (|value - exact| <= bound).
    bool insideEdge(int k, double value, double bound, double px, double py) const {
        if (value > bound) return true;
        if (value < -bound) return false;
        return exactInsideEdge(k, px, py);
    }
    bool exactInsideEdge(int k, double px, double py) const;
    // rowSpan's general case for edge k on the row at py: narrows [lo, hi] (lo <= hi) to the columns inside
    // the edge by the filtered exact sign at both ends and a bisection between them; false if none is.
    bool narrowByExactSign(int k, double py, int &lo, int &hi) const;
    // rowSpan from edge k on, which its common case left undecided, with the window [lo, hi] narrowed so far.
    bool finishRowSpan(int k, double py, int lo, int hi, int &first, int &last) const;
};
static_assert(sizeof(ScreenTriangle) == 6 * 64, "six cache lines (see above)");

// What TriangleSetup::bounds decides about a face that completeSetup needs (fields of ScreenTriangle): its
// orientation and candidate pixels. Kept by callers that need them before rendering (the work estimate),
// so that the renderer need not compute them again.
struct ScreenBounds {
    int orientation;
    int rowBegin, rowEnd, colBegin, colEnd;
};
inline ScreenBounds boundsOf(const ScreenTriangle &st) {
    return {st.orientation, st.rowBegin, st.rowEnd, st.colBegin, st.colEnd};
}
inline void applyBounds(const ScreenBounds &b, ScreenTriangle &st) {
    st.orientation = b.orientation;
    st.rowBegin = b.rowBegin, st.rowEnd = b.rowEnd, st.colBegin = b.colBegin, st.colEnd = b.colEnd;
}

// The extent of a face's projection (its part in front of the near plane), in pixel coordinates, from which
// TriangleSetup::bounds takes the candidate pixels; the work estimate's boxes take it too. Not kept in the
// ScreenTriangle, which the renderer's row loop reads on every row.
struct ProjectedExtent {
    double xMin = 0, xMax = 0, yMin = 0, yMax = 0;
};

// The pixels [begin, end) of a row or column of n whose centres i + 0.5 lie in [lo, hi] (the candidate pixels of
// an extent); false, leaving begin and end unspecified, if none (or lo or hi is NaN). Any finite or infinite lo
// and hi: clip points may project far outside the image.
inline bool pixelCentresIn(double lo, double hi, int n, int &begin, int &end) {
    // With x = lo - 0.5 and y = hi - 0.5 the pixels are [max(ceil x, 0), min(floor y + 1, n)): none unless
    // x <= n - 1 and y >= 0 (NaN fails here too); then x and y are clamped to [-1, n], which changes neither end
    // (clip points may project ~1e9 image widths away), and ceil and floor are taken by truncation to int, exact
    // there (std::ceil and std::floor are libm calls on baseline x86-64: 2 x 50 instructions a face). Inline: the
    // set-up calls it twice for every face of the frame.
    const double x = lo - 0.5, y = hi - 0.5, last = double(n) - 1.0;
    if (!(x <= last && y >= 0.0)) return false;
    const double xc = x > -1.0 ? x : -1.0, yc = y < double(n) ? y : double(n);
    const int ceilX = int(xc) + (double(int(xc)) < xc ? 1 : 0); // truncation, one up where it fell below
    const int floorY = int(yc);                                   // yc >= 0: truncation is floor
    begin = ceilX > 0 ? ceilX : 0;
    end = floorY + 1 < n ? floorY + 1 : n;
    return begin < end;
}

// One vertex as TriangleSetup::bounds needs it (projectedVertex), a cache line (VertexProjectionCache).
struct ProjectedVertex {
    Vec3 p;                  // the vertex
    double depth;            // PixelRays::depth(p)
    double px, py;           // its projection (TriangleSetup::project's bits); NaN behind the near plane
    double marginX, marginY; // the bound on the projection's rounding; marginX NaN where it does not apply
};
static_assert(sizeof(ProjectedVertex) == 64, "one cache line");

class VertexProjectionCache;

// Sets faces up for one camera. The ScreenTriangle refers to the RenderTriangle and to this object, which
// must outlive it.
class TriangleSetup {
  public:
    explicit TriangleSetup(const Camera &camera, double sceneRadius);
    // False (leaving `out` unspecified) when the face cannot cover a pixel centre: seen edge-on, behind the
    // near plane, or outside the image.
    bool setup(const RenderTriangle &tri, ScreenTriangle &out) const;
    // Only what decides whether and where the face can cover pixels (the same answer as setup): the
    // orientation, the vertex depths, the projected extent and the candidate pixels; false also for a face
    // wholly in front whose few candidate centres (at most four) all lie outside its projection grown by the
    // projection's rounding bound, which covers none. For work estimates
    // and routing, which need no edge functions. With a cache (made for this object), each vertex's
    // projection is taken from it: the same bits, computed once for the faces that share the vertex. With
    // `extent`, the projection's extent goes there too.
    bool bounds(const RenderTriangle &tri, ScreenTriangle &out, VertexProjectionCache *cache = nullptr,
                ProjectedExtent *extent = nullptr) const;
    // A vertex's depth, projection and the bound on the projection's rounding, as bounds() uses them.
    ProjectedVertex projectedVertex(Vec3 p) const;
    // The rest of setup() on a triangle that bounds() accepted: `out` must hold its ScreenBounds (orientation
    // and candidate pixels); fills the vertex depths, edge functions, linear forms and tets.
    // setup() is bounds() then this, so a renderer may bucket faces by bounds() alone and complete them
    // when they become active.
    void completeSetup(const RenderTriangle &tri, ScreenTriangle &out) const;
    const PixelRays &rays() const { return rays_; }
    // Crossings nearer than this (ray parameter) are not seen: 1e-9 of the scene radius in perspective, the
    // eye plane (0) in orthographic. The renderer drops them per ray, which keeps the rest of a chain whole.
    double nearDepth() const { return nearDepth_; }

  private:
    void project(Vec3 p, double &px, double &py) const;
    // project(p) = (px, py) and a bound on its rounding (|computed - exact|, in pixels) at once, from the
    // vertex's depth z (rays_.depth(p), the same dot product project() takes), sharing the offset and the
    // depth; false where the bound's first-order derivation does not apply (a vertex nearly in the eye plane,
    // far off to the side). (px, py) are set either way.
    bool projectVertex(Vec3 p, double z, double &px, double &py, double &marginX, double &marginY) const;
    const Camera &camera_;
    PixelRays rays_;
    double nearDepth_; // the near plane's distance in front of the eye (0 for orthographic)
    // Divisions of projectVertex's bound by camera constants, the same expressions evaluated once.
    double inverseHalfWidth_ = 1 / camera_.halfWidth(), inverseHalfHeight_ = 1 / camera_.halfHeight();
    // completeSetup's camera vectors (the rays' fw, ru = right * halfWidth, rv = up * halfHeight), the same
    // expressions evaluated once.
    Vec3 forward_ = camera_.forward(), ru_ = camera_.right() * camera_.halfWidth(), rv_ = camera_.up() * camera_.halfHeight();
};

} // namespace tetscan
