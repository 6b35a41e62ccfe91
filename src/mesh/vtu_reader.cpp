// VTK XML UnstructuredGrid reader (.vtu).
//
// Reference: "VTK File Formats", section "XML File Formats" (VTK User's Guide 11th ed., 19.3; kitware.com
// "VTK XML Formats"), and vtkXMLDataParser for the binary layouts:
// - inline binary: base64 of [header][data]; header = byte count (UInt32 or UInt64, header_type);
// - compressed (compressor="vtkZLibDataCompressor"): header = [nblocks][blockSize][lastBlockSize]
//   [compressedSize x nblocks], then the zlib blocks one after another; lastBlockSize 0 means a full block;
// - appended: DataArray offset="n" counts from the byte after the '_' that opens AppendedData (bytes for
//   encoding="raw", base64 characters for encoding="base64"), then the same header + data.
// Cells use the XML layout: connectivity, offsets (the end of each cell), types. Several Pieces are
// concatenated, their point indices shifted by the points of the pieces before.
#include "mesh/base64.h"
#include "mesh/mesh_reader.h"
#include "mesh/text_scanner.h"
#include "mesh/vtk_grid.h"
#include "mesh/xml_scanner.h"

#include <zlib.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>

namespace tetscan {

namespace {

class VtuReader {
  public:
    VtuReader(std::string_view content, const std::string &path, const ReadLimits &limits)
        : data_(content), path_(path), limits_(limits) {}

    TetMesh read() {
        if (data_.empty()) throw InputError(path_, lineWhere(1), "the file is empty");
        XmlElement doc = parseXml(data_, path_, "AppendedData");
        const XmlElement *file = doc.child("VTKFile");
        if (!file) throw InputError(path_, lineWhere(1), "not a VTK XML file: no <VTKFile> element");
        readFileAttributes(*file);
        const XmlElement *grid = file->child("UnstructuredGrid");
        if (!grid) failAt(*file, "<VTKFile> has no <UnstructuredGrid> element");
        if (const XmlElement *appended = file->child("AppendedData")) setUpAppended(*appended);

        size_t pieces = 0;
        for (const XmlElement &piece : grid->children)
            if (piece.name == "Piece") readPiece(piece, pieces++);
        if (pieces == 0) failAt(*grid, "<UnstructuredGrid> has no <Piece>");

        TetMesh mesh = assembleVtkGrid(std::move(grid_), path_, limits_);
        mesh.source.format = "VTK XML";
        std::string encoding;
        for (const std::string &e : encodings_) encoding += (encoding.empty() ? "" : ", ") + e;
        mesh.source.encoding = encoding + " (" + (headerBytes_ == 8 ? "UInt64" : "UInt32") + " headers, " +
                               (endian_ == Endian::Big ? "BigEndian" : "LittleEndian") + ")";
        if (pieces > 1) mesh.source.notes.insert(mesh.source.notes.begin(), std::to_string(pieces) + " pieces concatenated");
        return mesh;
    }

  private:
    [[noreturn]] void failAt(const XmlElement &e, const std::string &what) const {
        throw InputError(path_, lineWhere(e.line), what);
    }
    [[noreturn]] void failAtByte(size_t offset, const std::string &what) const {
        throw InputError(path_, byteWhere(offset), what);
    }

    std::string attributeOr(const XmlElement &e, const char *key, const char *fallback) const {
        const std::string *v = e.attribute(key);
        return v ? *v : std::string(fallback);
    }

    uint64_t countAttribute(const XmlElement &e, const char *key, uint64_t max, bool required) const {
        const std::string *v = e.attribute(key);
        if (!v) {
            if (required) failAt(e, "<" + e.name + "> lacks the attribute " + key);
            return 0;
        }
        int64_t n = 0;
        auto r = std::from_chars(v->data(), v->data() + v->size(), n);
        if (r.ec != std::errc() || r.ptr != v->data() + v->size())
            failAt(e, std::string(key) + "=\"" + v->substr(0, 40) + "\" is not an integer");
        if (n < 0) failAt(e, std::string(key) + " is negative: " + *v);
        if (uint64_t(n) > max) failAt(e, std::string(key) + " " + *v + " exceeds the limit " + std::to_string(max));
        return uint64_t(n);
    }

