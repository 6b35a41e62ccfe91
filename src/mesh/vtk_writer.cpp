#include "mesh/vtk_writer.h"

#include "core/error.h"

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <system_error>

#include <unistd.h>

namespace tetscan {

namespace {

constexpr int kVtkTetra = 10;
// The legacy format stores counts and the CELLS size (5 * cells) as C ints.
constexpr uint64_t kMaxLegacyInt = 2147483647u;

class LegacyEncoder {
  public:
    LegacyEncoder(VtkEncoding encoding, std::string &out) : binary_(encoding == VtkEncoding::Binary), out_(out) {}

    void text(std::string_view s) { out_.append(s); }

    void number(double v) {
        if (binary_) {
            uint64_t bits;
            std::memcpy(&bits, &v, sizeof bits);
            bigEndian(bits, 8);
        } else {
            char buffer[32]; // the longest shortest-round-trip double is 24 characters ("-2.2250738585072014e-308")
            auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
            out_.append(buffer, size_t(r.ptr - buffer));
        }
    }

    void integer(int32_t v) {
        if (binary_) {
            bigEndian(uint32_t(v), 4);
        } else {
            char buffer[16];
            auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
            out_.append(buffer, size_t(r.ptr - buffer));
        }
    }

    // Between values of one record: a space in ASCII, nothing in binary.
    void separator() {
        if (!binary_) out_.push_back(' ');
    }
    // After a record: a newline in ASCII, nothing in binary.
    void endRecord() {
        if (!binary_) out_.push_back('\n');
    }
    // After a whole binary array VTK writes one newline; in ASCII every record already ended with one.
    void endArray() {
        if (binary_) out_.push_back('\n');
    }

  private:
    void bigEndian(uint64_t bits, int bytes) {
        for (int i = bytes - 1; i >= 0; --i)
            out_.push_back(char((bits >> (8 * i)) & 0xFF));
    }

