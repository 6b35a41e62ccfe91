// VTK legacy reader: "# vtk DataFile Version x.y", ASCII or BINARY (big-endian), DATASET UNSTRUCTURED_GRID.
//
// Reference: "VTK File Formats" (VTK User's Guide, 11th ed., section 19.3) and vtkDataReader /
// vtkUnstructuredGridReader, which accept the geometry and attribute sections in any order. Headers are
// text lines; in BINARY files the data of a section starts right after the newline of its header line.
// Both cell layouts are read: the classic "CELLS n size" records (n, then n indices per cell) and the
// VTK >= 5.1 layout ("CELLS nOffsets nConnectivity" followed by OFFSETS and CONNECTIVITY arrays).
#include "mesh/mesh_reader.h"
#include "mesh/text_scanner.h"
#include "mesh/vtk_grid.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

namespace tetscan {

namespace {

bool equalsNoCase(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
    return true;
}

std::vector<std::string_view> splitWords(std::string_view line) {
    std::vector<std::string_view> words;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
        size_t start = i;
        while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
        if (i > start) words.push_back(line.substr(start, i - start));
    }
    return words;
}

enum class Section { Top, PointData, CellData };

class VtkLegacyReader {
  public:
    VtkLegacyReader(std::string_view content, const std::string &path, const ReadLimits &limits)
        : data_(content), path_(path), limits_(limits), text_(content, path) {}

    TetMesh read() {
        readHeader();
        while (!text_.atEnd()) readSection();
        std::string encoding = binary_ ? "BINARY big-endian" : "ASCII";
        TetMesh mesh = assembleVtkGrid(std::move(grid_), path_, limits_);
        mesh.source.format = "VTK legacy";
        mesh.source.encoding = encoding;
        mesh.source.notes.insert(mesh.source.notes.begin(), notes_.begin(), notes_.end());
        return mesh;
    }

  private:
    // A header line: its keyword, the other words, and where it started.
    struct Header {
        std::string_view keyword;
        std::vector<std::string_view> words;
        long long line = 0;
    };

    [[noreturn]] void failAtLine(long long line, const std::string &what) const {
        throw InputError(path_, lineWhere(line), what);
    }
    [[noreturn]] void failAtByte(size_t offset, const std::string &what) const {
        throw InputError(path_, byteWhere(offset), what);
    }
    // Where the data of the current section starts: a line in ASCII files, a byte in BINARY ones.
    std::string here() const { return binary_ ? byteWhere(text_.offset()) : lineWhere(text_.line()); }

    Header readHeaderLine() {
        Header h;
        text_.skipSpace();
        h.line = text_.line();
        h.keyword = text_.token();
        h.words = splitWords(text_.restOfLine());
        return h;
    }

    void readHeader() {
        if (data_.empty() || (data_.size() == 3 && data_ == "\xEF\xBB\xBF")) failAtLine(1, "the file is empty");
        std::string_view first = text_.restOfLine();
        constexpr std::string_view kMagic = "# vtk DataFile Version";
        if (first.size() < kMagic.size() || !equalsNoCase(first.substr(0, kMagic.size()), kMagic))
            failAtLine(1, "not a VTK legacy file: the first line must start with \"# vtk DataFile Version\"");
        std::vector<std::string_view> version = splitWords(first.substr(kMagic.size()));
        if (!version.empty()) notes_.push_back("file version " + std::string(version[0]));
        if (text_.remaining() == 0) failAtLine(2, "the file ends after the first line (expected a title line)");
        std::string_view title = text_.restOfLine();
        if (!title.empty()) notes_.push_back("title: " + std::string(title.substr(0, 256)));
        Header format = readHeaderLine();
        if (equalsNoCase(format.keyword, "ASCII"))
            binary_ = false;
        else if (equalsNoCase(format.keyword, "BINARY"))
            binary_ = true;
        else
            failAtLine(format.line, "expected ASCII or BINARY, got \"" + std::string(format.keyword.substr(0, 40)) + "\"");
        Header dataset = readHeaderLine();
        if (!equalsNoCase(dataset.keyword, "DATASET"))
            failAtLine(dataset.line, "expected DATASET UNSTRUCTURED_GRID, got \"" +
                                         std::string(dataset.keyword.substr(0, 40)) + "\"");
        if (dataset.words.empty() || !equalsNoCase(dataset.words[0], "UNSTRUCTURED_GRID"))
            failAtLine(dataset.line, "DATASET " + (dataset.words.empty() ? std::string() : std::string(dataset.words[0])) +
                                         " is not supported; only UNSTRUCTURED_GRID is");
    }

