// Gmsh .msh 2.2 and 4.1, ASCII and binary (Geuzaine, Remacle, "Gmsh: a 3-D finite element mesh
// generator", IJNME 79(11), 2009; formats in the Gmsh reference manual, "MSH file format" and
// "Legacy formats").
//
// Read: $MeshFormat (binary files follow it with the int 1, whose byte order gives the file's),
// $Nodes, $Elements, $NodeData and $ElementData; $Entities (4.1) is parsed to skip it exactly, every
// other section is skipped to its $End line. Node and element tags may be sparse; they are mapped.
//
// Volume elements: 4-node tetrahedron (type 4), hexahedron (5), prism (6), pyramid (7) and their
// higher-order variants (11, 29-31 tetrahedra; 12, 17, 92, 93 hexahedra; 13, 18 prisms; 14, 19
// pyramids), of which the corner nodes (always written first) are used. Gmsh's corner order for these
// equals VTK's (same reference elements; the orders differ only in higher-order edge nodes, e.g. the
// last two of the 10-node tetrahedron), so hexahedra, prisms and pyramids go through cell_split.h as
// they are. Points, lines, triangles and quadrangles (of any order) are boundary and physical-group
// markup in Gmsh, not volume, and are skipped, as every Gmsh user expects.
//
// Data: the first $NodeData (per view name) becomes a point field, the first $ElementData a cell
// field repeated on every tetrahedron of its element; 1, 3 or 9 components. Entities without a value
// get NaN, with a note. Later time steps of a view with the same name are skipped, with a note.
#include "mesh/byte_reader.h"
#include "mesh/cell_split.h"
#include "mesh/mesh_reader.h"
#include "mesh/text_scanner.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

namespace tetscan {
namespace {

// Nodes per element type, 0 for a type this reader does not know (Gmsh manual, "MSH file format",
// elementType list; the higher orders from GmshDefines.h).
int nodesOfType(int64_t type) {
    switch (type) {
    case 1: return 2;   case 2: return 3;   case 3: return 4;   case 4: return 4;   case 5: return 8;
    case 6: return 6;   case 7: return 5;   case 8: return 3;   case 9: return 6;   case 10: return 9;
    case 11: return 10; case 12: return 27; case 13: return 18; case 14: return 14; case 15: return 1;
    case 16: return 8;  case 17: return 20; case 18: return 15; case 19: return 13; case 20: return 9;
    case 21: return 10; case 22: return 12; case 23: return 15; case 24: return 15; case 25: return 21;
    case 26: return 4;  case 27: return 5;  case 28: return 6;  case 29: return 20; case 30: return 35;
    case 31: return 56; case 36: return 16; case 37: return 25; case 38: return 36; case 92: return 64;
    case 93: return 125;
    default: return 0;
    }
}

enum class Shape { Skip, Tetra, Hexa, Prism, Pyramid };

Shape shapeOfType(int64_t type) {
    switch (type) {
    case 4: case 11: case 29: case 30: case 31: return Shape::Tetra;
    case 5: case 12: case 17: case 92: case 93: return Shape::Hexa;
    case 6: case 13: case 18: return Shape::Prism;
    case 7: case 14: case 19: return Shape::Pyramid;
    default: return Shape::Skip;
    }
}

// Tag -> dense index. Dense table when the tags are compact (the usual 1..n), else a hash map.
class TagMap {
  public:
    static constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
    void build(const std::vector<uint64_t> &tags) {
        uint64_t maxTag = 0;
        for (uint64_t t : tags) maxTag = std::max(maxTag, t);
        // A table of up to 4 entries per tag (16 bytes per entity) costs no more than the entity arrays.
        dense_ = maxTag <= 4 * uint64_t(tags.size()) + 1024;
        if (dense_) {
            table_.assign(size_t(maxTag) + 1, kNone);
            for (size_t i = 0; i < tags.size(); ++i) table_[size_t(tags[i])] = uint32_t(i);
        } else {
            map_.reserve(tags.size());
            for (size_t i = 0; i < tags.size(); ++i) map_.emplace(tags[i], uint32_t(i));
        }
    }
    uint32_t find(uint64_t tag) const {
        if (dense_) return tag < table_.size() ? table_[size_t(tag)] : kNone;
        auto it = map_.find(tag);
        return it == map_.end() ? kNone : it->second;
    }

