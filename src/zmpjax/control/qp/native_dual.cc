// The "dual" QP backend (zmpjax/control/qp/dual.py) as one XLA FFI kernel, kLanes QPs per
// SIMD vector (8 with AVX-512, 4 with AVX2): backend "native" of zmpjax.control.qp (issues
// 14, 30).
//
//   min_x ½ xᵀPx + qᵀx  s.t.  Gx ≤ h,   P (n, n) SPD, G (p, n)
//
// The same algorithm, step for step, as dual.solve_factored(dual.factor(P, G), …): scaling,
// Cholesky of P, M = L⁻¹Gᵀ, D = MᵀM, the primal-dual active set (PDAS), the Mehrotra
// interior point on the dual for what PDAS left, one polishing step, the KKT check and the
// Farkas certificate. Each group of W = kLanes problems is copied into buffers with the
// problem index innermost ([row][col][lane]), so that every arithmetic line below is one
// W-wide vector operation and the lanes never branch apart: a loop runs until its slowest lane of
// the group is done, the others keep their values (what vmap does to dual.py's while loops,
// on W lanes instead of a tile's 32). A single problem (a batch of one: an unbatched MPC
// run) takes the same code with W = 1, except that its factorisation (namespace single)
// puts 8 rows or right-hand sides of the one problem in each v8 instead (one AVX-512
// vector, or two AVX2 halves: native_single.h). A lane's result does not depend on the
// other problems of its group (tests/test_qp.py), and the 4-lane build gives the 8-lane
// build's bits on the same problems (benchmarks/bench_native_isa.py, issue 30). No thread
// pool, no LAPACK: it runs on the calling thread (the XLA:CPU hang of NOTES cannot happen
// here).
//
// Compiled at first use by zmpjax/control/qp/native.py (g++ -O3 -march=native, safe because
// the library's name hashes the CPU's model and flags: a build is loaded only on its kind).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "native_single.h"  // namespace single: the one-problem factorisation
#include "xla/ffi/api/ffi.h"

namespace ffi = xla::ffi;

