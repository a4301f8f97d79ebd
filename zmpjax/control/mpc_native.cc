// The four-link MPC's condensed QP from its linearisation, as one XLA FFI kernel: what
// zmpjax/control/mpc_qp.py computes after `linearise` — the zero-order hold (the matrix
// exponential of the augmented system), the terminal weight Q_N (the DARE by doubling,
// zmpjax/control/dare.py), the condensing (P, G) and the state- and reference-dependent q, h
// (thesis §3.2.3, eq. 3.15–3.23) — for the "native" MPC backend (issue 14).
//
// On XLA:CPU these are ~400 small operations per sample, each a kernel launch of
// 0.2–0.4 µs whatever its arithmetic (~130 µs per sample for one unbatched run); here they
// are ~120 k multiply-adds on one problem at a time, in cache. The same mathematics as the
// Python (the tests compare the two to rounding, and Q_N with SciPy); the order of some
// sums differs: the free response and Ψ_m = A_d^m B_d are the plain recursion (the Python
// uses doublings, fewer kernels), the Gram's suffix sums run one diagonal step at a time.
//
// Compiled with native_dual.cc by zmpjax/control/qp/native.py.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "xla/ffi/api/ffi.h"

namespace ffi = xla::ffi;

namespace {

constexpr int kDareDoublings = 12;  // mpc_qp.DARE_DOUBLINGS
constexpr double kDareTol = 1e-8;   // mpc_qp.DARE_TOL

// C (m, n) = A (m, k) B (k, n), row-major with leading dimensions; C may not alias.
void mm(const double* A, int lda, const double* B, int ldb, double* C, int ldc, int m, int k,
        int n) {
  for (int i = 0; i < m; ++i) {
    double* Ci = C + (size_t)i * ldc;
    for (int j = 0; j < n; ++j) Ci[j] = 0.0;
    for (int l = 0; l < k; ++l) {
      const double a = A[(size_t)i * lda + l];
      const double* Bl = B + (size_t)l * ldb;
      for (int j = 0; j < n; ++j) Ci[j] += a * Bl[j];
    }
  }
}

// C (m, n) = Aᵀ B with A (k, m), B (k, n).
void mtm(const double* A, int lda, const double* B, int ldb, double* C, int ldc, int m, int k,
         int n) {
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < n; ++j) C[(size_t)i * ldc + j] = 0.0;
  for (int l = 0; l < k; ++l) {
    const double* Al = A + (size_t)l * lda;
    const double* Bl = B + (size_t)l * ldb;
    for (int i = 0; i < m; ++i) {
      const double a = Al[i];
      double* Ci = C + (size_t)i * ldc;
      for (int j = 0; j < n; ++j) Ci[j] += a * Bl[j];
    }
  }
}

// X (n, r) with A X = B (n, r), A (n, n) general: Gaussian elimination with partial
// pivoting on [A | B] (qp.linalg.gauss_solve; a zero pivot is replaced by 1e-300 as there).
template <int n, int r>
void gauss_solve(const double* A, const double* B, double* X, std::vector<double>& M) {
  const int w = n + r;
  M.resize((size_t)n * w);
  for (int i = 0; i < n; ++i) {
    std::copy(A + (size_t)i * n, A + (size_t)(i + 1) * n, M.begin() + (size_t)i * w);
    std::copy(B + (size_t)i * r, B + (size_t)(i + 1) * r, M.begin() + (size_t)i * w + n);
  }
  for (int k = 0; k < n; ++k) {
    int p = k;
    for (int i = k + 1; i < n; ++i)
      if (std::abs(M[(size_t)i * w + k]) > std::abs(M[(size_t)p * w + k])) p = i;
    if (p != k)
      for (int j = 0; j < w; ++j) std::swap(M[(size_t)k * w + j], M[(size_t)p * w + j]);
    double piv = M[(size_t)k * w + k];
    piv = piv == 0.0 ? 1e-300 : piv;
    const double inv = 1.0 / piv;
    double* Mk = &M[(size_t)k * w];
    for (int j = k; j < w; ++j) Mk[j] *= inv;
    for (int i = 0; i < n; ++i) {
      if (i == k) continue;
      double* Mi = &M[(size_t)i * w];
      const double f = Mi[k];
      for (int j = k; j < w; ++j) Mi[j] -= f * Mk[j];
    }
  }
  for (int i = 0; i < n; ++i)
    std::copy(M.begin() + (size_t)i * w + n, M.begin() + (size_t)(i + 1) * w, X + (size_t)i * r);
}

