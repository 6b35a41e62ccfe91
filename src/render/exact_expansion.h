// Exact arithmetic on floating-point expansions (Shewchuk, "Adaptive Precision Floating-Point Arithmetic
// and Fast Robust Geometric Predicates", Discrete & Computational Geometry 18, 1997): a real number held
// as a sum of doubles of increasing magnitude that do not overlap, so that sums and products of doubles
// are represented without any rounding and the sign is the sign of the largest term.
//
// Capacities are compile-time bounds (the number of terms an operation can produce), so the exact
// predicates built on these run without allocation; zero terms are eliminated as they are produced, which
// keeps the actual sizes small. Exact as long as no product overflows or underflows (inputs between about
// 1e-70 and 1e70 in the degree-3 predicates of pixel_rays.h).
#pragma once

namespace tetscan {

template <int N>
struct Expansion {
    static constexpr int kCapacity = N;
    int size = 0;
    double term[N];
};

namespace expansion_detail {

// Dekker's splitter for binary64 (2^27 + 1): no FMA is needed, so results do not depend on the hardware.
constexpr double kSplitter = 134217729.0;

inline void twoSum(double a, double b, double &x, double &y) {
    x = a + b;
    const double bv = x - a;
    const double av = x - bv;
    y = (a - av) + (b - bv);
}
// Requires |a| >= |b| (or a == 0).
inline void fastTwoSum(double a, double b, double &x, double &y) {
    x = a + b;
    y = b - (x - a);
}
inline void twoDiff(double a, double b, double &x, double &y) {
    x = a - b;
    const double bv = a - x;
    const double av = x + bv;
    y = (a - av) + (bv - b);
}
inline void split(double a, double &hi, double &lo) {
    const double c = kSplitter * a;
    const double big = c - a;
    hi = c - big;
    lo = a - hi;
}
inline void twoProduct(double a, double b, double &x, double &y) {
    x = a * b;
    double ahi, alo, bhi, blo;
    split(a, ahi, alo);
    split(b, bhi, blo);
    const double err1 = x - ahi * bhi;
    const double err2 = err1 - alo * bhi;
    const double err3 = err2 - ahi * blo;
    y = alo * blo - err3;
}

// h = e + b (Grow-Expansion with zero elimination); h has room for e.size + 1 terms.
inline int grow(const double *e, int n, double b, double *h) {
    double q = b;
    int k = 0;
    for (int i = 0; i < n; ++i) {
        double sum, err;
        twoSum(q, e[i], sum, err);
        q = sum;
        if (err != 0) h[k++] = err;
    }
    if (q != 0 || k == 0) h[k++] = q;
    return k;
}

} // namespace expansion_detail

inline Expansion<1> exactValue(double a) {
    Expansion<1> r;
    r.term[0] = a;
    r.size = 1;
    return r;
}

// a - b without rounding.
inline Expansion<2> exactDiff(double a, double b) {
    Expansion<2> r;
    double x, y;
    expansion_detail::twoDiff(a, b, x, y);
    r.size = 0;
    if (y != 0) r.term[r.size++] = y;
    if (x != 0 || r.size == 0) r.term[r.size++] = x;
    return r;
}

// e * b (Scale-Expansion with zero elimination, Shewchuk's Theorem 19).
template <int N>
Expansion<2 * N> scale(const Expansion<N> &e, double b) {
    using namespace expansion_detail;
    Expansion<2 * N> h;
    int k = 0;
    double q, err;
    twoProduct(e.term[0], b, q, err);
    if (err != 0) h.term[k++] = err;
    for (int i = 1; i < e.size; ++i) {
        double p1, p0, sum;
        twoProduct(e.term[i], b, p1, p0);
        twoSum(q, p0, sum, err);
        if (err != 0) h.term[k++] = err;
        fastTwoSum(p1, sum, q, err);
        if (err != 0) h.term[k++] = err;
    }
    if (q != 0 || k == 0) h.term[k++] = q;
    h.size = k;
    return h;
}

// acc += the n terms of f (Expansion-Sum: f's terms grown into acc one by one, Shewchuk's Theorem 12).
// The caller's capacity C must hold acc.size + n terms (each growth adds at most one).
template <int C>
void accumulate(Expansion<C> &acc, const double *f, int n) {
    double buffer[C];
    double *cur = acc.term, *next = buffer;
    int size = acc.size;
    for (int i = 0; i < n; ++i) {
        size = expansion_detail::grow(cur, size, f[i], next);
        double *t = cur;
        cur = next;
        next = t;
    }
    if (cur != acc.term)
        for (int i = 0; i < size; ++i) acc.term[i] = cur[i];
    acc.size = size;
}

template <int N, int M>
Expansion<N + M> operator+(const Expansion<N> &e, const Expansion<M> &f) {
    Expansion<N + M> r;
    for (int i = 0; i < e.size; ++i) r.term[i] = e.term[i];
    r.size = e.size;
    accumulate(r, f.term, f.size);
    return r;
}

template <int N>
Expansion<N> operator-(Expansion<N> e) {
    for (int i = 0; i < e.size; ++i) e.term[i] = -e.term[i];
    return e;
}

template <int N, int M>
Expansion<N + M> operator-(const Expansion<N> &e, const Expansion<M> &f) {
    return e + (-f);
}

// e * f: the sum of e scaled by each term of f (at most 2N terms each, 2NM in all).
template <int N, int M>
Expansion<2 * N * M> operator*(const Expansion<N> &e, const Expansion<M> &f) {
    Expansion<2 * N * M> r;
    const Expansion<2 * N> first = scale(e, f.term[0]);
    for (int i = 0; i < first.size; ++i) r.term[i] = first.term[i];
    r.size = first.size;
    for (int i = 1; i < f.size; ++i) {
        const Expansion<2 * N> p = scale(e, f.term[i]);
        accumulate(r, p.term, p.size);
    }
    return r;
}

// Sign (-1, 0, +1) of the exact value: the sign of the largest non-zero term.
template <int N>
int sign(const Expansion<N> &e) {
    for (int i = e.size - 1; i >= 0; --i)
        if (e.term[i] != 0) return e.term[i] > 0 ? 1 : -1;
    return 0;
}

} // namespace tetscan
