// generate_default_scene: writes data/default-scene.vtk, the bundled scene of the README's first command.
//
// A genuinely unstructured, non-convex mesh with analytic fields (docs/default-scene.md): CGAL's 3D mesh
// generator (Mesh_3, Delaunay refinement of Rineau & Yvinec, "A generic software design for Delaunay
// refinement meshing", CGAL 5.5 manual "3D Mesh Generation") on an implicit domain, a torus with a
// spherical bite out of its top. Rays through the hole leave the mesh and re-enter it, and the bite
// makes a concave dent, so the renderer's gap handling is exercised from most views.
//
// Determinism: the domain's random generator is seeded explicitly (kSeed), make_mesh_3 reseeds CGAL's default
// generator itself, the refinement is sequential, and the sliver perturbation and exudation run without
// their default time limit (which would make the result depend on machine speed and load), so the same
// CGAL version writes the same bytes every run.
//
// Usage: generate_default_scene OUTPUT.vtk
#include "core/error.h"
#include "mesh/face_table.h"
#include "mesh/vtk_writer.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/make_mesh_3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <unordered_map>

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using MeshDomain = CGAL::Labeled_mesh_domain_3<K>;
using Triangulation = CGAL::Mesh_triangulation_3<MeshDomain, CGAL::Default, CGAL::Sequential_tag>::type;
using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Triangulation>;
using Criteria = CGAL::Mesh_criteria_3<Triangulation>;

// The domain (all lengths in scene units): a torus around the z axis and a ball removed from its top.
constexpr double kRingRadius = 1.0;  // R, centre of the tube
constexpr double kTubeRadius = 0.45; // r
constexpr double kBiteRadius = 0.35; // the bite reaches down to z = r - 0.35 = 0.1, so the tube stays whole
const Point kBiteCentre(kRingRadius, 0.0, kTubeRadius);

// Mesh_3 criteria. Sizes are chosen for about 40k tetrahedra (a ~1.5 MB binary file): cell_size bounds
// the circumradius; facet_distance 0.005 keeps the boundary within 1% of r of the true surface.
constexpr double kFacetAngleDeg = 30;
constexpr double kFacetSize = 0.08;
constexpr double kFacetDistance = 0.005;
constexpr double kCellRadiusEdgeRatio = 2.0;
constexpr double kCellSize = 0.09;
constexpr unsigned kSeed = 20240601;
// Bisection accuracy of surface points, relative to the bounding sphere (CGAL's default is 1e-3).
constexpr double kRelativeErrorBound = 1e-6;

// Signed distance-like function, negative inside: max(torus, -ball) is the torus minus the ball.
K::FT domainFunction(const Point &p) {
    const double rho = std::sqrt(p.x() * p.x() + p.y() * p.y());
    const double torus = std::sqrt((rho - kRingRadius) * (rho - kRingRadius) + p.z() * p.z()) - kTubeRadius;
    const double ball = std::sqrt(CGAL::to_double(CGAL::squared_distance(p, kBiteCentre))) - kBiteRadius;
    return std::max(torus, -ball);
}

// "density": three Gaussian lumps on the ring at 90, 210 and 330 degrees, with amplitudes 1, 0.7, 0.4 and
// width sigma = 0.3, over a background of 0.05. Formula in docs/default-scene.md.
double density(tetscan::Vec3 p) {
    constexpr double kPi = 3.14159265358979323846;
    constexpr double kSigma = 0.3;
    const double amplitude[3] = {1.0, 0.7, 0.4};
    const double angleDeg[3] = {90, 210, 330};
    double sum = 0.05;
    for (int i = 0; i < 3; ++i) {
        const double a = angleDeg[i] * kPi / 180;
        const tetscan::Vec3 c{kRingRadius * std::cos(a), kRingRadius * std::sin(a), 0};
        const tetscan::Vec3 d = p - c;
        sum += amplitude[i] * std::exp(-dot(d, d) / (2 * kSigma * kSigma));
    }
    return sum;
}

// "velocity": a swirl around the z axis with a vertical stretch, v = (-y, x, 0.5 z).
tetscan::Vec3 velocity(tetscan::Vec3 p) { return {-p.y, p.x, 0.5 * p.z}; }