// exp(A) (n, n) by scaling and squaring of the degree-16 Taylor polynomial, evaluated by
// Paterson–Stockmeyer in X⁴ (qp.linalg.expm).
template <int n>
void expm(const double* A, double* E, std::vector<double>& work) {
  const size_t nn = (size_t)n * n;
  work.resize(7 * nn);
  double* X[5] = {nullptr, &work[0], &work[nn], &work[2 * nn], &work[3 * nn]};
  double* C = &work[4 * nn];
  double* T = &work[5 * nn];
  double norm = 0.0;
  for (int j = 0; j < n; ++j) {
    double col = 0.0;
    for (int i = 0; i < n; ++i) col += std::abs(A[(size_t)i * n + j]);
    norm = std::max(norm, col);
  }
  const double s = std::clamp(std::ceil(std::log2(std::max(norm, 1e-300) / 0.5)), 0.0, 30.0);
  const double scale = std::ldexp(1.0, -(int)s);
  for (size_t e = 0; e < nn; ++e) X[1][e] = A[e] * scale;
  for (int k = 2; k <= 4; ++k) mm(X[k - 1], n, X[1], n, X[k], n, n, n, n);
  double coef[17];
  coef[0] = 1.0;
  for (int k = 1; k <= 16; ++k) coef[k] = coef[k - 1] / k;
  auto chunk = [&](int j, double* out) {  // Σ_{i<4} coef[4j + i] X^i
    for (size_t e = 0; e < nn; ++e) out[e] = 0.0;
    for (int i = 0; i < 4 && 4 * j + i <= 16; ++i) {
      const double c = coef[4 * j + i];
      if (i == 0)
        for (int d = 0; d < n; ++d) out[(size_t)d * n + d] += c;
      else
        for (size_t e = 0; e < nn; ++e) out[e] += c * X[i][e];
    }
  };
  chunk(4, E);
  for (int j = 3; j >= 0; --j) {
    mm(X[4], n, E, n, T, n, n, n, n);
    chunk(j, C);
    for (size_t e = 0; e < nn; ++e) E[e] = C[e] + T[e];
  }
  for (int k = 0; k < (int)s; ++k) {
    mm(E, n, E, n, T, n, n, n, n);
    std::copy(T, T + nn, E);
  }
}