namespace {

// a lane-layout entry: W doubles (GCC ignores a vector_size that depends on a template
// parameter, hence the specialisations); W = 1 is one problem, a plain double
template <int W>
struct VecT;
template <>
struct VecT<8> {
  typedef double type __attribute__((vector_size(64), aligned(8)));
};
template <>
struct VecT<4> {
  typedef double type __attribute__((vector_size(32), aligned(8)));
};
template <>
struct VecT<1> {
  typedef double type;
};
// the lanes of a batch group: one AVX-512 vector of 8 doubles where the compiler targets
// AVX-512 (-march=native on a CPU that has it: native.py keys the library by the CPU, so it
// is never loaded on another kind), else one AVX2 vector of 4 (issue 30: 8 lanes as two
// halves spill the 8- and 16-accumulator blocks below, AVX2 has 16 vector registers)
#ifdef __AVX512F__
constexpr int kLanes = 8;
#else
constexpr int kLanes = 4;
#endif
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kConverged = 0, kIterationCap = 1, kInfeasible = 2, kNotConvex = 3;
constexpr double kFarkasTol = 1e-8;  // dual.FARKAS_TOL

#define V(ptr) (*reinterpret_cast<v8*>(ptr))
#define CV(ptr) (*reinterpret_cast<const v8*>(ptr))

#define LANES _Pragma("omp simd") for (int s = 0; s < W; ++s)


// The whole algorithm for W problems at a time: W = kLanes (one AVX-512 vector of 8, or
// one AVX2 vector of 4) for batches, W = 1 for a single problem (its O(n³) steps vectorised within the problem).
template <int W>
struct Kernel {
  typedef typename VecT<W>::type v8;

// Lower Cholesky factor of the SPD matrix A (n, n; lower triangle read), lane layout,
// left-looking (Crout), R = 8 rows at a time so that 8 independent sums hide the FMA
// latency. L gets zeros above the diagonal. min_piv[s]: smallest pivot L_kk², or -inf where
// the factorisation failed (a pivot ≤ 0 or NaN, as LAPACK potrf reports it); such a
// lane's L is all NaN, as jax.lax.linalg.cholesky gives.
template <int R>
static inline void crout_rows(const double* A, double* L, int n, int i, int j, const double* inv) {
  const double* Lj = L + (size_t)j * n * W;
  v8 acc[R];
  for (int r = 0; r < R; ++r) acc[r] = CV(A + ((size_t)(i + r) * n + j) * W);
  for (int k = 0; k < j; ++k) {
    const v8 x = CV(Lj + k * W);
    for (int r = 0; r < R; ++r) acc[r] -= CV(L + ((size_t)(i + r) * n + k) * W) * x;
  }
  const v8 iv = CV(inv);
  for (int r = 0; r < R; ++r) V(L + ((size_t)(i + r) * n + j) * W) = acc[r] * iv;
}

static void cholesky(const double* A, double* L, int n, double* min_piv, double* invd) {
  bool bad[W];
  double inv[W];
  LANES { min_piv[s] = kInf; bad[s] = false; }
  for (int j = 0; j < n; ++j) {
    double* Lj = L + (size_t)j * n * W;
    double d0[W], d1[W];
    LANES { d0[s] = A[((size_t)j * n + j) * W + s]; d1[s] = 0.0; }
    int k = 0;
    for (; k + 1 < j; k += 2)
      LANES {
        d0[s] -= Lj[k * W + s] * Lj[k * W + s];
        d1[s] -= Lj[(k + 1) * W + s] * Lj[(k + 1) * W + s];
      }
    for (; k < j; ++k) LANES d0[s] -= Lj[k * W + s] * Lj[k * W + s];
    LANES {
      const double dj = d0[s] + d1[s];
      bad[s] = bad[s] || !(dj > 0.0);
      min_piv[s] = std::min(min_piv[s], dj);
      Lj[j * W + s] = std::sqrt(dj);
      inv[s] = 1.0 / Lj[j * W + s];
      invd[j * W + s] = inv[s];
    }
    for (int c = j + 1; c < n; ++c) LANES Lj[c * W + s] = 0.0;
    int i = j + 1;
    for (; i + 7 < n; i += 8) crout_rows<8>(A, L, n, i, j, inv);
    for (; i + 3 < n; i += 4) crout_rows<4>(A, L, n, i, j, inv);
    for (; i < n; ++i) crout_rows<1>(A, L, n, i, j, inv);
  }
  bool any_bad = false;
  for (int s = 0; s < W; ++s) any_bad = any_bad || bad[s];
  if (any_bad)
    for (size_t e = 0; e < (size_t)n * n; ++e)
      for (int s = 0; s < W; ++s)
        if (bad[s]) L[e * W + s] = kNaN;
  LANES min_piv[s] = bad[s] ? -kInf : min_piv[s];
}

// X_c = L⁻¹ B_c for the m right-hand sides B_c (each an n-vector, rows of B (m, n)):
// blocks of RI rows × RC right-hand sides, so that each pair of loads (a row entry of L, an
// entry of X) feeds RI·RC/(RI + RC) independent FMAs; then the block's own triangle.
template <int RI, int RC>
static inline void trsm_block(const double* L, const double* invd, const double* B, double* X, int n,
                       int i0, int c0) {
  v8 acc[RI][RC];
  for (int a = 0; a < RI; ++a)
    for (int r = 0; r < RC; ++r) acc[a][r] = CV(B + ((size_t)(c0 + r) * n + i0 + a) * W);
  for (int k = 0; k < i0; ++k) {
    v8 x[RC];
    for (int r = 0; r < RC; ++r) x[r] = CV(X + ((size_t)(c0 + r) * n + k) * W);
    for (int a = 0; a < RI; ++a) {
      const v8 l = CV(L + ((size_t)(i0 + a) * n + k) * W);
      for (int r = 0; r < RC; ++r) acc[a][r] -= l * x[r];
    }
  }
  for (int a = 0; a < RI; ++a) {
    const int i = i0 + a;
    for (int b = 0; b < a; ++b) {
      const v8 l = CV(L + ((size_t)i * n + i0 + b) * W);
      for (int r = 0; r < RC; ++r) acc[a][r] -= l * CV(X + ((size_t)(c0 + r) * n + i0 + b) * W);
    }
    const v8 d = CV(invd + i * W);
    for (int r = 0; r < RC; ++r) {
      acc[a][r] *= d;
      V(X + ((size_t)(c0 + r) * n + i) * W) = acc[a][r];
    }
  }
}

template <int RC>
static inline void trsm_cols(const double* L, const double* invd, const double* B, double* X, int n,
                      int c0) {
  int i = 0;
  for (; i + 3 < n; i += 4) trsm_block<4, RC>(L, invd, B, X, n, i, c0);
  for (; i < n; ++i) trsm_block<1, RC>(L, invd, B, X, n, i, c0);
}

static void trsm(const double* L, const double* invd, const double* B, double* X, int n, int m) {
  int c = 0;
  for (; c + 3 < m; c += 4) trsm_cols<4>(L, invd, B, X, n, c);
  for (; c < m; ++c) trsm_cols<1>(L, invd, B, X, n, c);
}

// y = L⁻¹ b (forward substitution), b and y (n) may alias; two partial sums per row.
static void solve_lower(const double* L, const double* invd, const double* b, double* y, int n) {
  for (int i = 0; i < n; ++i) {
    const double* Li = L + (size_t)i * n * W;
    double a0[W], a1[W];
    LANES { a0[s] = b[i * W + s]; a1[s] = 0.0; }
    int k = 0;
    for (; k + 1 < i; k += 2)
      LANES {
        a0[s] -= Li[k * W + s] * y[k * W + s];
        a1[s] -= Li[(k + 1) * W + s] * y[(k + 1) * W + s];
      }
    for (; k < i; ++k) LANES a0[s] -= Li[k * W + s] * y[k * W + s];
    LANES y[i * W + s] = (a0[s] + a1[s]) * invd[i * W + s];
  }
}

// y = L⁻ᵀ b (backward substitution on Lᵀ), b and y (n) may alias: column-oriented, the
// updates of every row below run as independent vector operations.
static void solve_upper_t(const double* L, const double* invd, const double* b, double* y, int n) {
  for (int i = 0; i < n; ++i) LANES y[i * W + s] = b[i * W + s];
  for (int i = n - 1; i >= 0; --i) {
    const double* Li = L + (size_t)i * n * W;
    LANES y[i * W + s] *= invd[i * W + s];
    for (int k = 0; k < i; ++k) LANES y[k * W + s] -= Li[k * W + s] * y[i * W + s];
  }
}

// y = A x for a (p, p) A stored in full, 8 rows at a time.
template <int R>
static inline void gemv_rows(const double* A, const double* x, double* y, int p, int a) {
  v8 acc[R] = {};
  for (int b = 0; b < p; ++b) {
    const v8 xb = CV(x + b * W);
    for (int r = 0; r < R; ++r) acc[r] += CV(A + ((size_t)(a + r) * p + b) * W) * xb;
  }
  for (int r = 0; r < R; ++r) V(y + (a + r) * W) = acc[r];
}

static void symv(const double* A, const double* x, double* y, int p) {
  int a = 0;
  for (; a + 7 < p; a += 8) gemv_rows<8>(A, x, y, p, a);
  for (; a + 3 < p; a += 4) gemv_rows<4>(A, x, y, p, a);
  for (; a < p; ++a) gemv_rows<1>(A, x, y, p, a);
}

// D = Mᵀ M from the rows of Mᵀ (p, n): D_ab = Σ_i Mᵀ_ai Mᵀ_bi in blocks of 4 × 4 entries
// (8 loads for 16 FMAs), the blocks on and below the diagonal, then mirrored.
template <int RA, int RB>
static inline void gram_block(const double* MT, double* D, int n, int p, int a0, int b0) {
  v8 acc[RA][RB] = {};
  for (int i = 0; i < n; ++i) {
    v8 mb[RB];
    for (int r = 0; r < RB; ++r) mb[r] = CV(MT + ((size_t)(b0 + r) * n + i) * W);
    for (int a = 0; a < RA; ++a) {
      const v8 m = CV(MT + ((size_t)(a0 + a) * n + i) * W);
      for (int r = 0; r < RB; ++r) acc[a][r] += m * mb[r];
    }
  }
  for (int a = 0; a < RA; ++a)
    for (int r = 0; r < RB; ++r) V(D + ((size_t)(a0 + a) * p + b0 + r) * W) = acc[a][r];
}

template <int RA>
static inline void gram_rows(const double* MT, double* D, int n, int p, int a0) {
  int b = 0;  // columns up to the block's last row (past the diagonal: mirrored over below)
  for (; b < a0 + RA && b + 3 < p; b += 4) gram_block<RA, 4>(MT, D, n, p, a0, b);
  for (; b < a0 + RA; ++b) gram_block<RA, 1>(MT, D, n, p, a0, b);
}

static void gram(const double* MT, double* D, int n, int p) {
  int a = 0;
  for (; a + 3 < p; a += 4) gram_rows<4>(MT, D, n, p, a);
  for (; a < p; ++a) gram_rows<1>(MT, D, n, p, a);
  // symmetric to the last bit, as LAPACK's lower-triangle reads assume
  for (int a = 0; a < p; ++a)
    for (int b = 0; b < a; ++b)
      LANES D[((size_t)b * p + a) * W + s] = D[((size_t)a * p + b) * W + s];
}

// The workspace of one group: the dual of dual.py (_Dual / Factor), lane layout.
struct Group {
  int n = 0, p = 0;
  std::vector<double> P, G, L, MT, D, K, Lk, q, h, w, d, rn, Linv, Lkinv;
  std::vector<int> idx;
  std::vector<double> s1, s2, s3, s4;  // W = 1: the column-major copies of single::
  std::vector<double> lam, sl, act, lam1, lam3, lam_ip, s_ip, tmp, tmp2, dl_a, ds_a, dl, ds, r;
  double sP[W], maxD[W];
  bool convex[W];
  void resize(int n_, int p_) {
    n = n_;
    p = p_;
    for (auto* v : {&P, &L}) v->assign((size_t)n * n * W, 0.0);
    for (auto* v : {&G, &MT}) v->assign((size_t)p * n * W, 0.0);
    for (auto* v : {&D, &K, &Lk}) v->assign((size_t)p * p * W, 0.0);
    for (auto* v : {&q, &w, &tmp2, &Linv}) v->assign((size_t)n * W, 0.0);
    for (auto* v : {&h, &d, &rn, &Lkinv, &lam, &sl, &act, &lam1, &lam3, &lam_ip, &s_ip, &tmp, &dl_a,
                    &ds_a, &dl, &ds, &r})
      v->assign((size_t)p * W, 0.0);
    idx.assign((size_t)p * W, 0);
  }
};

// dual.factor and dual._dual: scale P by 1/max|P| and the rows of G, h to unit norm, then
// L, Mᵀ = (L⁻¹Gᵀ)ᵀ, D = MᵀM, w = L⁻¹q·sP, d = h/‖G_i‖ + Mᵀw.
static void factor(Group& g) {
  if constexpr (W == 1) {
    factor_one(g);
    return;
  }
  const int n = g.n, p = g.p;
  // max|P| over the lower triangle, all that the Cholesky reads (dual.py: over all of P,
  // the same for the symmetric P of every caller)
  double mx[W];
  LANES mx[s] = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) LANES mx[s] = std::max(mx[s], std::abs(g.P[((size_t)i * n + j) * W + s]));
  LANES g.sP[s] = 1.0 / mx[s];
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) LANES g.P[((size_t)i * n + j) * W + s] *= g.sP[s];
  for (int c = 0; c < p; ++c) {
    double* Gc = &g.G[(size_t)c * n * W];
    double acc[W];
    LANES acc[s] = 0.0;
    for (int i = 0; i < n; ++i) LANES acc[s] += Gc[i * W + s] * Gc[i * W + s];
    LANES {
      const double nr = std::sqrt(acc[s]);
      g.rn[c * W + s] = nr > 0.0 ? nr : 1.0;
    }
    double inv[W];
    LANES inv[s] = 1.0 / g.rn[c * W + s];
    for (int i = 0; i < n; ++i) LANES Gc[i * W + s] *= inv[s];
  }
  double mp[W];
  cholesky(g.P.data(), g.L.data(), n, mp, g.Linv.data());
  trsm(g.L.data(), g.Linv.data(), g.G.data(), g.MT.data(), n, p);
  gram(g.MT.data(), g.D.data(), n, p);
  // every entry of L enters its row's pivot, so a non-finite L has made a pivot fail
  // (mp = -inf): the pivot test is dual.py's `min_pivot > 1e-14 & all(isfinite(L))`
  LANES g.convex[s] = mp[s] > 1e-14;
  LANES g.maxD[s] = -kInf;
  for (size_t e = 0; e < (size_t)p * p; ++e) LANES g.maxD[s] = std::max(g.maxD[s], g.D[e * W + s]);
  for (int i = 0; i < n; ++i) LANES g.tmp2[i * W + s] = g.q[i * W + s] * g.sP[s];
  solve_lower(g.L.data(), g.Linv.data(), g.tmp2.data(), g.w.data(), n);
  for (int c = 0; c < p; ++c) {
    const double* Mc = &g.MT[(size_t)c * n * W];
    double acc[W];
    LANES acc[s] = 0.0;
    for (int i = 0; i < n; ++i) LANES acc[s] += Mc[i * W + s] * g.w[i * W + s];
    LANES g.d[c * W + s] = g.h[c * W + s] / g.rn[c * W + s] + acc[s];
  }
}

