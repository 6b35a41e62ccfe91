// PLOT3D curvilinear grids (Walatka, Buning, Pierce, Elson, "PLOT3D User's Manual", NASA TM 101067,
// 1990, ch. 8 "Data file formats"): 3D whole-format binary grid ("xyz") and solution ("q") files,
// single grid or multi-grid with a grid-count header.
//
//   xyz:  [ngrid]  (ni nj nk) per grid   then per grid  X[n] Y[n] Z[n] [IBLANK[n]]
//   q:    [ngrid]  (ni nj nk) per grid   then per grid  mach alpha re time   Q1[n] .. Q5[n]
//
// i varies fastest (point id = i + ni*(j + nj*k)). Nothing in the file says how it was written, so the
// layout is found by consistency, trying in order: big- then little-endian, without then with Fortran
// record markers (int32 byte counts around each record; taken only if the first marker equals the
// record size it frames), single grid then a grid-count header, float32 then float64, without then
// with iblank. The first layout whose size adds up to exactly the xyz file size wins. A q file may
// carry trailing bytes (bluntfinq.bin has 484), which are ignored with a note.
//
// Each hexahedral cell is split into 5 tetrahedra with the parity rule used for the classic
// tetrahedral versions of Blunt Fin and Comb (../shared/data/bluntfin/SOURCE.md), so the result equals
// bluntfin_tets.vtk and comb_tets.vtk tet for tet. Points with iblank = 0 are holes: every cell touching
// one is dropped. Q arrays become point fields Density = Q1, Momentum = (Q2, Q3, Q4), StagnationEnergy
// = Q5; an array constant over the whole grid carries no information and is left out, with a note.
#include "mesh/byte_reader.h"
#include "mesh/mesh_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

