#include "mesh/mesh_generators.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace tetscan {

namespace {

using Corners = std::array<int, 4>; // cube corner ids b = di + 2*dj + 4*dk

Vec3 unitCorner(int b) { return {double(b & 1), double((b >> 1) & 1), double((b >> 2) & 1)}; }

// Swaps the 2nd and 3rd corner of every tet whose unit-cube determinant is negative. The unit-cube corners
// are small integers, so the determinant is exact and so is the sign; an axis scaling with positive factors
// keeps it (SOURCE.md applies the same swap to the Blunt Fin split).
template <size_t N> std::array<Corners, N> orientedOnUnitCube(std::array<Corners, N> tets) {
    for (Corners &t : tets)
        if (orientDeterminant(unitCorner(t[0]), unitCorner(t[1]), unitCorner(t[2]), unitCorner(t[3])) < 0)
            std::swap(t[1], t[2]);
    return tets;
}

// ../shared/data/bluntfin/SOURCE.md: the 5-tet split by parity of i + j + k.
const std::array<Corners, 5> kFiveEven =
    orientedOnUnitCube<5>({{{0, 1, 2, 4}, {3, 2, 1, 7}, {5, 1, 4, 7}, {6, 4, 2, 7}, {1, 2, 4, 7}}});
const std::array<Corners, 5> kFiveOdd =
    orientedOnUnitCube<5>({{{1, 0, 3, 5}, {2, 0, 6, 3}, {4, 0, 5, 6}, {7, 3, 6, 5}, {0, 3, 5, 6}}});
// The six monotone paths c0 -> (one axis) -> (two axes) -> c7 around the main diagonal.
const std::array<Corners, 6> kSix =
    orientedOnUnitCube<6>({{{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}}});

void require(bool ok, const std::string &message) {
    if (!ok) throw std::invalid_argument(message);
}

void requireFinite(Vec3 v, const char *name) { require(isFinite(v), std::string(name) + " must be finite"); }

// Grid vertex coordinates along one axis; must increase strictly or the cubes would be flat.
std::vector<double> axisCoordinates(double origin, double spacing, int n, const char *axis) {
    require(std::isfinite(spacing) && spacing > 0, std::string("spacing.") + axis + " must be finite and > 0");
    std::vector<double> c(size_t(n) + 1);
    for (int i = 0; i <= n; ++i)
        c[size_t(i)] = origin + double(i) * spacing;
    for (int i = 0; i < n; ++i)
        require(c[size_t(i)] < c[size_t(i) + 1],
                std::string("spacing.") + axis + " is too small for the origin: grid coordinates coincide");
    require(std::isfinite(c.back()), std::string("grid extent along ") + axis + " overflows");
    return c;
}

void requireCounts(int nx, int ny, int nz, CubeSplit split) {
    require(nx >= 1 && ny >= 1 && nz >= 1, "cube counts nx, ny, nz must be >= 1");
    const uint64_t vertices = uint64_t(nx + 1ull) * uint64_t(ny + 1ull);
    require(vertices <= kMaxIndex && vertices * uint64_t(nz + 1ull) <= kMaxIndex,
            "too many grid vertices for 32-bit indices");
    const uint64_t cubes = uint64_t(nx) * uint64_t(ny) * uint64_t(nz);
    require(cubes * uint64_t(tetsPerCube(split)) <= kMaxIndex, "too many tetrahedra for 32-bit indices");
}

// A block of cubes; `keepCube(i, j, k)` selects which are emitted, `jitter(gridId)` displaces a vertex
// (in absolute units). Only vertices used by an emitted cube are kept, numbered in grid order.
template <class KeepCube, class Jitter>
TetMesh buildGrid(const std::array<std::vector<double>, 3> &axes, CubeSplit split, KeepCube keepCube, Jitter jitter) {
    const size_t nx = axes[0].size() - 1, ny = axes[1].size() - 1, nz = axes[2].size() - 1;
    const size_t sx = nx + 1, sxy = (nx + 1) * (ny + 1);
    auto gridId = [&](size_t i, size_t j, size_t k) { return i + sx * j + sxy * k; };

    constexpr Index kUnused = 0xFFFFFFFFu;
    std::vector<Index> newId(sxy * (nz + 1), kUnused);
    for (size_t k = 0; k < nz; ++k)
        for (size_t j = 0; j < ny; ++j)
            for (size_t i = 0; i < nx; ++i)
                if (keepCube(i, j, k))
                    for (int b = 0; b < 8; ++b)
                        newId[gridId(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1))] = 0;

