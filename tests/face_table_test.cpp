// Face table: sides decided combinatorially from orientation signs (src/mesh/face_table.h).
#include "core/error.h"
#include "mesh/face_table.h"
#include "mesh/mesh_generators.h"
#include "mesh/mesh_reader.h"
#include "mesh/validation/exact_geometry.h"
#include "mesh/validation/face_counts.h"
#include "test_support.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <utility>

namespace tetscan {
namespace {

Vec3 centroid(const TetMesh &m, size_t t) {
    Vec3 c;
    for (Index v : m.tets[t]) c += m.position(v);
    return c * 0.25;
}

// Which side of face f (normal (p1-p0) x (p2-p0) on its ascending vertices) the point lies: +1 above.
int sideOf(const TetMesh &m, const FaceTable &table, size_t f, Vec3 p) {
    const auto &v = table.vertices[f];
    const Vec3 p0 = m.position(v[0]);
    const double d = dot(p - p0, cross(m.position(v[1]) - p0, m.position(v[2]) - p0));
    return d > 0 ? 1 : (d < 0 ? -1 : 0);
}

// Every face: the tet recorded above has its centroid above, the one below below.
void expectSidesMatchGeometry(const TetMesh &m, const FaceTable &table) {
    for (size_t f = 0; f < table.size(); ++f) {
        EXPECT_TRUE(std::is_sorted(table.vertices[f].begin(), table.vertices[f].end()));
        if (table.tetAbove[f] != kOutside) {
            EXPECT_EQ(sideOf(m, table, f, centroid(m, size_t(table.tetAbove[f]))), 1);
        }
        if (table.tetBelow[f] != kOutside) {
            EXPECT_EQ(sideOf(m, table, f, centroid(m, size_t(table.tetBelow[f]))), -1);
        }
    }
}

TetMesh unitTet(bool positive) {
    TetMesh m;
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}}) m.addVertex(p);
    m.tets.push_back(positive ? std::array<Index, 4>{0, 1, 2, 3} : std::array<Index, 4>{0, 2, 1, 3});
    return m;
}

TEST(FaceTable, SingleTetHasFourBoundaryFacesWithTheTetInside) {
    for (bool positive : {true, false}) {
        const TetMesh m = unitTet(positive);
        const std::vector<int8_t> signs = exactOrientationSigns(m);
        ASSERT_EQ(signs[0], positive ? 1 : -1);
        FaceTableDefects defects;
        const FaceTable table = buildFaceTable(m, signs, &defects);
        ASSERT_EQ(table.size(), 4u);
        EXPECT_EQ(table.boundaryCount(), 4u);
        EXPECT_TRUE(defects.ok());
        for (size_t f = 0; f < 4; ++f) EXPECT_TRUE(table.tetAbove[f] == 0 || table.tetBelow[f] == 0);
        expectSidesMatchGeometry(m, table);
    }
}

TEST(FaceTable, TwoTetsSharingAFaceAreAboveAndBelowForEveryVertexOrder) {
    TetMesh base;
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0.2, 0.3, 1}, Vec3{0.3, 0.2, -1}})
        base.addVertex(p);
    std::array<Index, 4> a = {0, 1, 2, 3};
    std::sort(a.begin(), a.end());
    int tried = 0;
    do {
        std::array<Index, 4> bb = {0, 1, 2, 4};
        do {
            TetMesh m = base;
            m.tets = {a, bb};
            const std::vector<int8_t> signs = exactOrientationSigns(m);
            FaceTableDefects defects;
            const FaceTable table = buildFaceTable(m, signs, &defects);
            ASSERT_EQ(table.size(), 7u);
            ASSERT_EQ(table.boundaryCount(), 6u);
            ASSERT_TRUE(defects.ok());
            expectSidesMatchGeometry(m, table);
            for (size_t f = 0; f < table.size(); ++f)
                if (table.vertices[f] == std::array<Index, 3>{0, 1, 2}) {
                    // Normal (1,0,0)x(0,1,0) = +z: vertex 3 (z = 1) is above, vertex 4 below.
                    EXPECT_EQ(table.tetAbove[f], 0);
                    EXPECT_EQ(table.tetBelow[f], 1);
                }
            ++tried;
        } while (std::next_permutation(bb.begin(), bb.end()));
    } while (std::next_permutation(a.begin(), a.end()));
    EXPECT_EQ(tried, 24 * 24);
}