  private:
    bool dense_ = true;
    std::vector<uint32_t> table_;
    std::unordered_map<uint64_t, uint32_t> map_;
};

struct ElementRange {
    uint64_t firstTet = 0;
    uint32_t tetCount = 0;
};

class GmshReader {
  public:
    GmshReader(std::string_view data, const std::string &path, const ReadLimits &limits)
        : data_(data), path_(path), limits_(limits), text_(data, path) {}

    TetMesh read();

  private:
    [[noreturn]] void failHere(const std::string &message) {
        if (binary_) throw InputError(path_, byteWhere(text_.offset()), message);
        text_.fail(message);
    }
    [[noreturn]] void failAt(size_t offset, const std::string &message) const {
        throw InputError(path_, byteWhere(offset), message);
    }
    void readMeshFormat();
    void expectEnd(const char *section);
    void skipSection(std::string_view name);
    void skipEntitiesBinary();
    void readNodes();
    void readElements();
    void readData(bool nodeData);
    void addElement(uint64_t tag, int64_t type, const uint64_t *nodeTags, size_t where);
    uint64_t readSize(ByteReader &in, const char *what) {
        return in.read<uint64_t>(endian_, what);
    }
    // For binary reads: a ByteReader at the scanner's position; afterwards sync() moves the scanner on.
    ByteReader bytesHere() { return ByteReader(data_, path_, text_.offset()); }
    void sync(const ByteReader &in) { text_.seek(in.offset()); }
    void checkBytes(const ByteReader &in, uint64_t count, uint64_t bytesEach, const char *what) {
        if (bytesEach != 0 && count > in.remaining() / bytesEach)
            failAt(in.offset(), std::string(what) + ": " + std::to_string(count) + " entries of " +
                                    std::to_string(bytesEach) + " bytes need more than the " +
                                    std::to_string(in.remaining()) + " bytes left");
    }

    std::string_view data_;
    std::string path_;
    ReadLimits limits_;
    TextScanner text_;
    bool binary_ = false;
    int major_ = 2;
    Endian endian_ = Endian::Little;