    uint64_t parseCount(const Header &h, size_t index, const char *what, uint64_t max) const {
        if (index >= h.words.size())
            failAtLine(h.line, std::string(h.keyword) + " line lacks the " + what);
        std::string_view w = h.words[index];
        int64_t v = 0;
        auto r = std::from_chars(w.data(), w.data() + w.size(), v);
        if (r.ec == std::errc::result_out_of_range)
            failAtLine(h.line, std::string(what) + " " + std::string(w.substr(0, 40)) + " is out of range");
        if (r.ec != std::errc() || r.ptr != w.data() + w.size())
            failAtLine(h.line, std::string("expected an integer for the ") + what + ", got \"" +
                                   std::string(w.substr(0, 40)) + "\"");
        if (v < 0) failAtLine(h.line, std::string(what) + " is negative: " + std::to_string(v));
        if (uint64_t(v) > max)
            failAtLine(h.line, std::string(what) + " " + std::to_string(v) + " exceeds the limit " + std::to_string(max));
        return uint64_t(v);
    }

    VtkValueType parseType(const Header &h, size_t index) const {
        if (index >= h.words.size()) failAtLine(h.line, std::string(h.keyword) + " line lacks the data type");
        std::string_view w = h.words[index];
        VtkValueType type;
        if (parseLegacyValueType(w, type)) return type;
        if (equalsNoCase(w, "bit")) failAtLine(h.line, "data type bit is not supported (use unsigned_char)");
        if (equalsNoCase(w, "string") || equalsNoCase(w, "utf8_string") || equalsNoCase(w, "variant"))
            failAtLine(h.line, "data type " + std::string(w) + " is not supported; only numeric arrays are");
        failAtLine(h.line, "unknown data type \"" + std::string(w.substr(0, 40)) + "\"");
    }

    // Rejects a count before anything is allocated for it: against the bytes left in the file
    // (BINARY: exact size; ASCII: every value takes at least one character and one separator).
    void checkRoom(uint64_t values, VtkValueType type, const char *what, long long headerLine) const {
        size_t remaining = text_.remaining();
        if (binary_) {
            uint64_t bytes = checkedByteCount(values, vtkValueSize(type), path_, lineWhere(headerLine), what);
            if (bytes > remaining)
                failAtByte(text_.offset(), std::string("file is truncated: ") + what + " needs " + std::to_string(bytes) +
                                               " bytes, " + std::to_string(remaining) + " remain");
        } else if (values > remaining / 2 + 1) {
            failAtLine(headerLine, std::string(what) + " declares " + std::to_string(values) +
                                       " values but the rest of the file holds at most " +
                                       std::to_string(remaining / 2 + 1));
        }
    }

    // Reads `count` numbers of `type` into `out`.
    void readValues(uint64_t count, VtkValueType type, const char *what, long long headerLine, std::vector<double> &out) {
        checkRoom(count, type, what, headerLine);
        if (binary_) {
            size_t start = text_.offset();
            decodeValues(data_, start, size_t(count), type, Endian::Big, out);
            text_.seek(start + size_t(count) * vtkValueSize(type));
            return;
        }
        out.resize(size_t(count));
        for (double &v : out) v = text_.readDouble(what);
    }

    void skipValues(uint64_t count, VtkValueType type, const char *what, long long headerLine) {
        checkRoom(count, type, what, headerLine);
        if (binary_) {
            text_.seek(text_.offset() + size_t(count) * vtkValueSize(type));
            return;
        }
        for (uint64_t i = 0; i < count; ++i) text_.readDouble(what);
    }

