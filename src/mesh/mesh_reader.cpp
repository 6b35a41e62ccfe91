// Loading mesh files: whole-file reads with a size limit, gzip, format detection and dispatch.
#include "mesh/mesh_reader.h"

#include "core/error.h"

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

namespace tetscan {

namespace fs = std::filesystem;

namespace {

std::string lowerCase(std::string s) {
    for (char &c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool endsWith(const std::string &s, const std::string &suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The extension (lower case, with the dot) of the name without a trailing ".gz".
std::string meshExtension(const std::string &path) {
    std::string name = lowerCase(fs::path(path).filename().string());
    if (endsWith(name, ".gz")) name.resize(name.size() - 3);
    size_t dot = name.rfind('.');
    return dot == std::string::npos ? std::string() : name.substr(dot);
}

// The content after a UTF-8 byte-order mark and leading white space.
std::string_view contentStart(std::string_view content) {
    if (content.substr(0, 3) == "\xEF\xBB\xBF") content.remove_prefix(3);
    size_t i = 0;
    while (i < content.size() && std::isspace(static_cast<unsigned char>(content[i]))) ++i;
    return content.substr(i);
}

bool startsWithNoCase(std::string_view s, std::string_view prefix) {
    if (s.size() < prefix.size()) return false;
    for (size_t i = 0; i < prefix.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(s[i])) != std::tolower(static_cast<unsigned char>(prefix[i])))
            return false;
    return true;
}

// Formats with an unambiguous signature at the start of the file.
MeshFormat sniffSignature(std::string_view content) {
    std::string_view s = contentStart(content);
    if (startsWithNoCase(s, "# vtk DataFile")) return MeshFormat::VtkLegacy;
    if (s.substr(0, 11) == "$MeshFormat") return MeshFormat::Gmsh;
    // A VTK XML file may open with an XML declaration or comments before <VTKFile.
    if (s.substr(0, 1) == "<" && s.substr(0, 4096).find("<VTKFile") != std::string_view::npos) return MeshFormat::VtkXml;
    return MeshFormat::Unknown;
}

// The integers on the first non-comment line of a text file, at most 5; -1 if the line has other words.
std::vector<long long> firstLineIntegers(std::string_view s, std::string_view *rest) {
    std::vector<long long> values;
    while (!s.empty()) {
        size_t eol = s.find('\n');
        std::string_view line = s.substr(0, eol);
        s = eol == std::string_view::npos ? std::string_view() : s.substr(eol + 1);
        size_t hash = line.find('#');
        if (hash != std::string_view::npos) line = line.substr(0, hash);
        size_t i = 0;
        while (i < line.size()) {
            while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
            size_t start = i;
            while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
            if (i == start) break;
            long long v = 0;
            auto r = std::from_chars(line.data() + start, line.data() + i, v);
            if (r.ec != std::errc() || r.ptr != line.data() + i) return {-1};
            values.push_back(v);
            if (values.size() > 5) return {-1};
        }
        if (!values.empty()) break;
    }
    if (rest) *rest = s;
    return values;
}

// ZSweep .off opens with the vertex count and the tet count on lines of their own; a TetGen .node
// with "count 3 attributes markers" (TetGen manual, section 5.2.1).
MeshFormat sniffTextTables(std::string_view content) {
    std::string_view rest;
    std::vector<long long> first = firstLineIntegers(contentStart(content), &rest);
    if (first.size() == 1 && first[0] >= 0) {
        std::vector<long long> second = firstLineIntegers(rest, nullptr);
        if (second.size() == 1 && second[0] >= 0) return MeshFormat::ZSweepOff;
    }
    if (first.size() >= 2 && first.size() <= 4 && first[0] >= 0 && first[1] == 3) return MeshFormat::TetGen;
    return MeshFormat::Unknown;
}

const char *kSupportedFormats =
    "VTK legacy (.vtk), VTK XML (.vtu), ZSweep (.off), TetGen (.node/.ele), Gmsh (.msh), "
    "PLOT3D (.xyz/.x/.p3d/.bin/.q, or a folder holding them), and .gz of each";

} // namespace

bool looksGzipped(std::string_view data) {
    // RFC 1952 section 2.3.1: ID1 = 31, ID2 = 139.
    return data.size() >= 2 && static_cast<unsigned char>(data[0]) == 0x1f && static_cast<unsigned char>(data[1]) == 0x8b;
}

std::string gunzip(std::string_view data, const std::string &nameForErrors, uint64_t maxBytes) {
    z_stream stream{};
    // 15 + 16: the largest window, gzip wrapper only (zlib manual, inflateInit2).
    if (inflateInit2(&stream, 15 + 16) != Z_OK)
        throw InputError(nameForErrors, "", "cannot initialise zlib to decompress the file");
    std::unique_ptr<z_stream, int (*)(z_stream *)> guard(&stream, inflateEnd);

    std::string out;
    // The gzip trailer holds the uncompressed size modulo 2^32 (RFC 1952, ISIZE): a good first guess.
    uint64_t guess = 0;
    if (data.size() >= 18) {
        const auto *t = reinterpret_cast<const unsigned char *>(data.data() + data.size() - 4);
        guess = uint64_t(t[0]) | uint64_t(t[1]) << 8 | uint64_t(t[2]) << 16 | uint64_t(t[3]) << 24;
    }
    out.resize(size_t(std::min<uint64_t>(std::max<uint64_t>(guess, 1 << 16), maxBytes + 1)));

    size_t inPos = 0, outPos = 0;
    int ret = Z_OK;
    for (;;) {
        if (outPos == out.size()) {
            if (out.size() > maxBytes)
                throw InputError(nameForErrors, byteWhere(stream.total_in),
                                 "decompressed data exceeds the limit of " + std::to_string(maxBytes) + " bytes");
            out.resize(size_t(std::min<uint64_t>(uint64_t(out.size()) * 2, maxBytes + 1)));
        }
        // zlib counts in uInt; feed and drain in pieces that fit.
        uInt inChunk = uInt(std::min<size_t>(data.size() - inPos, 1u << 30));
        uInt outChunk = uInt(std::min<size_t>(out.size() - outPos, 1u << 30));
        stream.next_in = reinterpret_cast<Bytef *>(const_cast<char *>(data.data() + inPos));
        stream.avail_in = inChunk;
        stream.next_out = reinterpret_cast<Bytef *>(&out[outPos]);
        stream.avail_out = outChunk;
        ret = inflate(&stream, Z_NO_FLUSH);
        inPos += inChunk - stream.avail_in;
        outPos += outChunk - stream.avail_out;
        if (outPos > maxBytes)
            throw InputError(nameForErrors, byteWhere(inPos),
                             "decompressed data exceeds the limit of " + std::to_string(maxBytes) + " bytes");
        if (ret == Z_STREAM_END) {
            // A gzip file may hold several members one after another (RFC 1952 section 2.2).
            size_t next = inPos;
            if (next < data.size() && looksGzipped(data.substr(next))) {
                if (inflateReset(&stream) != Z_OK) throw InputError(nameForErrors, byteWhere(next), "corrupt gzip data");
                continue;
            }
            break;
        }
        if (ret == Z_NEED_DICT || ret == Z_DATA_ERROR || ret == Z_MEM_ERROR)
            throw InputError(nameForErrors, byteWhere(inPos),
                             std::string("corrupt gzip data: ") + (stream.msg ? stream.msg : "inflate failed"));
        // Z_OK or Z_BUF_ERROR: with output room left and no input left, the stream ended early.
        if (inPos == data.size() && stream.avail_out != 0)
            throw InputError(nameForErrors, byteWhere(inPos), "truncated gzip data (the compressed stream ends early)");
    }
    out.resize(outPos);
    return out;
}

FileLoader diskFileLoader(const ReadLimits &limits) {
    const uint64_t maxBytes = limits.maxFileBytes;
    return [maxBytes](const std::string &path) -> std::string {
        std::error_code ec;
        if (fs::is_directory(path, ec)) throw InputError(path, "", "cannot open: it is a directory");
        std::unique_ptr<FILE, int (*)(FILE *)> file(std::fopen(path.c_str(), "rb"), std::fclose);
        if (!file) throw InputError(path, "", "cannot open the file (missing or unreadable)");
        uint64_t size = fs::file_size(path, ec);
        if (ec) throw InputError(path, "", "cannot open the file: " + ec.message());
        if (size > maxBytes)
            throw InputError(path, "", "the file has " + std::to_string(size) + " bytes, over the limit of " +
                                           std::to_string(maxBytes));
        std::string content(size_t(size), '\0');
        size_t got = size ? std::fread(&content[0], 1, content.size(), file.get()) : 0;
        if (got != content.size())
            throw InputError(path, byteWhere(got), "read error: the file is shorter than its reported size");
        if (looksGzipped(content)) return gunzip(content, path, maxBytes);
        return content;
    };
}

MeshFormat detectMeshFormat(const std::string &path, std::string_view content) {
    const std::string ext = meshExtension(path);
    const MeshFormat signature = sniffSignature(content);
    if (ext == ".vtk") return MeshFormat::VtkLegacy;
    if (ext == ".vtu") return MeshFormat::VtkXml;
    if (ext == ".off") return MeshFormat::ZSweepOff;
    if (ext == ".node" || ext == ".ele") return MeshFormat::TetGen;
    if (ext == ".msh") return MeshFormat::Gmsh;
    // ".bin" is used for anything binary; trust a text signature over it.
    if (ext == ".bin" && signature != MeshFormat::Unknown) return signature;
    if (ext == ".xyz" || ext == ".x" || ext == ".p3d" || ext == ".bin" || ext == ".q") return MeshFormat::Plot3d;
    if (signature != MeshFormat::Unknown) return signature;
    return sniffTextTables(content);
}

TetMesh readMesh(const std::string &path, const ReadLimits &limits) {
    return readMesh(path, diskFileLoader(limits), limits);
}

TetMesh readMesh(const std::string &path, const FileLoader &loader, const ReadLimits &limits) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
        // A PLOT3D folder: the reader picks the grid and solution files in it.
        TetMesh mesh = readPlot3d("", path, loader, limits);
        if (mesh.source.path.empty()) mesh.source.path = path;
        return mesh;
    }
    std::string content = loader(path);
    // The disk loader decompresses transparently; a test loader may hand back the raw bytes.
    bool gzipped = false;
    if (looksGzipped(content)) {
        content = gunzip(content, path, limits.maxFileBytes);
        gzipped = true;
    } else if (endsWith(lowerCase(path), ".gz")) {
        gzipped = true;
    } else if (fs::is_regular_file(path, ec)) {
        // Gzip data under another name: the loader inflated it; look at the file's first bytes.
        std::unique_ptr<FILE, int (*)(FILE *)> file(std::fopen(path.c_str(), "rb"), std::fclose);
        unsigned char magic[2] = {0, 0};
        if (file && std::fread(magic, 1, 2, file.get()) == 2)
            gzipped = looksGzipped(std::string_view(reinterpret_cast<const char *>(magic), 2));
    }

    TetMesh mesh;
    switch (detectMeshFormat(path, content)) {
    case MeshFormat::VtkLegacy: mesh = readVtkLegacy(content, path, limits); break;
    case MeshFormat::VtkXml: mesh = readVtkXml(content, path, limits); break;
    case MeshFormat::ZSweepOff: mesh = readZSweepOff(content, path, limits); break;
    case MeshFormat::TetGen: mesh = readTetGen(content, path, loader, limits); break;
    case MeshFormat::Gmsh: mesh = readGmsh(content, path, limits); break;
    case MeshFormat::Plot3d: mesh = readPlot3d(content, path, loader, limits); break;
    case MeshFormat::Unknown:
        if (contentStart(content).empty()) throw InputError(path, "", "the file is empty");
        throw InputError(path, "", std::string("unknown mesh format (by name and content); supported: ") +
                                       kSupportedFormats);
    }
    mesh.source.path = path;
    mesh.source.gzipped = mesh.source.gzipped || gzipped;
    return mesh;
}

} // namespace tetscan
