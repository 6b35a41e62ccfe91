// Transfer-function culling (issue 8, "Skipping work"): a tetrahedron whose scalar range maps to zero
// opacity everywhere contributes nothing to any ray, so faces that border only such tetrahedra (or the
// outside) are dropped before distribution and the work estimate.
//
// Dropping them turns the visible tetrahedra into a sub-mesh: a face between a visible and a culled
// tetrahedron becomes a boundary face of it (the culled side is marked outside), so the renderer's
// boundary parity and tet chain stay exact, and a ray crossing culled tetrahedra sees a gap, which is what
// those tetrahedra contribute. The ranges are computed once per mesh and field; culling again for a new
// transfer function needs only them and the full face list, not the mesh (`cullByOpacity` is pure).
//
// Exactness: the renderer interpolates crossing scalars in double precision, so an unculled render can
// evaluate a culled tetrahedron's map a few ulps outside its vertex range; where the opacity rises right
// at the range's end that adds at most (slope x ulps) of opacity, about 1e-15, far below any bound of
// docs/integrators.md. With the range strictly inside a zero-opacity interval the images are identical.
#pragma once

#include "render/render_triangle.h"
#include "scene/scene.h"
#include "scene/transfer_function.h"

#include <cstdint>
#include <vector>

namespace tetscan {

// The scalar range of each tetrahedron: its four vertex values, or its cell value.
struct TetScalarRanges {
    std::vector<double> lo, hi;
};
TetScalarRanges tetScalarRanges(const TetMesh &mesh, const ScalarBinding &scalar);

// The largest opacity the map takes on [lo, hi] (piecewise linear: at the ends or at control points).
double maxOpacityOn(const TransferFunction &tf, double lo, double hi);

struct CullCounts {
    size_t tetsCulled = 0;
    size_t facesDropped = 0;
    size_t facesMadeBoundary = 0; // faces between a visible and a culled tetrahedron
};

// The faces of `faces` that border at least one tetrahedron with non-zero opacity somewhere in its range,
// with culled sides marked kOutside (order kept). `counts` may be null.
std::vector<RenderTriangle> cullByOpacity(std::vector<RenderTriangle> faces, const TetScalarRanges &ranges,
                                          const TransferFunction &tf, CullCounts *counts = nullptr);

} // namespace tetscan
