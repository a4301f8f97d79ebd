// The four-link MPC's condensed QP from its linearisation, as one XLA FFI kernel: what
// zmpjax/control/mpc_qp.py computes after `linearise` — the zero-order hold (the matrix
// exponential of the augmented system), the terminal weight Q_N (the DARE by doubling,
// zmpjax/control/dare.py), the condensing (P, G) and the state- and reference-dependent q, h
// (thesis §3.2.3, eq. 3.15–3.23) — for the "native" MPC backend (issue 14).
//
// On XLA:CPU these are ~400 small operations per sample, each a kernel launch of
// 0.2–0.4 µs whatever its arithmetic (~130 µs per sample for one unbatched run); here they
// are ~40 k multiply-adds on one problem at a time, in cache. The state has 8 entries, so a
// row of an 8 × 8 matrix, or 8 columns of a wider one, is one v8: an AVX-512 vector, or two
// AVX2 ones where the CPU has no AVX-512 (simd::v8, qp/native_single.h; issue 30).
//
// The same mathematics as the Python (the tests compare the two to rounding, and the QP
// with SciPy's ZOH and DARE); the order of some sums differs: the free response and
// Ψ_m = A_d^m B_d are the plain recursion (the Python uses doublings, fewer kernels); the
// exponential uses the structure [[F, B h], [0, 0]] of the augmented matrix (every product
// is an 8 × 8 times an 8 × 13 block); the Gram of the condensed Hessian is formed on Ψ in
// reversed block order, so that its block Toeplitz suffix sums are row shifts.
//
// Compiled with native_dual.cc by zmpjax/control/qp/native.py.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "qp/native_single.h"
#include "xla/ffi/api/ffi.h"

namespace ffi = xla::ffi;

namespace {

constexpr int kDareDoublings = 12;  // mpc_qp.DARE_DOUBLINGS
constexpr double kDareTol = 1e-8;   // mpc_qp.DARE_TOL
constexpr int NX = 8, NU = 4;       // the four-link robot's state and input sizes

using simd::v8;  // one AVX-512 vector, or two AVX2 halves (qp/native_single.h)
using simd::vabs;
#define LD(p) (*reinterpret_cast<const v8*>(p))
#define ST(p) (*reinterpret_cast<v8*>(p))

struct M8 {  // an 8 × 8 matrix, one vector per row
  v8 r[8];
};

inline M8 load(const double* a, int lda) {
  M8 m;
  for (int i = 0; i < 8; ++i) m.r[i] = LD(a + (size_t)i * lda);
  return m;
}

inline M8 mul(const M8& A, const M8& B) {  // A B
  M8 C;
  for (int i = 0; i < 8; ++i) {
    v8 acc = B.r[0] * A.r[i][0];
    for (int l = 1; l < 8; ++l) acc += B.r[l] * A.r[i][l];
    C.r[i] = acc;
  }
  return C;
}

inline M8 tmul(const M8& A, const M8& B) {  // Aᵀ B
  M8 C;
  for (int i = 0; i < 8; ++i) {
    v8 acc = B.r[0] * A.r[0][i];
    for (int l = 1; l < 8; ++l) acc += B.r[l] * A.r[l][i];
    C.r[i] = acc;
  }
  return C;
}

inline M8 transpose(const M8& A) {
  M8 T;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) T.r[i][j] = A.r[j][i];
  return T;
}

inline M8 sym(const M8& X, const M8& D) {  // X + ½(D + Dᵀ)
  const M8 Dt = transpose(D);
  M8 S;
  for (int i = 0; i < 8; ++i) S.r[i] = X.r[i] + 0.5 * (D.r[i] + Dt.r[i]);
  return S;
}

inline double hmax(v8 v) {
  double m = v[0];
  for (int e = 1; e < 8; ++e) m = std::max(m, v[e]);
  return m;
}