    TetMesh mesh_;
    bool haveNodes_ = false, haveElements_ = false;
    std::vector<uint64_t> nodeTags_;
    TagMap nodeIndex_;
    std::vector<uint64_t> elementTags_;
    std::vector<ElementRange> elementTets_;
    TagMap elementIndex_;
    uint64_t skippedElements_ = 0, volumeElements_ = 0;
    uint64_t splitCounts_[4] = {0, 0, 0, 0}; // tetra, hexa, prism, pyramid
};

void GmshReader::readMeshFormat() {
    text_.skipSpace();
    if (text_.atEnd()) text_.fail("empty file: expected $MeshFormat");
    std::string_view first = text_.token();
    if (first != "$MeshFormat") text_.fail("not a Gmsh file: expected $MeshFormat, got \"" + std::string(first.substr(0, 40)) + "\"");
    const double version = text_.readFiniteDouble("MSH version");
    const int64_t fileType = text_.readInt("file type");
    const int64_t dataSize = text_.readInt("data size");
    if (version >= 2.0 && version < 3.0) {
        major_ = 2;
    } else if (version >= 4.1 && version < 5.0) {
        major_ = 4;
    } else {
        text_.fail("MSH version " + std::to_string(version) + " is not supported (2.2 and 4.1 are)");
    }
    if (fileType != 0 && fileType != 1) text_.fail("file type must be 0 (ASCII) or 1 (binary)");
    if (dataSize != 8) text_.fail("data size " + std::to_string(dataSize) + " is not supported (8 is)");
    binary_ = fileType == 1;
    if (!text_.finishLine()) text_.fail("unexpected token after the $MeshFormat line");
    if (binary_) {
        ByteReader in = bytesHere();
        in.require(4, "byte-order int");
        const size_t at = in.offset();
        if (in.peekAt<int32_t>(at, Endian::Little) == 1) {
            endian_ = Endian::Little;
        } else if (in.peekAt<int32_t>(at, Endian::Big) == 1) {
            endian_ = Endian::Big;
        } else {
            failAt(at, "the binary byte-order int is neither 1 little-endian nor 1 big-endian");
        }
        in.skip(4, "byte-order int");
        sync(in);
    }
    expectEnd("MeshFormat");
    mesh_.source.encoding = std::string(major_ == 2 ? "MSH 2.2 " : "MSH 4.1 ") +
                            (binary_ ? (endian_ == Endian::Little ? "binary little-endian" : "binary big-endian")
                                     : "ASCII");
}

void GmshReader::expectEnd(const char *section) {
    std::string_view t = text_.token();
    if (t != std::string("$End") + section)
        failHere(std::string("expected $End") + section + ", got \"" +
                 (t.empty() ? std::string("end of file") : std::string(t.substr(0, 40))) + "\"");
}

void GmshReader::skipSection(std::string_view name) {
    const std::string end = "$End" + std::string(name);
    size_t from = text_.offset();
    while (true) {
        size_t at = data_.find(end, from);
        if (at == std::string_view::npos) failHere("section $" + std::string(name) + " has no " + end);
        // Only a marker at the start of a line counts (binary payloads are not searched for anything else).
        const bool lineStart = at == 0 || data_[at - 1] == '\n';
        const size_t after = at + end.size();
        const bool lineEnd = after == data_.size() || data_[after] == '\n' || data_[after] == '\r';
        if (lineStart && lineEnd) {
            text_.seek(after);
            return;
        }
        from = at + 1;
    }
}

// $Entities of MSH 4.1 binary: counts are size_t, tags int, bounding boxes double.
void GmshReader::skipEntitiesBinary() {
    ByteReader in = bytesHere();
    uint64_t counts[4];
    for (uint64_t &c : counts) c = readSize(in, "entity count");
    for (int dim = 0; dim < 4; ++dim) {
        checkBytes(in, counts[dim], dim == 0 ? 36 : 68, "$Entities");
        for (uint64_t e = 0; e < counts[dim]; ++e) {
            in.skip(4 + (dim == 0 ? 24 : 48), "entity tag and box");
            const uint64_t physical = readSize(in, "physical tag count");
            checkBytes(in, physical, 4, "physical tags");
            in.skip(4 * physical, "physical tags");
            if (dim > 0) {
                const uint64_t bounding = readSize(in, "bounding entity count");
                checkBytes(in, bounding, 4, "bounding entities");
                in.skip(4 * bounding, "bounding entities");
            }
        }
    }
    sync(in);
    expectEnd("Entities");
}

void GmshReader::readNodes() {
    if (haveNodes_) failHere("a second $Nodes section");
    haveNodes_ = true;
    uint64_t total = 0, blocks = 1;
    ByteReader in = bytesHere();
    if (major_ == 2) {
        total = text_.readCount("node count", limits_.maxVertices);
    } else if (binary_) {
        if (!text_.finishLine()) failHere("unexpected token after $Nodes");
        in = bytesHere();
        blocks = readSize(in, "entity block count");
        total = readSize(in, "node count");
        readSize(in, "min node tag");
        readSize(in, "max node tag");
        if (total > limits_.maxVertices)
            failAt(in.offset(), "node count " + std::to_string(total) + " exceeds the limit " +
                                    std::to_string(limits_.maxVertices));
        sync(in);
    } else {
        blocks = text_.readCount("entity block count", limits_.maxVertices);
        total = text_.readCount("node count", limits_.maxVertices);
        text_.readInt("min node tag");
        text_.readInt("max node tag");
    }
    // The least bytes a node takes: "t x y z\n" in ASCII, int + 3 doubles (2.2) or size_t + 3 doubles (4.1).
    const uint64_t leastBytes = binary_ ? (major_ == 2 ? 28 : 32) : 8;
    if (total > text_.remaining() / leastBytes)
        failHere("node count " + std::to_string(total) + " needs at least " + std::to_string(total * leastBytes) +
                 " bytes, but only " + std::to_string(text_.remaining()) + " remain");
    nodeTags_.resize(total);
    mesh_.x.resize(total);
    mesh_.y.resize(total);
    mesh_.z.resize(total);

    auto setNode = [&](uint64_t i, uint64_t tag, double x, double y, double z, size_t where) {
        if (tag == 0) {
            if (binary_) failAt(where, "node tag 0 (tags start at 1)");
            text_.fail("node tag 0 (tags start at 1)");
        }
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
            if (binary_) failAt(where, "node " + std::to_string(tag) + " has a non-finite coordinate");
            text_.fail("node " + std::to_string(tag) + " has a non-finite coordinate");
        }
        nodeTags_[i] = tag;
        mesh_.x[i] = x;
        mesh_.y[i] = y;
        mesh_.z[i] = z;
    };