    // Integers in [0, max]: cell records, offsets, connectivity, cell types.
    template <typename T>
    void readIndices(uint64_t count, VtkValueType type, uint64_t max, const char *what, long long headerLine,
                     std::vector<T> &out) {
        checkRoom(count, type, what, headerLine);
        if (binary_) {
            size_t start = text_.offset();
            decodeIndices(data_, start, size_t(count), type, Endian::Big, max, path_, what, out);
            text_.seek(start + size_t(count) * vtkValueSize(type));
            return;
        }
        out.resize(size_t(count));
        for (size_t i = 0; i < out.size(); ++i) {
            int64_t v = text_.readInt(what);
            if (v < 0 || uint64_t(v) > max)
                text_.fail(std::string(what) + " " + std::to_string(i) + " is " + std::to_string(v) + ", outside [0, " +
                           std::to_string(max) + "]");
            out[i] = T(v);
        }
    }

    // The largest point index a cell may use: exact when POINTS came first, else checked at assembly.
    uint64_t maxPointIndex() const {
        if (grid_.havePoints) return grid_.pointCount() == 0 ? 0 : grid_.pointCount() - 1;
        return std::min<uint64_t>(limits_.maxVertices, kMaxIndex);
    }

    void readSection() {
        Header h = readHeaderLine();
        std::string_view k = h.keyword;
        if (equalsNoCase(k, "POINTS")) {
            section_ = Section::Top;
            readPoints(h);
        } else if (equalsNoCase(k, "CELLS")) {
            section_ = Section::Top;
            readCells(h);
        } else if (equalsNoCase(k, "CELL_TYPES")) {
            section_ = Section::Top;
            readCellTypes(h);
        } else if (equalsNoCase(k, "POINT_DATA") || equalsNoCase(k, "CELL_DATA")) {
            bool point = equalsNoCase(k, "POINT_DATA");
            section_ = point ? Section::PointData : Section::CellData;
            sectionCount_ = parseCount(h, 0, point ? "POINT_DATA count" : "CELL_DATA count",
                                       point ? limits_.maxVertices : limits_.maxCells);
        } else if (equalsNoCase(k, "FIELD")) {
            readFieldBlock(h);
        } else if (equalsNoCase(k, "METADATA")) {
            skipMetadata();
        } else if (equalsNoCase(k, "DATASET")) {
            failAtLine(h.line, "a second DATASET line; only one UNSTRUCTURED_GRID per file is supported");
        } else {
            readAttribute(h);
        }
    }

    void readPoints(const Header &h) {
        if (grid_.havePoints) failAtLine(h.line, "a second POINTS section");
        uint64_t n = parseCount(h, 0, "point count", limits_.maxVertices);
        VtkValueType type = parseType(h, 1);
        grid_.pointsWhere = here();
        size_t start = text_.offset();
        if (binary_) {
            readValues(3 * n, type, "POINTS", h.line, grid_.points);
            for (size_t i = 0; i < grid_.points.size(); ++i)
                if (!std::isfinite(grid_.points[i]))
                    failAtByte(start + i * vtkValueSize(type),
                               "coordinate " + std::to_string(i % 3) + " of point " + std::to_string(i / 3) + " is not finite");
        } else {
            checkRoom(3 * n, type, "POINTS", h.line);
            grid_.points.resize(size_t(3 * n));
            for (double &v : grid_.points) v = text_.readFiniteDouble("point coordinate");
        }
        grid_.havePoints = true;
    }

    void readCells(const Header &h) {
        if (grid_.haveCells) failAtLine(h.line, "a second CELLS section");
        if (!grid_.havePoints) notes_.push_back("CELLS before POINTS");
        uint64_t first = parseCount(h, 0, "cell count", limits_.maxCells + 1);
        uint64_t size = parseCount(h, 1, "cell list size", std::numeric_limits<int64_t>::max());
        grid_.cellsWhere = here();
        if (equalsNoCase(text_.peekToken(), "OFFSETS")) {
            readCells51(first, size);
        } else {
            if (first > limits_.maxCells)
                failAtLine(h.line, "cell count " + std::to_string(first) + " exceeds the limit " +
                                       std::to_string(limits_.maxCells));
            readClassicCells(h, first, size);
        }
        grid_.haveCells = true;
    }

