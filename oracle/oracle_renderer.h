// The oracle: a slow, independent reference renderer (SPEC sections 1 and 4, docs/oracle.md).
//
// Embree (robust mode) is used only to FIND the tetrahedra a pixel ray may cross: every tetrahedron's own
// four faces, each slightly enlarged so that float rounding cannot lose a tetrahedron, and an intersection
// filter that records every hit and rejects it so the traversal goes on. Double-precision clipping
// (tet_ray_clip.h) then decides each candidate's chord, and the emission-absorption integral is evaluated
// per chord (oracle_integrator.h). Shares with the production renderer only the mesh, the camera and the
// transfer-function definition.
#pragma once

#include "core/image.h"
#include "scene/scene.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace tetscan {

struct OracleOptions {
    bool showProgress = false; // a progress bar on stderr (shown only when stderr is a terminal)
    int threads = 0;           // worker threads; 0: all cores
};

struct OracleStats {
    uint64_t rays = 0;
    uint64_t embreeHits = 0;      // triangle hits recorded by the filter
    uint64_t candidateTets = 0;   // distinct tetrahedra proposed by Embree, summed over rays
    // Chords of tetrahedra that Embree did not propose, found by the walk to the neighbours of those with a
    // chord (docs/oracle.md): rays nearly parallel to the faces they cross.
    uint64_t recoveredTets = 0;
    uint64_t segments = 0;        // non-empty chords
    uint64_t pieces = 0;          // pieces with linear colour and opacity integrated
    uint64_t quadratureNodes = 0; // integrand evaluations of the emission quadrature
    double maxOverlap = 0;        // largest overlap of consecutive chords along a ray (world units)
    // Tetrahedra so thin (inradius below the float margin, see docs/oracle.md) that their enlargement was
    // capped: for these alone a grazing ray could be lost by Embree's float arithmetic.
    uint64_t tetsWithoutMarginGuarantee = 0;
    double marginWorld = 0; // the face offset of the enlarged Embree geometry (world units)
    double buildSeconds = 0, renderSeconds = 0;
};

// One chord of a pixel ray, for debugging lost or doubled crossings.
struct OracleSegment {
    Index tet = 0;
    double tEnter = 0, tExit = 0; // ray parameters (world distance = t * |direction|)
    double sEnter = 0, sExit = 0; // scalar at entry and exit
};

struct OraclePixel {
    double rgba[4] = {0, 0, 0, 0};       // premultiplied, before rounding to float
    std::vector<Index> candidates;       // tetrahedra Embree proposed, sorted
    std::vector<OracleSegment> segments; // non-empty chords, front to back (before overlap trimming)
};

// Production resolves a ray exactly through an edge or a vertex, or lying in a face plane, as the ray of the
// pixel point shifted by (+e, +e^2) for an infinitesimal e > 0 (x right, y down; docs/design.md,
// "Watertight coverage"). Comparisons with the oracle realise it with these finite shifts, in pixels: far
// above the rounding of a ray (2^-52 relative) and far below a pixel; the y shift is smaller again, so it
// decides only where the x shift cannot (a plane containing the image's x direction).
inline constexpr double kTieShiftX = 1e-7;
inline constexpr double kTieShiftY = 1e-10;

class OracleRenderer {
  public:
    // Builds the Embree scene. The mesh must be positively oriented (the renderer's repairs guarantee it);
    // `scalar` must have one value per vertex (point data) or per tetrahedron (cell data). Throws
    // std::invalid_argument for a scalar of the wrong size or a clearly inverted tetrahedron, and
    // std::runtime_error if Embree fails. The referenced objects must outlive the renderer.
    OracleRenderer(const TetMesh &mesh, const ScalarBinding &scalar, const TransferFunction &tf, const Camera &camera);
    ~OracleRenderer();
    OracleRenderer(const OracleRenderer &) = delete;
    OracleRenderer &operator=(const OracleRenderer &) = delete;

    // The whole image, rows in parallel; the result does not depend on the thread count.
    Image render(const OracleOptions &options = {}, OracleStats *stats = nullptr) const;
    // One pixel with its candidate tetrahedra and chords.
    OraclePixel tracePixel(int i, int j) const;
    // Any ray from the camera's region of space (the float margin is sized for the camera's rays).
    OraclePixel traceRay(const Ray &ray) const;

    const OracleStats &buildStats() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Renders scene.camera's image of scene.mesh with scene.tf. Throws std::invalid_argument if the scene has
// no camera or transfer function.
Image renderOracle(const Scene &scene, const OracleOptions &options = {}, OracleStats *stats = nullptr);

} // namespace tetscan
