// Boundary surface checks. Candidate triangle pairs come from CGAL's box_intersection_d (Zomorodian and
// Edelsbrunner's streamed segment tree); each candidate is decided with exact predicates.
#include "mesh/validation/boundary_surface.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace tetscan {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Segment = Kernel::Segment_3;
using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, size_t>;

uint64_t edgeKey(Index a, Index b) { return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a; }

// Higham, "Accuracy and Stability of Numerical Algorithms", section 3.1: n roundings with unit roundoff u
// perturb a result by at most gamma(n) = n u / (1 - n u) relative to the sum of the absolute terms.
double gamma(double n) {
    const double u = std::numeric_limits<double>::epsilon() / 2;
    return n * u / (1 - n * u);
}

// a . (b x c) and the sum of the absolute values of its six products (the size its rounding error scales with).
void tripleProduct(Vec3 a, Vec3 b, Vec3 c, double &value, double &magnitude) {
    value = dot(a, cross(b, c));
    Vec3 aa = absolute(a), ab = absolute(b), ac = absolute(c);
    magnitude = dot(aa, Vec3{ab.y * ac.z + ab.z * ac.y, ab.z * ac.x + ab.x * ac.z, ab.x * ac.y + ab.y * ac.x});
}

// Do two boundary triangles that share exactly the vertices in `shared` meet anywhere else?
//  - no shared vertex: any contact is a defect (exact triangle-triangle test);
//  - a shared edge ab with third vertices c and d: if the triangles are not coplanar they meet only in ab;
//    if coplanar they overlap iff c and d lie on the same side of line ab;
//  - one shared vertex p, f = (p, q, r), g = (p, s, t): f and g meet beyond p iff edge qr meets g or edge st
//    meets f (the intersection of two convex sets containing p is convex; a point of it other than p can be
//    taken on the boundary of one triangle away from p, which lies on its edge opposite p or, following the
//    segment from p, gives a point of that opposite edge inside the other triangle).
bool meetBeyondSharedPart(const std::array<Point, 3> &f, const std::array<Index, 3> &fv, const std::array<Point, 3> &g,
                          const std::array<Index, 3> &gv) {
    int fShared[3], gShared[3], nShared = 0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            if (fv[i] == gv[j]) {
                fShared[nShared] = i;
                gShared[nShared] = j;
                ++nShared;
            }
    if (nShared == 0) return CGAL::do_intersect(Triangle(f[0], f[1], f[2]), Triangle(g[0], g[1], g[2]));
    if (nShared >= 3) return true; // the same triangle twice on the boundary
    if (nShared == 2) {
        const Point &a = f[fShared[0]], &b = f[fShared[1]];
        const Point &c = f[3 - fShared[0] - fShared[1]];
        const Point &d = g[3 - gShared[0] - gShared[1]];
        if (CGAL::orientation(a, b, c, d) != CGAL::COPLANAR) return false;
        return CGAL::coplanar_orientation(a, b, c, d) == CGAL::POSITIVE;
    }
    const int fp = fShared[0], gp = gShared[0];
    const Segment fOpposite(f[(fp + 1) % 3], f[(fp + 2) % 3]);
    const Segment gOpposite(g[(gp + 1) % 3], g[(gp + 2) % 3]);
    return CGAL::do_intersect(Triangle(g[0], g[1], g[2]), fOpposite) ||
           CGAL::do_intersect(Triangle(f[0], f[1], f[2]), gOpposite);
}

using ExactKernel = CGAL::Exact_predicates_exact_constructions_kernel;

// Two boundary triangles that meet beyond their shared vertices: is it a penetration (a defect) or a
// zero-thickness contact? Decided with exact constructions (only for the few pairs that meet):
//  - coplanar, overlapping in positive area: outward normals the same way means both tets lie on the same
//    side, i.e. overlapping cells (defect); opposite normals is a crack (the tets face each other);
//  - not coplanar: the intersection is a segment or a point on the common line. The faces cross (defect)
//    iff it has a point inside both triangles (not on an edge); the midpoint of the segment is such a point
//    whenever one exists, because the intersection of the two open triangles with the line is an open
//    interval whose closure is the segment.
bool penetrates(const std::array<Point, 3> &f, const std::array<Point, 3> &g) {
    auto exact = [](const Point &p) { return ExactKernel::Point_3(p.x(), p.y(), p.z()); };
    const ExactKernel::Triangle_3 tf(exact(f[0]), exact(f[1]), exact(f[2]));
    const ExactKernel::Triangle_3 tg(exact(g[0]), exact(g[1]), exact(g[2]));
    const auto result = CGAL::intersection(tf, tg);
    if (!result) return false;
    const bool coplanar = tf.supporting_plane().has_on(tg.vertex(0)) && tf.supporting_plane().has_on(tg.vertex(1)) &&
                          tf.supporting_plane().has_on(tg.vertex(2));
    if (coplanar) {
        const bool area = boost::get<ExactKernel::Triangle_3>(&*result) != nullptr ||
                          boost::get<std::vector<ExactKernel::Point_3>>(&*result) != nullptr;
        if (!area) return false;
        const auto nf = CGAL::cross_product(tf.vertex(1) - tf.vertex(0), tf.vertex(2) - tf.vertex(0));
        const auto ng = CGAL::cross_product(tg.vertex(1) - tg.vertex(0), tg.vertex(2) - tg.vertex(0));
        return CGAL::is_positive(nf * ng);
    }
    const auto *segment = boost::get<ExactKernel::Segment_3>(&*result);
    if (!segment) return false;
    const ExactKernel::Point_3 mid = CGAL::midpoint(segment->source(), segment->target());
    for (const ExactKernel::Triangle_3 *t : {&tf, &tg})
        for (int k = 0; k < 3; ++k)
            if (ExactKernel::Segment_3(t->vertex(k), t->vertex((k + 1) % 3)).has_on(mid)) return false;
    return true;
}

} // namespace