    // "CELLS n size", then per cell: its point count and that many point indices; size counts all integers.
    void readClassicCells(const Header &h, uint64_t n, uint64_t size) {
        if (size < n) failAtLine(h.line, "cell list size " + std::to_string(size) + " is smaller than the cell count " +
                                             std::to_string(n));
        checkRoom(size, VtkValueType::Int32, "CELLS", h.line);
        grid_.offsets.assign(1, 0);
        grid_.offsets.reserve(size_t(n) + 1);
        grid_.connectivity.resize(size_t(size - n));
        Index *conn = grid_.connectivity.data();
        size_t connUsed = 0;
        const uint64_t maxIndex = maxPointIndex();
        const size_t start = text_.offset();
        uint64_t used = 0; // integers of the list consumed so far
        // BINARY: big-endian int32 at start + 4 * used; ASCII: the next token, with its line.
        const ByteReader bytes(data_, path_);
        auto next = [&](const char *what) -> int64_t {
            if (binary_) return int64_t(int32_t(bytes.peekAt<uint32_t>(start + 4 * used, Endian::Big)));
            return text_.readInt(what);
        };
        auto failHere = [&](uint64_t atInteger, const std::string &what) {
            if (binary_) failAtByte(start + 4 * atInteger, what);
            text_.fail(what);
        };
        for (uint64_t c = 0; c < n; ++c) {
            if (used >= size) failHere(used, "the cell list size " + std::to_string(size) + " ends inside cell " + std::to_string(c));
            int64_t count = next("cell point count");
            // Room for this cell's indices after the counts of the cells still to come.
            const uint64_t room = size - used - 1 - (n - c - 1);
            if (count < 0 || uint64_t(count) > room)
                failHere(used, "cell " + std::to_string(c) + " has " + std::to_string(count) +
                                   " points; the cell list size leaves room for " + std::to_string(room));
            ++used;
            for (int64_t j = 0; j < count; ++j, ++used) {
                int64_t v = next("point index");
                if (v < 0 || uint64_t(v) > maxIndex)
                    failHere(used, "cell " + std::to_string(c) + " refers to point " + std::to_string(v) +
                                       (v < 0 ? std::string(", a negative index")
                                       : grid_.havePoints
                                           ? ", but there are only " + std::to_string(grid_.pointCount()) + " points"
                                           : ", beyond the vertex limit " + std::to_string(maxIndex)));
                conn[connUsed++] = Index(v);
            }
            grid_.offsets.push_back(connUsed);
        }
        grid_.connectivity.resize(connUsed);
        if (used != size)
            failHere(used, "the cell list size is " + std::to_string(size) + " but the " + std::to_string(n) +
                               " cells use " + std::to_string(used) + " integers");
        if (binary_) text_.seek(start + 4 * size_t(size));
    }

    // VTK >= 5.1: "CELLS nOffsets nConnectivity", "OFFSETS type" + nOffsets values, "CONNECTIVITY type" + values.
    void readCells51(uint64_t nOffsets, uint64_t nConnectivity) {
        notes_.push_back("VTK 5.1 cell layout (OFFSETS and CONNECTIVITY arrays)");
        Header off = readHeaderLine();
        VtkValueType offType = parseType(off, 0);
        std::vector<uint64_t> offsets;
        readIndices(nOffsets, offType, nConnectivity, "cell offset", off.line, offsets);
        if (offsets.empty()) offsets.push_back(0);
        if (offsets.front() != 0) failAtLine(off.line, "the first cell offset must be 0");
        for (size_t i = 1; i < offsets.size(); ++i)
            if (offsets[i] < offsets[i - 1])
                failAtLine(off.line, "cell offsets decrease at cell " + std::to_string(i - 1));
        if (offsets.back() != nConnectivity)
            failAtLine(off.line, "the last cell offset is " + std::to_string(offsets.back()) +
                                     " but CELLS declares " + std::to_string(nConnectivity) + " connectivity entries");
        Header conn = readHeaderLine();
        if (!equalsNoCase(conn.keyword, "CONNECTIVITY"))
            failAtLine(conn.line, "expected CONNECTIVITY after the OFFSETS array, got \"" +
                                      std::string(conn.keyword.substr(0, 40)) + "\"");
        VtkValueType connType = parseType(conn, 0);
        readIndices(nConnectivity, connType, maxPointIndex(), "connectivity entry", conn.line, grid_.connectivity);
        grid_.offsets = std::move(offsets);
    }