// One unit cube, split into 5 (bluntfin SOURCE.md recipe, even parity) or 6 tets around the diagonal c0-c7.
TetMesh splitCube(int split) {
    TetMesh m;
    for (int b = 0; b < 8; ++b) m.addVertex({double(b & 1), double((b >> 1) & 1), double((b >> 2) & 1)});
    if (split == 5)
        m.tets = {{0, 1, 2, 4}, {3, 2, 1, 7}, {5, 1, 4, 7}, {6, 4, 2, 7}, {1, 2, 4, 7}};
    else
        m.tets = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7}, {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
    return m;
}

TEST(FaceTable, CubeSplitInFiveAndSixTets) {
    for (int split : {5, 6}) {
        const TetMesh m = splitCube(split);
        const std::vector<int8_t> signs = exactOrientationSigns(m);
        FaceTableDefects defects;
        const FaceTable table = buildFaceTable(m, signs, &defects);
        // 12 boundary triangles (2 per cube face); interior faces = (4 * tets - 12) / 2.
        EXPECT_EQ(table.boundaryCount(), 12u) << split;
        EXPECT_EQ(table.size(), split == 5 ? 16u : 18u) << split;
        EXPECT_TRUE(defects.ok());
        expectSidesMatchGeometry(m, table);
        const FaceCounts counts = countFaces(m.tets);
        EXPECT_EQ(counts.faces, table.size());
        EXPECT_EQ(counts.boundaryFaces, 12u);
    }
}

// A mesh over the 32-bit occurrence limit (17 GB of tets, so the check is tested on the count alone) is
// refused with the count and the limit, as bad input (exit code 1), not a wrapped index.
TEST(FaceTable, MoreTetsThanTheOccurrenceIndicesHoldAreRefused) {
    EXPECT_EQ(kFaceTableMaxTets, 1073741823u);
    EXPECT_NO_THROW(requireFaceTableCapacity(kFaceTableMaxTets, "big.vtu"));
    try {
        requireFaceTableCapacity(kFaceTableMaxTets + 1, "big.vtu");
        FAIL() << "no error";
    } catch (const InputError &e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("big.vtu"), std::string::npos) << what;
        EXPECT_NE(what.find("1073741824 tetrahedra, more than the face table's limit of 1073741823"),
                  std::string::npos)
            << what;
    }
}

TEST(FaceTable, ThreeTetsOnOneFaceAreOverShared) {
    TetMesh m;
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0.2, 0.2, 1}, Vec3{0.2, 0.2, -1},
                   Vec3{0.3, 0.3, 2}})
        m.addVertex(p);
    m.tets = {{0, 1, 2, 3}, {0, 1, 2, 4}, {0, 1, 2, 5}};
    FaceTableDefects defects;
    const FaceTable table = buildFaceTable(m, exactOrientationSigns(m), &defects);
    EXPECT_EQ(defects.overSharedCount, 1u);
    ASSERT_EQ(defects.overShared.size(), 1u);
    EXPECT_EQ(table.vertices[defects.overShared[0]], (std::array<Index, 3>{0, 1, 2}));
}

TEST(FaceTable, TwoTetsOnTheSameSideOfAFaceAreReported) {
    TetMesh m;
    for (Vec3 p : {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0.2, 0.2, 1}, Vec3{0.25, 0.25, 0.1}})
        m.addVertex(p);
    m.tets = {{0, 1, 2, 3}, {0, 1, 2, 4}};
    FaceTableDefects defects;
    buildFaceTable(m, exactOrientationSigns(m), &defects);
    EXPECT_EQ(defects.sameSideCount, 1u);
    EXPECT_EQ(defects.overSharedCount, 0u);
}

// ---------------------------------------------------------------------------------------------------------
// Comparison with an independent reference: the face_table.h rule written as directly as possible. Every
// occurrence (tet t, vertex k; index 4 t + k) is filed under its sorted vertex triple in a std::map, with the
// side of its tet; a face's id is the rank of its first occurrence; each face's incidences, in occurrence
// order, decide its sides and its defect events (the 2nd incidence finding its side taken: same-side; the 3rd:
// over-shared, once; later ones: nothing), and the defect lists are the first 16 events in occurrence order.

struct ReferenceTable {
    FaceTable table;
    FaceTableDefects defects;
};