// W⁻¹ X1, W⁻¹ X2 in place: Gaussian elimination with partial pivoting on [W | X1 | X2]
// (qp.linalg.gauss_solve: the first largest pivot, a zero pivot replaced by 1e-300).
inline void solve2(M8 W, M8& X1, M8& X2) {
  for (int k = 0; k < 8; ++k) {
    int p = k;
    double best = std::abs(W.r[k][k]);
    for (int i = k + 1; i < 8; ++i)
      if (std::abs(W.r[i][k]) > best) {
        best = std::abs(W.r[i][k]);
        p = i;
      }
    if (p != k) {
      std::swap(W.r[k], W.r[p]);
      std::swap(X1.r[k], X1.r[p]);
      std::swap(X2.r[k], X2.r[p]);
    }
    double piv = W.r[k][k];
    piv = piv == 0.0 ? 1e-300 : piv;
    const double inv = 1.0 / piv;
    W.r[k] *= inv;
    X1.r[k] *= inv;
    X2.r[k] *= inv;
    for (int i = 0; i < 8; ++i) {
      if (i == k) continue;
      const double f = W.r[i][k];
      W.r[i] -= f * W.r[k];
      X1.r[i] -= f * X1.r[k];
      X2.r[i] -= f * X2.r[k];
    }
  }
}

// The stabilising DARE solution of (A, B, diag(Qd), r I) by the structure-preserving
// doubling of dare.py, stopping after the first update under kDareTol (relative).
M8 dare(const M8& A, const double* B, const double* Qd, double r) {
  M8 Ak = A, Gk, Hk;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j) {
      double acc = 0.0;
      for (int b = 0; b < NU; ++b) acc += B[i * NU + b] * (B[j * NU + b] / r);
      Gk.r[i][j] = acc;
      Hk.r[i][j] = i == j ? Qd[i] : 0.0;
    }
  for (int it = 0; it < kDareDoublings; ++it) {
    M8 W = mul(Gk, Hk);
    for (int d = 0; d < 8; ++d) W.r[d][d] += 1.0;
    M8 WA = Ak, WG = Gk;
    solve2(W, WA, WG);                              // W⁻¹A_k, W⁻¹G_k
    const M8 H = sym(Hk, tmul(Ak, mul(Hk, WA)));    // H_k + A_kᵀ H_k W⁻¹A_k
    Gk = sym(Gk, mul(mul(Ak, WG), transpose(Ak)));  // G_k + A_k W⁻¹G_k A_kᵀ
    Ak = mul(Ak, WA);                               // A_k W⁻¹A_k
    v8 ch = vabs(H.r[0] - Hk.r[0]), hm = vabs(H.r[0]);
    for (int i = 1; i < 8; ++i) {
      const v8 c = vabs(H.r[i] - Hk.r[i]), a = vabs(H.r[i]);
      ch = simd::vmax(ch, c);
      hm = simd::vmax(hm, a);
    }
    Hk = H;
    if (!(hmax(ch) > kDareTol * hmax(hm))) break;  // dare.py: continue while change > tol
  }
  return Hk;
}

struct Top {  // the top 8 rows of a 13 × 13 [[F, B h], [0, α I]]: columns 0–7 and 8–15
  v8 lo[8], hi[8];
};

// top(X Y) + α_Y [0 | X_hi] for X, Y of the form above with X's bottom block zero: the
// product's top rows are X_F Y_top + X_(B h) α_Y I
inline Top prod(const Top& X, const Top& Y, double alpha_y) {
  Top C;
  for (int i = 0; i < 8; ++i) {
    v8 lo = Y.lo[0] * X.lo[i][0], hi = Y.hi[0] * X.lo[i][0];
    for (int l = 1; l < 8; ++l) {
      lo += Y.lo[l] * X.lo[i][l];
      hi += Y.hi[l] * X.lo[i][l];
    }
    C.lo[i] = lo;
    C.hi[i] = hi + alpha_y * X.hi[i];
  }
  return C;
}