    if (major_ == 2) {
        if (binary_) {
            if (!text_.finishLine()) failHere("unexpected token after the node count");
            in = bytesHere();
            for (uint64_t i = 0; i < total; ++i) {
                const size_t at = in.offset();
                const int32_t tag = in.read<int32_t>(endian_, "node tag");
                if (tag < 0) failAt(at, "negative node tag " + std::to_string(tag));
                const double x = in.read<double>(endian_, "x"), y = in.read<double>(endian_, "y"),
                             z = in.read<double>(endian_, "z");
                setNode(i, uint64_t(tag), x, y, z, at);
            }
            sync(in);
        } else {
            for (uint64_t i = 0; i < total; ++i) {
                const int64_t tag = text_.readInt("node tag");
                if (tag < 0) text_.fail("negative node tag " + std::to_string(tag));
                const double x = text_.readDouble("x of a node"), y = text_.readDouble("y of a node"),
                             z = text_.readDouble("z of a node");
                setNode(i, uint64_t(tag), x, y, z, 0);
            }
        }
    } else {
        uint64_t next = 0;
        for (uint64_t b = 0; b < blocks; ++b) {
            int64_t dim = 0, parametric = 0;
            uint64_t count = 0;
            if (binary_) {
                in = bytesHere();
                dim = in.read<int32_t>(endian_, "entity dimension");
                in.read<int32_t>(endian_, "entity tag");
                parametric = in.read<int32_t>(endian_, "parametric flag");
                count = readSize(in, "nodes in block");
            } else {
                dim = text_.readInt("entity dimension");
                text_.readInt("entity tag");
                parametric = text_.readInt("parametric flag");
                count = text_.readCount("nodes in block", limits_.maxVertices);
            }
            if (dim < 0 || dim > 3 || (parametric != 0 && parametric != 1))
                failHere("bad node block header (dimension " + std::to_string(dim) + ", parametric " +
                         std::to_string(parametric) + ")");
            if (count > total - next)
                failHere("node blocks hold more nodes than the " + std::to_string(total) + " in the $Nodes header");
            const uint64_t values = 3 + (parametric ? uint64_t(dim) : 0);
            if (binary_) {
                checkBytes(in, count, 8 + 8 * values, "node block");
                const size_t tagsAt = in.offset();
                const size_t coordsAt = tagsAt + size_t(8 * count);
                for (uint64_t i = 0; i < count; ++i) {
                    const size_t at = coordsAt + size_t(8 * values * i);
                    setNode(next + i, in.peekAt<uint64_t>(tagsAt + size_t(8 * i), endian_),
                            in.peekAt<double>(at, endian_), in.peekAt<double>(at + 8, endian_),
                            in.peekAt<double>(at + 16, endian_), at);
                }
                in.seek(coordsAt + size_t(8 * values * count));
                sync(in);
            } else {
                for (uint64_t i = 0; i < count; ++i) {
                    const int64_t tag = text_.readInt("node tag");
                    if (tag < 0) text_.fail("negative node tag " + std::to_string(tag));
                    nodeTags_[next + i] = uint64_t(tag);
                    if (tag == 0) text_.fail("node tag 0 (tags start at 1)");
                }
                for (uint64_t i = 0; i < count; ++i) {
                    const double x = text_.readDouble("x of a node"), y = text_.readDouble("y of a node"),
                                 z = text_.readDouble("z of a node");
                    for (uint64_t extra = 3; extra < values; ++extra) text_.readDouble("a parametric coordinate");
                    setNode(next + i, nodeTags_[next + i], x, y, z, 0);
                }
            }
            next += count;
        }
        if (next != total)
            failHere("node blocks hold " + std::to_string(next) + " nodes, the $Nodes header says " +
                     std::to_string(total));
    }
    expectEnd("Nodes");
    nodeIndex_.build(nodeTags_);
    // A repeated tag leaves fewer distinct entries than nodes.
    for (size_t i = 0; i < nodeTags_.size(); ++i)
        if (nodeIndex_.find(nodeTags_[i]) != uint32_t(i))
            failHere("node tag " + std::to_string(nodeTags_[i]) + " appears twice in $Nodes");
}

void GmshReader::addElement(uint64_t tag, int64_t type, const uint64_t *nodeTags, size_t where) {
    auto fail = [&](const std::string &m) {
        if (binary_) failAt(where, m);
        text_.fail(m);
    };
    elementTags_.push_back(tag);
    ElementRange range;
    range.firstTet = mesh_.tets.size();
    const Shape shape = shapeOfType(type);
    if (shape == Shape::Skip) {
        ++skippedElements_;
        elementTets_.push_back(range);
        return;
    }
    Index v[8];
    const int corners = shape == Shape::Tetra ? 4 : shape == Shape::Hexa ? 8 : shape == Shape::Prism ? 6 : 5;
    for (int c = 0; c < corners; ++c) {
        const uint32_t index = nodeIndex_.find(nodeTags[c]);
        if (index == TagMap::kNone)
            fail("element " + std::to_string(tag) + " uses node tag " + std::to_string(nodeTags[c]) +
                 ", which is not in $Nodes");
        v[c] = index;
    }
    ++volumeElements_;
    size_t made = 0;
    switch (shape) {
    case Shape::Tetra:
        mesh_.tets.push_back({v[0], v[1], v[2], v[3]});
        made = 1;
        ++splitCounts_[0];
        break;
    case Shape::Hexa:
        made = splitHexahedron({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]}, mesh_);
        ++splitCounts_[1];
        break;
    case Shape::Prism:
        made = splitWedge({v[0], v[1], v[2], v[3], v[4], v[5]}, mesh_);
        ++splitCounts_[2];
        break;
    case Shape::Pyramid:
        made = splitPyramid({v[0], v[1], v[2], v[3], v[4]}, mesh_);
        ++splitCounts_[3];
        break;
    case Shape::Skip: break;
    }
    if (mesh_.tets.size() > limits_.maxCells)
        fail("more than the limit of " + std::to_string(limits_.maxCells) + " tetrahedra");
    range.tetCount = uint32_t(made);
    elementTets_.push_back(range);
}