    void readFileAttributes(const XmlElement &file) {
        std::string type = attributeOr(file, "type", "");
        if (type != "UnstructuredGrid")
            failAt(file, "VTKFile type \"" + type + "\" is not supported; only UnstructuredGrid (.vtu) is");
        std::string order = attributeOr(file, "byte_order", "LittleEndian");
        if (order == "LittleEndian") endian_ = Endian::Little;
        else if (order == "BigEndian") endian_ = Endian::Big;
        else failAt(file, "byte_order \"" + order + "\" is neither LittleEndian nor BigEndian");
        std::string header = attributeOr(file, "header_type", "UInt32");
        if (header == "UInt32") headerBytes_ = 4;
        else if (header == "UInt64") headerBytes_ = 8;
        else failAt(file, "header_type \"" + header + "\" is neither UInt32 nor UInt64");
        std::string compressor = attributeOr(file, "compressor", "");
        if (compressor == "vtkZLibDataCompressor") compressed_ = true;
        else if (!compressor.empty())
            failAt(file, "compressor \"" + compressor + "\" is not supported; only vtkZLibDataCompressor is");
    }

    void setUpAppended(const XmlElement &appended) {
        std::string encoding = attributeOr(appended, "encoding", "");
        if (encoding == "raw") appendedBase64_ = false;
        else if (encoding == "base64") appendedBase64_ = true;
        else failAt(appended, "AppendedData encoding \"" + encoding + "\" is neither raw nor base64");
        size_t p = appended.contentBegin;
        while (p < data_.size() && (data_[p] == ' ' || data_[p] == '\t' || data_[p] == '\r' || data_[p] == '\n')) ++p;
        if (p >= data_.size() || data_[p] != '_') failAt(appended, "AppendedData does not start with '_'");
        appendedBegin_ = p + 1;
        // Raw data may contain anything, so the end tag is searched from the end of the file.
        size_t end = data_.rfind("</AppendedData>");
        appendedEnd_ = end != std::string_view::npos && end >= appendedBegin_ ? end : data_.size();
        haveAppended_ = true;
    }

    // The bytes of one DataArray after decoding (base64, header, zlib); `storage` holds them unless
    // they can be used in place (raw appended, uncompressed). `expectedBytes` is checked first when known.
    struct ArrayBytes {
        std::string storage;
        std::string_view bytes;
        size_t fileOffset = 0; // where the array's data starts in the file, for messages
    };

    ArrayBytes arrayBytes(const XmlElement &e, const std::string &label, bool expectedKnown, uint64_t expectedBytes,
                          const char *encodingPrefix) {
        std::string format = attributeOr(e, "format", "");
        ArrayBytes out;
        if (format == "binary") {
            out.fileOffset = e.contentBegin;
            std::string_view text = data_.substr(0, e.contentEnd);
            Base64Decoder decoder(text, e.contentBegin);
            encodings_.insert(std::string(encodingPrefix) + (compressed_ ? "base64 zlib" : "base64"));
            decodeBlocks(label, expectedKnown, expectedBytes, out, nullptr, &decoder);
        } else if (format == "appended") {
            if (!haveAppended_) failAt(e, label + " is appended but the file has no AppendedData");
            uint64_t offset = countAttribute(e, "offset", std::numeric_limits<int64_t>::max(), true);
            if (offset >= appendedEnd_ - appendedBegin_)
                failAt(e, label + ": offset " + std::to_string(offset) + " lies past the end of the appended data (" +
                              std::to_string(appendedEnd_ - appendedBegin_) + " bytes)");
            out.fileOffset = appendedBegin_ + size_t(offset);
            std::string_view region = data_.substr(0, appendedEnd_);
            encodings_.insert(std::string("appended ") + (appendedBase64_ ? "base64" : "raw") + (compressed_ ? " zlib" : ""));
            if (appendedBase64_) {
                Base64Decoder decoder(region, out.fileOffset);
                decodeBlocks(label, expectedKnown, expectedBytes, out, nullptr, &decoder);
            } else {
                ByteReader reader(region, path_, out.fileOffset);
                decodeBlocks(label, expectedKnown, expectedBytes, out, &reader, nullptr);
            }
        } else {
            failAt(e, label + " has format \"" + format + "\"; expected ascii, binary or appended");
        }
        if (expectedKnown && out.bytes.size() != expectedBytes)
            failAtByte(out.fileOffset, label + " holds " + std::to_string(out.bytes.size()) + " bytes, expected " +
                                           std::to_string(expectedBytes));
        return out;
    }