// The stabilising DARE solution of (A, B, diag(Qd), r I) by the structure-preserving
// doubling of dare.py, stopping after the first update under kDareTol (relative).
template <int nx, int nu>
void dare(const double* A, const double* B, const double* Qd, double r, double* P,
          std::vector<double>& work, std::vector<double>& lu) {
  const size_t nn = (size_t)nx * nx;
  work.resize(10 * nn);
  double *Ak = &work[0], *Gk = &work[nn], *Hk = &work[2 * nn], *W = &work[3 * nn];
  double *AG = &work[4 * nn], *X = &work[6 * nn], *T1 = &work[8 * nn], *T2 = &work[9 * nn];
  std::copy(A, A + nn, Ak);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < nx; ++j) {
      double acc = 0.0;
      for (int b = 0; b < nu; ++b) acc += B[(size_t)i * nu + b] * (B[(size_t)j * nu + b] / r);
      Gk[(size_t)i * nx + j] = acc;
      Hk[(size_t)i * nx + j] = i == j ? Qd[i] : 0.0;
    }
  for (int it = 0; it < kDareDoublings; ++it) {
    mm(Gk, nx, Hk, nx, W, nx, nx, nx, nx);
    for (int d = 0; d < nx; ++d) W[(size_t)d * nx + d] += 1.0;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nx; ++j) {
        AG[(size_t)i * 2 * nx + j] = Ak[(size_t)i * nx + j];
        AG[(size_t)i * 2 * nx + nx + j] = Gk[(size_t)i * nx + j];
      }
    gauss_solve<nx, 2 * nx>(W, AG, X, lu);  // [W⁻¹A_k, W⁻¹G_k] (nx, 2nx)
    // H_{k+1} = H_k + A_kᵀ H_k W⁻¹A_k
    mm(Hk, nx, X, 2 * nx, T1, nx, nx, nx, nx);
    mtm(Ak, nx, T1, nx, T2, nx, nx, nx, nx);
    double change = 0.0, hmax = 0.0;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nx; ++j) {
        const double hn = Hk[(size_t)i * nx + j] +
                          0.5 * (T2[(size_t)i * nx + j] + T2[(size_t)j * nx + i]);
        T1[(size_t)i * nx + j] = hn;
        change = std::max(change, std::abs(hn - Hk[(size_t)i * nx + j]));
        hmax = std::max(hmax, std::abs(hn));
      }
    // G_{k+1} = G_k + A_k W⁻¹G_k A_kᵀ, A_{k+1} = A_k W⁻¹A_k
    mm(Ak, nx, X + nx, 2 * nx, T2, nx, nx, nx, nx);
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nx; ++j) {
        double acc = 0.0;
        for (int l = 0; l < nx; ++l) acc += T2[(size_t)i * nx + l] * Ak[(size_t)j * nx + l];
        W[(size_t)i * nx + j] = acc;  // A_k W⁻¹G_k A_kᵀ
      }
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < nx; ++j)
        Gk[(size_t)i * nx + j] += 0.5 * (W[(size_t)i * nx + j] + W[(size_t)j * nx + i]);
    mm(Ak, nx, X, 2 * nx, T2, nx, nx, nx, nx);
    std::copy(T2, T2 + nn, Ak);
    std::copy(T1, T1 + nn, Hk);
    if (!(change > kDareTol * hmax)) break;  // dare.py: continue while change / max > tol
  }
  std::copy(Hk, Hk + nn, P);
}

struct Work {
  std::vector<double> M, E, Psi, xbar, QN, T, U, QPsi, wk, lu, ew, dw;
};