void GmshReader::readElements() {
    if (!haveNodes_) failHere("$Elements before $Nodes");
    if (haveElements_) failHere("a second $Elements section");
    haveElements_ = true;
    uint64_t total = 0, blocks = 0;
    ByteReader in = bytesHere();
    if (major_ == 2) {
        total = text_.readCount("element count", limits_.maxCells);
    } else if (binary_) {
        if (!text_.finishLine()) failHere("unexpected token after $Elements");
        in = bytesHere();
        blocks = readSize(in, "entity block count");
        total = readSize(in, "element count");
        readSize(in, "min element tag");
        readSize(in, "max element tag");
        sync(in);
        if (total > limits_.maxCells)
            failHere("element count " + std::to_string(total) + " exceeds the limit " + std::to_string(limits_.maxCells));
    } else {
        blocks = text_.readCount("entity block count", limits_.maxCells);
        total = text_.readCount("element count", limits_.maxCells);
        text_.readInt("min element tag");
        text_.readInt("max element tag");
    }
    // The least bytes an element takes: "t y n a\n"-like rows in ASCII; tag + one node in binary.
    const uint64_t leastBytes = binary_ ? (major_ == 2 ? 12 : 16) : 6;
    if (total > text_.remaining() / leastBytes)
        failHere("element count " + std::to_string(total) + " needs at least " + std::to_string(total * leastBytes) +
                 " bytes, but only " + std::to_string(text_.remaining()) + " remain");
    elementTags_.reserve(total);
    elementTets_.reserve(total);
    mesh_.tets.reserve(total);
    uint64_t nodeTags[125];

    auto typeNodes = [&](int64_t type) {
        const int n = nodesOfType(type);
        if (n == 0) failHere("unknown element type " + std::to_string(type));
        return n;
    };
    if (major_ == 2 && !binary_) {
        for (uint64_t e = 0; e < total; ++e) {
            const int64_t tag = text_.readInt("element tag");
            if (tag <= 0) text_.fail("element tag " + std::to_string(tag) + " (tags start at 1)");
            const int64_t type = text_.readInt("element type");
            const int n = typeNodes(type);
            const uint64_t tagCount = text_.readCount("element tag count", 64);
            for (uint64_t t = 0; t < tagCount; ++t) text_.readInt("an element tag");
            for (int c = 0; c < n; ++c) {
                const int64_t node = text_.readInt("a node tag");
                if (node <= 0) text_.fail("node tag " + std::to_string(node) + " in element " + std::to_string(tag));
                nodeTags[c] = uint64_t(node);
            }
            addElement(uint64_t(tag), type, nodeTags, 0);
        }
    } else if (major_ == 2) {
        if (!text_.finishLine()) failHere("unexpected token after the element count");
        in = bytesHere();
        uint64_t done = 0;
        while (done < total) {
            const size_t headerAt = in.offset();
            const int32_t type = in.read<int32_t>(endian_, "element block type");
            const int32_t follow = in.read<int32_t>(endian_, "element block count");
            const int32_t tagCount = in.read<int32_t>(endian_, "element block tag count");
            const int n = nodesOfType(type);
            if (n == 0) failAt(headerAt, "unknown element type " + std::to_string(type));
            if (follow <= 0 || uint64_t(follow) > total - done || tagCount < 0 || tagCount > 64)
                failAt(headerAt, "bad element block header (" + std::to_string(follow) + " elements, " +
                                     std::to_string(tagCount) + " tags; " + std::to_string(total - done) +
                                     " elements remain)");
            const uint64_t each = 4 * (1 + uint64_t(tagCount) + uint64_t(n));
            checkBytes(in, uint64_t(follow), each, "element block");
            for (int32_t e = 0; e < follow; ++e) {
                const size_t at = in.offset();
                const int32_t tag = in.peekAt<int32_t>(at, endian_);
                if (tag <= 0) failAt(at, "element tag " + std::to_string(tag) + " (tags start at 1)");
                for (int c = 0; c < n; ++c) {
                    const int32_t node = in.peekAt<int32_t>(at + 4 * (1 + size_t(tagCount) + size_t(c)), endian_);
                    if (node <= 0) failAt(at, "node tag " + std::to_string(node) + " in element " + std::to_string(tag));
                    nodeTags[c] = uint64_t(node);
                }
                addElement(uint64_t(tag), type, nodeTags, at);
                in.seek(at + size_t(each));
            }
            done += uint64_t(follow);
        }
        sync(in);
    } else {
        uint64_t done = 0;
        for (uint64_t b = 0; b < blocks; ++b) {
            int64_t type = 0;
            uint64_t count = 0;
            if (binary_) {
                in = bytesHere();
                in.read<int32_t>(endian_, "entity dimension");
                in.read<int32_t>(endian_, "entity tag");
                type = in.read<int32_t>(endian_, "element type");
                count = readSize(in, "elements in block");
                sync(in);
            } else {
                text_.readInt("entity dimension");
                text_.readInt("entity tag");
                type = text_.readInt("element type");
                count = text_.readCount("elements in block", limits_.maxCells);
            }
            const int n = typeNodes(type);
            if (count > total - done)
                failHere("element blocks hold more elements than the " + std::to_string(total) +
                         " in the $Elements header");
            if (binary_) {
                in = bytesHere();
                const uint64_t each = 8 * (1 + uint64_t(n));
                checkBytes(in, count, each, "element block");
                for (uint64_t e = 0; e < count; ++e) {
                    const size_t at = in.offset();
                    const uint64_t tag = in.peekAt<uint64_t>(at, endian_);
                    if (tag == 0) failAt(at, "element tag 0 (tags start at 1)");
                    for (int c = 0; c < n; ++c) nodeTags[c] = in.peekAt<uint64_t>(at + 8 * (1 + size_t(c)), endian_);
                    addElement(tag, type, nodeTags, at);
                    in.seek(at + size_t(each));
                }
                sync(in);
            } else {
                for (uint64_t e = 0; e < count; ++e) {
                    const int64_t tag = text_.readInt("element tag");
                    if (tag <= 0) text_.fail("element tag " + std::to_string(tag) + " (tags start at 1)");
                    for (int c = 0; c < n; ++c) {
                        const int64_t node = text_.readInt("a node tag");
                        if (node <= 0)
                            text_.fail("node tag " + std::to_string(node) + " in element " + std::to_string(tag));
                        nodeTags[c] = uint64_t(node);
                    }
                    addElement(uint64_t(tag), type, nodeTags, 0);
                }
            }
            done += count;
        }
        if (done != total)
            failHere("element blocks hold " + std::to_string(done) + " elements, the $Elements header says " +
                     std::to_string(total));
    }
    expectEnd("Elements");
    elementIndex_.build(elementTags_);
    for (size_t i = 0; i < elementTags_.size(); ++i)
        if (elementIndex_.find(elementTags_[i]) != uint32_t(i))
            failHere("element tag " + std::to_string(elementTags_[i]) + " appears twice in $Elements");
}