    bool binary_;
    std::string &out_;
};

// vtkDataWriter's rule: bytes outside '!'..'~' and '%' are written as %XX.
std::string encodeName(const std::string &name) {
    if (name.empty()) return "unnamed";
    static const char kHex[] = "0123456789ABCDEF";
    std::string out;
    for (unsigned char c : name) {
        if (c < 33 || c > 126 || c == '%') {
            out.push_back('%');
            out.push_back(kHex[c >> 4]);
            out.push_back(kHex[c & 15]);
        } else {
            out.push_back(char(c));
        }
    }
    return out;
}

void checkField(const Field &f, size_t entities, const char *kind) {
    if (f.components < 1 || f.values.size() != entities * size_t(f.components))
        throw Error(kExitInvalidInput, "cannot write VTK: " + std::string(kind) + " field '" + f.name + "' has " +
                                           std::to_string(f.values.size()) + " values for " + std::to_string(entities) +
                                           " entities with " + std::to_string(f.components) + " components");
    if (entities > kMaxLegacyInt)
        throw Error(kExitInvalidInput, "cannot write VTK: too many entities for the legacy format");
}

void writeValues(LegacyEncoder &enc, const Field &f, size_t perRecord) {
    const size_t n = f.values.size();
    for (size_t i = 0; i < n; ++i) {
        enc.number(f.values[i]);
        if ((i + 1) % perRecord == 0 || i + 1 == n)
            enc.endRecord();
        else
            enc.separator();
    }
    enc.endArray();
}

// One POINT_DATA or CELL_DATA section.
void writeAttributes(LegacyEncoder &enc, const std::vector<Field> &fields, size_t entities, const char *section,
                     const char *kind) {
    if (fields.empty()) return;
    for (const Field &f : fields)
        checkField(f, entities, kind);
    enc.text(std::string(section) + " " + std::to_string(entities) + "\n");
    size_t others = 0;
    for (const Field &f : fields) {
        if (f.components == 1) {
            enc.text("SCALARS " + encodeName(f.name) + " double 1\nLOOKUP_TABLE default\n");
            writeValues(enc, f, 1);
        } else if (f.components == 3) {
            enc.text("VECTORS " + encodeName(f.name) + " double\n");
            writeValues(enc, f, 3);
        } else {
            ++others;
        }
    }
    if (others == 0) return;
    enc.text("FIELD FieldData " + std::to_string(others) + "\n");
    for (const Field &f : fields) {
        if (f.components == 1 || f.components == 3) continue;
        enc.text(encodeName(f.name) + " " + std::to_string(f.components) + " " + std::to_string(entities) +
                 " double\n");
        writeValues(enc, f, size_t(f.components));
    }
}

std::string systemError(int err) { return std::error_code(err, std::generic_category()).message(); }

} // namespace

std::string vtkLegacyBytes(const TetMesh &mesh, const VtkWriteOptions &options) {
    const size_t nv = mesh.vertexCount(), nt = mesh.tetCount();
    if (mesh.y.size() != nv || mesh.z.size() != nv)
        throw Error(kExitInvalidInput, "cannot write VTK: coordinate arrays differ in length");
    if (nv > kMaxLegacyInt || uint64_t(nt) * 5 > kMaxLegacyInt)
        throw Error(kExitInvalidInput, "cannot write VTK: " + std::to_string(nv) + " points and " + std::to_string(nt) +
                                           " cells exceed the legacy format's int32 counts");
    for (size_t t = 0; t < nt; ++t)
        for (Index v : mesh.tets[t])
            if (v >= nv)
                throw Error(kExitInvalidInput, "cannot write VTK: tetrahedron " + std::to_string(t) + " uses vertex " +
                                                   std::to_string(v) + " of " + std::to_string(nv));

    std::string title = options.title.substr(0, 255);
    for (char &c : title)
        if (c == '\n' || c == '\r') c = ' ';

    const bool binary = options.encoding == VtkEncoding::Binary;
    std::string out;
    // Binary size: points 24 nv, cells 20 nt + types 4 nt, fields 8 per value; ASCII is about 3 times that.
    size_t values = 0;
    for (const Field &f : mesh.pointFields)
        values += f.values.size();
    for (const Field &f : mesh.cellFields)
        values += f.values.size();
    out.reserve((24 * nv + 24 * nt + 8 * values) * (binary ? 1 : 3) + 1024);

    LegacyEncoder enc(options.encoding, out);
    enc.text("# vtk DataFile Version 3.0\n" + title + "\n" + (binary ? "BINARY\n" : "ASCII\n") +
             "DATASET UNSTRUCTURED_GRID\n");

    enc.text("POINTS " + std::to_string(nv) + " double\n");
    for (size_t v = 0; v < nv; ++v) {
        enc.number(mesh.x[v]);
        enc.separator();
        enc.number(mesh.y[v]);
        enc.separator();
        enc.number(mesh.z[v]);
        enc.endRecord();
    }
    enc.endArray();

    enc.text("CELLS " + std::to_string(nt) + " " + std::to_string(5 * nt) + "\n");
    for (const std::array<Index, 4> &tet : mesh.tets) {
        enc.integer(4);
        for (Index v : tet) {
            enc.separator();
            enc.integer(int32_t(v));
        }
        enc.endRecord();
    }
    enc.endArray();

    enc.text("CELL_TYPES " + std::to_string(nt) + "\n");
    for (size_t t = 0; t < nt; ++t) {
        enc.integer(kVtkTetra);
        enc.endRecord();
    }
    enc.endArray();

    writeAttributes(enc, mesh.pointFields, nv, "POINT_DATA", "point");
    writeAttributes(enc, mesh.cellFields, nt, "CELL_DATA", "cell");
    return out;
}

void writeVtkLegacy(const TetMesh &mesh, const std::string &path, const VtkWriteOptions &options) {
    const std::string bytes = vtkLegacyBytes(mesh, options);

    // Unique per process and call, in the target's folder so that rename() stays on one file system.
    static std::atomic<unsigned> counter{0};
    const std::string temp =
        path + ".tmp." + std::to_string(long(::getpid())) + "." + std::to_string(counter.fetch_add(1));
    auto fail = [&](const std::string &what, int err) {
        std::remove(temp.c_str());
        throw Error(kExitInvalidInput, path + ": cannot write VTK file: " + what + ": " + systemError(err));
    };

    std::FILE *file = std::fopen(temp.c_str(), "wb");
    if (!file)
        throw Error(kExitInvalidInput,
                    path + ": cannot write VTK file: cannot create " + temp + ": " + systemError(errno));
    const size_t written = std::fwrite(bytes.data(), 1, bytes.size(), file);
    const int writeErr = errno;
    if (written != bytes.size()) {
        std::fclose(file);
        fail("write failed", writeErr);
    }
    if (std::fclose(file) != 0) fail("close failed", errno);
    if (std::rename(temp.c_str(), path.c_str()) != 0) fail("rename failed", errno);
}

} // namespace tetscan
