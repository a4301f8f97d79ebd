// Batched Cholesky with 8 matrices in the SIMD lanes: an XLA FFI experiment (issue 14,
// benchmarks/bench_ffi_cholesky.py). Each group of W = 8 matrices is copied into a buffer
// with the lane index innermost, factorised left-looking (Crout: four rows at a time, the
// sums in registers, one 8-wide vector per entry), and copied back. Built with
// -DIO_ONLY it does the two copies only, to show what the layout change costs.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>
#include "xla/ffi/api/ffi.h"
namespace ffi = xla::ffi;
constexpr int W = 8;
static ffi::Error Chol(ffi::Buffer<ffi::F64> a, ffi::ResultBuffer<ffi::F64> l) {
  auto d = a.dimensions();
  const int64_t B = d[0], n = d[1];
  const double* in = a.typed_data();
  double* out = l->typed_data();
  std::vector<double> buf(n * n * W, 0.0);
  double inv[W];
  for (int64_t b0 = 0; b0 < B; b0 += W) {
    const int w = (int)std::min<int64_t>(W, B - b0);
    for (int lane = 0; lane < W; ++lane) {
      const int src = lane < w ? lane : 0;  // pad with a copy of the first
      const double* m = in + (b0 + src) * n * n;
      for (int64_t i = 0; i < n; ++i)
        for (int64_t j = 0; j <= i; ++j) buf[(i * n + j) * W + lane] = m[i * n + j];
    }
#ifndef IO_ONLY
    // left-looking (Crout): L_ij = (a_ij - sum_k<j L_ik L_jk) / L_jj, four rows at a time,
    // the sums in registers, the 8 lanes in one AVX-512 vector
    for (int64_t j = 0; j < n; ++j) {
      const double* Lj = &buf[(j * n) * W];
      double dj[W];
      for (int s = 0; s < W; ++s) dj[s] = Lj[j * W + s];
      for (int64_t k = 0; k < j; ++k)
#pragma omp simd
        for (int s = 0; s < W; ++s) dj[s] -= Lj[k * W + s] * Lj[k * W + s];
      double* Ljj = &buf[(j * n + j) * W];
      for (int s = 0; s < W; ++s) { Ljj[s] = std::sqrt(dj[s]); inv[s] = 1.0 / Ljj[s]; }
      int64_t i = j + 1;
      for (; i + 3 < n; i += 4) {
        double* L0 = &buf[(i * n) * W];
        double* L1 = L0 + n * W;
        double* L2 = L1 + n * W;
        double* L3 = L2 + n * W;
        double a0[W], a1[W], a2[W], a3[W];
        for (int s = 0; s < W; ++s) {
          a0[s] = L0[j * W + s]; a1[s] = L1[j * W + s]; a2[s] = L2[j * W + s]; a3[s] = L3[j * W + s];
        }
        for (int64_t k = 0; k < j; ++k) {
#pragma omp simd
          for (int s = 0; s < W; ++s) {
            const double x = Lj[k * W + s];
            a0[s] -= L0[k * W + s] * x; a1[s] -= L1[k * W + s] * x;
            a2[s] -= L2[k * W + s] * x; a3[s] -= L3[k * W + s] * x;
          }
        }
        for (int s = 0; s < W; ++s) {
          L0[j * W + s] = a0[s] * inv[s]; L1[j * W + s] = a1[s] * inv[s];
          L2[j * W + s] = a2[s] * inv[s]; L3[j * W + s] = a3[s] * inv[s];
        }
      }
      for (; i < n; ++i) {
        double* Li = &buf[(i * n) * W];
        double a0[W];
        for (int s = 0; s < W; ++s) a0[s] = Li[j * W + s];
        for (int64_t k = 0; k < j; ++k)
#pragma omp simd
          for (int s = 0; s < W; ++s) a0[s] -= Li[k * W + s] * Lj[k * W + s];
        for (int s = 0; s < W; ++s) Li[j * W + s] = a0[s] * inv[s];
      }
    }
#endif
    for (int lane = 0; lane < w; ++lane) {
      double* m = out + (b0 + lane) * n * n;
      for (int64_t i = 0; i < n; ++i)
        for (int64_t j = 0; j < n; ++j) m[i * n + j] = j <= i ? buf[(i * n + j) * W + lane] : 0.0;
    }
  }
  return ffi::Error::Success();
}
XLA_FFI_DEFINE_HANDLER_SYMBOL(BatchedCholesky, Chol,
    ffi::Ffi::Bind().Arg<ffi::Buffer<ffi::F64>>().Ret<ffi::Buffer<ffi::F64>>());
