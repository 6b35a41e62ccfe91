#include "mesh/vtk_grid.h"

#include "mesh/cell_split.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>

namespace tetscan {

namespace {

// vtkCellType.h
constexpr int kVtkTetra = 10;
constexpr int kVtkVoxel = 11;
constexpr int kVtkHexahedron = 12;
constexpr int kVtkWedge = 13;
constexpr int kVtkPyramid = 14;
constexpr int kVtkQuadraticTetra = 24;

const char *vtkCellTypeName(int type) {
    switch (type) {
    case 1: return "vertex";
    case 2: return "poly vertex";
    case 3: return "line";
    case 4: return "poly line";
    case 5: return "triangle";
    case 6: return "triangle strip";
    case 7: return "polygon";
    case 8: return "pixel";
    case 9: return "quad";
    case 10: return "tetra";
    case 11: return "voxel";
    case 12: return "hexahedron";
    case 13: return "wedge";
    case 14: return "pyramid";
    case 15: return "pentagonal prism";
    case 16: return "hexagonal prism";
    case 21: return "quadratic edge";
    case 22: return "quadratic triangle";
    case 23: return "quadratic quad";
    case 24: return "quadratic tetra";
    case 25: return "quadratic hexahedron";
    case 26: return "quadratic wedge";
    case 27: return "quadratic pyramid";
    case 42: return "polyhedron";
    default: return nullptr;
    }
}

// Nodes a cell type must have, or 0 for types that cannot become tetrahedra.
int requiredNodes(int type) {
    switch (type) {
    case kVtkTetra: return 4;
    case kVtkQuadraticTetra: return 10;
    case kVtkVoxel:
    case kVtkHexahedron: return 8;
    case kVtkWedge: return 6;
    case kVtkPyramid: return 5;
    default: return 0;
    }
}

std::string withCommas(uint64_t n) {
    std::string digits = std::to_string(n), out;
    for (size_t i = 0; i < digits.size(); ++i) {
        if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
        out += digits[i];
    }
    return out;
}

template <typename T> inline T loadValue(const char *p, bool swap) {
    T v;
    if (!swap) {
        std::memcpy(&v, p, sizeof(T));
        return v;
    }
    unsigned char b[sizeof(T)];
    for (size_t i = 0; i < sizeof(T); ++i) b[i] = static_cast<unsigned char>(p[sizeof(T) - 1 - i]);
    std::memcpy(&v, b, sizeof(T));
    return v;
}

template <typename T, typename Out> void decodeAs(const char *p, size_t count, bool swap, Out &&out) {
    for (size_t i = 0; i < count; ++i) out(i, loadValue<T>(p + i * sizeof(T), swap));
}

// Calls out(i, value) for each value, with value in its own C++ type.
template <typename Out>
void decodeTyped(std::string_view data, size_t offset, size_t count, VtkValueType type, Endian endian, Out &&out) {
    const char *p = data.data() + offset;
    bool swap = (endian == Endian::Big) != ByteReader::hostIsBig();
    switch (type) {
    case VtkValueType::Int8: decodeAs<int8_t>(p, count, swap, out); break;
    case VtkValueType::UInt8: decodeAs<uint8_t>(p, count, swap, out); break;
    case VtkValueType::Int16: decodeAs<int16_t>(p, count, swap, out); break;
    case VtkValueType::UInt16: decodeAs<uint16_t>(p, count, swap, out); break;
    case VtkValueType::Int32: decodeAs<int32_t>(p, count, swap, out); break;
    case VtkValueType::UInt32: decodeAs<uint32_t>(p, count, swap, out); break;
    case VtkValueType::Int64: decodeAs<int64_t>(p, count, swap, out); break;
    case VtkValueType::UInt64: decodeAs<uint64_t>(p, count, swap, out); break;
    case VtkValueType::Float32: decodeAs<float>(p, count, swap, out); break;
    case VtkValueType::Float64: decodeAs<double>(p, count, swap, out); break;
    }
}

} // namespace

size_t vtkValueSize(VtkValueType type) {
    switch (type) {
    case VtkValueType::Int8:
    case VtkValueType::UInt8: return 1;
    case VtkValueType::Int16:
    case VtkValueType::UInt16: return 2;
    case VtkValueType::Int32:
    case VtkValueType::UInt32:
    case VtkValueType::Float32: return 4;
    case VtkValueType::Int64:
    case VtkValueType::UInt64:
    case VtkValueType::Float64: return 8;
    }
    return 8;
}

bool vtkValueIsInteger(VtkValueType type) { return type != VtkValueType::Float32 && type != VtkValueType::Float64; }

bool parseLegacyValueType(std::string_view name, VtkValueType &type) {
    std::string n(name);
    for (char &c : n) c = char(std::tolower(static_cast<unsigned char>(c)));
    // vtkDataReader::ReadArray's names. `vtkidtype` is written as 32-bit int by vtkDataWriter.
    static const struct {
        const char *name;
        VtkValueType type;
    } kNames[] = {{"char", VtkValueType::Int8},         {"signed_char", VtkValueType::Int8},
                  {"unsigned_char", VtkValueType::UInt8}, {"short", VtkValueType::Int16},
                  {"unsigned_short", VtkValueType::UInt16}, {"int", VtkValueType::Int32},
                  {"unsigned_int", VtkValueType::UInt32}, {"vtkidtype", VtkValueType::Int32},
                  {"long", VtkValueType::Int64},          {"unsigned_long", VtkValueType::UInt64},
                  {"vtktypeint64", VtkValueType::Int64},  {"vtktypeuint64", VtkValueType::UInt64},
                  {"vtktypeint32", VtkValueType::Int32},  {"vtktypeuint32", VtkValueType::UInt32},
                  {"float", VtkValueType::Float32},       {"double", VtkValueType::Float64}};
    for (const auto &entry : kNames)
        if (n == entry.name) {
            type = entry.type;
            return true;
        }
    return false;
}

bool parseXmlValueType(std::string_view name, VtkValueType &type) {
    static const struct {
        const char *name;
        VtkValueType type;
    } kNames[] = {{"Int8", VtkValueType::Int8},       {"UInt8", VtkValueType::UInt8},
                  {"Int16", VtkValueType::Int16},     {"UInt16", VtkValueType::UInt16},
                  {"Int32", VtkValueType::Int32},     {"UInt32", VtkValueType::UInt32},
                  {"Int64", VtkValueType::Int64},     {"UInt64", VtkValueType::UInt64},
                  {"Float32", VtkValueType::Float32}, {"Float64", VtkValueType::Float64},
                  {"Char", VtkValueType::Int8}}; // very old writers
    for (const auto &entry : kNames)
        if (name == entry.name) {
            type = entry.type;
            return true;
        }
    return false;
}

void decodeValues(std::string_view data, size_t offset, size_t count, VtkValueType type, Endian endian,
                  std::vector<double> &out) {
    out.resize(count);
    double *dst = out.data();
    decodeTyped(data, offset, count, type, endian, [dst](size_t i, auto v) { dst[i] = static_cast<double>(v); });
}

template <typename T>
void decodeIndices(std::string_view data, size_t offset, size_t count, VtkValueType type, Endian endian,
                   uint64_t maxValue, const std::string &file, const char *what, std::vector<T> &out) {
    if (!vtkValueIsInteger(type))
        throw InputError(file, byteWhere(offset), std::string(what) + " must have an integer type");
    out.resize(count);
    T *dst = out.data();
    size_t size = vtkValueSize(type);
    size_t bad = count;
    decodeTyped(data, offset, count, type, endian, [&](size_t i, auto v) {
        using V = decltype(v);
        bool ok;
        if constexpr (std::is_signed_v<V>)
            ok = v >= 0 && uint64_t(v) <= maxValue;
        else
            ok = uint64_t(v) <= maxValue;
        dst[i] = T(v);
        if (!ok && bad == count) bad = i;
    });
    if (bad != count) {
        std::string value;
        decodeTyped(data, offset + bad * size, 1, type, endian, [&](size_t, auto v) { value = std::to_string(v); });
        throw InputError(file, byteWhere(offset + bad * size),
                         std::string(what) + " " + std::to_string(bad) + " is " + value + ", outside [0, " +
                             std::to_string(maxValue) + "]");
    }
}

template void decodeIndices<uint64_t>(std::string_view, size_t, size_t, VtkValueType, Endian, uint64_t,
                                      const std::string &, const char *, std::vector<uint64_t> &);
template void decodeIndices<uint8_t>(std::string_view, size_t, size_t, VtkValueType, Endian, uint64_t,
                                     const std::string &, const char *, std::vector<uint8_t> &);
template void decodeIndices<Index>(std::string_view, size_t, size_t, VtkValueType, Endian, uint64_t,
                                   const std::string &, const char *, std::vector<Index> &);

uint64_t checkedByteCount(uint64_t count, uint64_t size, const std::string &file, const std::string &where,
                          const std::string &what) {
    if (size != 0 && count > std::numeric_limits<uint64_t>::max() / size)
        throw InputError(file, where, what + ": " + std::to_string(count) + " values of " + std::to_string(size) +
                                          " bytes overflow a 64-bit byte count");
    return count * size;
}

std::string decodeVtkName(std::string_view name) {
    std::string out;
    out.reserve(name.size());
    auto hex = [](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
    };
    for (size_t i = 0; i < name.size(); ++i) {
        if (name[i] == '%' && i + 2 < name.size() && hex(name[i + 1]) >= 0 && hex(name[i + 2]) >= 0) {
            out += char(hex(name[i + 1]) * 16 + hex(name[i + 2]));
            i += 2;
        } else {
            out += name[i];
        }
    }
    return out;
}

TetMesh assembleVtkGrid(VtkGrid &&grid, const std::string &file, const ReadLimits &limits) {
    if (!grid.havePoints) throw InputError(file, "", "the file has no POINTS");
    if (!grid.haveCells) throw InputError(file, "", "the file has no cells (CELLS / Cells)");
    if (!grid.haveTypes) throw InputError(file, "", "the file has no cell types (CELL_TYPES / types)");
    const size_t pointCount = grid.pointCount();
    const size_t cellCount = grid.cellCount();
    if (grid.types.size() != cellCount)
        throw InputError(file, grid.typesWhere,
                         "there are " + std::to_string(grid.types.size()) + " cell types but " +
                             std::to_string(cellCount) + " cells");
    if (grid.offsets.back() != grid.connectivity.size())
        throw InputError(file, grid.cellsWhere,
                         "the cell offsets end at " + std::to_string(grid.offsets.back()) + " but there are " +
                             std::to_string(grid.connectivity.size()) + " connectivity entries");
    for (size_t i = 0; i < pointCount; ++i)
        if (!std::isfinite(grid.points[3 * i]) || !std::isfinite(grid.points[3 * i + 1]) ||
            !std::isfinite(grid.points[3 * i + 2]))
            throw InputError(file, grid.pointsWhere, "point " + std::to_string(i) + " has a non-finite coordinate");
    for (size_t i = 0; i < grid.connectivity.size(); ++i)
        if (grid.connectivity[i] >= pointCount) {
            size_t cell = size_t(std::upper_bound(grid.offsets.begin(), grid.offsets.end(), i) - grid.offsets.begin()) - 1;
            throw InputError(file, grid.cellsWhere,
                             "cell " + std::to_string(cell) + " refers to point " + std::to_string(grid.connectivity[i]) +
                                 ", but there are only " + std::to_string(pointCount) + " points");
        }
    auto checkCount = [&](const VtkFieldRecord &r, size_t expected, const char *entity) {
        if (r.field.count() != expected || r.field.values.size() != expected * size_t(r.field.components))
            throw InputError(file, r.where,
                             "array \"" + r.field.name + "\" has " + std::to_string(r.field.count()) + " values but there are " +
                                 std::to_string(expected) + " " + entity);
    };
    for (const VtkFieldRecord &r : grid.pointFields) checkCount(r, pointCount, "points");
    for (const VtkFieldRecord &r : grid.cellFields) checkCount(r, cellCount, "cells");

    // Count each cell type first: unsplittable cells are rejected before any work, and the tet
    // count is known in advance for the common all-tetra case.
    uint64_t perType[256] = {};
    for (size_t c = 0; c < cellCount; ++c) {
        int type = grid.types[c];
        int nodes = requiredNodes(type);
        uint64_t have = grid.offsets[c + 1] - grid.offsets[c];
        if (nodes == 0) {
            const char *name = vtkCellTypeName(type);
            throw InputError(file, grid.typesWhere,
                             "cell " + std::to_string(c) + " has " +
                                 (name ? "VTK type " + std::to_string(type) + " (" + name +
                                             "), which cannot be split into tetrahedra"
                                       : "unknown VTK cell type " + std::to_string(type)));
        }
        if (have != uint64_t(nodes))
            throw InputError(file, grid.cellsWhere,
                             "cell " + std::to_string(c) + " (" + vtkCellTypeName(type) + ") has " + std::to_string(have) +
                                 " points, expected " + std::to_string(nodes));
        ++perType[type];
    }

    TetMesh mesh;
    mesh.source.inputCells = cellCount;
    mesh.x.resize(pointCount);
    mesh.y.resize(pointCount);
    mesh.z.resize(pointCount);
    for (size_t i = 0; i < pointCount; ++i) {
        mesh.x[i] = grid.points[3 * i];
        mesh.y[i] = grid.points[3 * i + 1];
        mesh.z[i] = grid.points[3 * i + 2];
    }
    std::vector<double>().swap(grid.points);
    for (VtkFieldRecord &r : grid.pointFields) mesh.pointFields.push_back(std::move(r.field));

    const uint64_t splitCells = perType[kVtkHexahedron] + perType[kVtkVoxel] + perType[kVtkWedge] + perType[kVtkPyramid];
    const bool needSource = !grid.cellFields.empty() && splitCells > 0;
    std::vector<uint64_t> tetSource; // the input cell of each tetrahedron, to repeat cell fields
    // At most 6 tets per hexahedron (cell_split.h), 3 per wedge, 2 per pyramid.
    uint64_t estimate = perType[kVtkTetra] + perType[kVtkQuadraticTetra] +
                        6 * (perType[kVtkHexahedron] + perType[kVtkVoxel]) + 3 * perType[kVtkWedge] +
                        2 * perType[kVtkPyramid];
    mesh.tets.reserve(size_t(std::min<uint64_t>(estimate, limits.maxCells)));
    if (needSource) tetSource.reserve(mesh.tets.capacity());

    const Index *conn = grid.connectivity.data();
    uint64_t emptyCells = 0; // collapsed cells whose split has no tetrahedron of non-zero volume
    for (size_t c = 0; c < cellCount; ++c) {
        const Index *v = conn + grid.offsets[c];
        size_t added = 1;
        switch (grid.types[c]) {
        case kVtkTetra:
        case kVtkQuadraticTetra: // VTK orders the 4 corner nodes first, then the 6 edge nodes.
            mesh.tets.push_back({Index(v[0]), Index(v[1]), Index(v[2]), Index(v[3])});
            break;
        case kVtkHexahedron:
            added = splitHexahedron({Index(v[0]), Index(v[1]), Index(v[2]), Index(v[3]), Index(v[4]), Index(v[5]),
                                     Index(v[6]), Index(v[7])},
                                    mesh);
            break;
        case kVtkVoxel: // voxel nodes are in x-fastest lattice order; hexahedron order goes around each face
            added = splitHexahedron({Index(v[0]), Index(v[1]), Index(v[3]), Index(v[2]), Index(v[4]), Index(v[5]),
                                     Index(v[7]), Index(v[6])},
                                    mesh);
            break;
        case kVtkWedge:
            added = splitWedge({Index(v[0]), Index(v[1]), Index(v[2]), Index(v[3]), Index(v[4]), Index(v[5])}, mesh);
            break;
        case kVtkPyramid:
            added = splitPyramid({Index(v[0]), Index(v[1]), Index(v[2]), Index(v[3]), Index(v[4])}, mesh);
            break;
        }
        emptyCells += added == 0;
        if (mesh.tets.size() > limits.maxCells)
            throw InputError(file, grid.cellsWhere,
                             "splitting the cells gives more than " + std::to_string(limits.maxCells) + " tetrahedra");
        if (needSource) tetSource.resize(mesh.tets.size(), c);
    }
    std::vector<Index>().swap(grid.connectivity);

    for (VtkFieldRecord &r : grid.cellFields) {
        Field f = std::move(r.field);
        if (needSource) {
            const size_t k = size_t(f.components);
            std::vector<double> perTet(tetSource.size() * k);
            for (size_t t = 0; t < tetSource.size(); ++t)
                std::copy_n(f.values.begin() + std::ptrdiff_t(tetSource[t] * k), k, perTet.begin() + std::ptrdiff_t(t * k));
            f.values = std::move(perTet);
        }
        mesh.cellFields.push_back(std::move(f));
    }

    if (perType[kVtkQuadraticTetra] > 0)
        mesh.source.notes.push_back("used the 4 corner nodes of " + withCommas(perType[kVtkQuadraticTetra]) +
                                    " quadratic tetrahedra");
    if (splitCells > 0) {
        std::string what;
        auto add = [&](uint64_t n, const char *name) {
            if (n == 0) return;
            if (!what.empty()) what += ", ";
            what += withCommas(n) + " " + name;
        };
        add(perType[kVtkHexahedron], "hexahedra");
        add(perType[kVtkVoxel], "voxels");
        add(perType[kVtkWedge], "wedges");
        add(perType[kVtkPyramid], "pyramids");
        uint64_t fromSplit = mesh.tets.size() - perType[kVtkTetra] - perType[kVtkQuadraticTetra];
        mesh.source.notes.push_back("split " + what + " into " + withCommas(fromSplit) + " tetrahedra");
        if (emptyCells > 0)
            mesh.source.notes.push_back(withCommas(emptyCells) + " collapsed cells gave no tetrahedron of non-zero volume");
    }
    return mesh;
}

} // namespace tetscan
