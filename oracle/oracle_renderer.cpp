#include "oracle/oracle_renderer.h"

#include "core/cpu_timer.h"
#include "core/progress.h"
#include "oracle/oracle_integrator.h"
#include "oracle/tet_ray_clip.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

namespace tetscan {

namespace {

// Unit roundoff of float: a double rounded to float moves by at most this fraction of its magnitude.
constexpr double kFloatRoundoff = 0x1p-24;

// The enlarged faces sit this many float roundoffs of the scene scale S = R + max |ray origin - centre|
// (R: the mesh's half-diagonal) outside the true faces. What can separate Embree's float picture from
// the double one, each at most a few roundoffs of S: rounding the enlarged vertices (1), the ray origin
// and direction (2, the direction's error growing with the distance travelled, at most S), and Embree's
// robust-mode edge tests in float relative to the ray origin (a handful); 32 leaves a factor of ~4.
constexpr double kMarginRoundoffs = 32;

// Same vertex order as tet_ray_clip.cpp (outward normals); Embree culls no side, so only the
// triangle's position matters here.
constexpr unsigned kFaceCorners[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

// The context handed through rtcIntersect1 to the filter: Embree's context first, so the filter can
// cast back (the extension pattern of the Embree 3 API manual, RTCIntersectContext).
struct CollectContext {
    RTCIntersectContext base;
    std::vector<unsigned> *primitives;
};

// Records every hit and rejects it (valid = 0), so the traversal reports all triangles along the ray.
void collectAndReject(const RTCFilterFunctionNArguments *args) {
    auto *ctx = reinterpret_cast<CollectContext *>(args->context);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] == 0) continue;
        ctx->primitives->push_back(RTCHitN_primID(args->hit, args->N, i));
        args->valid[i] = 0;
    }
}

void recordEmbreeError(void *userPtr, RTCError code, const char *message) {
    auto *sink = static_cast<std::string *>(userPtr);
    if (sink->empty()) sink->assign("Embree error " + std::to_string(int(code)) + ": " + (message ? message : ""));
}

struct RayScratch {
    std::vector<unsigned> primitives;
    std::vector<Index> tets;
    std::vector<OracleSegment> segments;
    std::vector<Index> examined, frontier; // the neighbour walk (trace): tets clipped beyond the candidates; to visit
};

// No tetrahedron on that side of a face (the mesh boundary).
constexpr Index kNoNeighbour = std::numeric_limits<Index>::max();

// The tetrahedron across each face of each tetrahedron (4 t + k: the face opposite vertex k), or
// kNoNeighbour: the oracle's own adjacency, from sorting the faces' vertex triples (independent of the
// renderer's face table). A face shared by more than two tetrahedra (an invalid mesh) links none of them.
std::vector<Index> faceNeighbours(const TetMesh &mesh) {
    struct Occurrence {
        std::array<Index, 3> key;
        size_t slot; // 4 t + k
    };
    std::vector<Occurrence> faces;
    faces.reserve(4 * mesh.tetCount());
    for (size_t t = 0; t < mesh.tetCount(); ++t)
        for (int k = 0; k < 4; ++k) {
            std::array<Index, 3> key;
            for (int c = 0, n = 0; c < 4; ++c)
                if (c != k) key[size_t(n++)] = mesh.tets[t][size_t(c)];
            std::sort(key.begin(), key.end());
            faces.push_back({key, 4 * t + size_t(k)});
        }
    std::sort(faces.begin(), faces.end(), [](const Occurrence &a, const Occurrence &b) {
        return a.key != b.key ? a.key < b.key : a.slot < b.slot;
    });
    std::vector<Index> neighbour(faces.size(), kNoNeighbour);
    for (size_t a = 0; a < faces.size();) {
        size_t b = a + 1;
        while (b < faces.size() && faces[b].key == faces[a].key) ++b;
        if (b - a == 2) {
            neighbour[faces[a].slot] = Index(faces[a + 1].slot / 4);
            neighbour[faces[a + 1].slot] = Index(faces[a].slot / 4);
        }
        a = b;
    }
    return neighbour;
}

