// The factorisation of one QP (the W = 1 path of native_dual.cc) vectorised within the
// problem: included by native_dual.cc (issue 14), and the 8-double vector type v8 of both
// kernels (namespace simd; mpc_native.cc uses it too).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

// v8: 8 doubles. With AVX-512 (__AVX512F__, the library built with -march=native on the CPU
// that loads it: native.py keys the file by that CPU) one zmm register, a GCC vector type,
// exactly the code measured in benchmarks/RESULTS.md rows 17-20. Without it, two 4-wide
// halves (ymm on AVX2) with the same element-wise operators: GCC lowers a 64-byte vector
// type that the target lacks into pieces, but builds every vector-times-scalar product
// element by element through the stack (vmovsd/vpinsrq, objdump of the AVX2 build), which
// made the kernels 6-10x slower than the AVX-512 build on the same CPU (issue 30;
// benchmarks/bench_native_isa.py). Here each half is a native vector and a scalar is one
// broadcast. vabs, vmax: the element-wise |v| and max(a, b) (b where a > b is false).
namespace simd {
#ifdef __AVX512F__
typedef double v8 __attribute__((vector_size(64), aligned(8)));
inline v8 vabs(v8 v) { return v < 0.0 ? -v : v; }
inline v8 vmax(v8 a, v8 b) { return a > b ? a : b; }
#else
typedef double v4 __attribute__((vector_size(32), aligned(8)));
struct v8 {
  v4 lo, hi;
  double operator[](int e) const { return e < 4 ? lo[e] : hi[e - 4]; }
  double& operator[](int e) { return reinterpret_cast<double*>(this)[e]; }
  v8& operator+=(const v8& o) { lo += o.lo; hi += o.hi; return *this; }
  v8& operator-=(const v8& o) { lo -= o.lo; hi -= o.hi; return *this; }
  v8& operator*=(double s) { lo *= s; hi *= s; return *this; }
};
inline v8 operator+(v8 a, const v8& b) { return a += b; }
inline v8 operator-(v8 a, const v8& b) { return a -= b; }
inline v8 operator-(const v8& a) { return v8{-a.lo, -a.hi}; }
inline v8 operator*(const v8& a, const v8& b) { return v8{a.lo * b.lo, a.hi * b.hi}; }
inline v8 operator*(const v8& a, double s) { return v8{a.lo * s, a.hi * s}; }
inline v8 operator*(double s, const v8& a) { return v8{s * a.lo, s * a.hi}; }
inline v4 vabs4(v4 v) { return v < 0.0 ? -v : v; }
inline v8 vabs(const v8& v) { return v8{vabs4(v.lo), vabs4(v.hi)}; }
inline v8 vmax(const v8& a, const v8& b) {
  return v8{a.lo > b.lo ? a.lo : b.lo, a.hi > b.hi ? a.hi : b.hi};
}
#endif
}  // namespace simd