// exp of M = [[F, B h], [0, 0]] (13 × 13, given by its top rows; bottom block zero) by
// scaling and squaring of the degree-16 Taylor polynomial in Paterson–Stockmeyer form in X⁴
// (qp.linalg.expm): every product is prod() above. Returns the top rows [Φ | Γ].
Top expm(const Top& M) {
  v8 col = vabs(M.lo[0]), colh = vabs(M.hi[0]);
  for (int i = 1; i < 8; ++i) {
    col += vabs(M.lo[i]);
    colh += vabs(M.hi[i]);
  }
  const double norm = std::max(hmax(col), hmax(colh));  // the 1-norm of the 13 × 13 matrix
  const double s = std::clamp(std::ceil(std::log2(std::max(norm, 1e-300) / 0.5)), 0.0, 30.0);
  const double scale = std::ldexp(1.0, -(int)s);
  Top X[5];
  for (int i = 0; i < 8; ++i) {
    X[0].lo[i] = v8{} * 0.0;
    X[0].lo[i][i] = 1.0;
    X[0].hi[i] = v8{} * 0.0;
    X[1].lo[i] = M.lo[i] * scale;
    X[1].hi[i] = M.hi[i] * scale;
  }
  for (int k = 2; k <= 4; ++k) X[k] = prod(X[k - 1], X[1], 0.0);  // X's bottom block is zero
  double coef[17];
  coef[0] = 1.0;
  for (int k = 1; k <= 16; ++k) coef[k] = coef[k - 1] / k;
  // E = chunk(4) = c16 I; then E ← chunk(j) + X⁴ E for j = 3 … 0, chunk(j) = Σ_{i<4} c_{4j+i} X^i
  Top E;
  for (int i = 0; i < 8; ++i) {
    E.lo[i] = coef[16] * X[0].lo[i];
    E.hi[i] = v8{} * 0.0;
  }
  double alpha = coef[16];  // E's bottom-right block is α I
  for (int j = 3; j >= 0; --j) {
    Top C = prod(X[4], E, alpha);
    for (int i = 0; i < 8; ++i)
      for (int d = 0; d < 4; ++d) {
        C.lo[i] += coef[4 * j + d] * X[d].lo[i];
        C.hi[i] += coef[4 * j + d] * X[d].hi[i];
      }
    E = C;
    alpha = coef[4 * j];
  }
  for (int k = 0; k < (int)s; ++k) E = prod(E, E, alpha);  // α = c0 = 1
  return E;
}

struct Work {
  std::vector<double> Zf, Wf, Y, Tq, U, buf;
};

using single::aligned;  // buffers at a 64-byte boundary (qp/native_single.h)

// out[0, nc·8) (+)= Σ_i s_i X_i[0, nc·8) over the 8 rows X_i (stride ld) of X
inline void rows_combination(double* out, const double* X, int ld, const double* s, int nc,
                             bool accumulate) {
  for (int c = 0; c < nc; ++c) {
    v8 acc = accumulate ? LD(out + 8 * c) : v8{} * 0.0;
    for (int i = 0; i < 8; ++i) acc += LD(X + (size_t)i * ld + 8 * c) * s[i];
    ST(out + 8 * c) = acc;
  }
}

