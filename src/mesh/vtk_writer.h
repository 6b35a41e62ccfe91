// Writing a TetMesh as a VTK legacy file ("# vtk DataFile Version 3.0", DATASET UNSTRUCTURED_GRID), the
// format of the shared datasets and the one ParaView, VisIt and VTK read everywhere.
//
// Layout (VTK File Formats, "Simple Legacy Formats", VTK User's Guide 4th ed., ch. 19):
//   POINTS n double; CELLS n 5n (each record "4 a b c d"); CELL_TYPES n (all 10 = VTK_TETRA);
//   POINT_DATA / CELL_DATA with, per field: SCALARS name double 1 + LOOKUP_TABLE default (1 component),
//   VECTORS name double (3 components), or one FIELD FieldData block holding every other field.
// BINARY data is big-endian (the legacy format's byte order), int32 for indices and float64 for values,
// each array followed by a newline as VTK's own writer does. ASCII numbers are the shortest decimal that
// reads back to the same double (std::to_chars), so both encodings round-trip exactly.
// Field names with characters the format cannot hold (whitespace, '%', control characters) are written
// %XX-encoded, as vtkDataWriter does; an empty name becomes "unnamed".
#pragma once

#include "mesh/tet_mesh.h"

#include <string>

namespace tetscan {

enum class VtkEncoding { Ascii, Binary };

struct VtkWriteOptions {
    VtkEncoding encoding = VtkEncoding::Binary;
    std::string title = "tetscan"; // header line 2; newlines are replaced, truncated to 255 characters
};

// The whole file as bytes. Throws Error (exit code 1) if the mesh is inconsistent: an index out of range,
// a field whose size is not components * entity count, or counts too large for the format's int32 fields.
std::string vtkLegacyBytes(const TetMesh &mesh, const VtkWriteOptions &options = {});

// Writes atomically: the bytes go to a temporary file next to `path`, which is renamed over `path` only
// after a successful write and close, so `path` never holds a partial file. Throws Error (exit code 1)
// naming the path and the system error on failure; the temporary file is removed then.
void writeVtkLegacy(const TetMesh &mesh, const std::string &path, const VtkWriteOptions &options = {});

} // namespace tetscan