void GmshReader::readData(bool nodeData) {
    const char *section = nodeData ? "NodeData" : "ElementData";
    if (!haveNodes_ || (!nodeData && !haveElements_))
        failHere(std::string("$") + section + " before the " + (nodeData ? "$Nodes" : "$Elements") + " it refers to");
    // The tag header is ASCII in every encoding: strings (quoted, one per line), reals, integers.
    const uint64_t stringCount = text_.readCount("string tag count", 64);
    std::string name;
    for (uint64_t s = 0; s < stringCount; ++s) {
        text_.skipSpace();
        std::string_view line = text_.restOfLine();
        while (!line.empty() && (line.back() == ' ' || line.back() == '\t')) line.remove_suffix(1);
        if (line.size() >= 2 && line.front() == '"' && line.back() == '"') line = line.substr(1, line.size() - 2);
        if (s == 0) name = std::string(line);
    }
    const uint64_t realCount = text_.readCount("real tag count", 64);
    for (uint64_t r = 0; r < realCount; ++r) text_.readDouble("a real tag");
    const uint64_t intCount = text_.readCount("integer tag count", 64);
    int64_t ints[64] = {0};
    for (uint64_t i = 0; i < intCount; ++i) ints[i] = text_.readInt("an integer tag");
    if (intCount < 3) failHere(std::string("$") + section + " needs 3 integer tags (time step, components, count)");
    const int64_t components = ints[1];
    if (components != 1 && components != 3 && components != 9)
        failHere("a field has " + std::to_string(components) + " components; Gmsh allows 1, 3 or 9");
    const uint64_t entityCount = nodeData ? mesh_.vertexCount() : elementTags_.size();
    if (ints[2] < 0 || uint64_t(ints[2]) > entityCount)
        failHere(std::string("$") + section + " has " + std::to_string(ints[2]) + " values, more than the " +
                 std::to_string(entityCount) + (nodeData ? " nodes" : " elements"));
    const uint64_t count = uint64_t(ints[2]);
    const uint64_t leastBytes = binary_ ? 4 + 8 * uint64_t(components) : 2 * (1 + uint64_t(components));
    if (count > text_.remaining() / leastBytes)
        failHere(std::string("$") + section + " header says " + std::to_string(count) + " values, which need at least " +
                 std::to_string(count * leastBytes) + " bytes, but only " + std::to_string(text_.remaining()) +
                 " remain");
    if (name.empty()) name = std::string(nodeData ? "nodeData" : "elementData");
    std::vector<Field> &fields = nodeData ? mesh_.pointFields : mesh_.cellFields;
    const bool duplicate =
        std::any_of(fields.begin(), fields.end(), [&](const Field &f) { return f.name == name; });

    std::vector<double> perEntity(entityCount * size_t(components), std::numeric_limits<double>::quiet_NaN());
    std::vector<uint8_t> seen(entityCount, 0);
    const TagMap &index = nodeData ? nodeIndex_ : elementIndex_;
    ByteReader in = bytesHere();
    if (binary_ && !text_.finishLine()) failHere("unexpected token after the integer tags");
    if (binary_) in = bytesHere();
    for (uint64_t e = 0; e < count; ++e) {
        uint64_t tag = 0;
        size_t at = 0;
        if (binary_) {
            at = in.offset();
            const int32_t t = in.read<int32_t>(endian_, "entity tag");
            if (t <= 0) failAt(at, "tag " + std::to_string(t) + " in $" + section);
            tag = uint64_t(t);
        } else {
            const int64_t t = text_.readInt("an entity tag");
            if (t <= 0) text_.fail("tag " + std::to_string(t) + " in $" + section);
            tag = uint64_t(t);
        }
        const uint32_t i = index.find(tag);
        if (i == TagMap::kNone) {
            const std::string m = std::string("$") + section + " refers to tag " + std::to_string(tag) + ", which is not in " +
                                  (nodeData ? "$Nodes" : "$Elements");
            if (binary_) failAt(at, m);
            text_.fail(m);
        }
        seen[i] = 1;
        for (int64_t c = 0; c < components; ++c)
            perEntity[size_t(i) * size_t(components) + size_t(c)] =
                binary_ ? in.read<double>(endian_, "a field value") : text_.readDouble("a field value");
    }
    if (binary_) sync(in);
    expectEnd(section);
    if (duplicate) {
        mesh_.source.notes.push_back(std::string("skipped a later $") + section + " named \"" + name +
                                     "\" (another time step)");
        return;
    }
    const uint64_t missing = entityCount - uint64_t(std::count(seen.begin(), seen.end(), uint8_t(1)));
    Field f;
    f.name = name;
    f.components = int(components);
    f.sourceType = binary_ ? "double" : "ASCII";
    if (nodeData) {
        f.association = FieldAssociation::Point;
        f.values = std::move(perEntity);
        if (missing)
            mesh_.source.notes.push_back("point field \"" + name + "\": " + std::to_string(missing) +
                                         " nodes have no value (NaN)");
    } else {
        f.association = FieldAssociation::Cell;
        f.values.assign(mesh_.tetCount() * size_t(components), std::numeric_limits<double>::quiet_NaN());
        uint64_t missingVolume = 0;
        for (size_t el = 0; el < elementTets_.size(); ++el) {
            const ElementRange &r = elementTets_[el];
            if (r.tetCount && !seen[el]) ++missingVolume;
            for (uint32_t t = 0; t < r.tetCount; ++t)
                for (int64_t c = 0; c < components; ++c)
                    f.values[(r.firstTet + t) * size_t(components) + size_t(c)] =
                        perEntity[el * size_t(components) + size_t(c)];
        }
        if (missingVolume)
            mesh_.source.notes.push_back("cell field \"" + name + "\": " + std::to_string(missingVolume) +
                                         " volume elements have no value (NaN)");
    }
    fields.push_back(std::move(f));
}