// One problem. w: [ts, r, terminal code, hi·m_tot, lo·m_tot, g, Qd (8)].
void condense(const double* A, const double* Bm, const double* h, const double* S,
              const double* Tu, double c, const double* x0, const double* x_refs,
              const double* u_refs, const double* w, int N, double* P, double* q, double* G,
              double* hv, Work& k) {
  const double ts = w[0], r = w[1], hi_m = w[3], lo_m = w[4], g = w[5];
  const bool terminal_dare = w[2] == 0.0;
  const double* Qd = w + 6;
  // zero-order hold: exp of [[A, B, h·2^-k], 0] T_s, h scaled so that it does not set the
  // number of squarings (mpc_qp.discretise)
  double norm_a = 1.0 / ts, hsum = 0.0;
  for (int j = 0; j < NX; ++j) {
    double col = 0.0;
    for (int i = 0; i < NX; ++i) col += std::abs(A[i * NX + j]);
    norm_a = std::max(norm_a, col);
  }
  for (int i = 0; i < NX; ++i) hsum += std::abs(h[i]);
  const double kk = std::clamp(std::ceil(std::log2(hsum / norm_a)), 0.0, 60.0);
  const double hscale = std::ldexp(1.0, -(int)kk);
  Top M;
  for (int i = 0; i < NX; ++i) {
    M.lo[i] = LD(A + i * NX) * ts;
    M.hi[i] = v8{} * 0.0;
    for (int j = 0; j < NU; ++j) M.hi[i][j] = Bm[i * NU + j] * ts;
    M.hi[i][NU] = h[i] * hscale * ts;
  }
  const Top E = expm(M);
  M8 Ad;
  double Bd[NX * NU], hd[NX];
  for (int i = 0; i < NX; ++i) {
    Ad.r[i] = E.lo[i];
    for (int j = 0; j < NU; ++j) Bd[i * NU + j] = E.hi[i][j];
    hd[i] = E.hi[i][NU] / hscale;
  }
  M8 QN;
  if (terminal_dare) {
    QN = dare(Ad, Bd, Qd, r);
  } else {
    for (int i = 0; i < NX; ++i) {
      QN.r[i] = v8{} * 0.0;
      QN.r[i][i] = Qd[i];
    }
  }
  // Zf (8, ld): Ψ_m = A_d^m B_d in column block N−1−m (reversed), ld = 4N rounded up to 8
  const int nU = N * NU, nc = (nU + 7) / 8, ld = 8 * nc;
  double* Zf = aligned(k.Zf, (size_t)NX * ld);
  for (int i = 0; i < NX; ++i) std::fill(Zf + (size_t)i * ld + nU, Zf + (size_t)(i + 1) * ld, 0.0);
  for (int i = 0; i < NX; ++i)
    for (int b = 0; b < NU; ++b) Zf[(size_t)i * ld + (N - 1) * NU + b] = Bd[i * NU + b];
  for (int m = 1; m < N; ++m) {
    const int src = (N - m) * NU, dst = (N - 1 - m) * NU;
    for (int i = 0; i < NX; ++i)
      for (int b = 0; b < NU; ++b) {
        double acc = 0.0;
        for (int l = 0; l < NX; ++l) acc += Ad.r[i][l] * Zf[(size_t)l * ld + src + b];
        Zf[(size_t)i * ld + dst + b] = acc;
      }
  }
  // free response x̄ (N+1, 8)
  double* xbar = aligned(k.buf, (size_t)(N + 1) * NX + 2 * (size_t)ld);
  const M8 AdT = transpose(Ad);  // row l: column l of A_d
  for (int i = 0; i < NX; ++i) xbar[i] = x0[i];
  for (int m = 1; m <= N; ++m) {
    v8 acc = LD(hd);
    for (int l = 0; l < NX; ++l) acc += AdT.r[l] * xbar[(m - 1) * NX + l];
    ST(xbar + m * NX) = acc;
  }
  // Gram: block (i, j) of P/2 − r I is U_ij + Ψ_{N−1−i}ᵀ Q_N Ψ_{N−1−j} with
  // U_ij = U_{i+1,j+1} + Ψ_{N−2−i}ᵀ Q Ψ_{N−2−j}, U = 0 in the last block row and column
  // (mpc_qp._toeplitz_gram). With Zf's reversed blocks, Tq = Zfᵀ Q Zf and Tt = Zfᵀ Q_N Zf
  // are in P's block order and U_ij = U_{i+1,j+1} + Tq_{i+1,j+1}: a row shifted by one block.
  double* Wf = aligned(k.Wf, (size_t)NX * ld);  // diag(√Qd) Zf: Tq = Wfᵀ Wf exactly symmetric
  double* Y = aligned(k.Y, (size_t)NX * ld);    // Q_N Zf
  for (int i = 0; i < NX; ++i) {
    const double sq = std::sqrt(Qd[i]);
    for (int cc = 0; cc < nc; ++cc) ST(Wf + (size_t)i * ld + 8 * cc) = LD(Zf + (size_t)i * ld + 8 * cc) * sq;
    double qn[NX];
    for (int l = 0; l < NX; ++l) qn[l] = QN.r[i][l];
    rows_combination(Y + (size_t)i * ld, Zf, ld, qn, nc, false);
  }
  double* U = aligned(k.U, (size_t)(nU + NU) * ld + 8);
  double* Tq = aligned(k.Tq, (size_t)ld);
  std::fill(U + (size_t)(nU - NU) * ld, U + (size_t)(nU + NU) * ld + 8, 0.0);  // U's last block row
  for (int a = nU - 1; a >= 0; --a) {
    double* Ua = U + (size_t)a * ld;
    if (a < nU - NU) {  // U_a· = U_{a+4}·(shifted by 4) + Tq_{a+4}·(shifted by 4)
      double s[NX];
      for (int i = 0; i < NX; ++i) s[i] = Wf[(size_t)i * ld + a + NU];
      rows_combination(Tq, Wf, ld, s, nc, false);
      const double* Un = U + (size_t)(a + NU) * ld;
      for (int b = 0; b + NU < nU; ++b) Ua[b] = Un[b + NU] + Tq[b + NU];
      for (int b = nU - NU; b < ld; ++b) Ua[b] = 0.0;
    }
    // P's row a: 2 (U_a· + (Zfᵀ Q_N Zf)_a·) + 2 r e_a
    double s[NX];
    for (int i = 0; i < NX; ++i) s[i] = Zf[(size_t)i * ld + a];
    double* row = Tq;  // Tq is consumed above
    rows_combination(row, Y, ld, s, nc, false);
    for (int b = 0; b < nU; ++b) P[(size_t)a * nU + b] = 2.0 * (Ua[b] + row[b]);
    P[(size_t)a * nU + a] += 2.0 * r;
  }
  for (int a = 0; a < nU; ++a)  // ½(P + Pᵀ), as the Python
    for (int b = 0; b < a; ++b) {
      const double v = 0.5 * (P[(size_t)a * nU + b] + P[(size_t)b * nU + a]);
      P[(size_t)a * nU + b] = P[(size_t)b * nU + a] = v;
    }
  // ZMP rows k = 0..N−1: ÿ_k = S x̄_k + c + Σ_{j<k} S Ψ_{k−1−j} u_j + T u_k;
  // G = [τ1 − hi m ÿ_U; −τ1 + lo m ÿ_U], h = [hi m (g + ÿ_0); −lo m (g + ÿ_0)]
  double* SPf = xbar + (size_t)(N + 1) * NX;  // S Ψ in Zf's reversed block order
  rows_combination(SPf, Zf, ld, S, nc, false);
  for (int kr = 0; kr < N; ++kr) {
    double* Gh = G + (size_t)kr * nU;
    double* Gl = G + (size_t)(N + kr) * nU;
    const double* y = SPf + (N - kr) * NU;  // columns j < kr: S Ψ_{kr−1−j}
    for (int col = 0; col < kr * NU; ++col) {
      Gh[col] = -hi_m * y[col];
      Gl[col] = lo_m * y[col];
    }
    for (int b = 0; b < NU; ++b) {
      const double tau = b == 0 ? 1.0 : 0.0;
      Gh[kr * NU + b] = tau - hi_m * Tu[b];
      Gl[kr * NU + b] = -tau + lo_m * Tu[b];
    }
    for (int col = (kr + 1) * NU; col < nU; ++col) Gh[col] = Gl[col] = 0.0;
    double ydd0 = c;
    for (int i = 0; i < NX; ++i) ydd0 += xbar[kr * NX + i] * S[i];
    hv[kr] = hi_m * (g + ydd0);
    hv[N + kr] = -lo_m * (g + ydd0);
  }
  // q: block j = 2 (Σ_{k ≥ j} Ψ_{k−j}ᵀ w_k − r u_ref,j), w_k = Q (x̄_{k+1} − x_ref,k)
  // (k < N − 1), Q_N (x̄_N − x_ref,N−1) (mpc_qp.qp_vectors); Ψ_{k−j} is Zf's block N−1−k+j
  double* qv = SPf + ld;
  std::fill(qv, qv + ld, 0.0);
  for (int kr = 0; kr < N; ++kr) {
    double e[NX], wk[NX];
    for (int i = 0; i < NX; ++i) e[i] = xbar[(kr + 1) * NX + i] - x_refs[kr * NX + i];
    for (int i = 0; i < NX; ++i) {
      if (kr < N - 1) {
        wk[i] = Qd[i] * e[i];
      } else {
        double acc = 0.0;
        for (int l = 0; l < NX; ++l) acc += QN.r[i][l] * e[l];
        wk[i] = acc;
      }
    }
    const int off = (N - 1 - kr) * NU;
    for (int col = 0; col < (kr + 1) * NU; ++col) {
      double acc = 0.0;
      for (int i = 0; i < NX; ++i) acc += wk[i] * Zf[(size_t)i * ld + off + col];
      qv[col] += acc;
    }
  }
  for (int col = 0; col < nU; ++col) q[col] = 2.0 * (qv[col] - r * u_refs[col]);
}