struct RayResult {
    OracleAccumulator acc;
    double maxOverlap = 0;
    uint64_t hits = 0, candidates = 0, recovered = 0, segments = 0;
};

} // namespace

struct OracleRenderer::Impl {
    const TetMesh &mesh;
    const ScalarBinding &scalar;
    const Camera &camera;
    OracleIntegrator integrator;
    Vec3 centre;
    OracleStats build;
    std::string embreeError;
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<Index> neighbours; // faceNeighbours(mesh)

    Impl(const TetMesh &m, const ScalarBinding &s, const TransferFunction &tf, const Camera &c)
        : mesh(m), scalar(s), camera(c), integrator(tf) {}
    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }

    void checkInputs() const;
    double marginWorld() const;
    void buildScene();
    void trace(const Ray &ray, RayScratch &scratch, RayResult &result, OraclePixel *detail) const;
};

void OracleRenderer::Impl::checkInputs() const {
    const size_t expected = scalar.association == FieldAssociation::Point ? mesh.vertexCount() : mesh.tetCount();
    if (scalar.values.size() != expected)
        throw std::invalid_argument("oracle: scalar \"" + scalar.name + "\" has " +
                                    std::to_string(scalar.values.size()) + " values, the mesh needs " +
                                    std::to_string(expected));
    if (mesh.tetCount() > (uint64_t(std::numeric_limits<unsigned>::max()) - 3) / 4)
        throw std::invalid_argument("oracle: too many tetrahedra for Embree's 32-bit primitive ids");
    for (size_t t = 0; t < mesh.tetCount(); ++t) {
        for (Index v : mesh.tets[t])
            if (v >= mesh.vertexCount())
                throw std::invalid_argument("oracle: tetrahedron " + std::to_string(t) +
                                            " has vertex index out of range");
        const Vec3 p0 = mesh.position(mesh.tets[t][0]);
        const Vec3 e1 = mesh.position(mesh.tets[t][1]) - p0, e2 = mesh.position(mesh.tets[t][2]) - p0,
                   e3 = mesh.position(mesh.tets[t][3]) - p0;
        const double det = dot(e1, cross(e2, e3));
        // Shewchuk's orient3d bound (7 eps times the permanent, which is at most 6 |e1||e2||e3|) with
        // the roundings of the edge vectors on top: below -16 DBL_EPSILON |e1||e2||e3| the sign is certain.
        if (det < -16 * DBL_EPSILON * length(e1) * length(e2) * length(e3))
            throw std::invalid_argument("oracle: tetrahedron " + std::to_string(t) +
                                        " is inverted (the mesh must be repaired first)");
    }
}

double OracleRenderer::Impl::marginWorld() const {
    const BBox box = mesh.bounds();
    const double radius = 0.5 * box.diagonal();
    double originReach = length(camera.eye() - centre);
    if (camera.orthographic()) originReach += std::hypot(camera.halfWidth(), camera.halfHeight());
    return kMarginRoundoffs * kFloatRoundoff * (radius + originReach);
}