ReferenceTable referenceFaceTable(const TetMesh &m, const std::vector<int8_t> &signs) {
    struct Incidence {
        size_t occurrence;
        int32_t tet;
        bool above;
    };
    std::map<std::array<Index, 3>, std::vector<Incidence>> incidences;
    for (size_t t = 0; t < m.tetCount(); ++t) {
        const std::array<Index, 4> &tet = m.tets[t];
        for (int k = 0; k < 4; ++k) {
            // Positions of the face's vertices in the tet, stably sorted by vertex id, then the opposite one:
            // the permutation from the tet's order to (sorted face, opposite). Its parity times the tet's
            // sign is the orientation of (sorted face, opposite), positive iff the tet lies above.
            std::array<int, 4> perm{};
            int n = 0;
            for (int i = 0; i < 4; ++i)
                if (i != k) perm[size_t(n++)] = i;
            std::stable_sort(perm.begin(), perm.begin() + 3, [&](int i, int j) { return tet[size_t(i)] < tet[size_t(j)]; });
            perm[3] = k;
            int inversions = 0;
            for (int i = 0; i < 4; ++i)
                for (int j = i + 1; j < 4; ++j) inversions += perm[size_t(i)] > perm[size_t(j)] ? 1 : 0;
            const int sign = signs.empty() ? 1 : signs[t];
            const bool above = (inversions % 2 == 0 ? sign : -sign) > 0;
            const std::array<Index, 3> key = {tet[size_t(perm[0])], tet[size_t(perm[1])], tet[size_t(perm[2])]};
            incidences[key].push_back({4 * t + size_t(k), int32_t(t), above});
        }
    }
    std::vector<std::pair<size_t, const std::array<Index, 3> *>> firsts;
    for (const auto &entry : incidences) firsts.push_back({entry.second.front().occurrence, &entry.first});
    std::sort(firsts.begin(), firsts.end());

    ReferenceTable r;
    std::vector<std::pair<size_t, size_t>> overSharedEvents, sameSideEvents; // (occurrence, face id)
    for (size_t f = 0; f < firsts.size(); ++f) {
        const std::array<Index, 3> &key = *firsts[f].second;
        r.table.vertices.push_back(key);
        r.table.tetAbove.push_back(kOutside);
        r.table.tetBelow.push_back(kOutside);
        const std::vector<Incidence> &list = incidences.at(key);
        for (size_t n = 0; n < list.size(); ++n) {
            if (n == 2) overSharedEvents.push_back({list[n].occurrence, f});
            if (n >= 2) continue;
            int32_t &side = list[n].above ? r.table.tetAbove[f] : r.table.tetBelow[f];
            if (side != kOutside)
                sameSideEvents.push_back({list[n].occurrence, f});
            else
                side = list[n].tet;
        }
    }
    std::sort(overSharedEvents.begin(), overSharedEvents.end());
    std::sort(sameSideEvents.begin(), sameSideEvents.end());
    r.defects.overSharedCount = overSharedEvents.size();
    r.defects.sameSideCount = sameSideEvents.size();
    for (size_t i = 0; i < overSharedEvents.size() && i < 16; ++i) r.defects.overShared.push_back(overSharedEvents[i].second);
    for (size_t i = 0; i < sameSideEvents.size() && i < 16; ++i) r.defects.sameSide.push_back(sameSideEvents[i].second);
    return r;
}

// Equality of two tables, reporting the first face that differs (a whole-vector dump would be unreadable).
::testing::AssertionResult sameTables(const FaceTable &actual, const FaceTableDefects &actualDefects,
                                      const ReferenceTable &expected) {
    if (actual.size() != expected.table.size() || actual.tetAbove.size() != actual.size() ||
        actual.tetBelow.size() != actual.size())
        return ::testing::AssertionFailure() << actual.size() << " faces, expected " << expected.table.size();
    for (size_t f = 0; f < actual.size(); ++f) {
        const auto &a = actual.vertices[f], &e = expected.table.vertices[f];
        if (a != e || actual.tetAbove[f] != expected.table.tetAbove[f] || actual.tetBelow[f] != expected.table.tetBelow[f])
            return ::testing::AssertionFailure()
                   << "face " << f << ": (" << a[0] << ", " << a[1] << ", " << a[2] << ") above " << actual.tetAbove[f]
                   << " below " << actual.tetBelow[f] << "; expected (" << e[0] << ", " << e[1] << ", " << e[2]
                   << ") above " << expected.table.tetAbove[f] << " below " << expected.table.tetBelow[f];
    }
    const FaceTableDefects &d = expected.defects;
    if (actualDefects.overSharedCount != d.overSharedCount || actualDefects.sameSideCount != d.sameSideCount)
        return ::testing::AssertionFailure() << "defect counts " << actualDefects.overSharedCount << " over-shared, "
                                             << actualDefects.sameSideCount << " same-side; expected "
                                             << d.overSharedCount << ", " << d.sameSideCount;
    if (actualDefects.overShared != d.overShared) return ::testing::AssertionFailure() << "over-shared face lists differ";
    if (actualDefects.sameSide != d.sameSide) return ::testing::AssertionFailure() << "same-side face lists differ";
    return ::testing::AssertionSuccess();
}