EdgeDefects findOpenBoundaryEdges(const std::vector<BoundaryTriangle> &boundary, size_t maxListed) {
    std::vector<uint64_t> edges;
    edges.reserve(3 * boundary.size());
    for (const BoundaryTriangle &t : boundary)
        for (int i = 0; i < 3; ++i) edges.push_back(edgeKey(t.v[i], t.v[(i + 1) % 3]));
    std::sort(edges.begin(), edges.end());
    EdgeDefects defects;
    for (size_t i = 0; i < edges.size();) {
        size_t j = i;
        while (j < edges.size() && edges[j] == edges[i]) ++j;
        if (j - i != 2) {
            ++defects.count;
            if (defects.firstEdges.size() < 2 * maxListed) {
                defects.firstEdges.push_back(edges[i] >> 32);
                defects.firstEdges.push_back(edges[i] & 0xFFFFFFFFu);
            }
        }
        i = j;
    }
    return defects;
}

IntersectionDefects findBoundarySelfIntersections(const TetMesh &mesh, const std::vector<BoundaryTriangle> &boundary,
                                                  size_t maxListedPairs) {
    std::vector<Box> boxes;
    boxes.reserve(boundary.size());
    for (size_t i = 0; i < boundary.size(); ++i) {
        CGAL::Bbox_3 b;
        for (Index v : boundary[i].v) b += CGAL::Bbox_3(mesh.x[v], mesh.y[v], mesh.z[v], mesh.x[v], mesh.y[v], mesh.z[v]);
        boxes.emplace_back(b, i);
    }
    auto points = [&](size_t i) {
        const std::array<Index, 3> &v = boundary[i].v;
        return std::array<Point, 3>{Point(mesh.x[v[0]], mesh.y[v[0]], mesh.z[v[0]]),
                                    Point(mesh.x[v[1]], mesh.y[v[1]], mesh.z[v[1]]),
                                    Point(mesh.x[v[2]], mesh.y[v[2]], mesh.z[v[2]])};
    };
    IntersectionDefects defects;
    auto callback = [&](const Box &a, const Box &b) {
        const size_t i = a.info(), j = b.info();
        const std::array<Point, 3> pi = points(i), pj = points(j);
        if (!meetBeyondSharedPart(pi, boundary[i].v, pj, boundary[j].v)) return;
        const bool crossing = penetrates(pi, pj);
        uint64_t &count = crossing ? defects.pairs : defects.contacts;
        std::vector<uint64_t> &first = crossing ? defects.firstTets : defects.firstContactTets;
        ++count;
        if (first.size() < 2 * maxListedPairs) {
            first.push_back(std::min(boundary[i].tet, boundary[j].tet));
            first.push_back(std::max(boundary[i].tet, boundary[j].tet));
        }
    };
    // Closed boxes: triangles that merely touch are candidates and the exact test decides.
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), callback);
    return defects;
}

// Error bound of the sum: each triple product of (rounded-once) differences costs at most 8 roundings
// (3 differences, 6 products, 5 additions bounded as gamma(8) relative to the absolute products), and the
// recursive sum of n terms adds gamma(n - 1) relative to the sum of absolute terms (Higham, section 4.2);
// together at most gamma(n + 8) times the sum of the per-term magnitudes.
VolumeSum boundaryVolume(const TetMesh &mesh, const std::vector<BoundaryTriangle> &boundary, Vec3 origin) {
    VolumeSum sum;
    double magnitudes = 0;
    for (const BoundaryTriangle &t : boundary) {
        double value, magnitude;
        tripleProduct(mesh.position(t.v[0]) - origin, mesh.position(t.v[1]) - origin, mesh.position(t.v[2]) - origin,
                      value, magnitude);
        sum.sixVolume += value;
        magnitudes += magnitude;
    }
    sum.errorBound = gamma(double(boundary.size()) + 8) * magnitudes;
    return sum;
}

VolumeSum tetrahedraVolume(const TetMesh &mesh, const std::vector<std::array<Index, 4>> &tets, Vec3 origin) {
    VolumeSum sum;
    double magnitudes = 0;
    for (const std::array<Index, 4> &t : tets) {
        // The same rounded q = p - origin as boundaryVolume, so that in exact arithmetic both sums are
        // evaluated on identical points and agree whenever every interior face cancels.
        const Vec3 q0 = mesh.position(t[0]) - origin;
        double value, magnitude;
        tripleProduct((mesh.position(t[1]) - origin) - q0, (mesh.position(t[2]) - origin) - q0,
                      (mesh.position(t[3]) - origin) - q0, value, magnitude);
        sum.sixVolume += value;
        magnitudes += magnitude;
    }
    sum.errorBound = gamma(double(tets.size()) + 8) * magnitudes;
    return sum;
}

} // namespace tetscan