// factor for W = 1, the same steps with single::'s vectorised kernels: the O(n²) scans and
// dot products as 4 independent vector chains, the solve with L column-oriented.
static void factor_one(Group& g) {
  const int n = g.n, p = g.p, ld = single::pad8(n);
  // P holds both triangles here (to_lanes_lower mirrors for W = 1): max|P| as dual.py
  g.sP[0] = 1.0 / single::max_abs(g.P.data(), n * n, 0.0);
  for (int e = 0; e < n * n; ++e) g.P[e] *= g.sP[0];
  for (int c = 0; c < p; ++c) {
    double* Gc = &g.G[(size_t)c * n];
    const double nr = std::sqrt(single::dot(Gc, Gc, n));
    g.rn[c] = nr > 0.0 ? nr : 1.0;
    const double inv = 1.0 / g.rn[c];
    for (int i = 0; i < n; ++i) Gc[i] *= inv;
  }
  double mp[1];
  const double* Lc = single::cholesky(g.P.data(), g.L.data(), n, mp, g.Linv.data(), g.s1, g.s2);
  g.convex[0] = mp[0] > 1e-14;  // as in factor
  const double* X = single::trsm_gram(g.L.data(), g.Linv.data(), g.G.data(), g.MT.data(),
                                      g.D.data(), n, p, g.s1, g.s3, g.s4);
  g.maxD[0] = single::max_of(g.D.data(), p * p);
  // w = L⁻¹ q sP by the columns of L (Lc column-major, columns padded to ld)
  const int lp = single::pad8(p);
  double* b = single::aligned(g.s4, (size_t)ld + lp);
  for (int i = 0; i < n; ++i) b[i] = g.q[i] * g.sP[0];
  for (int k = 0; k < n; ++k) {
    const double yk = b[k] * g.Linv[k];
    g.w[k] = yk;
    const double* Lk = Lc + (size_t)k * ld;
    for (int i = k + 1; i < n; ++i) b[i] -= Lk[i] * yk;
  }
  // d = h / ‖G_i‖ + Mᵀ w (X = Mᵀ transposed, (n, lp))
  double* md = b + ld;
  std::fill(md, md + lp, 0.0);
  single::axpy_all(md, md, X, lp, g.w.data(), 1, n, 0);  // −Mᵀw
  for (int c = 0; c < p; ++c) g.d[c] = g.h[c] / g.rn[c] - md[c];
}