    TetMesh mesh;
    Index next = 0;
    for (size_t k = 0; k <= nz; ++k)
        for (size_t j = 0; j <= ny; ++j)
            for (size_t i = 0; i <= nx; ++i) {
                const size_t g = gridId(i, j, k);
                if (newId[g] == kUnused) continue;
                newId[g] = next++;
                mesh.addVertex(Vec3{axes[0][i], axes[1][j], axes[2][k]} + jitter(i, j, k));
            }

    for (size_t k = 0; k < nz; ++k)
        for (size_t j = 0; j < ny; ++j)
            for (size_t i = 0; i < nx; ++i) {
                if (!keepCube(i, j, k)) continue;
                std::array<Index, 8> c;
                for (int b = 0; b < 8; ++b)
                    c[size_t(b)] = newId[gridId(i + (b & 1), j + ((b >> 1) & 1), k + ((b >> 2) & 1))];
                auto emit = [&](const auto &pattern) {
                    for (const Corners &t : pattern)
                        mesh.tets.push_back({c[size_t(t[0])], c[size_t(t[1])], c[size_t(t[2])], c[size_t(t[3])]});
                };
                if (split == CubeSplit::Six)
                    emit(kSix);
                else if ((i + j + k) % 2 == 0)
                    emit(kFiveEven);
                else
                    emit(kFiveOdd);
            }
    return mesh;
}

std::array<std::vector<double>, 3> gridAxes(int nx, int ny, int nz, Vec3 origin, Vec3 spacing) {
    requireFinite(origin, "origin");
    return {axisCoordinates(origin.x, spacing.x, nx, "x"), axisCoordinates(origin.y, spacing.y, ny, "y"),
            axisCoordinates(origin.z, spacing.z, nz, "z")};
}

const auto noJitter = [](size_t, size_t, size_t) { return Vec3{}; };

// splitmix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number generators", OOPSLA 2014): fully
// specified here, so generated meshes are the same with every standard library.
struct SplitMix64 {
    uint64_t state;
    uint64_t next() {
        uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    // Uniform in [-1, 1): 53 random bits.
    double symmetricUnit() { return double(next() >> 11) * 0x1.0p-52 - 1.0; }
    // Uniform in [0, n) by rejection (no modulo bias).
    uint64_t below(uint64_t n) {
        const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
        for (;;) {
            uint64_t r = next();
            if (r < limit) return r % n;
        }
    }
};

template <class T> void shuffle(std::vector<T> &v, SplitMix64 &rng) {
    for (size_t i = v.size(); i > 1; --i)
        std::swap(v[i - 1], v[size_t(rng.below(i))]);
}

// The 12 even permutations of (0, 1, 2, 3).
std::array<std::array<int, 4>, 12> evenPermutations() {
    std::array<std::array<int, 4>, 12> out{};
    std::array<int, 4> p = {0, 1, 2, 3};
    size_t n = 0;
    do {
        int inversions = 0;
        for (int i = 0; i < 4; ++i)
            for (int j = i + 1; j < 4; ++j)
                inversions += p[size_t(i)] > p[size_t(j)] ? 1 : 0;
        if (inversions % 2 == 0) out[n++] = p;
    } while (std::next_permutation(p.begin(), p.end()));
    return out;
}

void requireFiniteResult(const TetMesh &mesh, const char *what) {
    for (size_t v = 0; v < mesh.vertexCount(); ++v)
        require(std::isfinite(mesh.x[v]) && std::isfinite(mesh.y[v]) && std::isfinite(mesh.z[v]),
                std::string(what) + " produces a non-finite coordinate");
}

} // namespace

void addPointField(TetMesh &mesh, const std::string &name, const PointFunction &f) {
    Field field;
    field.name = name;
    field.association = FieldAssociation::Point;
    field.components = 1;
    field.sourceType = "double";
    field.values.resize(mesh.vertexCount());
    for (size_t v = 0; v < mesh.vertexCount(); ++v)
        field.values[v] = f(mesh.position(Index(v)));
    mesh.pointFields.push_back(std::move(field));
}