ffi::Error Condense(ffi::Buffer<ffi::F64> A, ffi::Buffer<ffi::F64> B, ffi::Buffer<ffi::F64> h,
                    ffi::Buffer<ffi::F64> S, ffi::Buffer<ffi::F64> T, ffi::Buffer<ffi::F64> c,
                    ffi::Buffer<ffi::F64> x0, ffi::Buffer<ffi::F64> x_refs,
                    ffi::Buffer<ffi::F64> u_refs, ffi::Buffer<ffi::F64> w,
                    ffi::ResultBuffer<ffi::F64> P, ffi::ResultBuffer<ffi::F64> q,
                    ffi::ResultBuffer<ffi::F64> G, ffi::ResultBuffer<ffi::F64> hv) {
  const auto bd = B.dimensions();
  const auto rd = x_refs.dimensions();
  if (bd.size() < 2 || rd.size() < 2)
    return ffi::Error(ffi::ErrorCode::kInvalidArgument, "zmpjax_mpc_condense: bad shapes");
  const int nx = (int)bd[bd.size() - 2], nu = (int)bd.back(), N = (int)rd[rd.size() - 2];
  if (nx != NX || nu != NU)
    return ffi::Error(ffi::ErrorCode::kInvalidArgument,
                      "zmpjax_mpc_condense: built for 8 states and 4 inputs");
  const int64_t nb = (int64_t)(c.element_count());
  if ((int64_t)A.element_count() != nb * NX * NX || (int64_t)h.element_count() != nb * NX ||
      (int64_t)x_refs.element_count() != nb * N * NX ||
      (int64_t)u_refs.element_count() != nb * N * NU ||
      (int64_t)w.element_count() != nb * (6 + NX))
    return ffi::Error(ffi::ErrorCode::kInvalidArgument, "zmpjax_mpc_condense: inconsistent shapes");
  thread_local Work k;
  const int nU = N * NU, p = 2 * N;
  for (int64_t b = 0; b < nb; ++b)
    condense(A.typed_data() + b * NX * NX, B.typed_data() + b * NX * NU, h.typed_data() + b * NX,
             S.typed_data() + b * NX, T.typed_data() + b * NU, c.typed_data()[b],
             x0.typed_data() + b * NX, x_refs.typed_data() + b * N * NX,
             u_refs.typed_data() + b * N * NU, w.typed_data() + b * (6 + NX), N,
             P->typed_data() + b * nU * nU, q->typed_data() + b * nU,
             G->typed_data() + b * p * nU, hv->typed_data() + b * p, k);
  return ffi::Error::Success();
}

}  // namespace

XLA_FFI_DEFINE_HANDLER_SYMBOL(ZmpjaxMPCCondense, Condense,
                              ffi::Ffi::Bind()
                                  .Arg<ffi::Buffer<ffi::F64>>()  // A (…, 8, 8)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // B (…, 8, 4)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // h (…, 8)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // S (…, 8)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // T (…, 4)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // c (…)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // x0 (…, 8)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // x_refs (…, N, 8)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // u_refs (…, N, 4)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // w (…, 14)
                                  .Ret<ffi::Buffer<ffi::F64>>()   // P (…, 4N, 4N)
                                  .Ret<ffi::Buffer<ffi::F64>>()   // q (…, 4N)
                                  .Ret<ffi::Buffer<ffi::F64>>()   // G (…, 2N, 4N)
                                  .Ret<ffi::Buffer<ffi::F64>>()); // h (…, 2N)