    // Reads the header and data from either a raw reader or a base64 decoder.
    void decodeBlocks(const std::string &label, bool expectedKnown, uint64_t expectedBytes, ArrayBytes &out,
                      ByteReader *raw, Base64Decoder *b64) {
        // Bytes left at most: exact for raw data, 3 per 4 characters for base64.
        const uint64_t available = raw ? raw->remaining() : b64->remainingChars() / 4 * 3 + 3;
        auto take = [&](size_t n, const char *what) -> std::string_view {
            if (raw) {
                raw->require(n, what);
                std::string_view v = raw->data().substr(raw->offset(), n);
                raw->skip(n, what);
                return v;
            }
            scratch_.resize(n);
            size_t got = b64->decode(&scratch_[0], n);
            if (b64->error()) failAtByte(b64->errorOffset(), label + ": invalid base64 character");
            if (got != n)
                failAtByte(out.fileOffset, label + " is truncated: " + what + " needs " + std::to_string(n) +
                                               " bytes, the base64 data holds " + std::to_string(got));
            return scratch_;
        };
        auto headerWord = [&](std::string_view bytes, size_t i) -> uint64_t {
            ByteReader r(bytes, path_);
            return headerBytes_ == 8 ? r.peekAt<uint64_t>(i * 8, endian_) : r.peekAt<uint32_t>(i * 4, endian_);
        };
        auto checkSize = [&](uint64_t bytes) {
            if (expectedKnown && bytes != expectedBytes)
                failAtByte(out.fileOffset, label + " holds " + std::to_string(bytes) + " bytes, expected " +
                                               std::to_string(expectedBytes));
            if (bytes > limits_.maxFileBytes)
                failAtByte(out.fileOffset, label + " declares " + std::to_string(bytes) + " bytes, over the limit");
        };

        if (!compressed_) {
            uint64_t bytes = headerWord(take(headerBytes_, "the array header"), 0);
            checkSize(bytes);
            const uint64_t left = raw ? raw->remaining() : b64->remainingChars() / 4 * 3 + 3;
            if (bytes > left)
                failAtByte(out.fileOffset, label + " is truncated: it declares " + std::to_string(bytes) +
                                               " bytes, at most " + std::to_string(left) + " remain");
            if (raw) {
                out.bytes = take(size_t(bytes), "the array data");
            } else {
                std::swap(out.storage, scratch_);
                take(size_t(bytes), "the array data");
                std::swap(out.storage, scratch_);
                out.bytes = out.storage;
            }
            return;
        }

        std::string head(take(3 * headerBytes_, "the compression header"));
        const uint64_t blocks = headerWord(head, 0), blockSize = headerWord(head, 1), lastSize = headerWord(head, 2);
        if (blocks > available / headerBytes_)
            failAtByte(out.fileOffset, label + ": " + std::to_string(blocks) + " compressed blocks cannot fit in the " +
                                           std::to_string(available) + " bytes left");
        if (lastSize > blockSize)
            failAtByte(out.fileOffset, label + ": the last block size " + std::to_string(lastSize) +
                                           " exceeds the block size " + std::to_string(blockSize));
        std::string sizes(take(size_t(blocks) * headerBytes_, "the compressed block sizes"));
        uint64_t total = 0;
        if (blocks > 0) {
            const uint64_t full = checkedByteCount(blocks - 1, blockSize, path_, byteWhere(out.fileOffset), label);
            const uint64_t last = lastSize == 0 ? blockSize : lastSize;
            if (full > std::numeric_limits<uint64_t>::max() - last)
                failAtByte(out.fileOffset, label + ": the block sizes overflow a 64-bit byte count");
            total = full + last;
        }
        checkSize(total);
        uint64_t compressedTotal = 0;
        for (uint64_t b = 0; b < blocks; ++b) {
            compressedTotal += headerWord(sizes, size_t(b));
            if (compressedTotal > available)
                failAtByte(out.fileOffset, label + " is truncated: its compressed blocks need " +
                                               std::to_string(compressedTotal) + " bytes, at most " +
                                               std::to_string(available) + " remain");
        }
        std::string compressed(take(size_t(compressedTotal), "the compressed blocks"));
        out.storage.resize(size_t(total));
        size_t in = 0, at = 0;
        for (uint64_t b = 0; b < blocks; ++b) {
            uLongf want = uLongf(b + 1 == blocks && lastSize != 0 ? lastSize : blockSize);
            uLong csize = uLong(headerWord(sizes, size_t(b)));
            uLongf got = want;
            int ret = uncompress(reinterpret_cast<Bytef *>(&out.storage[at]), &got,
                                 reinterpret_cast<const Bytef *>(compressed.data() + in), csize);
            if (ret != Z_OK || got != want)
                failAtByte(out.fileOffset, label + ": zlib block " + std::to_string(b) + " is corrupt (" +
                                               (ret == Z_OK ? "wrong size" : zError(ret)) + ")");
            in += csize;
            at += want;
        }
        out.bytes = out.storage;
    }