// dual._active_set_step on the active set act (1/0): λ into lam, slack s = Dλ + d into sl,
// ok[s] whether the KKT conditions hold (dual._kkt_ok) and K_𝒜𝒜 is well conditioned.
// dual.py factorises the whole p × p matrix K = [D_𝒜𝒜 on 𝒜, identity elsewhere]; its
// identity rows add exact zeros to every sum, so factorising only D_𝒜𝒜 — each lane's active
// rows gathered to the front (idx), the lanes with fewer padded by identity rows — gives
// the same numbers at (m/p)³ of the cost, m the group's largest active set.
static void active_set_step(Group& g, const double* act, double tol, bool* ok) {
  const int p = g.p;
  int cnt[W];
  int m = 0;
  for (int s = 0; s < W; ++s) {
    cnt[s] = 0;
    for (int a = 0; a < p; ++a)
      if (act[a * W + s] > 0.0) g.idx[cnt[s]++ * W + s] = a;
    m = std::max(m, cnt[s]);
  }
  for (int i = 0; i < m; ++i)
    for (int j = 0; j <= i; ++j)
      for (int s = 0; s < W; ++s)
        g.K[((size_t)i * m + j) * W + s] =
            i < cnt[s] ? g.D[((size_t)g.idx[i * W + s] * p + g.idx[j * W + s]) * W + s]
                       : (i == j ? 1.0 : 0.0);
  double mp[W];
  cholesky(g.K.data(), g.Lk.data(), m, mp, g.Lkinv.data());
  for (int i = 0; i < m; ++i)
    for (int s = 0; s < W; ++s) g.tmp[i * W + s] = i < cnt[s] ? -g.d[g.idx[i * W + s] * W + s] : 0.0;
  solve_lower(g.Lk.data(), g.Lkinv.data(), g.tmp.data(), g.tmp.data(), m);
  solve_upper_t(g.Lk.data(), g.Lkinv.data(), g.tmp.data(), g.tmp.data(), m);
  for (int a = 0; a < p; ++a) LANES g.lam[a * W + s] = 0.0;
  for (int s = 0; s < W; ++s) {
    for (int i = 0; i < cnt[s]; ++i) g.lam[g.idx[i * W + s] * W + s] = g.tmp[i * W + s];
    if (cnt[s] < p) mp[s] = std::min(mp[s], 1.0);  // the identity rows' pivots
  }
  symv(g.D.data(), g.lam.data(), g.sl.data(), p);
  for (int a = 0; a < p; ++a) LANES g.sl[a * W + s] += g.d[a * W + s];
  double lmax[W];
  bool good[W];
  LANES { lmax[s] = 0.0; good[s] = true; }
  for (int a = 0; a < p; ++a) LANES lmax[s] = std::max(lmax[s], std::abs(g.lam[a * W + s]));
  for (int a = 0; a < p; ++a)
    LANES {
      const double l = g.lam[a * W + s], sv = g.sl[a * W + s];
      const double lam_tol = tol * std::max(1.0, lmax[s]);
      bool e = l >= -lam_tol && sv >= -tol;
      e = e && (act[a * W + s] > 0.0 ? std::abs(sv) <= tol : std::abs(l) <= lam_tol);
      e = e && std::isfinite(l) && std::isfinite(sv);
      good[s] = good[s] && e;
    }
  LANES ok[s] = good[s] && (mp[s] > 1e-13 * std::max(1.0, g.maxD[s]));
}