// Builds the table with and without a defects record (the table must not depend on it) and compares both
// with the reference.
::testing::AssertionResult matchesReference(const TetMesh &m, const std::vector<int8_t> &signs) {
    const ReferenceTable expected = referenceFaceTable(m, signs);
    FaceTableDefects defects;
    const FaceTable table = buildFaceTable(m, signs, &defects);
    ::testing::AssertionResult same = sameTables(table, defects, expected);
    if (!same) return same;
    const FaceTable withoutDefects = buildFaceTable(m, signs, nullptr);
    return sameTables(withoutDefects, defects, expected) << " (built without a defects record)";
}

// Swaps corners 0 and 1 of about a `fraction` of the tets and negates their signs (the combinatorial truth
// for a positively oriented mesh), so that the signs matter. Returns the signs.
std::vector<int8_t> flipSomeCorners(TetMesh &m, double fraction, std::mt19937_64 &rng) {
    std::bernoulli_distribution flip(fraction);
    std::vector<int8_t> signs(m.tetCount(), 1);
    for (size_t t = 0; t < m.tetCount(); ++t)
        if (flip(rng)) {
            std::swap(m.tets[t][0], m.tets[t][1]);
            signs[t] = -1;
        }
    return signs;
}

// Inserts `count` copies of random tets at random positions: exact copies (same sign: every face of the copy
// is on the same side as the original's, over-shared where the original had a neighbour) and, when
// `flipped`, copies with two corners swapped and the sign negated (the same cell, listed the other way).
void insertDuplicates(TetMesh &m, std::vector<int8_t> &signs, size_t count, bool flipped, std::mt19937_64 &rng) {
    for (size_t i = 0; i < count && m.tetCount() > 0; ++i) {
        const size_t from = std::uniform_int_distribution<size_t>(0, m.tetCount() - 1)(rng);
        const size_t at = std::uniform_int_distribution<size_t>(0, m.tetCount())(rng);
        std::array<Index, 4> tet = m.tets[from];
        int8_t sign = signs[from];
        if (flipped && i % 2 == 1) {
            std::swap(tet[2], tet[3]);
            sign = int8_t(-sign);
        }
        m.tets.insert(m.tets.begin() + std::ptrdiff_t(at), tet);
        signs.insert(signs.begin() + std::ptrdiff_t(at), sign);
    }
}

TEST(FaceTable, DefectListsHoldTheFirstSixteenInEventOrder) {
    // 20 disjoint tets (80 faces, ids 4 i .. 4 i + 3 for tet i), then copies of them in reverse order: each
    // copy's four faces meet their side taken, in the order of the copies (faces of tet 19 first); then
    // copies in forward order: each face's third incidence, faces of tet 0 first.
    TetMesh m;
    for (int i = 0; i < 80; ++i) m.addVertex({double(i), 0, 0});
    for (Index i = 0; i < 20; ++i) m.tets.push_back({4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3});
    for (int i = 19; i >= 0; --i) m.tets.push_back(m.tets[size_t(i)]);
    for (size_t i = 0; i < 20; ++i) m.tets.push_back(m.tets[i]);
    FaceTableDefects defects;
    const FaceTable table = buildFaceTable(m, {}, &defects);
    ASSERT_EQ(table.size(), 80u);
    EXPECT_EQ(defects.sameSideCount, 80u);
    EXPECT_EQ(defects.overSharedCount, 80u);
    std::vector<size_t> expectedSameSide, expectedOverShared;
    for (size_t i = 0; i < 16; ++i) {
        expectedSameSide.push_back(4 * (19 - i / 4) + i % 4);
        expectedOverShared.push_back(i);
    }
    EXPECT_EQ(defects.sameSide, expectedSameSide);
    EXPECT_EQ(defects.overShared, expectedOverShared);
    for (size_t f = 0; f < 80; ++f) {
        EXPECT_EQ(table.vertices[f][0], 4 * (f / 4) + (f % 4 == 0 ? 1 : 0)) << f; // face k of tet f / 4
        const int32_t owner = table.tetAbove[f] != kOutside ? table.tetAbove[f] : table.tetBelow[f];
        EXPECT_EQ(owner, int32_t(f / 4)) << f; // the first tet keeps its side; copies change nothing
        EXPECT_TRUE(table.isBoundary(f));
    }
}