    // A DataArray's type, components and name.
    struct ArrayInfo {
        VtkValueType type;
        std::string typeName, name, label;
        uint64_t components = 1;
    };
    ArrayInfo arrayInfo(const XmlElement &e) const {
        ArrayInfo info;
        info.name = attributeOr(e, "Name", "");
        info.label = (info.name.empty() ? std::string("DataArray") : "DataArray \"" + info.name + "\"") + " (line " +
                     std::to_string(e.line) + ")";
        info.typeName = attributeOr(e, "type", "");
        if (!parseXmlValueType(info.typeName, info.type)) {
            if (info.typeName == "String" || info.typeName == "Bit")
                failAt(e, info.label + " has type " + info.typeName + "; only numeric arrays are supported");
            failAt(e, info.label + " has unknown type \"" + info.typeName + "\"");
        }
        info.components = countAttribute(e, "NumberOfComponents", 1 << 16, false);
        if (!e.attribute("NumberOfComponents")) info.components = 1;
        if (info.components == 0) failAt(e, info.label + " has NumberOfComponents 0");
        return info;
    }

    // ASCII values of an element, `count` of them or (count unknown) all.
    template <typename Out> void readAscii(const XmlElement &e, const ArrayInfo &info, bool countKnown, uint64_t count,
                                           Out &&store) {
        encodings_.insert("ascii");
        TextScanner text(data_.substr(0, e.contentEnd), path_, e.contentBegin, e.contentLine);
        const uint64_t room = (e.contentEnd - e.contentBegin) / 2 + 1;
        if (countKnown && count > room)
            failAt(e, info.label + " should hold " + std::to_string(count) + " values but its text has room for at most " +
                          std::to_string(room));
        uint64_t i = 0;
        for (; countKnown ? i < count : !text.atEnd(); ++i) {
            if (countKnown && text.atEnd())
                text.fail(info.label + " has " + std::to_string(i) + " values, expected " + std::to_string(count));
            store(text, size_t(i));
        }
        if (!text.atEnd()) text.fail(info.label + " has more than the expected " + std::to_string(count) + " values");
    }

    // A floating-point array with `tuples` tuples (components from the element, or `wantComponents`).
    std::vector<double> readValues(const XmlElement &e, const ArrayInfo &info, uint64_t tuples) {
        if (tuples != 0 && info.components > std::numeric_limits<uint64_t>::max() / tuples)
            failAt(e, info.label + ": tuples x components overflows");
        const uint64_t count = tuples * info.components;
        std::vector<double> values;
        if (attributeOr(e, "format", "") == "ascii") {
            values.resize(size_t(std::min<uint64_t>(count, (e.contentEnd - e.contentBegin) / 2 + 1)));
            readAscii(e, info, true, count, [&](TextScanner &t, size_t i) { values[i] = t.readDouble("array value"); });
            return values;
        }
        uint64_t bytes = checkedByteCount(count, vtkValueSize(info.type), path_, lineWhere(e.line), info.label);
        ArrayBytes a = arrayBytes(e, info.label, true, bytes, "");
        decodeValues(a.bytes, 0, size_t(count), info.type, endian_, values);
        return values;
    }