    void readCellTypes(const Header &h) {
        if (grid_.haveTypes) failAtLine(h.line, "a second CELL_TYPES section");
        uint64_t n = parseCount(h, 0, "cell type count", limits_.maxCells);
        grid_.typesWhere = here();
        // 255 bounds vtkCellType.h's ids (VTK_NUMBER_OF_CELL_TYPES); larger ones cannot be any cell.
        readIndices(n, VtkValueType::Int32, 255, "cell type", h.line, grid_.types);
        grid_.haveTypes = true;
    }

    // Adds a field read in a POINT_DATA or CELL_DATA section. The first SCALARS array becomes the
    // default (front) field of its association, as vtkDataSetAttributes makes it the active scalars.
    void addField(Field field, const std::string &where, bool isScalars) {
        std::vector<VtkFieldRecord> &list = section_ == Section::PointData ? grid_.pointFields : grid_.cellFields;
        bool &haveScalars = section_ == Section::PointData ? havePointScalars_ : haveCellScalars_;
        field.association = section_ == Section::PointData ? FieldAssociation::Point : FieldAssociation::Cell;
        VtkFieldRecord record{std::move(field), where};
        if (isScalars && !haveScalars) {
            list.insert(list.begin(), std::move(record));
            haveScalars = true;
        } else {
            list.push_back(std::move(record));
        }
    }

    void requireAttributeSection(const Header &h) const {
        if (section_ == Section::Top)
            failAtLine(h.line, std::string(h.keyword) + " outside POINT_DATA or CELL_DATA");
    }

    std::string nameWord(const Header &h) const {
        if (h.words.empty()) failAtLine(h.line, std::string(h.keyword) + " line lacks the array name");
        return decodeVtkName(h.words[0]);
    }

    void readAttribute(const Header &h) {
        std::string_view k = h.keyword;
        const char *what = "attribute value";
        if (equalsNoCase(k, "SCALARS")) {
            requireAttributeSection(h);
            std::string name = nameWord(h);
            VtkValueType type = parseType(h, 1);
            uint64_t comps = h.words.size() > 2 ? parseCount(h, 2, "component count", 4) : 1;
            if (comps == 0) failAtLine(h.line, "component count must be 1 to 4");
            // The LOOKUP_TABLE line is required by the format; tolerate its absence.
            if (equalsNoCase(text_.peekToken(), "LOOKUP_TABLE")) readHeaderLine();
            Field f;
            f.name = name;
            f.components = int(comps);
            f.sourceType = std::string(h.words[1]);
            std::string where = here();
            readValues(sectionCount_ * comps, type, "SCALARS value", h.line, f.values);
            addField(std::move(f), where, true);
        } else if (equalsNoCase(k, "VECTORS") || equalsNoCase(k, "NORMALS")) {
            requireAttributeSection(h);
            Field f;
            f.name = nameWord(h);
            VtkValueType type = parseType(h, 1);
            f.components = 3;
            f.sourceType = std::string(h.words[1]);
            std::string where = here();
            readValues(sectionCount_ * 3, type, equalsNoCase(k, "VECTORS") ? "VECTORS value" : "NORMALS value", h.line,
                       f.values);
            addField(std::move(f), where, false);
        } else if (equalsNoCase(k, "GLOBAL_IDS") || equalsNoCase(k, "PEDIGREE_IDS")) {
            requireAttributeSection(h);
            nameWord(h);
            skipValues(sectionCount_, parseType(h, 1), what, h.line);
            notes_.push_back("skipped " + std::string(k) + " " + std::string(h.words[0]));
        } else if (equalsNoCase(k, "TEXTURE_COORDINATES")) {
            requireAttributeSection(h);
            nameWord(h);
            uint64_t dim = parseCount(h, 1, "dimension", 3);
            skipValues(sectionCount_ * dim, parseType(h, 2), what, h.line);
            notes_.push_back("skipped TEXTURE_COORDINATES " + std::string(h.words[0]));
        } else if (equalsNoCase(k, "TENSORS") || equalsNoCase(k, "TENSORS6")) {
            requireAttributeSection(h);
            nameWord(h);
            uint64_t comps = equalsNoCase(k, "TENSORS") ? 9 : 6;
            skipValues(sectionCount_ * comps, parseType(h, 1), what, h.line);
            notes_.push_back("skipped " + std::string(k) + " " + std::string(h.words[0]));
        } else if (equalsNoCase(k, "LOOKUP_TABLE")) {
            // A colour table: size RGBA entries, unsigned char in BINARY files, floats in ASCII ones.
            requireAttributeSection(h);
            nameWord(h);
            uint64_t size = parseCount(h, 1, "lookup table size", limits_.maxFileBytes);
            skipValues(4 * size, binary_ ? VtkValueType::UInt8 : VtkValueType::Float32, what, h.line);
            notes_.push_back("skipped LOOKUP_TABLE " + std::string(h.words[0]));
        } else if (equalsNoCase(k, "COLOR_SCALARS")) {
            requireAttributeSection(h);
            nameWord(h);
            uint64_t comps = parseCount(h, 1, "component count", 4);
            skipValues(sectionCount_ * comps, binary_ ? VtkValueType::UInt8 : VtkValueType::Float32, what, h.line);
            notes_.push_back("skipped COLOR_SCALARS " + std::string(h.words[0]));
        } else {
            failAtLine(h.line, "unknown keyword \"" + std::string(k.substr(0, 40)) + "\"");
        }
    }