// dual._pdas: active-set steps from act until the KKT check passes, at most iters; lanes
// with ok[s] already set keep lam_io. On return lam_io = max(λ, 0), k[s] += steps.
static void pdas(Group& g, double* act, double tol, int iters, double* lam_io, bool* ok, int* k) {
  const int p = g.p;
  int steps[W];
  LANES steps[s] = 0;
  for (;;) {
    bool run[W], any = false;
    for (int s = 0; s < W; ++s) {
      run[s] = !ok[s] && steps[s] < iters;
      any = any || run[s];
    }
    if (!any) break;
    bool ok_new[W];
    active_set_step(g, act, tol, ok_new);
    for (int a = 0; a < p; ++a)
      LANES {
        if (run[s]) {
          lam_io[a * W + s] = g.lam[a * W + s];
          act[a * W + s] = (g.lam[a * W + s] - g.sl[a * W + s] > 0.0) ? 1.0 : 0.0;
        }
      }
    LANES {
      if (run[s]) {
        ok[s] = ok_new[s];
        steps[s] += 1;
      }
    }
  }
  for (int a = 0; a < p; ++a) LANES lam_io[a * W + s] = std::max(lam_io[a * W + s], 0.0);
  LANES k[s] += steps[s];
}

// min over i with dv_i < 0 of −v_i/dv_i (inf if none): dual._interior_point's step_to_boundary.
static void step_to_boundary(const double* v, const double* dv, int p, double* out) {
  LANES out[s] = kInf;
  for (int a = 0; a < p; ++a)
    LANES {
      const double x = dv[a * W + s];
      out[s] = x < 0.0 ? std::min(out[s], -v[a * W + s] / x) : out[s];
    }
}

// Farkas certificate of dual._interior_point.farkas on λ = lam.
static void farkas(Group& g, const double* lam, bool* out) {
  const int n = g.n, p = g.p;
  double vmax[W];
  LANES vmax[s] = -kInf;
  for (int a = 0; a < p; ++a) LANES vmax[s] = std::max(vmax[s], lam[a * W + s]);
  // Mv (n) = Σ_c Mᵀ[c] v_c; Gᵀv = L Mv; hᵀv = dᵀv − wᵀMv
  std::vector<double>& Mv = g.tmp2;
  for (int i = 0; i < n; ++i) LANES Mv[i * W + s] = 0.0;
  double dv[W];
  LANES dv[s] = 0.0;
  for (int c = 0; c < p; ++c) {
    const double* Mc = &g.MT[(size_t)c * n * W];
    double v[W];
    LANES {
      v[s] = lam[c * W + s] / vmax[s];
      dv[s] += g.d[c * W + s] * v[s];
    }
    for (int i = 0; i < n; ++i) LANES Mv[i * W + s] += Mc[i * W + s] * v[s];
  }
  double gmax[W], wm[W];
  LANES { gmax[s] = 0.0; wm[s] = 0.0; }
  for (int i = 0; i < n; ++i) {
    const double* Li = &g.L[(size_t)i * n * W];
    double acc[W];
    LANES acc[s] = 0.0;
    for (int k = 0; k <= i; ++k) LANES acc[s] += Li[k * W + s] * Mv[k * W + s];
    LANES {
      // NaN must fail the test (max in JAX propagates NaN): keep it
      gmax[s] = std::isnan(acc[s]) || std::isnan(gmax[s]) ? kNaN : std::max(gmax[s], std::abs(acc[s]));
      wm[s] += g.w[i * W + s] * Mv[i * W + s];
    }
  }
  LANES {
    const double htv = dv[s] - wm[s];
    out[s] = (gmax[s] <= kFarkasTol) && (htv < -kFarkasTol);
  }
}