    // An integer array; `count` values if known, else as many as the data holds. Values in [0, max].
    std::vector<uint64_t> readIntegers(const XmlElement &e, const ArrayInfo &info, bool countKnown, uint64_t count,
                                       uint64_t max) {
        if (!vtkValueIsInteger(info.type)) failAt(e, info.label + " must have an integer type, not " + info.typeName);
        std::vector<uint64_t> values;
        if (attributeOr(e, "format", "") == "ascii") {
            if (countKnown) values.resize(size_t(std::min<uint64_t>(count, (e.contentEnd - e.contentBegin) / 2 + 1)));
            readAscii(e, info, countKnown, count, [&](TextScanner &t, size_t i) {
                int64_t v = t.readInt("array value");
                if (v < 0 || uint64_t(v) > max)
                    t.fail(info.label + " value " + std::to_string(i) + " is " + std::to_string(v) + ", outside [0, " +
                           std::to_string(max) + "]");
                if (countKnown) values[i] = uint64_t(v);
                else values.push_back(uint64_t(v));
            });
            return values;
        }
        const size_t size = vtkValueSize(info.type);
        uint64_t bytes = countKnown ? checkedByteCount(count, size, path_, lineWhere(e.line), info.label) : 0;
        ArrayBytes a = arrayBytes(e, info.label, countKnown, bytes, "");
        if (a.bytes.size() % size != 0)
            failAtByte(a.fileOffset, info.label + " holds " + std::to_string(a.bytes.size()) +
                                         " bytes, not a multiple of its value size " + std::to_string(size));
        try {
            decodeIndices(a.bytes, 0, a.bytes.size() / size, info.type, endian_, max, path_, "value", values);
        } catch (const InputError &err) {
            // The offset in the decoded data means little to a user; name the array and its place instead.
            failAtByte(a.fileOffset, info.label + ": " + err.detail());
        }
        return values;
    }

    const XmlElement *namedArray(const XmlElement &cells, const char *name) const {
        for (const XmlElement &c : cells.children)
            if (c.name == "DataArray" && attributeOr(c, "Name", "") == name) return &c;
        return nullptr;
    }

    void readPiece(const XmlElement &piece, size_t index) {
        const uint64_t points = countAttribute(piece, "NumberOfPoints", limits_.maxVertices, true);
        const uint64_t cells = countAttribute(piece, "NumberOfCells", limits_.maxCells, true);
        const size_t pointBase = grid_.pointCount();
        const uint64_t connBase = grid_.connectivity.size();
        if (pointBase + points > limits_.maxVertices || grid_.cellCount() + cells > limits_.maxCells)
            failAt(piece, "the pieces together exceed the vertex or cell limit");

        // Points
        const XmlElement *pts = piece.child("Points");
        if (points > 0 || pts) {
            const XmlElement *arr = pts ? pts->child("DataArray") : nullptr;
            if (!arr) failAt(pts ? *pts : piece, "<Piece> has no <Points> <DataArray>");
            ArrayInfo info = arrayInfo(*arr);
            if (info.components != 3) failAt(*arr, info.label + " has " + std::to_string(info.components) +
                                                       " components; points need 3");
            std::vector<double> xyz = readValues(*arr, info, points);
            for (size_t i = 0; i < xyz.size(); ++i)
                if (!std::isfinite(xyz[i]))
                    failAt(*arr, "coordinate " + std::to_string(i % 3) + " of point " + std::to_string(pointBase + i / 3) +
                                     " is not finite");
            if (index == 0) grid_.pointsWhere = lineWhere(arr->line);
            grid_.points.insert(grid_.points.end(), xyz.begin(), xyz.end());
        }
        grid_.havePoints = true;

        // Cells
        const XmlElement *cellsElement = piece.child("Cells");
        if (cells > 0 || cellsElement) {
            if (!cellsElement) failAt(piece, "<Piece> has " + std::to_string(cells) + " cells but no <Cells>");
            const XmlElement *conn = namedArray(*cellsElement, "connectivity");
            const XmlElement *offs = namedArray(*cellsElement, "offsets");
            const XmlElement *types = namedArray(*cellsElement, "types");
            if (!conn || !offs || !types)
                failAt(*cellsElement, "<Cells> needs the DataArrays connectivity, offsets and types");
            if (namedArray(*cellsElement, "faces"))
                failAt(*cellsElement, "polyhedron cells (faces/faceoffsets) cannot be split into tetrahedra");
            const uint64_t maxPoint = points == 0 ? 0 : points - 1;
            std::vector<uint64_t> connectivity = readIntegers(*conn, arrayInfo(*conn), false, 0, maxPoint);
            if (points == 0 && !connectivity.empty())
                failAt(*conn, "cells refer to points, but the piece has none");
            std::vector<uint64_t> offsets = readIntegers(*offs, arrayInfo(*offs), true, cells, connectivity.size());
            std::vector<uint64_t> typeValues = readIntegers(*types, arrayInfo(*types), true, cells, 255);
            for (size_t i = 1; i < offsets.size(); ++i)
                if (offsets[i] < offsets[i - 1])
                    failAt(*offs, "the offsets decrease at cell " + std::to_string(i));
            if ((offsets.empty() ? 0 : offsets.back()) != connectivity.size())
                failAt(*offs, "the last offset is " + std::to_string(offsets.empty() ? 0 : offsets.back()) +
                                  " but connectivity has " + std::to_string(connectivity.size()) + " entries");
            if (index == 0) {
                grid_.cellsWhere = lineWhere(conn->line);
                grid_.typesWhere = lineWhere(types->line);
            }
            for (uint64_t v : connectivity) grid_.connectivity.push_back(Index(v + pointBase));
            for (uint64_t o : offsets) grid_.offsets.push_back(o + connBase);
            grid_.types.insert(grid_.types.end(), typeValues.begin(), typeValues.end());
        }
        grid_.haveCells = grid_.haveTypes = true;

        readFields(piece.child("PointData"), points, index, grid_.pointFields, FieldAssociation::Point);
        readFields(piece.child("CellData"), cells, index, grid_.cellFields, FieldAssociation::Cell);
    }

