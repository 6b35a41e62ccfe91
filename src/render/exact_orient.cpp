#include "render/exact_orient.h"

#include <cmath>

namespace tetscan {

namespace {

// Error-free transformations (Shewchuk 1997, section 2). Splitting uses Dekker's constant for
// binary64 (2^27 + 1) so no FMA hardware is needed.
constexpr double kSplitter = 134217729.0;
// |det - exact| <= kCcwErrBoundA * (|detLeft| + |detRight|) for the filter (Shewchuk's ccwerrboundA,
// (3 + 16 eps) eps with eps = 2^-53).
constexpr double kEpsilon = 1.1102230246251565e-16;
constexpr double kCcwErrBoundA = (3.0 + 16.0 * kEpsilon) * kEpsilon;

inline void twoSum(double a, double b, double &x, double &y) {
    x = a + b;
    double bv = x - a;
    double av = x - bv;
    y = (a - av) + (b - bv);
}
inline void twoDiff(double a, double b, double &x, double &y) {
    x = a - b;
    double bv = a - x;
    double av = x + bv;
    y = (a - av) + (bv - b);
}
inline void split(double a, double &hi, double &lo) {
    double c = kSplitter * a;
    double big = c - a;
    hi = c - big;
    lo = a - hi;
}
inline void twoProduct(double a, double b, double &x, double &y) {
    x = a * b;
    double ahi, alo, bhi, blo;
    split(a, ahi, alo);
    split(b, bhi, blo);
    double err1 = x - ahi * bhi;
    double err2 = err1 - alo * bhi;
    double err3 = err2 - ahi * blo;
    y = alo * blo - err3;
}

// Adds scalar b to expansion e (n terms, increasing magnitude, non-overlapping): Grow-Expansion.
int growExpansion(int n, const double *e, double b, double *h) {
    double q = b;
    for (int i = 0; i < n; ++i) {
        double qn, hi;
        twoSum(q, e[i], qn, hi);
        h[i] = hi;
        q = qn;
    }
    h[n] = q;
    return n + 1;
}

// Product of two 2-term expansions (a1 + a0)(b1 + b0) as an expansion of up to 8 terms.
int productExpansion(double a1, double a0, double b1, double b0, double *out) {
    double terms[8];
    twoProduct(a0, b0, terms[1], terms[0]);
    twoProduct(a0, b1, terms[3], terms[2]);
    twoProduct(a1, b0, terms[5], terms[4]);
    twoProduct(a1, b1, terms[7], terms[6]);
    int n = 0;
    double buf[2][16];
    int cur = 0;
    for (int k = 0; k < 8; ++k) {
        n = growExpansion(n, buf[cur], terms[k], buf[1 - cur]);
        cur = 1 - cur;
    }
    for (int i = 0; i < n; ++i) out[i] = buf[cur][i];
    return n;
}

int exactOrientSign(double ax, double ay, double bx, double by, double cx, double cy) {
    double bax1, bax0, cay1, cay0, bay1, bay0, cax1, cax0;
    twoDiff(bx, ax, bax1, bax0);
    twoDiff(cy, ay, cay1, cay0);
    twoDiff(by, ay, bay1, bay0);
    twoDiff(cx, ax, cax1, cax0);
    double left[16], right[16];
    int nl = productExpansion(bax1, bax0, cay1, cay0, left);
    int nr = productExpansion(bay1, bay0, cax1, cax0, right);
    // left - right, accumulated term by term (sizes stay small: at most 8 + 8 terms).
    double acc[2][40];
    int n = 0, cur = 0;
    for (int i = 0; i < nl; ++i) {
        n = growExpansion(n, acc[cur], left[i], acc[1 - cur]);
        cur = 1 - cur;
    }
    for (int i = 0; i < nr; ++i) {
        n = growExpansion(n, acc[cur], -right[i], acc[1 - cur]);
        cur = 1 - cur;
    }
    // The most significant non-zero component carries the sign of a non-overlapping expansion.
    for (int i = n - 1; i >= 0; --i)
        if (acc[cur][i] != 0) return acc[cur][i] > 0 ? 1 : -1;
    return 0;
}

} // namespace

int orient2dSign(double ax, double ay, double bx, double by, double cx, double cy) {
    const double detLeft = (bx - ax) * (cy - ay);
    const double detRight = (by - ay) * (cx - ax);
    const double det = detLeft - detRight;
    const double bound = kCcwErrBoundA * (std::fabs(detLeft) + std::fabs(detRight));
    if (det > bound) return 1;
    if (-det > bound) return -1;
    return exactOrientSign(ax, ay, bx, by, cx, cy);
}

} // namespace tetscan
