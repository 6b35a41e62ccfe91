// The code behind every fuzz target (docs/fuzzing.md): how one input is fed to a reader, the writer, the
// validator and the repairs, and the properties checked on the result. Header-only so that the libFuzzer
// executables (clang, fuzz/*_fuzzer.cpp) and the regression test run by ctest (gcc,
// tests/fuzz_regression_test.cpp) run exactly the same code on the same bytes.
//
// An input either yields a mesh that passes the consistency checks below (Accepted) or an InputError that
// names one of the files the reader was given and says what is wrong (Rejected). Anything else (another
// exception type, an inconsistent mesh, a round trip that changes the mesh, a validator that contradicts
// itself) throws FuzzCheckFailure: the fuzzers turn it into an abort (a crash libFuzzer records), the
// regression test into a test failure. Like meshoptimizer's fuzzers, the targets assert properties, not
// only the absence of crashes.
#pragma once

#include "core/error.h"
#include "mesh/mesh_reader.h"
#include "mesh/tet_mesh.h"
#include "mesh/validation/mesh_repair.h"
#include "mesh/validation/mesh_validator.h"
#include "mesh/vtk_writer.h"
#include "render/frame_setup.h"
#include "scene/scene.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <typeinfo>
#include <vector>

#include <stdlib.h> // mkdtemp (POSIX)