void OracleRenderer::Impl::buildScene() {
    const double t0 = wallSeconds();
    const BBox box = mesh.bounds();
    centre = box.empty() ? Vec3{0, 0, 0} : box.center();
    const double margin = marginWorld();
    const double radius = 0.5 * box.diagonal();
    build.marginWorld = margin;

    device = rtcNewDevice(nullptr);
    if (!device) throw std::runtime_error("oracle: cannot create an Embree device");
    rtcSetDeviceErrorFunction(device, recordEmbreeError, &embreeError);
    if (!rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED) ||
        rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_BACKFACE_CULLING_ENABLED))
        throw std::runtime_error("oracle: this Embree build lacks filter functions or culls back faces");
    scene = rtcNewScene(device);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);

    const size_t tets = mesh.tetCount();
    if (tets == 0) { // nothing to find: an empty committed scene answers every ray with no hit
        rtcCommitScene(scene);
        build.buildSeconds = wallSeconds() - t0;
        return;
    }
    RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto *vertices = static_cast<float *>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4 * tets));
    auto *triangles = static_cast<unsigned *>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), 4 * tets));
    if (!vertices || !triangles) {
        rtcReleaseGeometry(geom);
        throw std::runtime_error("oracle: " +
                                 (embreeError.empty() ? std::string("Embree buffer allocation failed") : embreeError));
    }
    std::mutex statsMutex;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, tets), [&](const tbb::blocked_range<size_t> &range) {
        uint64_t capped = 0;
        for (size_t t = range.begin(); t != range.end(); ++t) {
            Vec3 p[4];
            for (int k = 0; k < 4; ++k)
                p[k] = mesh.position(mesh.tets[t][size_t(k)]);
            // Offsetting every face plane of a tetrahedron outwards by m is the homothety about its
            // incentre I with ratio 1 + m / r (r: inradius, the common distance of I to the faces).
            double area[4], areaSum = 0;
            for (int k = 0; k < 4; ++k) {
                const Vec3 a = p[kFaceCorners[k][0]], b = p[kFaceCorners[k][1]], c = p[kFaceCorners[k][2]];
                area[k] = 0.5 * length(cross(b - a, c - a));
                areaSum += area[k];
            }
            Vec3 incentre{0, 0, 0};
            for (int k = 0; k < 4; ++k)
                incentre += p[k] * (area[k] / areaSum);
            const double volume = std::fabs(orientDeterminant(p[0], p[1], p[2], p[3])) / 6.0;
            const double inradius = 3.0 * volume / areaSum;
            double reach = 0;
            for (int k = 0; k < 4; ++k)
                reach = std::max(reach, length(p[k] - incentre));
            double growth = inradius > 0 ? margin / inradius : std::numeric_limits<double>::infinity();
            // A sliver thinner than the margin would grow without bound; cap its vertices' displacement
            // at the mesh's diameter and count it (docs/oracle.md: the only case without a guarantee).
            const double maxGrowth = reach > 0 ? 2.0 * radius / reach : 0.0;
            if (!(growth <= maxGrowth)) {
                growth = maxGrowth;
                if (!(growth * inradius >= margin)) ++capped;
            }
            for (int k = 0; k < 4; ++k) {
                const Vec3 q = (incentre - centre) + (p[k] - incentre) * (1.0 + growth);
                float *out = vertices + 3 * (4 * t + size_t(k));
                out[0] = float(q.x), out[1] = float(q.y), out[2] = float(q.z);
            }
            for (int k = 0; k < 4; ++k) {
                unsigned *tri = triangles + 3 * (4 * t + size_t(k));
                for (int c = 0; c < 3; ++c)
                    tri[c] = unsigned(4 * t + kFaceCorners[k][c]);
            }
        }
        if (capped) {
            std::lock_guard<std::mutex> lock(statsMutex);
            build.tetsWithoutMarginGuarantee += capped;
        }
    });
    rtcSetGeometryIntersectFilterFunction(geom, collectAndReject);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene);
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE || !embreeError.empty())
        throw std::runtime_error("oracle: " +
                                 (embreeError.empty() ? std::string("Embree scene build failed") : embreeError));
    neighbours = faceNeighbours(mesh);
    build.buildSeconds = wallSeconds() - t0;
}