// dual._interior_point for the lanes with flag[s] == 0; returns λ, s, k, flag in place.
static void interior_point(Group& g, double tol, int max_iter, int* flag, int* kk) {
  const int p = g.p;
  double* lam = g.lam_ip.data();
  double* sv = g.s_ip.data();
  symv(g.D.data(), std::vector<double>(p * W, 1.0).data(), g.tmp.data(), p);
  for (int a = 0; a < p; ++a)
    LANES {
      lam[a * W + s] = 1.0;
      sv[a * W + s] = std::max(g.d[a * W + s] + g.tmp[a * W + s], 1.0);
    }
  double dmax[W];
  LANES { dmax[s] = 0.0; kk[s] = 0; }
  for (int a = 0; a < p; ++a) LANES dmax[s] = std::max(dmax[s], std::abs(g.d[a * W + s]));
  std::vector<double> old(p * W), lam_n(p * W), s_n(p * W);
  auto direction = [&](const double* r, const double* extra, double* dl, double* ds) {
    for (int a = 0; a < p; ++a)
      LANES g.tmp[a * W + s] = -r[a * W + s] - sv[a * W + s] + extra[a * W + s] / lam[a * W + s];
    solve_lower(g.Lk.data(), g.Lkinv.data(), g.tmp.data(), g.tmp.data(), p);
    solve_upper_t(g.Lk.data(), g.Lkinv.data(), g.tmp.data(), dl, p);
    symv(g.D.data(), dl, ds, p);
    for (int a = 0; a < p; ++a) LANES ds[a * W + s] += r[a * W + s];
  };
  std::vector<double> zero(p * W, 0.0), extra(p * W);
  for (;;) {
    bool run[W], any = false;
    for (int s = 0; s < W; ++s) {
      run[s] = flag[s] == 0 && kk[s] < max_iter;
      any = any || run[s];
    }
    if (!any) break;
    double* r = g.r.data();
    symv(g.D.data(), lam, r, p);
    double mu[W];
    LANES mu[s] = 0.0;
    for (int a = 0; a < p; ++a)
      LANES {
        r[a * W + s] += g.d[a * W + s] - sv[a * W + s];
        mu[s] += lam[a * W + s] * sv[a * W + s];
      }
    LANES mu[s] /= p;
    for (int a = 0; a < p; ++a)
      for (int b = 0; b <= a; ++b)
        LANES {
          double v = g.D[((size_t)a * p + b) * W + s];
          if (a == b) v += sv[a * W + s] / lam[a * W + s];
          g.K[((size_t)a * p + b) * W + s] = v;
        }
    double mp[W];
    cholesky(g.K.data(), g.Lk.data(), p, mp, g.Lkinv.data());
    direction(r, zero.data(), g.dl_a.data(), g.ds_a.data());
    double t1[W], t2[W], a_aff[W], mu_aff[W], alpha[W];
    step_to_boundary(lam, g.dl_a.data(), p, t1);
    step_to_boundary(sv, g.ds_a.data(), p, t2);
    LANES { a_aff[s] = std::min(1.0, std::min(t1[s], t2[s])); mu_aff[s] = 0.0; }
    for (int a = 0; a < p; ++a)
      LANES mu_aff[s] += (lam[a * W + s] + a_aff[s] * g.dl_a[a * W + s]) *
                         (sv[a * W + s] + a_aff[s] * g.ds_a[a * W + s]);
    double sm[W];
    LANES {
      mu_aff[s] /= p;
      const double ratio = mu_aff[s] / mu[s];
      sm[s] = ratio * ratio * ratio * mu[s];
    }
    for (int a = 0; a < p; ++a)
      LANES extra[a * W + s] = sm[s] - g.dl_a[a * W + s] * g.ds_a[a * W + s];
    direction(r, extra.data(), g.dl.data(), g.ds.data());
    step_to_boundary(lam, g.dl.data(), p, t1);
    step_to_boundary(sv, g.ds.data(), p, t2);
    LANES alpha[s] = std::min(1.0, 0.99 * std::min(t1[s], t2[s]));
    for (int a = 0; a < p; ++a)
      LANES {
        lam_n[a * W + s] = lam[a * W + s] + alpha[s] * g.dl[a * W + s];
        s_n[a * W + s] = sv[a * W + s] + alpha[s] * g.ds[a * W + s];
      }
    symv(g.D.data(), lam_n.data(), r, p);
    double rmax[W], gap[W];
    bool fin[W];
    LANES { rmax[s] = 0.0; gap[s] = 0.0; fin[s] = true; }
    for (int a = 0; a < p; ++a)
      LANES {
        const double ra = r[a * W + s] + g.d[a * W + s] - s_n[a * W + s];
        rmax[s] = std::isnan(ra) || std::isnan(rmax[s]) ? kNaN : std::max(rmax[s], std::abs(ra));
        gap[s] += lam_n[a * W + s] * s_n[a * W + s];
        fin[s] = fin[s] && std::isfinite(lam_n[a * W + s]) && std::isfinite(s_n[a * W + s]);
      }
    bool f_new[W], f_old[W];
    farkas(g, lam_n.data(), f_new);
    farkas(g, lam, f_old);
    LANES {
      if (run[s]) {
        const bool done = rmax[s] <= tol * (1.0 + dmax[s]) && gap[s] / p <= 1e-3 * tol;
        const bool bad = !fin[s];
        const bool infeasible = f_new[s] || (bad && f_old[s]);
        flag[s] = done ? 1 : (infeasible ? 2 : (bad ? 3 : 0));
        kk[s] += 1;
      }
    }
    for (int a = 0; a < p; ++a)
      LANES {
        if (run[s]) {
          lam[a * W + s] = lam_n[a * W + s];
          sv[a * W + s] = s_n[a * W + s];
        }
      }
  }
}

