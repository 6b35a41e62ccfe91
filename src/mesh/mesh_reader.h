// Reading meshes from files: format detection (by extension and content), .gz, and the limits
// that keep a hostile header from allocating absurd amounts of memory.
//
// Every reader works on an in-memory byte buffer so that fuzzers can drive it without files; a
// format that needs a second file (TetGen .ele next to .node, PLOT3D q next to xyz) asks the
// FileLoader for it. Readers throw InputError naming the file and line/byte; they never abort.
#pragma once

#include "mesh/tet_mesh.h"

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace tetscan {

struct ReadLimits {
    uint64_t maxFileBytes = uint64_t(16) << 30;  // after decompression
    uint64_t maxVertices = kMaxIndex;
    uint64_t maxCells = kMaxIndex;
};

// Loads a whole file (decompressing .gz); throws InputError if it is missing or over the limit.
using FileLoader = std::function<std::string(const std::string &path)>;
FileLoader diskFileLoader(const ReadLimits &limits);

enum class MeshFormat { Unknown, VtkLegacy, VtkXml, ZSweepOff, TetGen, Gmsh, Plot3d };

// Detects the format from the name (ignoring a trailing .gz) and, when that is ambiguous, the content.
MeshFormat detectMeshFormat(const std::string &path, std::string_view content);

// Reads `path` with the format detected from its name and content.
TetMesh readMesh(const std::string &path, const ReadLimits &limits = {});
// Same, with an injectable loader (tests, fuzzers).
TetMesh readMesh(const std::string &path, const FileLoader &loader, const ReadLimits &limits);

// Decompresses gzip data; throws InputError on corrupt or over-limit data.
std::string gunzip(std::string_view data, const std::string &nameForErrors, uint64_t maxBytes);
bool looksGzipped(std::string_view data);

// The per-format readers. `content` is the decompressed file; `path` is used for messages and to find
// companion files through `loader`.
TetMesh readVtkLegacy(std::string_view content, const std::string &path, const ReadLimits &limits);
TetMesh readVtkXml(std::string_view content, const std::string &path, const ReadLimits &limits);
TetMesh readZSweepOff(std::string_view content, const std::string &path, const ReadLimits &limits);
TetMesh readTetGen(std::string_view content, const std::string &path, const FileLoader &loader,
                   const ReadLimits &limits);
TetMesh readGmsh(std::string_view content, const std::string &path, const ReadLimits &limits);
TetMesh readPlot3d(std::string_view content, const std::string &path, const FileLoader &loader,
                   const ReadLimits &limits);

} // namespace tetscan