TetMesh singleTetrahedron(const std::array<Vec3, 4> &corners, const std::array<double, 4> &values,
                          const std::string &fieldName) {
    for (const Vec3 &c : corners)
        requireFinite(c, "corner");
    std::array<Vec3, 4> p = corners;
    std::array<double, 4> s = values;
    const double det = orientDeterminant(p[0], p[1], p[2], p[3]);
    require(det != 0, "tetrahedron corners are coplanar");
    if (det < 0) {
        std::swap(p[1], p[2]);
        std::swap(s[1], s[2]);
    }
    TetMesh mesh;
    for (const Vec3 &c : p)
        mesh.addVertex(c);
    mesh.tets.push_back({0, 1, 2, 3});
    Field field;
    field.name = fieldName;
    field.sourceType = "double";
    field.values.assign(s.begin(), s.end());
    mesh.pointFields.push_back(std::move(field));
    return mesh;
}

TetMesh cubeGrid(int nx, int ny, int nz, Vec3 origin, Vec3 spacing, CubeSplit split, const PointFunction &field,
                 const std::string &fieldName) {
    requireCounts(nx, ny, nz, split);
    TetMesh mesh = buildGrid(
        gridAxes(nx, ny, nz, origin, spacing), split, [](size_t, size_t, size_t) { return true; }, noJitter);
    addPointField(mesh, fieldName, field);
    return mesh;
}

TetMesh homogeneousSlab(Vec3 lo, Vec3 hi, double value, int cellsPerAxis, const std::string &fieldName) {
    requireFinite(lo, "lo");
    requireFinite(hi, "hi");
    require(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z, "slab needs lo < hi on every axis");
    const int n = cellsPerAxis;
    requireCounts(n, n, n, CubeSplit::Five);
    // Interpolate rather than step, so the last coordinate is exactly hi.
    std::array<std::vector<double>, 3> axes;
    for (int a = 0; a < 3; ++a) {
        std::vector<double> &c = axes[size_t(a)];
        c.resize(size_t(n) + 1);
        for (int i = 0; i <= n; ++i) {
            const double t = double(i) / double(n);
            c[size_t(i)] = i == n ? hi[a] : lo[a] + (hi[a] - lo[a]) * t;
        }
        for (int i = 0; i < n; ++i)
            require(c[size_t(i)] < c[size_t(i) + 1], "slab too thin for cellsPerAxis");
    }
    TetMesh mesh = buildGrid(
        axes, CubeSplit::Five, [](size_t, size_t, size_t) { return true; }, noJitter);
    addPointField(mesh, fieldName, constantFunction(value));
    return mesh;
}

TetMesh nonConvexU(int n, Vec3 origin, Vec3 spacing, CubeSplit split, const PointFunction &field,
                   const std::string &fieldName) {
    require(n >= 1 && n <= 400, "nonConvexU size n must be in [1, 400]");
    requireCounts(3 * n, 3 * n, n, split);
    const size_t un = size_t(n);
    auto keep = [un](size_t i, size_t j, size_t) { return !(i >= un && i < 2 * un && j >= un); };
    TetMesh mesh = buildGrid(gridAxes(3 * n, 3 * n, n, origin, spacing), split, keep, noJitter);
    addPointField(mesh, fieldName, field);
    return mesh;
}

double maxJitterFraction() { return (std::cbrt(1.0 + 1.0 / (3.0 * std::sqrt(3.0))) - 1.0) / 2.0; }