namespace tetscan {

// A property of the code under test does not hold for this input: a bug (never an input error).
class FuzzCheckFailure : public std::logic_error {
  public:
    explicit FuzzCheckFailure(const std::string &message) : std::logic_error(message) {}
};

enum class FuzzOutcome { Accepted, Rejected };

struct FuzzResult {
    FuzzOutcome outcome = FuzzOutcome::Rejected;
    std::string message; // the InputError's what() when rejected, a one-line summary when accepted
};

// Reader limits in the harness, well under tools/fuzz's -rss_limit_mb=2048: a 1 MiB input (libFuzzer's
// inputs stay far smaller; -max_len is 16 KiB in tools/fuzz) cannot grow past 100k vertices and cells,
// whose arrays (3 doubles + 4 indices + a few field values each) plus the face table and CGAL's copies stay
// below about 100 MB, so a limit that a reader forgets to check shows up as an RSS crash, not as noise.
inline ReadLimits fuzzReadLimits() {
    ReadLimits limits;
    limits.maxFileBytes = uint64_t(1) << 20;
    limits.maxVertices = 100000;
    limits.maxCells = 100000;
    return limits;
}

// Splits a two-file input (TetGen .node + .ele, PLOT3D xyz + q) at the first separator line. The
// separator is in the dictionaries (fuzz/dict/*.dict) so that the fuzzer can move it around.
constexpr std::string_view kCompanionSeparator = "\n==> companion <==\n";

struct SplitInput {
    std::string_view first, second;
    bool hasSecond = false;
};

inline SplitInput splitCompanion(std::string_view input) {
    SplitInput s;
    const size_t at = input.find(kCompanionSeparator);
    if (at == std::string_view::npos) {
        s.first = input;
        return s;
    }
    s.first = input.substr(0, at);
    s.second = input.substr(at + kCompanionSeparator.size());
    s.hasSecond = true;
    return s;
}

// The inverse of splitCompanion, for seed corpora.
inline std::string joinCompanion(std::string_view first, std::string_view second) {
    return std::string(first) + std::string(kCompanionSeparator) + std::string(second);
}

[[noreturn]] inline void fuzzFail(const std::string &target, const std::string &what) {
    throw FuzzCheckFailure(target + ": " + what);
}

// A FileLoader serving companion files from memory; any other path is a missing file, reported the way
// diskFileLoader reports it.
inline FileLoader memoryLoader(std::vector<std::pair<std::string, std::string_view>> files) {
    return [files = std::move(files)](const std::string &path) -> std::string {
        for (const auto &[name, bytes] : files)
            if (name == path) return std::string(bytes);
        throw InputError(path, "", "cannot open the file (missing or unreadable)");
    };
}

// The consistency every accepted mesh must have, whatever its reader: what the renderer, the validator
// and the writer rely on without checking again.
inline void checkMeshConsistent(const TetMesh &mesh, const ReadLimits &limits, const std::string &target) {
    const size_t nv = mesh.x.size();
    if (mesh.y.size() != nv || mesh.z.size() != nv)
        fuzzFail(target, "coordinate arrays differ in size: " + std::to_string(nv) + ", " +
                             std::to_string(mesh.y.size()) + ", " + std::to_string(mesh.z.size()));
    if (nv > limits.maxVertices) fuzzFail(target, std::to_string(nv) + " vertices, over the limit");
    if (mesh.tetCount() > limits.maxCells) fuzzFail(target, std::to_string(mesh.tetCount()) + " tets, over the limit");
    for (size_t v = 0; v < nv; ++v)
        if (!std::isfinite(mesh.x[v]) || !std::isfinite(mesh.y[v]) || !std::isfinite(mesh.z[v]))
            fuzzFail(target, "vertex " + std::to_string(v) + " has a non-finite coordinate (readers reject those)");
    for (size_t t = 0; t < mesh.tetCount(); ++t)
        for (Index v : mesh.tets[t])
            if (v >= nv)
                fuzzFail(target, "tet " + std::to_string(t) + " uses vertex " + std::to_string(v) + " of " +
                                     std::to_string(nv));
    auto checkFields = [&](const std::vector<Field> &fields, size_t entities, const char *kind) {
        for (const Field &f : fields)
            if (f.components < 1 || f.values.size() != size_t(f.components) * entities)
                fuzzFail(target, std::string(kind) + " field '" + f.name + "' has " + std::to_string(f.values.size()) +
                                     " values of " + std::to_string(f.components) + " components for " +
                                     std::to_string(entities) + " entities");
    };
    checkFields(mesh.pointFields, nv, "point");
    checkFields(mesh.cellFields, mesh.tetCount(), "cell");
    if (mesh.source.format.empty()) fuzzFail(target, "the mesh does not say which format it was read from");
}

// An InputError is a clean rejection only if it names one of the files the reader was given and says
// what is wrong (STYLE.md "Errors": file:where: what), with the input-error exit code.
inline void checkInputError(const InputError &e, const std::vector<std::string> &paths, const std::string &target) {
    if (e.exitCode() != kExitInvalidInput) fuzzFail(target, "InputError with exit code " + std::to_string(e.exitCode()));
    if (std::find(paths.begin(), paths.end(), e.file()) == paths.end())
        fuzzFail(target, "InputError names the file '" + e.file() + "', not one of the inputs: " + e.what());
    if (e.detail().empty()) fuzzFail(target, "InputError without a description: " + std::string(e.what()));
}

// Runs `read` and classifies what happened. Any exception but InputError is a failure: readers promise to
// throw nothing else on bad input (bad_alloc included: sizes are checked against the limits first).
inline FuzzResult runReader(const std::function<TetMesh()> &read, const std::vector<std::string> &paths,
                            const ReadLimits &limits, const std::string &target, TetMesh *out = nullptr) {
    TetMesh mesh;
    try {
        mesh = read();
    } catch (const InputError &e) {
        checkInputError(e, paths, target);
        return {FuzzOutcome::Rejected, e.what()};
    } catch (const FuzzCheckFailure &) {
        throw;
    } catch (const std::exception &e) {
        fuzzFail(target, std::string("the reader threw ") + typeid(e).name() + " instead of InputError: " + e.what());
    }
    checkMeshConsistent(mesh, limits, target);
    FuzzResult r{FuzzOutcome::Accepted, std::to_string(mesh.vertexCount()) + " vertices, " +
                                            std::to_string(mesh.tetCount()) + " tets"};
    if (out) *out = std::move(mesh);
    return r;
}

// ---- the readers --------------------------------------------------------------------------------------

enum class FuzzFormat { VtkLegacy, Vtu, ZSweepOff, TetGen, Gmsh, Plot3d, Sniffed };
constexpr int kFuzzFormatCount = 7;

// PLOT3D finds its q file (and tells a q file from a grid) by looking at the disk, not through the
// loader, so the harness keeps empty placeholder files in a private temporary folder: with-q/ holds
// fuzz.xyz and fuzz.q (the reader then asks the loader for fuzz.q, served from memory), grid-only/ nothing.
inline const std::filesystem::path &plot3dScratch() {
    // Never destroyed: the exit handler below still needs it after static destruction has begun.
    static const std::filesystem::path *dir = [] {
        namespace fs = std::filesystem;
        std::error_code ec;
        fs::path base = fs::temp_directory_path(ec);
        if (ec) base = "/tmp";
        std::string pattern = (base / "tetscan-fuzz-plot3d-XXXXXX").string();
        if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary folder in " + base.string());
        const fs::path d = pattern;
        fs::create_directories(d / "with-q");
        fs::create_directories(d / "grid-only");
        for (const char *name : {"fuzz.xyz", "fuzz.q"})
            if (std::FILE *f = std::fopen((d / "with-q" / name).string().c_str(), "wb")) std::fclose(f);
        std::atexit([] {
            std::error_code ignored;
            std::filesystem::remove_all(plot3dScratch(), ignored);
        });
        return new fs::path(d);
    }();
    return *dir;
}

// Reads `input` as `format` through the same entry points as `tetscan` (the per-format readers, or
// readMesh's detection for Sniffed), with the companion of a two-file format served from memory.
inline FuzzResult readFuzzInput(FuzzFormat format, std::string_view input, const std::string &target,
                                TetMesh *out = nullptr) {
    const ReadLimits limits = fuzzReadLimits();
    switch (format) {
    case FuzzFormat::VtkLegacy:
        return runReader([&] { return readVtkLegacy(input, "fuzz.vtk", limits); }, {"fuzz.vtk"}, limits, target, out);
    case FuzzFormat::Vtu:
        return runReader([&] { return readVtkXml(input, "fuzz.vtu", limits); }, {"fuzz.vtu"}, limits, target, out);
    case FuzzFormat::ZSweepOff:
        return runReader([&] { return readZSweepOff(input, "fuzz.off", limits); }, {"fuzz.off"}, limits, target, out);
    case FuzzFormat::Gmsh:
        return runReader([&] { return readGmsh(input, "fuzz.msh", limits); }, {"fuzz.msh"}, limits, target, out);
    case FuzzFormat::TetGen: {
        // The .node part first; without a separator the .ele file is missing (a clean error too).
        const SplitInput s = splitCompanion(input);
        std::vector<std::pair<std::string, std::string_view>> files;
        if (s.hasSecond) files.push_back({"fuzz.ele", s.second});
        const FileLoader loader = memoryLoader(files);
        return runReader([&] { return readTetGen(s.first, "fuzz.node", loader, limits); }, {"fuzz.node", "fuzz.ele"},
                         limits, target, out);
    }
    case FuzzFormat::Plot3d: {
        const SplitInput s = splitCompanion(input);
        const std::filesystem::path dir = plot3dScratch() / (s.hasSecond ? "with-q" : "grid-only");
        const std::string grid = (dir / "fuzz.xyz").string(), q = (dir / "fuzz.q").string();
        std::vector<std::pair<std::string, std::string_view>> files;
        if (s.hasSecond) files.push_back({q, s.second});
        const FileLoader loader = memoryLoader(files);
        return runReader([&] { return readPlot3d(s.first, grid, loader, limits); }, {grid, q}, limits, target, out);
    }
    case FuzzFormat::Sniffed: {
        // No extension: readMesh detects the format from the content (gzip included).
        const FileLoader loader = memoryLoader({{"fuzz-mesh", input}});
        return runReader([&] { return readMesh("fuzz-mesh", loader, limits); }, {"fuzz-mesh"}, limits, target, out);
    }
    }
    fuzzFail(target, "unknown format");
}

// ---- gunzip --------------------------------------------------------------------------------------------

// Accepted data must decompress within the limit; a clean error otherwise. The limit here is small
// (64 KiB) so that the over-limit paths are reachable from small inputs.
constexpr uint64_t kFuzzGunzipLimit = uint64_t(1) << 16;

inline FuzzResult fuzzGunzip(std::string_view input) {
    const std::string target = "gunzip";
    std::string out;
    try {
        out = gunzip(input, "fuzz.gz", kFuzzGunzipLimit);
    } catch (const InputError &e) {
        checkInputError(e, {"fuzz.gz"}, target);
        return {FuzzOutcome::Rejected, e.what()};
    } catch (const std::exception &e) {
        fuzzFail(target, std::string("gunzip threw ") + typeid(e).name() + " instead of InputError: " + e.what());
    }
    if (out.size() > kFuzzGunzipLimit) fuzzFail(target, "output of " + std::to_string(out.size()) + " bytes, over the limit");
    // gunzip accepts only gzip members (windowBits 15 + 16), so accepted input starts with the magic.
    if (!looksGzipped(input)) fuzzFail(target, "accepted data without the gzip magic bytes");
    return {FuzzOutcome::Accepted, std::to_string(out.size()) + " bytes"};
}

// ---- VTK legacy round trip -----------------------------------------------------------------------------

inline bool sameBits(const std::vector<double> &a, const std::vector<double> &b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

// Field values survive the round trip exactly, except that a NaN comes back as some NaN: the ASCII writer
// prints "nan", which carries neither the sign nor the payload (found by the fuzzer: float NaNs 0xffffffff).
inline bool sameValues(const std::vector<double> &a, const std::vector<double> &b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (std::memcmp(&a[i], &b[i], sizeof(double)) != 0 && !(std::isnan(a[i]) && std::isnan(b[i]))) return false;
    return true;
}

// Fields compared as a set: the writer groups them (SCALARS, VECTORS, then one FIELD block), so their
// order in the file may differ from the order in the mesh.
inline void checkSameFields(std::vector<Field> a, std::vector<Field> b, const char *kind, const std::string &target) {
    if (a.size() != b.size())
        fuzzFail(target, std::string(kind) + " fields: " + std::to_string(a.size()) + " before, " +
                             std::to_string(b.size()) + " after the round trip");
    auto less = [](const Field &f, const Field &g) {
        if (f.name != g.name) return f.name < g.name;
        if (f.components != g.components) return f.components < g.components;
        return std::lexicographical_compare(f.values.begin(), f.values.end(), g.values.begin(), g.values.end(),
                                            [](double x, double y) {
                                                uint64_t bx, by;
                                                std::memcpy(&bx, &x, 8);
                                                std::memcpy(&by, &y, 8);
                                                return bx < by;
                                            });
    };
    std::sort(a.begin(), a.end(), less);
    std::sort(b.begin(), b.end(), less);
    for (size_t i = 0; i < a.size(); ++i) {
        const std::string expected = a[i].name.empty() ? "unnamed" : a[i].name; // the writer's name for ""
        if (expected != b[i].name || a[i].components != b[i].components || a[i].association != b[i].association ||
            !sameValues(a[i].values, b[i].values))
            fuzzFail(target, std::string(kind) + " field '" + a[i].name + "' (" + std::to_string(a[i].components) +
                                 " components, " + std::to_string(a[i].values.size()) + " values) came back as '" +
                                 b[i].name + "' (" + std::to_string(b[i].components) + " components, " +
                                 std::to_string(b[i].values.size()) + " values, bits " +
                                 (sameValues(a[i].values, b[i].values) ? "equal" : "different") + ")");
    }
}

// What the reader accepts, the writer must write (in both encodings) and the reader read back with
// bit-identical points, the same tets and the same field values (NaN for NaN).
inline FuzzResult fuzzVtkRoundTrip(std::string_view input) {
    const std::string target = "vtk_round_trip";
    TetMesh mesh;
    FuzzResult first = readFuzzInput(FuzzFormat::VtkLegacy, input, target, &mesh);
    if (first.outcome != FuzzOutcome::Accepted) return first;
    for (VtkEncoding encoding : {VtkEncoding::Ascii, VtkEncoding::Binary}) {
        const char *name = encoding == VtkEncoding::Ascii ? "ASCII" : "binary";
        std::string bytes;
        try {
            bytes = vtkLegacyBytes(mesh, {encoding, "fuzz round trip"});
        } catch (const std::exception &e) {
            fuzzFail(target, std::string("the writer (") + name + ") refused a mesh the reader accepted: " + e.what());
        }
        TetMesh back;
        try {
            back = readVtkLegacy(bytes, "round-trip.vtk", ReadLimits{});
        } catch (const std::exception &e) {
            fuzzFail(target, std::string("the reader rejected the writer's ") + name + " output: " + e.what());
        }
        checkMeshConsistent(back, ReadLimits{}, target);
        if (!sameBits(mesh.x, back.x) || !sameBits(mesh.y, back.y) || !sameBits(mesh.z, back.z))
            fuzzFail(target, std::string("points changed in the ") + name + " round trip");
        if (mesh.tets != back.tets) fuzzFail(target, std::string("tets changed in the ") + name + " round trip");
        checkSameFields(mesh.pointFields, back.pointFields, "point", target);
        checkSameFields(mesh.cellFields, back.cellFields, "cell", target);
    }
    return first;
}

// ---- validator and repairs -----------------------------------------------------------------------------

inline void checkReportConsistent(const ValidationReport &report, const TetMesh &mesh, const std::string &stage,
                                  const std::string &target) {
    if (report.statistics.vertices != mesh.vertexCount() || report.statistics.tetrahedra != mesh.tetCount())
        fuzzFail(target, stage + ": statistics count " + std::to_string(report.statistics.vertices) + " vertices, " +
                             std::to_string(report.statistics.tetrahedra) + " tets for a mesh of " +
                             std::to_string(mesh.vertexCount()) + " and " + std::to_string(mesh.tetCount()));
    for (const Finding &f : report.findings) {
        // Edges and face pairs list two ids each ("vertex id pairs", "tet id pairs" in the description).
        const uint64_t idsPerItem = f.description.find("pairs") != std::string::npos ? 2 : 1;
        if (f.firstIds.size() > idsPerItem * f.count)
            fuzzFail(target, stage + ": finding " + f.check + " lists " + std::to_string(f.firstIds.size()) +
                                 " ids for a count of " + std::to_string(f.count));
    }
    const std::vector<std::string> problems = report.problems();
    if (report.valid() != problems.empty())
        fuzzFail(target, stage + ": valid() is " + (report.valid() ? "true" : "false") + " but problems() lists " +
                             std::to_string(problems.size()));
    for (const std::string &p : problems)
        if (p.empty()) fuzzFail(target, stage + ": an empty problem sentence");
    (void)report.toText();
    if (!nlohmann::json::accept(report.toJson())) fuzzFail(target, stage + ": toJson() is not valid JSON");
}

// The first byte picks the reader (and so the path); the rest is that reader's input. On what the reader
// accepts: the validator's report is self-consistent; after repairForRendering no repairable finding is
// left, the mesh is still valid if it was, and an invalid one says why; a valid repaired mesh is accepted
// by the renderer's frame setup (the validator and the renderer agree on what a valid mesh is).
inline FuzzResult fuzzValidate(std::string_view input) {
    const std::string target = "validate";
    if (input.empty()) return {FuzzOutcome::Rejected, "empty input"};
    const FuzzFormat format = FuzzFormat(static_cast<unsigned char>(input[0]) % kFuzzFormatCount);
    TetMesh mesh;
    FuzzResult read = readFuzzInput(format, input.substr(1), target, &mesh);
    if (read.outcome != FuzzOutcome::Accepted) return read;

    const ValidationReport before = validateMesh(mesh);
    checkReportConsistent(before, mesh, "before repair", target);
    TetMesh repaired = mesh;
    const RepairReport repairs = repairForRendering(repaired);
    (void)repairs.messages();
    checkMeshConsistent(repaired, fuzzReadLimits(), target);
    const ValidationReport after = validateMesh(repaired);
    checkReportConsistent(after, repaired, "after repair", target);
    for (const char *check : {"inverted_tetrahedra", "zero_volume_tetrahedra", "repeated_vertex_tetrahedra"})
        if (const Finding *f = after.find(check); f && f->count != 0)
            fuzzFail(target, std::string("after repairForRendering, ") + check + " = " + std::to_string(f->count));
    if (before.valid() && !after.valid())
        fuzzFail(target, "the repairs made a valid mesh invalid: " + after.problems().front());
    if (after.valid() && repaired.tetCount() > 0) {
        Scene scene;
        scene.mesh = std::move(repaired);
        try {
            scene.scalar = bindScalar(scene.mesh, "");
        } catch (const InputError &) {
            return read; // non-finite field values: rejected at binding, by policy (scene.h)
        }
        try {
            (void)setUpFrame(scene);
        } catch (const std::exception &e) {
            fuzzFail(target, std::string("the validator accepts the repaired mesh, the frame setup does not: ") + e.what());
        }
    }
    return read;
}

// ---- libFuzzer glue ------------------------------------------------------------------------------------

// The body of every LLVMFuzzerTestOneInput: a failed check aborts, so libFuzzer saves the input as a crash.
inline int runFuzzerInput(const std::function<FuzzResult(std::string_view)> &run, const uint8_t *data, size_t size) {
    try {
        (void)run(std::string_view(reinterpret_cast<const char *>(data), size));
    } catch (const FuzzCheckFailure &e) {
        std::fprintf(stderr, "\nFUZZ CHECK FAILED: %s\n", e.what());
        std::abort();
    }
    return 0;
}

} // namespace tetscan