TEST(FaceTable, FaceSeenAFourthTimeIsReportedOnce) {
    // One tet and three copies: incidence saturates at 3, so each face is over-shared once, and only the
    // second incidence (the first copy) is a same-side event.
    TetMesh m = unitTet(true);
    for (int i = 0; i < 3; ++i) m.tets.push_back(m.tets[0]);
    FaceTableDefects defects;
    const FaceTable table = buildFaceTable(m, {}, &defects);
    EXPECT_EQ(table.size(), 4u);
    EXPECT_EQ(defects.overSharedCount, 4u);
    EXPECT_EQ(defects.sameSideCount, 4u);
    EXPECT_EQ(defects.overShared, (std::vector<size_t>{0, 1, 2, 3}));
    EXPECT_EQ(defects.sameSide, (std::vector<size_t>{0, 1, 2, 3}));
}

// Soups: random tets over a small vertex pool, so faces coincide in every way (a face on 1..many tets, both
// sides, long buckets past the insertion-sort size), with random signs or none; a few tets repeat a vertex
// (outside the precondition, but the table still follows the documented rule for them).
RC_GTEST_PROP(FaceTable, MatchesReferenceOnRandomSoups, ()) {
    const uint64_t seed = *rc::gen::arbitrary<uint64_t>();
    const int poolSize = *rc::gen::inRange(4, 40);
    const int tetCount = *rc::gen::inRange(1, 400);
    const bool withSigns = *rc::gen::arbitrary<bool>();
    const bool withRepeats = *rc::gen::arbitrary<bool>();
    std::mt19937_64 rng(seed);
    TetMesh m;
    for (int i = 0; i < poolSize; ++i) m.addVertex({double(i), double(i * i % 7), double(i % 3)});
    std::uniform_int_distribution<Index> vertex(0, Index(poolSize - 1));
    std::vector<int8_t> signs;
    for (int t = 0; t < tetCount; ++t) {
        std::array<Index, 4> tet;
        do {
            for (Index &v : tet) v = vertex(rng);
        } while (!(withRepeats && rng() % 10 == 0) &&
                 (tet[0] == tet[1] || tet[0] == tet[2] || tet[0] == tet[3] || tet[1] == tet[2] || tet[1] == tet[3] ||
                  tet[2] == tet[3]));
        m.tets.push_back(tet);
        if (withSigns) signs.push_back(rng() % 2 ? 1 : -1);
    }
    RC_ASSERT(matchesReference(m, signs));
}

// Conforming grids (both splits), renumbered (vertex ids, tet order and corner order shuffled), some corners
// flipped with their signs, then exact and flipped duplicates inserted: over-shared and same-side faces.
RC_GTEST_PROP(FaceTable, MatchesReferenceOnShuffledGridsWithDuplicates, ()) {
    const uint64_t seed = *rc::gen::arbitrary<uint64_t>();
    const int nx = *rc::gen::inRange(1, 5), ny = *rc::gen::inRange(1, 5), nz = *rc::gen::inRange(1, 4);
    const CubeSplit split = *rc::gen::element(CubeSplit::Five, CubeSplit::Six);
    const bool shuffle = *rc::gen::arbitrary<bool>();
    const bool giveSigns = *rc::gen::arbitrary<bool>();
    const int duplicates = *rc::gen::inRange(0, 12);
    const bool flipped = *rc::gen::arbitrary<bool>();
    std::mt19937_64 rng(seed);
    TetMesh m = cubeGrid(nx, ny, nz, {0, 0, 0}, {1, 1, 1}, split);
    if (shuffle) m = permuted(m, seed);
    std::vector<int8_t> signs = flipSomeCorners(m, 0.3, rng);
    insertDuplicates(m, signs, size_t(duplicates), flipped, rng);
    if (duplicates == 0 && giveSigns) {
        // A conforming mesh with the right signs: no defects, and every interior face has both sides.
        FaceTableDefects defects;
        buildFaceTable(m, signs, &defects);
        RC_ASSERT(defects.ok());
    }
    RC_ASSERT(matchesReference(m, giveSigns ? signs : std::vector<int8_t>{}));
}