TetMesh jitteredGrid(int nx, int ny, int nz, double fraction, uint64_t seed, Vec3 origin, Vec3 spacing, CubeSplit split,
                     const PointFunction &field, const std::string &fieldName) {
    requireCounts(nx, ny, nz, split);
    require(std::isfinite(fraction) && fraction >= 0 && fraction < maxJitterFraction(),
            "jitter fraction must be in [0, maxJitterFraction() = " + std::to_string(maxJitterFraction()) + ")");
    const auto axes = gridAxes(nx, ny, nz, origin, spacing);
    // One offset per grid vertex, drawn in grid order whether or not it is used, so a seed means one mesh.
    const size_t sx = size_t(nx) + 1, sy = size_t(ny) + 1, sz = size_t(nz) + 1;
    std::vector<Vec3> offsets(sx * sy * sz);
    SplitMix64 rng{seed};
    for (size_t k = 0; k < sz; ++k)
        for (size_t j = 0; j < sy; ++j)
            for (size_t i = 0; i < sx; ++i) {
                Vec3 &o = offsets[i + sx * (j + sy * k)];
                o.x = rng.symmetricUnit() * fraction * spacing.x;
                o.y = rng.symmetricUnit() * fraction * spacing.y;
                o.z = rng.symmetricUnit() * fraction * spacing.z;
                const bool boundary = i == 0 || j == 0 || k == 0 || i + 1 == sx || j + 1 == sy || k + 1 == sz;
                if (boundary) o = Vec3{};
            }
    auto jitter = [&](size_t i, size_t j, size_t k) { return offsets[i + sx * (j + sy * k)]; };
    TetMesh mesh = buildGrid(
        axes, split, [](size_t, size_t, size_t) { return true; }, jitter);
    addPointField(mesh, fieldName, field);
    return mesh;
}

TetMesh translated(const TetMesh &mesh, Vec3 offset) {
    requireFinite(offset, "offset");
    TetMesh out = mesh;
    for (size_t v = 0; v < out.vertexCount(); ++v) {
        out.x[v] += offset.x;
        out.y[v] += offset.y;
        out.z[v] += offset.z;
    }
    requireFiniteResult(out, "translation");
    return out;
}

TetMesh scaled(const TetMesh &mesh, double factor) {
    require(std::isfinite(factor) && factor > 0, "scale factor must be finite and > 0");
    TetMesh out = mesh;
    for (size_t v = 0; v < out.vertexCount(); ++v) {
        out.x[v] *= factor;
        out.y[v] *= factor;
        out.z[v] *= factor;
    }
    requireFiniteResult(out, "scaling");
    return out;
}

TetMesh permuted(const TetMesh &mesh, uint64_t seed) {
    SplitMix64 rng{seed};
    const size_t nv = mesh.vertexCount(), nt = mesh.tetCount();

    std::vector<Index> vertexOrder(nv); // vertexOrder[new] = old
    for (size_t v = 0; v < nv; ++v)
        vertexOrder[v] = Index(v);
    shuffle(vertexOrder, rng);
    std::vector<Index> newVertex(nv);
    for (size_t v = 0; v < nv; ++v)
        newVertex[vertexOrder[v]] = Index(v);

    std::vector<Index> tetOrder(nt); // tetOrder[new] = old
    for (size_t t = 0; t < nt; ++t)
        tetOrder[t] = Index(t);
    shuffle(tetOrder, rng);

    static const std::array<std::array<int, 4>, 12> kEven = evenPermutations();

    TetMesh out;
    out.source = mesh.source;
    out.x.resize(nv);
    out.y.resize(nv);
    out.z.resize(nv);
    for (size_t v = 0; v < nv; ++v) {
        out.x[v] = mesh.x[vertexOrder[v]];
        out.y[v] = mesh.y[vertexOrder[v]];
        out.z[v] = mesh.z[vertexOrder[v]];
    }
    out.tets.resize(nt);
    for (size_t t = 0; t < nt; ++t) {
        const std::array<Index, 4> &old = mesh.tets[tetOrder[t]];
        const std::array<int, 4> &p = kEven[size_t(rng.below(12))];
        for (int c = 0; c < 4; ++c)
            out.tets[t][size_t(c)] = newVertex[old[size_t(p[size_t(c)])]];
    }
    auto permuteField = [](const Field &f, const std::vector<Index> &order) {
        require(f.components >= 1 && f.values.size() == order.size() * size_t(f.components),
                "field '" + f.name + "' does not have one tuple per entity");
        Field g = f;
        const size_t comps = size_t(f.components);
        for (size_t e = 0; e < order.size(); ++e)
            for (size_t c = 0; c < comps; ++c)
                g.values[e * comps + c] = f.values[size_t(order[e]) * comps + c];
        return g;
    };
    for (const Field &f : mesh.pointFields)
        out.pointFields.push_back(permuteField(f, vertexOrder));
    for (const Field &f : mesh.cellFields)
        out.cellFields.push_back(permuteField(f, tetOrder));
    return out;
}

} // namespace tetscan