TetMesh GmshReader::read() {
    mesh_.source.path = path_;
    mesh_.source.format = "Gmsh";
    readMeshFormat();
    while (true) {
        std::string_view t = text_.token();
        if (t.empty()) break;
        if (t.front() != '$') failHere("expected a section ($Name), got \"" + std::string(t.substr(0, 40)) + "\"");
        std::string_view name = t.substr(1);
        if (name == "Nodes") {
            readNodes();
        } else if (name == "Elements") {
            readElements();
        } else if (name == "NodeData") {
            readData(true);
        } else if (name == "ElementData") {
            readData(false);
        } else if (name == "Entities" && major_ == 4 && binary_) {
            if (!text_.finishLine()) failHere("unexpected token after $Entities");
            skipEntitiesBinary();
        } else {
            skipSection(name);
        }
    }
    if (!haveNodes_) failHere("no $Nodes section");
    if (!haveElements_) failHere("no $Elements section");
    mesh_.source.inputCells = volumeElements_;
    if (skippedElements_)
        mesh_.source.notes.push_back("skipped " + std::to_string(skippedElements_) +
                                     " points, lines, triangles and quadrangles (boundary markup)");
    if (splitCounts_[1] || splitCounts_[2] || splitCounts_[3])
        mesh_.source.notes.push_back("split " + std::to_string(splitCounts_[1]) + " hexahedra, " +
                                     std::to_string(splitCounts_[2]) + " prisms and " + std::to_string(splitCounts_[3]) +
                                     " pyramids into tetrahedra (Dompierre et al. 1999, min-index diagonals)");
    return std::move(mesh_);
}

} // namespace

TetMesh readGmsh(std::string_view content, const std::string &path, const ReadLimits &limits) {
    return GmshReader(content, path, limits).read();
}

} // namespace tetscan
