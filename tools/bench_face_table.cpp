// bench_face_table: time of buildFaceTable on a mesh, as JSON on stdout.
//
// Usage: bench_face_table MESH [runs] [shuffled]   (default 9 runs; `shuffled` renumbers vertices, tets and
// corners at random first, mesh_generators.h `permuted`: the build without the locality of a mesh listed in
// spatial order, its worst case). Prints the median and the minimum of the runs in
// ns per tetrahedron (wall clock and thread CPU time; on a shared machine other jobs inflate the wall
// time), the face and defect counts, and an FNV-1a checksum of the whole output (face vertices, both
// tets, defect counts and lists), so two builds can be compared for identical output as well as speed.
#include "core/cpu_timer.h"
#include "mesh/face_table.h"
#include "mesh/mesh_generators.h"
#include "mesh/mesh_reader.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <vector>

namespace {

struct Fnv1a {
    uint64_t h = 0xCBF29CE484222325ull;
    void add(uint64_t v) {
        for (int i = 0; i < 8; ++i) {
            h ^= (v >> (8 * i)) & 0xFF;
            h *= 0x100000001B3ull;
        }
    }
};

uint64_t checksum(const tetscan::FaceTable &table, const tetscan::FaceTableDefects &defects) {
    Fnv1a f;
    f.add(table.size());
    for (size_t i = 0; i < table.size(); ++i) {
        for (tetscan::Index v : table.vertices[i]) f.add(v);
        f.add(uint64_t(uint32_t(table.tetAbove[i])));
        f.add(uint64_t(uint32_t(table.tetBelow[i])));
    }
    f.add(defects.overSharedCount);
    f.add(defects.sameSideCount);
    for (size_t id : defects.overShared) f.add(id);
    for (size_t id : defects.sameSide) f.add(id);
    return f.h;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

} // namespace

int main(int argc, char **argv) {
    const bool shuffled = argc == 4 && std::strcmp(argv[3], "shuffled") == 0;
    if (argc < 2 || argc > 4 || (argc == 4 && !shuffled)) {
        std::fprintf(stderr, "usage: bench_face_table MESH [runs] [shuffled]\n");
        return 2;
    }
    const int runs = argc >= 3 ? std::atoi(argv[2]) : 9;
    if (runs < 1) {
        std::fprintf(stderr, "bench_face_table: runs must be a positive integer\n");
        return 2;
    }
    try {
        tetscan::TetMesh mesh = tetscan::readMesh(argv[1]);
        if (shuffled) mesh = tetscan::permuted(mesh, 1);
        const double nt = double(std::max<size_t>(1, mesh.tetCount()));
        std::vector<double> wall, cpu;
        uint64_t sum = 0;
        size_t faces = 0;
        tetscan::FaceTableDefects last;
        for (int r = 0; r < runs; ++r) {
            tetscan::FaceTableDefects defects;
            const double w0 = tetscan::wallSeconds();
            const double c0 = tetscan::threadCpuSeconds();
            const tetscan::FaceTable table = tetscan::buildFaceTable(mesh, {}, &defects);
            cpu.push_back((tetscan::threadCpuSeconds() - c0) * 1e9 / nt);
            wall.push_back((tetscan::wallSeconds() - w0) * 1e9 / nt);
            sum = checksum(table, defects);
            faces = table.size();
            last = defects;
        }
        std::printf("{\"mesh\": \"%s\", \"shuffled\": %s, \"tets\": %zu, \"faces\": %zu, \"over_shared\": %llu, \"same_side\": %llu,\n"
                    " \"runs\": %d, \"wall_ns_per_tet_median\": %.1f, \"wall_ns_per_tet_min\": %.1f,\n"
                    " \"cpu_ns_per_tet_median\": %.1f, \"cpu_ns_per_tet_min\": %.1f, \"checksum\": \"%016llx\"}\n",
                    argv[1], shuffled ? "true" : "false", mesh.tetCount(), faces, (unsigned long long)last.overSharedCount,
                    (unsigned long long)last.sameSideCount, runs, median(wall),
                    *std::min_element(wall.begin(), wall.end()), median(cpu), *std::min_element(cpu.begin(), cpu.end()),
                    (unsigned long long)sum);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "bench_face_table: %s\n", e.what());
        return 1;
    }
    return 0;
}