    // "FIELD name numArrays", then per array "name numComponents numTuples type" and its values.
    // Outside POINT_DATA/CELL_DATA it is the dataset's field data (e.g. post.vtk's "Properties"),
    // which has no place in a TetMesh: it is reported in the notes.
    void readFieldBlock(const Header &h) {
        uint64_t arrays = parseCount(h, 1, "array count", text_.remaining());
        const bool datasetLevel = section_ == Section::Top;
        if (datasetLevel && !grid_.havePoints) notes_.push_back("FIELD block before POINTS");
        for (uint64_t a = 0; a < arrays; ++a) {
            if (equalsNoCase(text_.peekToken(), "NULL_ARRAY")) {
                readHeaderLine();
                continue;
            }
            Header ah = readHeaderLine();
            if (ah.keyword.empty()) failAtLine(ah.line, "unexpected end of file in FIELD " + std::string(h.words[0]));
            uint64_t comps = parseCount(ah, 0, "component count", limits_.maxFileBytes);
            uint64_t tuples = parseCount(ah, 1, "tuple count", datasetLevel ? limits_.maxFileBytes
                                                                            : std::max(limits_.maxVertices, limits_.maxCells));
            VtkValueType type = parseType(ah, 2);
            if (comps == 0) failAtLine(ah.line, "component count of array " + std::string(ah.keyword) + " is 0");
            if (tuples != 0 && comps > std::numeric_limits<uint64_t>::max() / tuples)
                failAtLine(ah.line, "array " + std::string(ah.keyword) + ": components x tuples overflows");
            Field f;
            f.name = decodeVtkName(ah.keyword);
            f.components = comps > uint64_t(std::numeric_limits<int>::max()) ? 0 : int(comps);
            if (f.components == 0) failAtLine(ah.line, "component count " + std::to_string(comps) + " is too large");
            f.sourceType = std::string(ah.words[2]);
            std::string where = here();
            readValues(comps * tuples, type, "FIELD value", ah.line, f.values);
            if (datasetLevel) {
                std::ostringstream note;
                note << "dataset field data " << f.name << " (" << tuples << " x " << comps << " " << f.sourceType << ")";
                if (f.values.size() <= 8) {
                    note << " =";
                    for (double v : f.values) note << " " << v;
                }
                notes_.push_back(note.str());
            } else {
                addField(std::move(f), where, false);
            }
        }
    }

    // METADATA (VTK >= 8): COMPONENT_NAMES / INFORMATION lines up to an empty line.
    void skipMetadata() {
        while (text_.remaining() > 0) {
            std::string_view line = text_.restOfLine();
            if (splitWords(line).empty()) break;
        }
    }

    std::string_view data_;
    const std::string &path_;
    const ReadLimits &limits_;
    TextScanner text_;
    bool binary_ = false;
    VtkGrid grid_;
    std::vector<std::string> notes_;
    Section section_ = Section::Top;
    uint64_t sectionCount_ = 0;
    bool havePointScalars_ = false, haveCellScalars_ = false;
};

} // namespace

TetMesh readVtkLegacy(std::string_view content, const std::string &path, const ReadLimits &limits) {
    return VtkLegacyReader(content, path, limits).read();
}

} // namespace tetscan