// dual.solve_factored(dual.factor(P, G), q, h, lam0, …) on one group; writes the outputs of
// lanes [0, w) at problem b0.
static void solve_group(Group& g, const double* lam0, double tol, int max_iter, int pdas_iter,
                 double* x_out, double* lam_out, int32_t* status_out, int32_t* iter_out,
                 int64_t b0, int w) {
  const int n = g.n, p = g.p;
  factor(g);
  // warm start: the previous λ's positive entries if any, else the rows −P⁻¹q violates
  bool any_pos[W];
  LANES any_pos[s] = false;
  for (int a = 0; a < p; ++a) LANES any_pos[s] = any_pos[s] || lam0[a * W + s] > 0.0;
  std::vector<double>& act = g.act;
  for (int a = 0; a < p; ++a)
    LANES act[a * W + s] = (any_pos[s] ? lam0[a * W + s] > 0.0 : g.d[a * W + s] < 0.0) ? 1.0 : 0.0;
  bool ok1[W], skip[W];
  int k1[W], k2[W], k3[W], flag[W];
  LANES { skip[s] = !g.convex[s]; ok1[s] = skip[s]; k1[s] = 0; k3[s] = 0; }
  for (int a = 0; a < p; ++a) LANES g.lam1[a * W + s] = 0.0;
  pdas(g, act.data(), tol, pdas_iter, g.lam1.data(), ok1, k1);
  LANES { ok1[s] = ok1[s] && g.convex[s]; flag[s] = (ok1[s] || skip[s]) ? 1 : 0; }
  bool any_ip = false;
  for (int s = 0; s < W; ++s) any_ip = any_ip || flag[s] == 0;
  if (any_ip) {
    interior_point(g, tol, max_iter, flag, k2);
  } else {
    LANES k2[s] = 0;
    for (int a = 0; a < p * W; ++a) g.lam_ip[a] = g.s_ip[a] = 1.0;
  }
  bool pre[W], ok3[W];
  LANES { pre[s] = ok1[s] || skip[s] || flag[s] != 1; ok3[s] = pre[s]; }
  for (int a = 0; a < p; ++a) {
    LANES {
      act[a * W + s] = g.lam_ip[a * W + s] > g.s_ip[a * W + s] ? 1.0 : 0.0;
      g.lam3[a * W + s] = g.lam1[a * W + s];
    }
  }
  pdas(g, act.data(), tol, 1, g.lam3.data(), ok3, k3);
  int status[W];
  LANES {
    const bool polished = ok3[s] && !pre[s];
    const bool ip_done = flag[s] == 1 && !ok1[s];
    status[s] = (ok1[s] || polished || ip_done) ? kConverged
                                                : (flag[s] == 2 ? kInfeasible : kIterationCap);
    status[s] = g.convex[s] ? status[s] : kNotConvex;
  }
  for (int a = 0; a < p; ++a)
    LANES {
      const bool polished = ok3[s] && !pre[s];
      const bool ip_done = flag[s] == 1 && !ok1[s];
      g.lam[a * W + s] = (ok1[s] || polished) ? g.lam3[a * W + s]
                         : ip_done ? std::max(g.lam_ip[a * W + s], 0.0)
                                   : g.lam1[a * W + s];
    }
  // x = −L⁻ᵀ(w + Mλ)
  for (int i = 0; i < n; ++i) LANES g.tmp2[i * W + s] = g.w[i * W + s];
  for (int c = 0; c < p; ++c) {
    const double* Mc = &g.MT[(size_t)c * n * W];
    for (int i = 0; i < n; ++i) LANES g.tmp2[i * W + s] += Mc[i * W + s] * g.lam[c * W + s];
  }
  solve_upper_t(g.L.data(), g.Linv.data(), g.tmp2.data(), g.tmp2.data(), n);
  for (int s = 0; s < w; ++s) {
    const int64_t b = b0 + s;
    for (int i = 0; i < n; ++i)
      x_out[b * n + i] = status[s] == kConverged ? -g.tmp2[i * W + s] : kNaN;
    for (int a = 0; a < p; ++a)
      lam_out[b * p + a] = g.lam[a * W + s] / (g.rn[a * W + s] * g.sP[s]);
    status_out[b] = status[s];
    iter_out[b] = k1[s] + k2[s] + k3[s];
  }
}

// Copy lanes [b0, b0 + w) of a (B, rows, cols) array into lane layout (padding lanes repeat
// the group's first problem, so they stay well posed).
static void to_lanes(const double* src, double* dst, size_t size, int64_t b0, int w) {
  const double* rows[W];
  for (int s = 0; s < W; ++s) rows[s] = src + (b0 + (s < w ? s : 0)) * size;
  for (size_t e = 0; e < size; ++e)
    for (int s = 0; s < W; ++s) dst[e * W + s] = rows[s][e];
}