// One problem (W = 1): the O(n³) steps of the factorisation vectorised within the problem,
// 8 rows (or right-hand sides) per v8 (one AVX-512 vector, or two AVX2 ones), in column-major copies padded to a
// multiple of 8, so that every inner step is a broadcast and independent vector FMAs.
namespace single {

using simd::v8;
#define SV(ptr) (*reinterpret_cast<v8*>(ptr))

inline int pad8(int n) { return (n + 7) & ~7; }

// out[i0 + 8r] = init[i0 + 8r] − Σ_{k<kn} X[k][i0 + 8r] · y[k·ystride] for R vectors r, with
// S sets of partial sums so that ≥ 8 FMA chains hide the FMA latency
template <int R>
inline void axpy_rows(double* out, const double* init, const double* X, int ld, const double* y,
                      int ystride, int kn, int i0) {
  constexpr int S = R == 1 ? 4 : (R <= 4 ? 2 : 1);
  v8 acc[S][R];
  for (int r = 0; r < R; ++r) {
    acc[0][r] = SV(const_cast<double*>(init) + i0 + 8 * r);
    for (int t = 1; t < S; ++t) acc[t][r] = v8{} * 0.0;
  }
  int k = 0;
  for (; k + S <= kn; k += S)
    for (int t = 0; t < S; ++t) {
      const double yk = y[(size_t)(k + t) * ystride];
      const double* Xk = X + (size_t)(k + t) * ld + i0;
      for (int r = 0; r < R; ++r) acc[t][r] -= SV(const_cast<double*>(Xk) + 8 * r) * yk;
    }
  for (; k < kn; ++k) {
    const double yk = y[(size_t)k * ystride];
    const double* Xk = X + (size_t)k * ld + i0;
    for (int r = 0; r < R; ++r) acc[0][r] -= SV(const_cast<double*>(Xk) + 8 * r) * yk;
  }
  for (int r = 0; r < R; ++r) {
    for (int t = 1; t < S; ++t) acc[0][r] += acc[t][r];
    SV(out + i0 + 8 * r) = acc[0][r];
  }
}

// out[i0 : ld) = init[i0 : ld) − Σ_{k<kn} X[k][i0 : ld) · y[k·ystride], 8 vectors at a time
inline void axpy_all(double* out, const double* init, const double* X, int ld, const double* y,
                     int ystride, int kn, int i0) {
  for (; i0 < ld; i0 += 64) {
    switch (std::min(8, (ld - i0) / 8)) {
      case 8: axpy_rows<8>(out, init, X, ld, y, ystride, kn, i0); break;
      case 7: axpy_rows<7>(out, init, X, ld, y, ystride, kn, i0); break;
      case 6: axpy_rows<6>(out, init, X, ld, y, ystride, kn, i0); break;
      case 5: axpy_rows<5>(out, init, X, ld, y, ystride, kn, i0); break;
      case 4: axpy_rows<4>(out, init, X, ld, y, ystride, kn, i0); break;
      case 3: axpy_rows<3>(out, init, X, ld, y, ystride, kn, i0); break;
      case 2: axpy_rows<2>(out, init, X, ld, y, ystride, kn, i0); break;
      default: axpy_rows<1>(out, init, X, ld, y, ystride, kn, i0); break;
    }
  }
}

// size doubles of v, the first at a 64-byte boundary (so that no vector load splits a cache
// line); not cleared
inline double* aligned(std::vector<double>& v, size_t size) {
  if (v.size() < size + 8) v.resize(size + 8);
  const uintptr_t a = reinterpret_cast<uintptr_t>(v.data());
  return v.data() + ((64 - (a & 63)) & 63) / sizeof(double);
}

// The lower Cholesky factor L (n, n, row-major, zeros above) of the symmetric A (both
// triangles), its reciprocal pivots invd, and the smallest pivot (−inf and L all NaN where a
// pivot fails, as Kernel::cholesky). Left-looking by columns on the column-major copy Lc
// (columns padded to pad8(n)), returned for the column-oriented solves.
inline double* cholesky(const double* A, double* L, int n, double* min_piv, double* invd,
                        std::vector<double>& Ab, std::vector<double>& Lb) {
  const int ld = pad8(n);
  // no clearing: column j reads the columns k < j of Lc from row j & ~7 on, which column k
  // has written (rows below n: padding, zero in Ac); L's upper triangle is never read
  double* Ac = aligned(Ab, (size_t)n * ld);
  double* Lc = aligned(Lb, (size_t)n * ld);
  for (int j = 0; j < n; ++j) {  // column j of the symmetric A = its row j
    std::copy(A + (size_t)j * n, A + (size_t)(j + 1) * n, Ac + (size_t)j * ld);
    std::fill(Ac + (size_t)j * ld + n, Ac + (size_t)(j + 1) * ld, 0.0);
  }
  bool bad = false;
  double mp = std::numeric_limits<double>::infinity();
  for (int j = 0; j < n; ++j) {
    double* col = Lc + (size_t)j * ld;
    const int i0 = j & ~7;
    axpy_all(col, Ac + (size_t)j * ld, Lc, ld, Lc + j, ld, j, i0);
    for (int i = i0; i < j; ++i) col[i] = 0.0;
    const double d = col[j];
    bad = bad || !(d > 0.0);
    mp = std::min(mp, d);
    col[j] = std::sqrt(d);
    const double inv = 1.0 / col[j];
    invd[j] = inv;
    L[(size_t)j * n + j] = col[j];
    for (int i = j + 1; i < n; ++i) {
      col[i] *= inv;
      L[(size_t)i * n + j] = col[i];
    }
  }
  if (bad) std::fill(L, L + (size_t)n * n, std::numeric_limits<double>::quiet_NaN());
  *min_piv = bad ? -std::numeric_limits<double>::infinity() : mp;
  return Lc;
}

// Mᵀ (m, n) with rows L⁻¹ B_c for the rows B_c of B (m, n), and D = MᵀM (m, m): forward
// substitution with the m right-hand sides as the vector axis (X (n, pad8(m)) row-major).
inline double* trsm_gram(const double* L, const double* invd, const double* B, double* MT,
                         double* D, int n, int m, std::vector<double>& Bb, std::vector<double>& Xb,
                         std::vector<double>& rowb) {
  const int ld = pad8(m);
  double* Bt = aligned(Bb, (size_t)n * ld);
  double* X = aligned(Xb, (size_t)n * ld);  // every row written whole below
  for (int i = 0; i < n; ++i) std::fill(Bt + (size_t)i * ld + m, Bt + (size_t)(i + 1) * ld, 0.0);
  for (int c = 0; c < m; ++c)
    for (int i = 0; i < n; ++i) Bt[(size_t)i * ld + c] = B[(size_t)c * n + i];
  for (int i = 0; i < n; ++i) {
    double* Xi = X + (size_t)i * ld;
    axpy_all(Xi, Bt + (size_t)i * ld, X, ld, L + (size_t)i * n, 1, i, 0);
    const double d = invd[i];
    for (int c = 0; c < ld; ++c) Xi[c] *= d;
  }
  for (int c = 0; c < m; ++c)
    for (int i = 0; i < n; ++i) MT[(size_t)c * n + i] = X[(size_t)i * ld + c];
  // D_a· = Σ_i X_ia X_i·: row a as the vector over b (negated sums of axpy_all, negated back)
  double* row = aligned(rowb, 2 * (size_t)ld);
  std::fill(row + ld, row + 2 * ld, 0.0);
  for (int a = 0; a < m; ++a) {
    axpy_all(row, row + ld, X, ld, X + a, ld, n, 0);
    for (int b = 0; b < m; ++b) D[(size_t)a * m + b] = -row[b];
  }
  return X;
}

// max(cur, max_i |x_i|) over len entries, 4 vector maxima at a time
inline double max_abs(const double* x, int len, double cur) {
  v8 m[4] = {};
  int i = 0;
  for (; i + 32 <= len; i += 32)
    for (int t = 0; t < 4; ++t) {
      v8 v = SV(const_cast<double*>(x) + i + 8 * t);
      v = simd::vabs(v);
      m[t] = simd::vmax(m[t], v);
    }
  for (int t = 1; t < 4; ++t) m[0] = simd::vmax(m[0], m[t]);
  for (int e = 0; e < 8; ++e) cur = std::max(cur, m[0][e]);
  for (; i < len; ++i) cur = std::max(cur, std::abs(x[i]));
  return cur;
}

// max_i x_i over len ≥ 1 entries, 4 vector maxima at a time
inline double max_of(const double* x, int len) {
  double cur = x[0];
  int i = 0;
  if (len >= 32) {
    v8 m[4];
    for (int t = 0; t < 4; ++t) m[t] = SV(const_cast<double*>(x) + 8 * t);
    for (i = 32; i + 32 <= len; i += 32)
      for (int t = 0; t < 4; ++t) {
        const v8 v = SV(const_cast<double*>(x) + i + 8 * t);
        m[t] = simd::vmax(m[t], v);
      }
    for (int t = 1; t < 4; ++t) m[0] = simd::vmax(m[0], m[t]);
    for (int e = 0; e < 8; ++e) cur = std::max(cur, m[0][e]);
  }
  for (; i < len; ++i) cur = std::max(cur, x[i]);
  return cur;
}

// Σ_i a_i b_i over len entries, 4 vector partial sums
inline double dot(const double* a, const double* b, int len) {
  v8 acc[4] = {};
  int i = 0;
  for (; i + 32 <= len; i += 32)
    for (int t = 0; t < 4; ++t)
      acc[t] += SV(const_cast<double*>(a) + i + 8 * t) * SV(const_cast<double*>(b) + i + 8 * t);
  double sum = 0.0;
  for (; i + 8 <= len; i += 8) acc[0] += SV(const_cast<double*>(a) + i) * SV(const_cast<double*>(b) + i);
  for (int t = 1; t < 4; ++t) acc[0] += acc[t];
  for (int e = 0; e < 8; ++e) sum += acc[0][e];
  for (; i < len; ++i) sum += a[i] * b[i];
  return sum;
}

#undef SV
}  // namespace single