tetscan::TetMesh generate() {
    CGAL::Random rng(kSeed);
    namespace params = CGAL::parameters;
    // The bounding sphere must contain the domain: radius R + r + margin. (Sphere_3 takes the squared radius.)
    const double bound = kRingRadius + kTubeRadius + 0.5;
    MeshDomain domain = MeshDomain::create_implicit_mesh_domain(
        domainFunction, K::Sphere_3(CGAL::ORIGIN, bound * bound), params::relative_error_bound = kRelativeErrorBound,
        params::p_rng = &rng);
    Criteria criteria(params::facet_angle = kFacetAngleDeg, params::facet_size = kFacetSize,
                      params::facet_distance = kFacetDistance, params::cell_radius_edge_ratio = kCellRadiusEdgeRatio,
                      params::cell_size = kCellSize);
    // Perturbation and exudation remove slivers. By default each stops after as long as the refinement took
    // (refine_mesh_3.h), which makes the output depend on the machine's speed; time_limit = 0 means none.
    C3t3 c3t3 = CGAL::make_mesh_3<C3t3>(domain, criteria, params::no_lloyd(), params::no_odt(),
                                        params::perturb(params::time_limit = 0), params::exude(params::time_limit = 0));

    tetscan::TetMesh mesh;
    std::unordered_map<Triangulation::Vertex_handle, tetscan::Index> ids;
    for (auto c = c3t3.cells_in_complex_begin(); c != c3t3.cells_in_complex_end(); ++c) {
        std::array<tetscan::Index, 4> tet;
        for (int i = 0; i < 4; ++i) {
            const Triangulation::Vertex_handle v = c->vertex(i);
            auto [it, inserted] = ids.emplace(v, tetscan::Index(mesh.vertexCount()));
            if (inserted) {
                const auto &wp = v->point();
                mesh.addVertex({CGAL::to_double(wp.x()), CGAL::to_double(wp.y()), CGAL::to_double(wp.z())});
            }
            tet[size_t(i)] = it->second;
        }
        mesh.tets.push_back(tet);
    }

    tetscan::Field rho{"density", tetscan::FieldAssociation::Point, 1, {}, "double"};
    tetscan::Field vel{"velocity", tetscan::FieldAssociation::Point, 3, {}, "double"};
    for (tetscan::Index v = 0; v < mesh.vertexCount(); ++v) {
        const tetscan::Vec3 p = mesh.position(v);
        rho.values.push_back(density(p));
        const tetscan::Vec3 u = velocity(p);
        vel.values.insert(vel.values.end(), {u.x, u.y, u.z});
    }
    mesh.pointFields.push_back(std::move(rho));
    mesh.pointFields.push_back(std::move(vel));
    return mesh;
}

} // namespace

int main(int argc, char **argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s OUTPUT.vtk\n", argv[0]);
        return tetscan::kExitUsage;
    }
    try {
        const auto start = std::chrono::steady_clock::now();
        tetscan::TetMesh mesh = generate();
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

        // CGAL's cells are positively oriented exactly; the renderer uses double determinants, so make sure
        // they agree before writing (exudation leaves no slivers flat enough to flip the double sign).
        double volume = 0, minDet = INFINITY;
        for (size_t t = 0; t < mesh.tetCount(); ++t) {
            const auto &v = mesh.tets[t];
            const double det = tetscan::orientDeterminant(mesh.position(v[0]), mesh.position(v[1]), mesh.position(v[2]),
                                                          mesh.position(v[3]));
            minDet = std::min(minDet, det);
            volume += det / 6;
        }
        if (!(minDet > 0)) {
            std::fprintf(stderr, "generate_default_scene: a tetrahedron has double determinant %g\n", minDet);
            return tetscan::kExitInvalidInput;
        }
        tetscan::FaceTableDefects defects;
        tetscan::FaceTable faces = tetscan::buildFaceTable(mesh, {}, &defects);
        if (!defects.ok()) {
            std::fprintf(stderr, "generate_default_scene: face table defects: %llu over-shared, %llu same-side\n",
                         (unsigned long long)defects.overSharedCount, (unsigned long long)defects.sameSideCount);
            return tetscan::kExitInvalidInput;
        }
        tetscan::VtkWriteOptions options;
        options.title = "tetscan default scene: torus with a bite, fields density and velocity";
        tetscan::writeVtkLegacy(mesh, argv[1], options);

        const tetscan::BBox box = mesh.bounds();
        const auto &rho = mesh.pointFields[0].values;
        std::printf("{\"output\":\"%s\", \"vertices\":%zu, \"tetrahedra\":%zu, \"faces\":%zu, "
                    "\"boundary_triangles\":%zu, \"volume\":%.6f, \"min_det\":%.3e, "
                    "\"bounds\":[[%.6f,%.6f,%.6f],[%.6f,%.6f,%.6f]], \"density_range\":[%.6f,%.6f], "
                    "\"mesh_seconds\":%.2f}\n",
                    argv[1], mesh.vertexCount(), mesh.tetCount(), faces.size(), faces.boundaryCount(), volume, minDet,
                    box.lo.x, box.lo.y, box.lo.z, box.hi.x, box.hi.y, box.hi.z,
                    *std::min_element(rho.begin(), rho.end()), *std::max_element(rho.begin(), rho.end()), seconds);
        return tetscan::kExitSuccess;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "generate_default_scene: %s\n", e.what());
        return tetscan::kExitInvalidInput;
    }
}
