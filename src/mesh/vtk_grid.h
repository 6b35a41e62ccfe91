// VtkGrid: what the VTK legacy and VTK XML readers share — the numeric value types of both formats,
// bounds-checked decoding of binary arrays, and the conversion of VTK cells into tetrahedra.
//
// A reader first collects the file's arrays into a VtkGrid (points, the cell arrays in the VTK XML
// layout — connectivity, offsets, types — and the point and cell fields as read), in whatever order
// the file has them; assembleVtkGrid() then checks the counts against each other and builds the TetMesh.
// Cell types follow VTK's vtkCellType.h; vertex orders follow "VTK File Formats" (VTK User's Guide, fig. 5.2).
#pragma once

#include "core/error.h"
#include "mesh/byte_reader.h"
#include "mesh/mesh_reader.h"
#include "mesh/tet_mesh.h"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace tetscan {

enum class VtkValueType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };

size_t vtkValueSize(VtkValueType type);
bool vtkValueIsInteger(VtkValueType type);
// Type names of the legacy format ("float", "unsigned_char", "vtktypeint64", ...), case-insensitive.
// Returns false for an unknown name; `bit` and `string` are known but unsupported (the caller says so).
bool parseLegacyValueType(std::string_view name, VtkValueType &type);
// Type names of the XML format ("Float32", "UInt8", ...).
bool parseXmlValueType(std::string_view name, VtkValueType &type);

// Decodes `count` values of `type` starting at data[offset] into `out` (resized to count).
// The caller has checked that count * vtkValueSize(type) bytes are available.
void decodeValues(std::string_view data, size_t offset, size_t count, VtkValueType type, Endian endian,
                  std::vector<double> &out);
// Decodes integers; each must lie in [0, maxValue] (maxValue must fit in T) or the InputError names
// `what`, the value index and the byte where it sits. T is uint64_t, Index or uint8_t.
template <typename T>
void decodeIndices(std::string_view data, size_t offset, size_t count, VtkValueType type, Endian endian,
                   uint64_t maxValue, const std::string &file, const char *what, std::vector<T> &out);

// count * size without overflow, or an InputError at `where`.
uint64_t checkedByteCount(uint64_t count, uint64_t size, const std::string &file, const std::string &where,
                          const std::string &what);

// A field as read, with the place it was read for messages about its length.
struct VtkFieldRecord {
    Field field;
    std::string where; // "line 12" / "byte 4096"
};

struct VtkGrid {
    std::vector<double> points; // x, y, z interleaved
    std::string pointsWhere;
    bool havePoints = false;

    // Cell i uses connectivity[offsets[i] .. offsets[i + 1]); offsets has cellCount + 1 entries.
    std::vector<uint64_t> offsets{0};
    std::vector<Index> connectivity; // readers check each entry against kMaxIndex / maxVertices
    std::vector<uint8_t> types;
    std::string cellsWhere, typesWhere;
    bool haveCells = false, haveTypes = false;

    // Fields in the order the default field should be chosen (readers put the default first).
    std::vector<VtkFieldRecord> pointFields, cellFields;

    size_t pointCount() const { return points.size() / 3; }
    size_t cellCount() const { return offsets.size() - 1; }
};

// Checks the grid (counts agree, indices in range, coordinates finite, every cell type splittable)
// and builds the mesh: tetra as is, quadratic tetra by their corners, hexahedra, voxels, wedges and
// pyramids through cell_split.h. Cell fields are repeated for every tetrahedron of a split cell.
// Fills source.inputCells and adds notes about splits; the caller sets format and encoding.
TetMesh assembleVtkGrid(VtkGrid &&grid, const std::string &file, const ReadLimits &limits);

// VTK writes array names with spaces and other special characters as %XX (vtkDataWriter, VTK >= 5.1).
std::string decodeVtkName(std::string_view name);

} // namespace tetscan