void OracleRenderer::Impl::trace(const Ray &ray, RayScratch &s, RayResult &r, OraclePixel *detail) const {
    s.primitives.clear();
    CollectContext ctx;
    rtcInitIntersectContext(&ctx.base);
    ctx.primitives = &s.primitives;
    RTCRayHit rh{};
    const Vec3 origin = ray.origin - centre;
    rh.ray.org_x = float(origin.x), rh.ray.org_y = float(origin.y), rh.ray.org_z = float(origin.z);
    rh.ray.dir_x = float(ray.direction.x), rh.ray.dir_y = float(ray.direction.y), rh.ray.dir_z = float(ray.direction.z);
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx.base, &rh);
    r.hits += s.primitives.size();

    s.tets.clear();
    for (unsigned prim : s.primitives)
        s.tets.push_back(Index(prim / 4));
    std::sort(s.tets.begin(), s.tets.end());
    s.tets.erase(std::unique(s.tets.begin(), s.tets.end()), s.tets.end());
    r.candidates += s.tets.size();

    s.segments.clear();
    const bool cellData = scalar.association == FieldAssociation::Cell;
    // A candidate's chord, if any, joins the segments; whether it had one is returned.
    auto clip = [&](Index tet) {
        const std::optional<TetChord> chord = clipRayToTet(mesh, tet, ray);
        if (!chord) return false;
        OracleSegment seg;
        seg.tet = tet;
        seg.tEnter = chord->tEnter;
        seg.tExit = chord->tExit;
        if (cellData) {
            seg.sEnter = seg.sExit = scalar.values[tet];
        } else {
            seg.sEnter = interpolateInTet(mesh, tet, scalar.values, ray.origin + ray.direction * seg.tEnter);
            seg.sExit = interpolateInTet(mesh, tet, scalar.values, ray.origin + ray.direction * seg.tExit);
        }
        s.segments.push_back(seg);
        return true;
    };
    s.frontier.clear();
    for (Index tet : s.tets)
        if (clip(tet)) s.frontier.push_back(tet);
    // The neighbours of every tetrahedron with a chord, until none has one that is not known yet: a ray that
    // crosses a tetrahedron through two faces nearly parallel to it can miss its float triangles in Embree
    // (found by the render fuzzer: a ray along the diagonal shared by a six-split cube's tetrahedra, every
    // Embree hit of one of them lost), but it enters it from a neighbour that has a chord. The walk finds
    // every tetrahedron connected to one that Embree found through faces the ray crosses.
    // Examined so far: the candidates (s.tets, sorted) and the neighbours clipped beyond them (sorted too).
    s.examined.clear();
    while (!s.frontier.empty()) {
        const Index tet = s.frontier.back();
        s.frontier.pop_back();
        for (int k = 0; k < 4; ++k) {
            const Index next = neighbours[4 * size_t(tet) + size_t(k)];
            if (next == kNoNeighbour || std::binary_search(s.tets.begin(), s.tets.end(), next)) continue;
            const auto at = std::lower_bound(s.examined.begin(), s.examined.end(), next); // kept sorted
            if (at != s.examined.end() && *at == next) continue;
            s.examined.insert(at, next);
            if (clip(next)) {
                s.frontier.push_back(next);
                ++r.recovered;
            }
        }
    }
    std::sort(s.segments.begin(), s.segments.end(), [](const OracleSegment &a, const OracleSegment &b) {
        if (a.tEnter != b.tEnter) return a.tEnter < b.tEnter;
        if (a.tExit != b.tExit) return a.tExit < b.tExit;
        return a.tet < b.tet;
    });
    r.segments += s.segments.size();
    if (detail) {
        detail->candidates = s.tets;
        detail->segments = s.segments;
    }

    // Front to back. Chords of a valid mesh only touch (shared faces give bit-identical crossings); where
    // they overlap by rounding at an edge or vertex, or in an invalid mesh, each point is counted once.
    const double speed = length(ray.direction); // world distance per unit of t
    double covered = 0;
    for (const OracleSegment &seg : s.segments) {
        double start = seg.tEnter, sStart = seg.sEnter;
        if (covered > start) {
            r.maxOverlap = std::max(r.maxOverlap, (std::min(covered, seg.tExit) - start) * speed);
            if (covered >= seg.tExit) continue;
            sStart = seg.sEnter + (seg.sExit - seg.sEnter) * (covered - seg.tEnter) / (seg.tExit - seg.tEnter);
            start = covered;
        }
        integrator.addSegment((seg.tExit - start) * speed, sStart, seg.sExit, r.acc);
        covered = seg.tExit;
        if (r.acc.transmittance() < kTerminationTransmittance) break;
    }
}