// One problem. w: [ts, r, terminal code, hi·m_tot, lo·m_tot, g, Qd (nx)]. The state and
// input sizes are template parameters, so that the compiler unrolls and vectorises their
// loops (the four-link robot's 8 and 4; 3× faster than with run-time sizes).
template <int nx, int nu>
void condense(const double* A, const double* Bm, const double* h, const double* S,
              const double* Tu, double c, const double* x0, const double* x_refs,
              const double* u_refs, const double* w, int N, double* P, double* q, double* G,
              double* hv, Work& k) {
  const double ts = w[0], r = w[1], hi_m = w[3], lo_m = w[4], g = w[5];
  const bool terminal_dare = w[2] == 0.0;
  const double* Qd = w + 6;
  // zero-order hold: exp of [[A, B, h·2^-k], 0] T_s, h scaled so that it does not set the
  // number of squarings (mpc_qp.discretise)
  constexpr int na = nx + nu + 1;
  double norm_a = 1.0 / ts, hsum = 0.0;
  for (int j = 0; j < nx; ++j) {
    double col = 0.0;
    for (int i = 0; i < nx; ++i) col += std::abs(A[(size_t)i * nx + j]);
    norm_a = std::max(norm_a, col);
  }
  for (int i = 0; i < nx; ++i) hsum += std::abs(h[i]);
  const double kk = std::clamp(std::ceil(std::log2(hsum / norm_a)), 0.0, 60.0);
  const double hscale = std::ldexp(1.0, -(int)kk);
  k.M.assign((size_t)na * na, 0.0);
  k.E.resize((size_t)na * na);
  for (int i = 0; i < nx; ++i) {
    double* Mi = &k.M[(size_t)i * na];
    for (int j = 0; j < nx; ++j) Mi[j] = A[(size_t)i * nx + j] * ts;
    for (int j = 0; j < nu; ++j) Mi[nx + j] = Bm[(size_t)i * nu + j] * ts;
    Mi[nx + nu] = h[i] * hscale * ts;
  }
  expm<nx + nu + 1>(k.M.data(), k.E.data(), k.ew);
  std::vector<double> Ad(nx * nx), Bd(nx * nu), hd(nx);
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < nx; ++j) Ad[i * nx + j] = k.E[(size_t)i * na + j];
    for (int j = 0; j < nu; ++j) Bd[i * nu + j] = k.E[(size_t)i * na + nx + j];
    hd[i] = k.E[(size_t)i * na + nx + nu] / hscale;
  }
  // terminal weight
  k.QN.assign((size_t)nx * nx, 0.0);
  if (terminal_dare) {
    dare<nx, nu>(Ad.data(), Bd.data(), Qd, r, k.QN.data(), k.dw, k.lu);
  } else {
    for (int i = 0; i < nx; ++i) k.QN[(size_t)i * nx + i] = Qd[i];
  }
  // Ψ_m = A_d^m B_d (N, nx, nu), free response x̄ (N+1, nx)
  k.Psi.resize((size_t)N * nx * nu);
  k.xbar.resize((size_t)(N + 1) * nx);
  std::copy(Bd.begin(), Bd.end(), k.Psi.begin());
  std::copy(x0, x0 + nx, k.xbar.begin());
  for (int m = 1; m < N; ++m)
    mm(Ad.data(), nx, &k.Psi[(size_t)(m - 1) * nx * nu], nu, &k.Psi[(size_t)m * nx * nu], nu, nx,
       nx, nu);
  for (int m = 1; m <= N; ++m) {
    const double* xp = &k.xbar[(size_t)(m - 1) * nx];
    for (int i = 0; i < nx; ++i) {
      double acc = hd[i];
      for (int j = 0; j < nx; ++j) acc += Ad[i * nx + j] * xp[j];
      k.xbar[(size_t)m * nx + i] = acc;
    }
  }
  // P = 2 (Σ_{k=1}^{N−1} Γ_kᵀ Q Γ_k + Γ_Nᵀ Q_N Γ_N + r I): block (i, j) =
  // Σ_{k>max(i,j)}^{N−1} Ψ_{k−1−i}ᵀ Q Ψ_{k−1−j} + Ψ_{N−1−i}ᵀ Q_N Ψ_{N−1−j} (mpc_qp._toeplitz_gram)
  const int nU = N * nu;
  const size_t bs = (size_t)nx * nu;
  k.QPsi.resize((size_t)N * bs);  // Q Ψ_m, then Q_N Ψ_m
  for (int m = 0; m < N; ++m)
    for (int i = 0; i < nx; ++i)
      for (int b = 0; b < nu; ++b) k.QPsi[m * bs + i * nu + b] = Qd[i] * k.Psi[m * bs + i * nu + b];
  // T_ab = Ψ_aᵀ Q Ψ_b (a, b < N − 1) in an (N nu, N nu) array indexed by the blocks
  k.T.assign((size_t)nU * nU, 0.0);
  for (int a = 0; a + 1 < N; ++a)
    for (int b = 0; b <= a; ++b)
      mtm(&k.Psi[a * bs], nu, &k.QPsi[b * bs], nu, &k.T[(size_t)a * nu * nU + b * nu], nU, nu, nx,
          nu);
  // U_ij = U_{i+1,j+1} + T_{N−2−i, N−2−j}, U_{N−1,·} = 0, for j ≤ i; then the terminal term
  k.U.assign((size_t)nU * nU, 0.0);
  for (int i = N - 2; i >= 0; --i)
    for (int j = 0; j <= i; ++j) {
      const int a = N - 2 - i, b = N - 2 - j;  // a ≤ b: T_ab = T_baᵀ
      for (int x = 0; x < nu; ++x)
        for (int y = 0; y < nu; ++y) {
          const double t = k.T[(size_t)(b * nu + y) * nU + a * nu + x];
          const double prev = k.U[(size_t)((i + 1) * nu + x) * nU + (j + 1) * nu + y];
          k.U[(size_t)(i * nu + x) * nU + j * nu + y] = prev + t;
        }
    }
  for (int m = 0; m < N; ++m)
    mm(k.QN.data(), nx, &k.Psi[m * bs], nu, &k.QPsi[m * bs], nu, nx, nx, nu);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j <= i; ++j) {
      double blk[64];
      mtm(&k.Psi[(size_t)(N - 1 - i) * bs], nu, &k.QPsi[(size_t)(N - 1 - j) * bs], nu, blk, nu, nu,
          nx, nu);
      for (int x = 0; x < nu; ++x)
        for (int y = 0; y < nu; ++y) {
          const double v = 2.0 * (k.U[(size_t)(i * nu + x) * nU + j * nu + y] + blk[x * nu + y]);
          P[(size_t)(i * nu + x) * nU + j * nu + y] = v;
        }
    }
  for (int a = 0; a < nU; ++a) {  // the diagonal blocks' upper halves are computed too
    P[(size_t)a * nU + a] += 2.0 * r;
    for (int b = 0; b < a; ++b) {
      const int bi = a / nu, bj = b / nu;
      if (bi == bj) {
        const double v = 0.5 * (P[(size_t)a * nU + b] + P[(size_t)b * nU + a]);
        P[(size_t)a * nU + b] = v;
        P[(size_t)b * nU + a] = v;
      } else {
        P[(size_t)b * nU + a] = P[(size_t)a * nU + b];
      }
    }
  }
  // ZMP rows k = 0..N−1: ÿ_k = S x̄_k + c + Σ_{j<k} S Ψ_{k−1−j} u_j + T u_k;
  // G = [τ1 − hi m ÿ_U; −τ1 + lo m ÿ_U], h = [hi m (g + ÿ_0); −lo m (g + ÿ_0)]
  std::vector<double> SPsi((size_t)N * nu);
  for (int m = 0; m < N; ++m)
    for (int b = 0; b < nu; ++b) {
      double acc = 0.0;
      for (int i = 0; i < nx; ++i) acc += S[i] * k.Psi[m * bs + i * nu + b];
      SPsi[m * nu + b] = acc;
    }
  for (int kr = 0; kr < N; ++kr) {
    double* Gh = G + (size_t)kr * nU;
    double* Gl = G + (size_t)(N + kr) * nU;
    for (int col = 0; col < nU; ++col) {
      const int j = col / nu, b = col % nu;
      const double y = j < kr ? SPsi[(kr - 1 - j) * nu + b] : (j == kr ? Tu[b] : 0.0);
      const double tau = col == kr * nu ? 1.0 : 0.0;
      Gh[col] = tau - hi_m * y;
      Gl[col] = -tau + lo_m * y;
    }
    double ydd0 = c;
    for (int i = 0; i < nx; ++i) ydd0 += k.xbar[(size_t)kr * nx + i] * S[i];
    hv[kr] = hi_m * (g + ydd0);
    hv[N + kr] = -lo_m * (g + ydd0);
  }
  // q: block j = 2 (Σ_{m ≤ N−1−j} Ψ_mᵀ w_{m+j} − r u_ref,j), w_i = Q (x̄_{i+1} − x_ref,i)
  // (i < N − 1), Q_N (x̄_N − x_ref,N−1) (mpc_qp.qp_vectors)
  k.wk.resize((size_t)N * nx);
  for (int i = 0; i < N; ++i)
    for (int a = 0; a < nx; ++a) k.wk[i * nx + a] = k.xbar[(size_t)(i + 1) * nx + a] - x_refs[i * nx + a];
  {
    std::vector<double> last(k.wk.end() - nx, k.wk.end());
    for (int a = 0; a < nx; ++a) {
      double acc = 0.0;
      for (int b = 0; b < nx; ++b) acc += k.QN[(size_t)a * nx + b] * last[b];
      k.wk[(size_t)(N - 1) * nx + a] = acc;
    }
    for (int i = 0; i + 1 < N; ++i)
      for (int a = 0; a < nx; ++a) k.wk[i * nx + a] *= Qd[a];
  }
  for (int j = 0; j < N; ++j)
    for (int b = 0; b < nu; ++b) {
      double acc = 0.0;
      for (int m = 0; m + j < N; ++m)
        for (int i = 0; i < nx; ++i) acc += k.Psi[m * bs + i * nu + b] * k.wk[(m + j) * nx + i];
      q[j * nu + b] = 2.0 * (acc - r * u_refs[j * nu + b]);
    }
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
  const int64_t nb = (int64_t)(c.element_count());
  if ((int64_t)A.element_count() != nb * nx * nx || (int64_t)h.element_count() != nb * nx ||
      (int64_t)x_refs.element_count() != nb * N * nx ||
      (int64_t)u_refs.element_count() != nb * N * nu ||
      (int64_t)w.element_count() != nb * (6 + nx))
    return ffi::Error(ffi::ErrorCode::kInvalidArgument, "zmpjax_mpc_condense: inconsistent shapes");
  if (nx != 8 || nu != 4)
    return ffi::Error(ffi::ErrorCode::kInvalidArgument,
                      "zmpjax_mpc_condense: built for 8 states and 4 inputs");
  thread_local Work k;
  const int nU = N * nu, p = 2 * N;
  for (int64_t b = 0; b < nb; ++b)
    condense<8, 4>(A.typed_data() + b * nx * nx, B.typed_data() + b * nx * nu, h.typed_data() + b * nx,
             S.typed_data() + b * nx, T.typed_data() + b * nu, c.typed_data()[b],
             x0.typed_data() + b * nx, x_refs.typed_data() + b * N * nx,
             u_refs.typed_data() + b * N * nu, w.typed_data() + b * (6 + nx), N,
             P->typed_data() + b * nU * nU, q->typed_data() + b * nU,
             G->typed_data() + b * p * nU, hv->typed_data() + b * p, k);
  return ffi::Error::Success();
}

}  // namespace

XLA_FFI_DEFINE_HANDLER_SYMBOL(ZmpjaxMPCCondense, Condense,
                              ffi::Ffi::Bind()
                                  .Arg<ffi::Buffer<ffi::F64>>()  // A (…, nx, nx)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // B (…, nx, nu)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // h (…, nx)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // S (…, nx)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // T (…, nu)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // c (…)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // x0 (…, nx)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // x_refs (…, N, nx)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // u_refs (…, N, nu)
                                  .Arg<ffi::Buffer<ffi::F64>>()  // w (…, 6 + nx)
                                  .Ret<ffi::Buffer<ffi::F64>>()   // P (…, N nu, N nu)
                                  .Ret<ffi::Buffer<ffi::F64>>()   // q (…, N nu)
                                  .Ret<ffi::Buffer<ffi::F64>>()   // G (…, 2N, N nu)
                                  .Ret<ffi::Buffer<ffi::F64>>()); // h (…, 2N)