    // The first piece defines the arrays; later pieces must have the same ones (ParaView's rule for
    // appending pieces). The array named by the section's Scalars attribute becomes the default.
    void readFields(const XmlElement *section, uint64_t tuples, size_t pieceIndex, std::vector<VtkFieldRecord> &fields,
                    FieldAssociation association) {
        const char *kind = association == FieldAssociation::Point ? "PointData" : "CellData";
        std::vector<bool> seen(fields.size(), false);
        if (section) {
            const std::string active = attributeOr(*section, "Scalars", "");
            for (const XmlElement &e : section->children) {
                if (e.name != "DataArray") continue;
                ArrayInfo info = arrayInfo(e);
                std::vector<double> values = readValues(e, info, tuples);
                if (pieceIndex == 0) {
                    VtkFieldRecord r;
                    r.field.name = info.name;
                    r.field.association = association;
                    r.field.components = int(info.components);
                    r.field.sourceType = info.typeName;
                    r.field.values = std::move(values);
                    r.where = lineWhere(e.line);
                    if (!active.empty() && info.name == active) fields.insert(fields.begin(), std::move(r));
                    else fields.push_back(std::move(r));
                    continue;
                }
                auto it = std::find_if(fields.begin(), fields.end(), [&](const VtkFieldRecord &r) { return r.field.name == info.name; });
                if (it == fields.end() || uint64_t(it->field.components) != info.components)
                    failAt(e, info.label + " is not in the first piece's " + kind + " (with the same components)");
                seen[size_t(it - fields.begin())] = true;
                it->field.values.insert(it->field.values.end(), values.begin(), values.end());
            }
        }
        if (pieceIndex > 0)
            for (size_t i = 0; i < fields.size(); ++i)
                if (!seen[i])
                    throw InputError(path_, section ? lineWhere(section->line) : "",
                                     "piece " + std::to_string(pieceIndex) + " lacks the " + kind + " array \"" +
                                         fields[i].field.name + "\"");
    }

    std::string_view data_;
    const std::string &path_;
    const ReadLimits &limits_;
    Endian endian_ = Endian::Little;
    size_t headerBytes_ = 4;
    bool compressed_ = false;
    bool haveAppended_ = false, appendedBase64_ = false;
    size_t appendedBegin_ = 0, appendedEnd_ = 0;
    std::string scratch_;
    std::set<std::string> encodings_;
    VtkGrid grid_;
};

} // namespace

TetMesh readVtkXml(std::string_view content, const std::string &path, const ReadLimits &limits) {
    return VtuReader(content, path, limits).read();
}

} // namespace tetscan