TEST(FaceTable, MatchesReferenceOnManyShuffledTetsWithDefects) {
    // About 20,000 tets, shuffled: buckets fill from far-apart tets, and the defect lists truncate at 16.
    std::mt19937_64 rng(20240611);
    for (CubeSplit split : {CubeSplit::Five, CubeSplit::Six}) {
        TetMesh m = permuted(cubeGrid(16, 16, split == CubeSplit::Five ? 16 : 14, {0, 0, 0}, {1, 1, 1}, split), 7);
        std::vector<int8_t> signs = flipSomeCorners(m, 0.5, rng);
        const ReferenceTable clean = referenceFaceTable(m, signs);
        EXPECT_TRUE(clean.defects.ok());
        EXPECT_TRUE(matchesReference(m, signs));
        EXPECT_TRUE(matchesReference(m, {})); // all signs +1: half the tets land on the wrong side
        insertDuplicates(m, signs, 200, true, rng);
        const ReferenceTable broken = referenceFaceTable(m, signs);
        EXPECT_GT(broken.defects.overSharedCount, 16u);
        EXPECT_GT(broken.defects.sameSideCount, 16u);
        EXPECT_TRUE(matchesReference(m, signs));
    }
}

TEST(FaceTable, MatchesReferenceWithVertexIdsFarBeyondTheVertexCount) {
    // A hand-built mesh may use any 32-bit ids; the table never reads positions. Ids spread over the whole
    // range make buckets span many ids (the bucket count stays within max(vertexCount, tets)).
    std::mt19937_64 rng(99);
    TetMesh m;
    m.addVertex({0, 0, 0});
    std::vector<Index> pool = {0, 1, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFEu, 0xFFFFFFFFu};
    for (int i = 0; i < 30; ++i) pool.push_back(Index(rng()));
    std::uniform_int_distribution<size_t> pick(0, pool.size() - 1);
    for (int t = 0; t < 500; ++t) {
        std::array<Index, 4> tet;
        do {
            for (Index &v : tet) v = pool[pick(rng)];
        } while (tet[0] == tet[1] || tet[0] == tet[2] || tet[0] == tet[3] || tet[1] == tet[2] || tet[1] == tet[3] ||
                 tet[2] == tet[3]);
        m.tets.push_back(tet);
    }
    EXPECT_TRUE(matchesReference(m, {}));
}

TEST(FaceTable, EmptyMeshHasNoFaces) {
    FaceTableDefects defects;
    const FaceTable table = buildFaceTable(TetMesh{}, {}, &defects);
    EXPECT_EQ(table.size(), 0u);
    EXPECT_TRUE(defects.ok());
}

TEST(FaceTable, MatchesReferenceOnBluntFin) {
    TETSCAN_SKIP_WITHOUT_SHARED_DATA();
    TetMesh m = readMesh(test::sharedData("bluntfin/bluntfin_tets.vtk"));
    ASSERT_EQ(m.tetCount(), 187395u);
    // As the renderer builds it (no signs) and as validation does (exact signs, 0 for the 77 zero-volume
    // tets of SOURCE.md).
    EXPECT_TRUE(matchesReference(m, {}));
    std::vector<int8_t> signs = exactOrientationSigns(m);
    EXPECT_TRUE(matchesReference(m, signs));
    // Without the zero-volume tets (the renderer's repair), a conforming mesh: no defects.
    size_t kept = 0;
    for (size_t t = 0; t < m.tetCount(); ++t)
        if (signs[t] != 0) {
            m.tets[kept] = m.tets[t];
            signs[kept++] = signs[t];
        }
    m.tets.resize(kept);
    signs.resize(kept);
    ASSERT_EQ(kept, 187395u - 77u);
    EXPECT_TRUE(matchesReference(m, signs));
    FaceTableDefects defects;
    const FaceTable table = buildFaceTable(m, signs, &defects);
    EXPECT_TRUE(defects.ok());
    EXPECT_EQ(table.size(), countFaces(m.tets).faces);
}

} // namespace
} // namespace tetscan
