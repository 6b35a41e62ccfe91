#include "render/render_triangle.h"

#include "core/huge_page_allocator.h"

namespace tetscan {

namespace {

// Gradient of the linear interpolant of the four vertex values of tet t (Cramer's rule on the edge matrix).
Vec3 tetGradient(const TetMesh &mesh, const std::vector<double> &values, int32_t t) {
    const auto &tet = mesh.tets[size_t(t)];
    const Vec3 p0 = mesh.position(tet[0]);
    const Vec3 e1 = mesh.position(tet[1]) - p0, e2 = mesh.position(tet[2]) - p0, e3 = mesh.position(tet[3]) - p0;
    const double d1 = values[tet[1]] - values[tet[0]], d2 = values[tet[2]] - values[tet[0]],
                 d3 = values[tet[3]] - values[tet[0]];
    const double det = dot(e1, cross(e2, e3));
    if (det == 0) return {};
    // grad . e_k = d_k  =>  grad = (d1 (e2 x e3) + d2 (e3 x e1) + d3 (e1 x e2)) / det
    return (cross(e2, e3) * d1 + cross(e3, e1) * d2 + cross(e1, e2) * d3) / det;
}

} // namespace

std::vector<RenderTriangle> buildRenderTriangles(const TetMesh &mesh, const FaceTable &faces,
                                                 const ScalarBinding &scalar) {
    const bool pointData = scalar.association == FieldAssociation::Point;
    std::vector<RenderTriangle> out;
    out.reserve(faces.size());
    adviseHugePages(out); // ~170 bytes per face, first touched below
    for (size_t f = 0; f < faces.size(); ++f) {
        RenderTriangle r{};
        for (int k = 0; k < 3; ++k) {
            const Index v = faces.vertices[f][size_t(k)];
            r.p[k] = mesh.position(v);
            r.s[k] = pointData ? scalar.values[v] : 0.0;
        }
        r.tetAbove = faces.tetAbove[f];
        r.tetBelow = faces.tetBelow[f];
        if (pointData) {
            if (r.tetAbove != kOutside) r.gradAbove = tetGradient(mesh, scalar.values, r.tetAbove);
            if (r.tetBelow != kOutside) r.gradBelow = tetGradient(mesh, scalar.values, r.tetBelow);
        } else {
            if (r.tetAbove != kOutside) r.cellAbove = scalar.values[size_t(r.tetAbove)];
            if (r.tetBelow != kOutside) r.cellBelow = scalar.values[size_t(r.tetBelow)];
        }
        r.faceId = uint32_t(f);
        out.push_back(r);
    }
    return out;
}

} // namespace tetscan