// The lower triangle of lanes [b0, b0 + w) of a (B, n, n) array into lane layout.
static void to_lanes_lower(const double* src, double* dst, int n, int64_t b0, int w) {
  if constexpr (W == 1) {  // the lower triangle, mirrored: factor_one reads rows as columns
    const double* m = src + b0 * (size_t)n * n;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) dst[(size_t)i * n + j] = dst[(size_t)j * n + i] = m[(size_t)i * n + j];
    return;
  }
  const double* m[W];
  for (int s = 0; s < W; ++s) m[s] = src + (b0 + (s < w ? s : 0)) * (size_t)n * n;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j <= i; ++j) {
      const size_t e = (size_t)i * n + j;
      for (int s = 0; s < W; ++s) dst[e * W + s] = m[s][e];
    }
}

};  // struct Kernel

// Groups of W problems through Kernel<W>.
template <int W>
void solve_all(ffi::Buffer<ffi::F64>& P, ffi::Buffer<ffi::F64>& q, ffi::Buffer<ffi::F64>& G,
               ffi::Buffer<ffi::F64>& h, ffi::Buffer<ffi::F64>& lam0, double tol,
               int64_t max_iter, int64_t pdas_iter, ffi::ResultBuffer<ffi::F64>& x,
               ffi::ResultBuffer<ffi::F64>& lam, ffi::ResultBuffer<ffi::S32>& status,
               ffi::ResultBuffer<ffi::S32>& iters, int n, int p, int64_t B) {
  using K = Kernel<W>;
  thread_local typename K::Group g;
  thread_local std::vector<double> l0;
  if (g.n != n || g.p != p || g.P.empty()) g.resize(n, p);
  l0.resize((size_t)p * W);
  for (int64_t b0 = 0; b0 < B; b0 += W) {
    const int w = (int)std::min<int64_t>(W, B - b0);
    K::to_lanes_lower(P.typed_data(), g.P.data(), n, b0, w);
    K::to_lanes(G.typed_data(), g.G.data(), (size_t)p * n, b0, w);
    K::to_lanes(q.typed_data(), g.q.data(), (size_t)n, b0, w);
    K::to_lanes(h.typed_data(), g.h.data(), (size_t)p, b0, w);
    K::to_lanes(lam0.typed_data(), l0.data(), (size_t)p, b0, w);
    K::solve_group(g, l0.data(), tol, (int)max_iter, (int)pdas_iter, x->typed_data(),
                   lam->typed_data(), status->typed_data(), iters->typed_data(), b0, w);
  }
}

ffi::Error DualQP(ffi::Buffer<ffi::F64> P, ffi::Buffer<ffi::F64> q, ffi::Buffer<ffi::F64> G,
                  ffi::Buffer<ffi::F64> h, ffi::Buffer<ffi::F64> lam0, double tol,
                  int64_t max_iter, int64_t pdas_iter, ffi::ResultBuffer<ffi::F64> x,
                  ffi::ResultBuffer<ffi::F64> lam, ffi::ResultBuffer<ffi::S32> status,
                  ffi::ResultBuffer<ffi::S32> iters) {
  const auto pd = P.dimensions();
  const auto gd = G.dimensions();
  if (pd.size() < 2 || gd.size() < 2)
    return ffi::Error(ffi::ErrorCode::kInvalidArgument, "zmpjax_dual_qp: P and G must be matrices");
  const int n = (int)pd.back(), p = (int)gd[gd.size() - 2];
  const int64_t B = (int64_t)(P.element_count() / ((size_t)n * n));
  if ((int64_t)gd.back() != n || (int64_t)(G.element_count() / ((size_t)p * n)) != B ||
      (int64_t)q.element_count() != B * n || (int64_t)h.element_count() != B * p ||
      (int64_t)lam0.element_count() != B * p)
    return ffi::Error(ffi::ErrorCode::kInvalidArgument, "zmpjax_dual_qp: inconsistent shapes");
  if (B == 1)  // one problem: W = 1, vectorised within it
    solve_all<1>(P, q, G, h, lam0, tol, max_iter, pdas_iter, x, lam, status, iters, n, p, B);
  else
    solve_all<kLanes>(P, q, G, h, lam0, tol, max_iter, pdas_iter, x, lam, status, iters, n, p, B);
  return ffi::Error::Success();
}

}  // namespace

XLA_FFI_DEFINE_HANDLER_SYMBOL(ZmpjaxDualQP, DualQP,
                              ffi::Ffi::Bind()
                                  .Arg<ffi::Buffer<ffi::F64>>()  // P (…, n, n)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // q (…, n)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // G (…, p, n)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // h (…, p)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // lam0 (…, p)
                                  .Attr<double>("tol")
                                  .Attr<int64_t>("max_iter")
                                  .Attr<int64_t>("pdas_iter")
                                  .Ret<ffi::Buffer<ffi::F64>>()   // x (…, n)
                                  .Ret<ffi::Buffer<ffi::F64>>()   // lam (…, p)
                                  .Ret<ffi::Buffer<ffi::S32>>()   // status (…)
                                  .Ret<ffi::Buffer<ffi::S32>>()); // iterations (…)