OracleRenderer::OracleRenderer(const TetMesh &mesh, const ScalarBinding &scalar, const TransferFunction &tf,
                               const Camera &camera)
    : impl_(std::make_unique<Impl>(mesh, scalar, tf, camera)) {
    impl_->checkInputs();
    impl_->buildScene();
}

OracleRenderer::~OracleRenderer() = default;

const OracleStats &OracleRenderer::buildStats() const { return impl_->build; }

OraclePixel OracleRenderer::traceRay(const Ray &ray) const {
    RayScratch scratch;
    RayResult result;
    OraclePixel pixel;
    impl_->trace(ray, scratch, result, &pixel);
    for (int c = 0; c < 3; ++c)
        pixel.rgba[c] = double(result.acc.rgb[c]);
    pixel.rgba[3] = double(result.acc.alpha());
    return pixel;
}

OraclePixel OracleRenderer::tracePixel(int i, int j) const { return traceRay(impl_->camera.pixelRay(i, j)); }

Image OracleRenderer::render(const OracleOptions &options, OracleStats *stats) const {
    const double t0 = wallSeconds();
    const int width = impl_->camera.width(), height = impl_->camera.height();
    Image image(width, height);
    OracleStats total = impl_->build;
    std::mutex totalMutex;
    Progress progress("oracle", uint64_t(height), options.showProgress);
    auto rows = [&](const tbb::blocked_range<int> &range) {
        RayScratch scratch;
        OracleStats local;
        for (int j = range.begin(); j != range.end(); ++j) {
            for (int i = 0; i < width; ++i) {
                RayResult r;
                impl_->trace(impl_->camera.pixelRay(i, j), scratch, r, nullptr);
                float *px = image.pixel(i, j);
                for (int c = 0; c < 3; ++c)
                    px[c] = float(std::min(1.0L, std::max(0.0L, r.acc.rgb[c])));
                px[3] = float(std::min(1.0L, std::max(0.0L, r.acc.alpha())));
                ++local.rays;
                local.embreeHits += r.hits;
                local.candidateTets += r.candidates;
                local.recoveredTets += r.recovered;
                local.segments += r.segments;
                local.pieces += r.acc.pieces;
                local.quadratureNodes += r.acc.quadratureNodes;
                local.maxOverlap = std::max(local.maxOverlap, r.maxOverlap);
            }
            progress.advance(1);
        }
        std::lock_guard<std::mutex> lock(totalMutex);
        total.rays += local.rays;
        total.embreeHits += local.embreeHits;
        total.candidateTets += local.candidateTets;
        total.recoveredTets += local.recoveredTets;
        total.segments += local.segments;
        total.pieces += local.pieces;
        total.quadratureNodes += local.quadratureNodes;
        total.maxOverlap = std::max(total.maxOverlap, local.maxOverlap);
    };
    // One row per task: rows differ widely in cost (empty background against the mesh's silhouette).
    if (options.threads > 0) {
        tbb::task_arena arena(options.threads);
        arena.execute([&] { tbb::parallel_for(tbb::blocked_range<int>(0, height, 1), rows); });
    } else {
        tbb::parallel_for(tbb::blocked_range<int>(0, height, 1), rows);
    }
    progress.finish();
    total.renderSeconds = wallSeconds() - t0;
    if (stats) *stats = total;
    return image;
}

Image renderOracle(const Scene &scene, const OracleOptions &options, OracleStats *stats) {
    if (!scene.camera) throw std::invalid_argument("oracle: the scene has no camera");
    if (!scene.tf) throw std::invalid_argument("oracle: the scene has no transfer function");
    OracleRenderer renderer(scene.mesh, scene.scalar, *scene.tf, *scene.camera);
    return renderer.render(options, stats);
}

} // namespace tetscan
