// TetMesh: the tetrahedral mesh every module works on, as a structure of arrays.
//
// Positions are double so that meshes far from the origin keep their precision (a float loses
// centimetres at 1e5). Indices are 32-bit; readers check counts against kMaxIndex before allocating.
#pragma once

#include "core/bbox.h"
#include "core/vec3.h"

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace tetscan {

using Index = uint32_t;
constexpr uint64_t kMaxIndex = std::numeric_limits<int32_t>::max(); // face table stores tet ids as int32

enum class FieldAssociation { Point, Cell };

// A named array over points or cells. `values` holds `components` numbers per entity, entity-major.
struct Field {
    std::string name;
    FieldAssociation association = FieldAssociation::Point;
    int components = 1;
    std::vector<double> values;
    std::string sourceType; // the type in the file ("float", "Float64", ...), for `info`

    size_t count() const { return components > 0 ? values.size() / size_t(components) : 0; }
    // The scalar a renderer uses for entity i: the value itself, or the magnitude of a vector
    // (ParaView's default "Magnitude" mode).
    double scalar(size_t i) const;
};

// How the mesh was read, for `tetscan info`.
struct MeshSourceInfo {
    std::string path;
    std::string format;   // "VTK legacy", "VTK XML", "ZSweep OFF", "TetGen", "Gmsh", "PLOT3D"
    std::string encoding; // "ASCII", "BINARY big-endian", "appended base64 zlib", ...
    bool gzipped = false;
    std::vector<std::string> notes; // e.g. "FIELD block before POINTS", "split 37,479 hexahedra into 5 tetrahedra"
    uint64_t inputCells = 0;        // cells in the file before splitting
};

struct TetMesh {
    std::vector<double> x, y, z;             // vertex positions
    std::vector<std::array<Index, 4>> tets;  // vertex indices, 0-based
    std::vector<Field> pointFields;
    std::vector<Field> cellFields;
    MeshSourceInfo source;

    size_t vertexCount() const { return x.size(); }
    size_t tetCount() const { return tets.size(); }
    Vec3 position(Index v) const { return {x[v], y[v], z[v]}; }
    void addVertex(Vec3 p) {
        x.push_back(p.x);
        y.push_back(p.y);
        z.push_back(p.z);
    }
    BBox bounds() const;
    // The field named `name` (point fields first), or nullptr. An empty name picks the default field:
    // the first point field, else the first cell field.
    const Field *findField(const std::string &name) const;
};

// The coordinates the renderer renders exactly: its coverage predicates are degree-3 polynomials of
// coordinate differences and camera vectors scaled by W H <= 2^32, evaluated in expansion arithmetic
// (render/pixel_rays.h), exact while no product overflows or underflows. Coordinates within
// +-kMaxExactCoordinate keep every product below ~1e280; a mesh at least kMinExactMeshSize across keeps the
// differences that matter far above the subnormal range (2.2e-308) in a product of three. `tetscan validate`
// reports meshes outside as invalid and `tetscan render` refuses them.
constexpr double kMaxExactCoordinate = 1e90;
constexpr double kMinExactMeshSize = 1e-90;
inline bool beyondExactRange(Vec3 p) {
    auto beyond = [](double c) { return c > kMaxExactCoordinate || c < -kMaxExactCoordinate; }; // NaN is not
    return beyond(p.x) || beyond(p.y) || beyond(p.z);
}

} // namespace tetscan