namespace tetscan {
namespace {

namespace fs = std::filesystem;

struct GridDims {
    uint64_t ni = 0, nj = 0, nk = 0;
    uint64_t points() const { return ni * nj * nk; }
};

// How a file was written, as far as the layout detection found out.
struct Plot3dLayout {
    Endian endian = Endian::Big;
    bool recordMarkers = false;
    bool gridCount = false;      // the file starts with the number of grids
    int precision = 4;           // bytes per real
    bool iblank = false;         // xyz only
    std::vector<GridDims> grids;
    size_t dataOffset = 0;       // first byte after the header records
};

std::string describe(const Plot3dLayout &l, bool withIblank) {
    std::string s = std::string("binary ") + (l.endian == Endian::Big ? "big-endian " : "little-endian ") +
                    (l.precision == 4 ? "float32" : "float64") +
                    (l.recordMarkers ? ", Fortran record markers" : ", no record markers");
    if (withIblank) s += l.iblank ? ", iblank" : ", no iblank";
    if (l.gridCount) s += ", " + std::to_string(l.grids.size()) + " grid(s)";
    return s;
}

std::string dimsText(const GridDims &d) {
    return std::to_string(d.ni) + " x " + std::to_string(d.nj) + " x " + std::to_string(d.nk);
}

// Reads the grid-count and dimension records for one hypothesis. Returns false (without throwing) if
// the bytes cannot be such a header: markers that do not frame their record, non-positive or absurd
// dimensions. Absurd means more points than the limit, or more grids than the file has bytes for, so
// nothing is allocated for a hostile header.
bool parseHeader(std::string_view data, Endian endian, bool markers, bool gridCount, uint64_t maxVertices,
                 Plot3dLayout &layout) {
    ByteReader in(data, "");
    auto readInt = [&](int32_t &v) {
        if (in.remaining() < 4) return false;
        v = in.peekAt<int32_t>(in.offset(), endian);
        in.seek(in.offset() + 4);
        return true;
    };
    // A record framed by markers: leading count == expected, trailing count == expected.
    auto openRecord = [&](uint64_t bytes) {
        int32_t marker;
        return !markers || (readInt(marker) && marker >= 0 && uint64_t(marker) == bytes);
    };
    auto closeRecord = [&](uint64_t bytes) {
        int32_t marker;
        return !markers || (readInt(marker) && uint64_t(uint32_t(marker)) == bytes);
    };
    uint64_t gridTotal = 1;
    if (gridCount) {
        int32_t n;
        if (!openRecord(4) || !readInt(n) || !closeRecord(4)) return false;
        if (n < 1 || uint64_t(n) * 12 > data.size()) return false;
        gridTotal = uint64_t(n);
    }
    if (!openRecord(12 * gridTotal)) return false;
    layout.grids.assign(gridTotal, {});
    uint64_t totalPoints = 0;
    for (GridDims &g : layout.grids) {
        int32_t d[3];
        for (int32_t &v : d)
            if (!readInt(v) || v < 1 || uint64_t(v) > maxVertices) return false;
        g = {uint64_t(d[0]), uint64_t(d[1]), uint64_t(d[2])};
        if (g.ni * g.nj > maxVertices || g.points() > maxVertices) return false;
        totalPoints += g.points();
        if (totalPoints > maxVertices) return false;
    }
    if (!closeRecord(12 * gridTotal)) return false;
    layout.endian = endian;
    layout.recordMarkers = markers;
    layout.gridCount = gridCount;
    layout.dataOffset = in.offset();
    return true;
}

// Bytes the per-grid records of an xyz file need under `layout` (header excluded).
uint64_t xyzDataBytes(const Plot3dLayout &l) {
    uint64_t bytes = 0;
    for (const GridDims &g : l.grids)
        bytes += g.points() * (3 * uint64_t(l.precision) + (l.iblank ? 4 : 0)) + (l.recordMarkers ? 8 : 0);
    return bytes;
}
uint64_t qDataBytes(const Plot3dLayout &l) {
    uint64_t bytes = 0;
    for (const GridDims &g : l.grids)
        bytes += 4 * uint64_t(l.precision) + g.points() * 5 * uint64_t(l.precision) + (l.recordMarkers ? 16 : 0);
    return bytes;
}

Plot3dLayout detectXyzLayout(std::string_view data, const std::string &path, const ReadLimits &limits) {
    if (data.empty()) throw InputError(path, byteWhere(0), "empty file: expected a PLOT3D grid (xyz) file");
    std::string tried;
    for (Endian endian : {Endian::Big, Endian::Little})
        for (bool markers : {false, true})
            for (bool gridCount : {false, true}) {
                Plot3dLayout l;
                if (!parseHeader(data, endian, markers, gridCount, limits.maxVertices, l)) continue;
                for (int precision : {4, 8})
                    for (bool iblank : {false, true}) {
                        l.precision = precision;
                        l.iblank = iblank;
                        if (l.dataOffset + xyzDataBytes(l) == data.size()) return l;
                    }
                if (tried.size() < 400) {
                    l.precision = 4;
                    l.iblank = false;
                    tried += "; read as " + describe(l, false) + " the first grid is " + dimsText(l.grids[0]) +
                             ", which needs " + std::to_string(l.dataOffset + xyzDataBytes(l)) +
                             " bytes (float32, no iblank)";
                }
            }
    if (tried.empty())
        throw InputError(path, byteWhere(0),
                         "no plausible PLOT3D grid header (positive dimensions within the limit of " +
                             std::to_string(limits.maxVertices) +
                             " points, in either byte order, with or without record markers)");
    throw InputError(path, byteWhere(0),
                     "the file size " + std::to_string(data.size()) +
                         " bytes matches no 3D whole-format PLOT3D layout (float32/float64, with or without "
                         "iblank), so it is truncated or not a grid file" + tried);
}

// The q file's layout: its header must repeat the grid's dimensions; the precision comes from the record
// markers if there are any, else the grid's precision is preferred.
Plot3dLayout detectQLayout(std::string_view data, const std::string &path, const Plot3dLayout &grid,
                           const ReadLimits &limits) {
    if (data.empty()) throw InputError(path, byteWhere(0), "empty file: expected a PLOT3D solution (q) file");
    bool dimsMismatch = false;
    std::string mismatchText;
    for (Endian endian : {grid.endian, grid.endian == Endian::Big ? Endian::Little : Endian::Big})
        for (bool markers : {grid.recordMarkers, !grid.recordMarkers})
            for (bool gridCount : {grid.gridCount, !grid.gridCount}) {
                Plot3dLayout l;
                if (!parseHeader(data, endian, markers, gridCount, limits.maxVertices, l)) continue;
                bool same = l.grids.size() == grid.grids.size();
                for (size_t g = 0; same && g < l.grids.size(); ++g)
                    same = l.grids[g].ni == grid.grids[g].ni && l.grids[g].nj == grid.grids[g].nj &&
                           l.grids[g].nk == grid.grids[g].nk;
                if (!same) {
                    if (!dimsMismatch) mismatchText = dimsText(l.grids[0]);
                    dimsMismatch = true;
                    continue;
                }
                for (int precision : {grid.precision, 12 - grid.precision}) {
                    l.precision = precision;
                    if (markers) {
                        ByteReader in(data, path, l.dataOffset);
                        if (in.remaining() < 4 || in.peekAt<int32_t>(l.dataOffset, endian) != 4 * precision)
                            continue;
                    }
                    if (l.dataOffset + qDataBytes(l) <= data.size()) return l;
                }
                l.precision = grid.precision;
                throw InputError(path, byteWhere(data.size()),
                                 "file is truncated: the q arrays of a " + dimsText(l.grids[0]) + " grid need " +
                                     std::to_string(l.dataOffset + qDataBytes(l)) + " bytes, the file has " +
                                     std::to_string(data.size()));
            }
    if (dimsMismatch)
        throw InputError(path, byteWhere(0),
                         "q file dimensions " + mismatchText + " do not match the grid's " +
                             dimsText(grid.grids[0]));
    throw InputError(path, byteWhere(0), "no plausible PLOT3D q header (dimensions " + dimsText(grid.grids[0]) +
                                             " in either byte order, with or without record markers)");
}

double readReal(const ByteReader &in, size_t offset, const Plot3dLayout &l) {
    return l.precision == 4 ? double(in.peekAt<float>(offset, l.endian)) : in.peekAt<double>(offset, l.endian);
}

// Checks the leading and trailing marker of a record that starts at `offset` (the leading marker).
void checkRecord(const ByteReader &in, size_t offset, uint64_t bytes, const Plot3dLayout &l, const char *what) {
    if (!l.recordMarkers) return;
    const int32_t lead = in.peekAt<int32_t>(offset, l.endian);
    const int32_t trail = in.peekAt<int32_t>(offset + 4 + bytes, l.endian);
    if (lead < 0 || uint64_t(lead) != bytes || uint64_t(uint32_t(trail)) != bytes)
        throw InputError(in.file(), byteWhere(offset),
                         std::string("Fortran record markers of the ") + what + " record are " + std::to_string(lead) +
                             " and " + std::to_string(trail) + ", expected " + std::to_string(bytes));
}

std::string formatNumber(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

std::string withThousands(uint64_t v) {
    std::string s = std::to_string(v);
    for (int i = int(s.size()) - 3; i > 0; i -= 3) s.insert(size_t(i), ",");
    return s;
}

// Finds the grid file in a directory: the one regular file whose name contains "xyz" (any case), or, if
// none does, the one ending in .x, .g or .p3d (before an optional .gz).
std::string findGridInDirectory(const std::string &dir) {
    std::vector<std::string> named, byExtension;
    std::error_code ec;
    for (const fs::directory_entry &e : fs::directory_iterator(dir, ec)) {
        if (!e.is_regular_file(ec)) continue;
        std::string lower = e.path().filename().string();
        std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
        if (lower.size() > 3 && lower.compare(lower.size() - 3, 3, ".gz") == 0) lower.resize(lower.size() - 3);
        const std::string ext = fs::path(lower).extension().string();
        if (lower.find("xyz") != std::string::npos) named.push_back(e.path().string());
        else if (ext == ".x" || ext == ".g" || ext == ".p3d") byExtension.push_back(e.path().string());
    }
    if (ec) throw InputError(dir, "", "cannot list the directory: " + ec.message());
    std::vector<std::string> &found = named.empty() ? byExtension : named;
    std::sort(found.begin(), found.end());
    if (found.empty())
        throw InputError(dir, "", "no PLOT3D grid file (a name containing \"xyz\", or NAME.x, NAME.g, NAME.p3d) in "
                                  "the directory");
    if (found.size() > 1)
        throw InputError(dir, "", "more than one PLOT3D grid file in the directory: " +
                                      fs::path(found[0]).filename().string() + ", " +
                                      fs::path(found[1]).filename().string() + (found.size() > 2 ? ", ..." : ""));
    return found[0];
}

// Replaces the last case-insensitive occurrence of `from` in the file name (not the directory) of `path`.
std::string replaceInFileName(const std::string &path, const std::string &from, const std::string &to) {
    fs::path p(path);
    std::string name = p.filename().string();
    std::string lower = name;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    size_t at = lower.rfind(from);
    if (at == std::string::npos) return {};
    name.replace(at, from.size(), to);
    return (p.parent_path() / name).string();
}

bool fileExists(const std::string &path) {
    std::error_code ec;
    return !path.empty() && fs::is_regular_file(path, ec);
}

std::string lowerName(const std::string &path) {
    std::string name = fs::path(path).filename().string();
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
    if (name.size() > 3 && name.compare(name.size() - 3, 3, ".gz") == 0) name.resize(name.size() - 3);
    return name;
}

// `path` with its extension (before a ".gz") replaced by `extension`.
std::string withExtension(const std::string &path, const std::string &extension) {
    fs::path p(path);
    if (p.extension() == ".gz") p.replace_extension();
    return p.replace_extension(extension).string();
}

// The q file of a grid: the name with the last "xyz" replaced by "q" (bluntfinxyz.bin -> bluntfinq.bin,
// grid.xyz -> grid.q), else NAME.q (grid.x -> grid.q). The first entry names the file in messages.
std::vector<std::string> solutionCandidates(const std::string &gridPath) {
    std::vector<std::string> c;
    std::string replaced = replaceInFileName(gridPath, "xyz", "q");
    if (!replaced.empty()) c.push_back(replaced);
    c.push_back(withExtension(gridPath, ".q"));
    return c;
}

// The grid of a q file: the last "q" replaced by "xyz" (bluntfinq.bin -> bluntfinxyz.bin), else NAME.x,
// NAME.xyz, NAME.g.
std::vector<std::string> gridCandidates(const std::string &qPath) {
    std::vector<std::string> c;
    std::string replaced = replaceInFileName(qPath, "q", "xyz");
    if (!replaced.empty()) c.push_back(replaced);
    for (const char *e : {".x", ".xyz", ".g"}) c.push_back(withExtension(qPath, e));
    return c;
}

std::string firstExisting(const std::vector<std::string> &candidates) {
    for (const std::string &c : candidates)
        if (fileExists(c)) return c;
    return {};
}

// A q file: NAME.q, or a name with a "q" and no "xyz" whose grid file exists next to it.
bool isSolutionName(const std::string &path) {
    const std::string name = lowerName(path);
    if (name.size() > 2 && name.compare(name.size() - 2, 2, ".q") == 0) return true;
    if (name.find("xyz") != std::string::npos || name.find('q') == std::string::npos) return false;
    std::string replaced = replaceInFileName(path, "q", "xyz");
    return fileExists(replaced);
}

void readQ(std::string_view data, const std::string &path, const Plot3dLayout &grid, const ReadLimits &limits,
           TetMesh &mesh) {
    const Plot3dLayout l = detectQLayout(data, path, grid, limits);
    ByteReader in(data, path);
    const size_t n = mesh.vertexCount();
    std::vector<double> q[5];
    for (auto &a : q) a.resize(n);
    const size_t prec = size_t(l.precision);
    size_t offset = l.dataOffset;
    size_t pointBase = 0;
    for (size_t g = 0; g < l.grids.size(); ++g) {
        const size_t points = size_t(l.grids[g].points());
        checkRecord(in, offset, 4 * prec, l, "free-stream conditions");
        const size_t conditions = offset + (l.recordMarkers ? 4 : 0);
        if (g == 0) {
            static const char *const kNames[4] = {"Mach", "alpha", "Re", "time"};
            std::string note = "q free-stream conditions:";
            for (int c = 0; c < 4; ++c)
                note += std::string(" ") + kNames[c] + " " + formatNumber(readReal(in, conditions + c * prec, l));
            mesh.source.notes.push_back(note);
        }
        offset = conditions + 4 * prec + (l.recordMarkers ? 4 : 0);
        checkRecord(in, offset, 5 * points * prec, l, "Q");
        const size_t values = offset + (l.recordMarkers ? 4 : 0);
        for (size_t m = 0; m < 5; ++m)
            for (size_t p = 0; p < points; ++p)
                q[m][pointBase + p] = readReal(in, values + (m * points + p) * prec, l);
        offset = values + 5 * points * prec + (l.recordMarkers ? 4 : 0);
        pointBase += points;
    }
    if (offset < data.size())
        mesh.source.notes.push_back("ignored " + std::to_string(data.size() - offset) +
                                    " trailing bytes after the Q arrays of " + fs::path(path).filename().string());

    auto constant = [&](const std::vector<double> &a) {
        return std::all_of(a.begin(), a.end(), [&](double v) { return v == a[0]; });
    };
    const std::string type = l.precision == 4 ? "float32" : "float64";
    auto addScalar = [&](const char *name, int m) {
        if (constant(q[m])) {
            mesh.source.notes.push_back(std::string(name) + " (Q" + std::to_string(m + 1) + ") is " +
                                        formatNumber(n ? q[m][0] : 0.0) + " everywhere; left out");
            return;
        }
        Field f;
        f.name = name;
        f.sourceType = type;
        f.values = std::move(q[m]);
        mesh.pointFields.push_back(std::move(f));
    };
    addScalar("Density", 0);
    if (constant(q[1]) && constant(q[2]) && constant(q[3])) {
        mesh.source.notes.push_back("Momentum (Q2, Q3, Q4) is constant; left out");
    } else {
        Field f;
        f.name = "Momentum";
        f.components = 3;
        f.sourceType = type;
        f.values.resize(3 * n);
        for (size_t p = 0; p < n; ++p)
            for (int c = 0; c < 3; ++c) f.values[3 * p + size_t(c)] = q[1 + c][p];
        mesh.pointFields.push_back(std::move(f));
    }
    addScalar("StagnationEnergy", 4);
}

} // namespace

TetMesh readPlot3d(std::string_view content, const std::string &path, const FileLoader &loader,
                   const ReadLimits &limits) {
    std::error_code ec;
    std::string gridPath = path;
    std::string qPath;
    std::string loaded;
    std::string_view gridData = content;
    const bool isDirectory = content.empty() && fs::is_directory(path, ec);
    if (isDirectory) {
        gridPath = findGridInDirectory(path);
        loaded = loader(gridPath);
        gridData = loaded;
    } else if (isSolutionName(path)) {
        // Given the q file, read the grid next to it.
        gridPath = firstExisting(gridCandidates(path));
        if (gridPath.empty())
            throw InputError(path, "", "this is a PLOT3D q file and no grid file (" +
                                           fs::path(gridCandidates(path).front()).filename().string() +
                                           ", NAME.x, NAME.xyz or NAME.g) is next to it");
        qPath = path;
        loaded = loader(gridPath);
        gridData = loaded;
    }
    // Without a q file the mesh has no fields.
    if (qPath.empty()) qPath = firstExisting(solutionCandidates(gridPath));

    const Plot3dLayout layout = detectXyzLayout(gridData, gridPath, limits);
    ByteReader in(gridData, gridPath);
    uint64_t totalPoints = 0, totalHexes = 0;
    for (const GridDims &g : layout.grids) {
        totalPoints += g.points();
        totalHexes += (g.ni - 1) * (g.nj - 1) * (g.nk - 1);
    }
    if (totalHexes * 5 > limits.maxCells)
        throw InputError(gridPath, byteWhere(0),
                         std::to_string(totalHexes) + " hexahedra make " + std::to_string(totalHexes * 5) +
                             " tetrahedra, more than the limit " + std::to_string(limits.maxCells));

    TetMesh mesh;
    mesh.source.path = isDirectory ? path : gridPath;
    mesh.source.format = "PLOT3D";
    mesh.source.encoding = describe(layout, true);
    mesh.source.inputCells = totalHexes;
    mesh.x.resize(totalPoints);
    mesh.y.resize(totalPoints);
    mesh.z.resize(totalPoints);
    mesh.tets.reserve(totalHexes * 5);
    std::vector<uint8_t> blanked; // 1 = hole (iblank 0)
    if (layout.iblank) blanked.assign(totalPoints, 0);

    const size_t prec = size_t(layout.precision);
    size_t offset = layout.dataOffset;
    size_t pointBase = 0;
    uint64_t droppedHexes = 0, holes = 0;
    for (const GridDims &g : layout.grids) {
        const size_t n = size_t(g.points());
        const size_t recordBytes = n * (3 * prec + (layout.iblank ? 4 : 0));
        checkRecord(in, offset, recordBytes, layout, "grid");
        const size_t values = offset + (layout.recordMarkers ? 4 : 0);
        std::vector<double> *coord[3] = {&mesh.x, &mesh.y, &mesh.z};
        for (size_t c = 0; c < 3; ++c)
            for (size_t p = 0; p < n; ++p) {
                const size_t at = values + (c * n + p) * prec;
                const double v = readReal(in, at, layout);
                if (!std::isfinite(v))
                    throw InputError(gridPath, byteWhere(at),
                                     std::string(1, char('X' + c)) + " of point " + std::to_string(pointBase + p) +
                                         " is not finite");
                (*coord[c])[pointBase + p] = v;
            }
        if (layout.iblank)
            for (size_t p = 0; p < n; ++p)
                if (in.peekAt<int32_t>(values + 3 * n * prec + 4 * p, layout.endian) == 0) {
                    blanked[pointBase + p] = 1;
                    ++holes;
                }
        offset = values + recordBytes + (layout.recordMarkers ? 4 : 0);

        // The parity 5-tetrahedron split of bluntfin/SOURCE.md: corner c[b] = (i+di, j+dj, k+dk) with
        // b = di + 2 dj + 4 dk; alternating the pattern with (i+j+k) makes neighbours' face diagonals match.
        static constexpr int kEven[5][4] = {{0, 1, 2, 4}, {3, 2, 1, 7}, {5, 1, 4, 7}, {6, 4, 2, 7}, {1, 2, 4, 7}};
        static constexpr int kOdd[5][4] = {{1, 0, 3, 5}, {2, 0, 6, 3}, {4, 0, 5, 6}, {7, 3, 6, 5}, {0, 3, 5, 6}};
        const size_t ni = size_t(g.ni), nj = size_t(g.nj);
        for (size_t k = 0; k + 1 < g.nk; ++k)
            for (size_t j = 0; j + 1 < g.nj; ++j)
                for (size_t i = 0; i + 1 < g.ni; ++i) {
                    Index c[8];
                    for (int b = 0; b < 8; ++b)
                        c[b] = Index(pointBase + (i + (b & 1)) + ni * ((j + ((b >> 1) & 1)) + nj * (k + (b >> 2))));
                    if (layout.iblank && std::any_of(c, c + 8, [&](Index v) { return blanked[v] != 0; })) {
                        ++droppedHexes;
                        continue;
                    }
                    const auto &pattern = ((i + j + k) % 2 == 0) ? kEven : kOdd;
                    for (const auto &t : pattern) {
                        std::array<Index, 4> tet{c[t[0]], c[t[1]], c[t[2]], c[t[3]]};
                        // Positive orientation (VTK convention), exactly as the reference files were made.
                        if (orientDeterminant(mesh.position(tet[0]), mesh.position(tet[1]), mesh.position(tet[2]),
                                              mesh.position(tet[3])) < 0)
                            std::swap(tet[1], tet[2]);
                        mesh.tets.push_back(tet);
                    }
                }
        pointBase += n;
    }
    mesh.source.notes.push_back("split " + withThousands(totalHexes - droppedHexes) +
                                " hexahedra into 5 tetrahedra each (alternating by i+j+k parity)");
    if (layout.iblank)
        mesh.source.notes.push_back("iblank: " + withThousands(holes) + " blanked points (iblank 0); dropped " +
                                    withThousands(droppedHexes) + " cells touching them");
    if (layout.grids.size() > 1)
        mesh.source.notes.push_back(std::to_string(layout.grids.size()) +
                                    " grids, read as separate blocks (points on block interfaces are not merged)");

    if (!qPath.empty()) {
        std::string qLoaded;
        std::string_view qData;
        if (qPath == path && !isDirectory && !content.empty()) {
            qData = content;
        } else {
            qLoaded = loader(qPath);
            qData = qLoaded;
        }
        readQ(qData, qPath, layout, limits, mesh);
    } else {
        mesh.source.notes.push_back("no q file (" + fs::path(solutionCandidates(gridPath).front()).filename().string() +
                                    ") next to the grid; no fields");
    }
    return mesh;
}

} // namespace tetscan
