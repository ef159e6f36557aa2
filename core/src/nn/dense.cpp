// The Linear layer's products. A kernel holds a tile of 16 output rows (two AVX2 vectors) by
// up to 6 columns in 12 accumulators, beside 2 weight vectors and a broadcast: 15 of the 16
// registers. A tile's sums run over k in order, so the numbers do not depend on the thread
// count or the block a column falls in.
#include "dense.hpp"

#include <algorithm>
#include <cstdlib>
#include <string>
#include <type_traits>

#include "flowcalib/error.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define FLOWCALIB_AVX2_KERNELS 1
#endif

namespace flowcalib::nn {
namespace {

constexpr long kPanelRows = 16;
constexpr long kTileColumns = 6;
constexpr long kOuterChunk = 32;  // columns summed in registers before dW is updated in memory

// FLOWCALIB_DENSE_KERNEL=blas sends every product to BLAS, as on a CPU without AVX2 and FMA.
bool kernels_chosen() {
  const char* choice = std::getenv("FLOWCALIB_DENSE_KERNEL");
  const std::string c = choice ? choice : "avx2";
  if (c != "avx2" && c != "blas") throw Error("FLOWCALIB_DENSE_KERNEL: '" + c + "' is neither avx2 nor blas");
#ifdef FLOWCALIB_AVX2_KERNELS
  return c == "avx2" && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

bool kernels_serve(long rows) {
  static const bool chosen = kernels_chosen();
  return chosen && rows % kPanelRows == 0;
}

void check_shapes(const char* what, long m, long k, long kb, long n, long rows, long cols) {
  if (k != kb || rows != m || cols != n)
    throw Error(std::string("nn::") + what + ": shapes do not match (" + std::to_string(m) + "x" + std::to_string(k) +
                " by " + std::to_string(kb) + "x" + std::to_string(n) + " into " + std::to_string(rows) + "x" +
                std::to_string(cols) + ")");
}

#ifdef FLOWCALIB_AVX2_KERNELS
#pragma GCC push_options
#pragma GCC target("avx2,fma")
#define FLOWCALIB_INLINE __attribute__((always_inline))  // lambdas too

// Calls tile(std::integral_constant<int, width>, first column) over n columns.
template <class Tile>
FLOWCALIB_INLINE inline void for_tiles(long n, Tile&& tile) {
  long c = 0;
  for (; c + kTileColumns <= n; c += kTileColumns) tile(std::integral_constant<int, kTileColumns>{}, c);
  switch (n - c) {
    case 5: tile(std::integral_constant<int, 5>{}, c); break;
    case 4: tile(std::integral_constant<int, 4>{}, c); break;
    case 3: tile(std::integral_constant<int, 3>{}, c); break;
    case 2: tile(std::integral_constant<int, 2>{}, c); break;
    case 1: tile(std::integral_constant<int, 1>{}, c); break;
    default: break;
  }
}

// y[:, j] = act(b + sum_k a[:, k] x[k, j]) for 16 rows and NR columns; a's column k at
// a + k * lda, x's columns contiguous (k_len each), y's columns ldy apart.
template <int NR>
FLOWCALIB_INLINE inline void affine_tile(const float* a, long lda, const float* x, long k_len, const float* bias, bool relu,
                                  float* y, long ldy) {
  __m256 acc[NR][2];
  const __m256 b0 = bias ? _mm256_loadu_ps(bias) : _mm256_setzero_ps();
  const __m256 b1 = bias ? _mm256_loadu_ps(bias + 8) : _mm256_setzero_ps();
  for (int j = 0; j < NR; ++j) acc[j][0] = b0, acc[j][1] = b1;
  for (long k = 0; k < k_len; ++k) {
    const __m256 a0 = _mm256_loadu_ps(a + k * lda), a1 = _mm256_loadu_ps(a + k * lda + 8);
    for (int j = 0; j < NR; ++j) {
      const __m256 xj = _mm256_broadcast_ss(x + j * k_len + k);
      acc[j][0] = _mm256_fmadd_ps(a0, xj, acc[j][0]);
      acc[j][1] = _mm256_fmadd_ps(a1, xj, acc[j][1]);
    }
  }
  const __m256 zero = _mm256_setzero_ps();
  for (int j = 0; j < NR; ++j) {
    if (relu) acc[j][0] = _mm256_max_ps(acc[j][0], zero), acc[j][1] = _mm256_max_ps(acc[j][1], zero);  // NaN -> 0
    _mm256_storeu_ps(y + j * ldy, acc[j][0]);
    _mm256_storeu_ps(y + j * ldy + 8, acc[j][1]);
  }
}

// y (rows x n) = act(A x + b), A's panel p (rows 16p..16p+15) at a + p * panel_stride.
void affine_kernel(const float* a, long lda, long panel_stride, long rows, const float* bias, ConstView x, bool relu,
                   float* y) {
  const long k_len = x.rows();
  for (long p = 0; p < rows / kPanelRows; ++p)
    for_tiles(x.cols(), [&](auto width, long c) FLOWCALIB_INLINE {
      affine_tile<decltype(width)::value>(a + p * panel_stride, lda, x.data() + c * k_len, k_len,
                                          bias ? bias + p * kPanelRows : nullptr, relu, y + c * rows + p * kPanelRows, rows);
    });
}

// dw[:, j] += sum_n dz[:, n] x[j, n] for 16 rows of dw and NR of its columns; dz's and x's
// columns ldz and ldx apart, dw's ldw.
template <int NR>
FLOWCALIB_INLINE inline void outer_tile(const float* dz, long ldz, const float* x, long ldx, long n_len, float* dw, long ldw) {
  __m256 acc[NR][2];
  for (int j = 0; j < NR; ++j) acc[j][0] = acc[j][1] = _mm256_setzero_ps();
  for (long n = 0; n < n_len; ++n) {
    const __m256 d0 = _mm256_loadu_ps(dz + n * ldz), d1 = _mm256_loadu_ps(dz + n * ldz + 8);
    for (int j = 0; j < NR; ++j) {
      const __m256 xj = _mm256_broadcast_ss(x + n * ldx + j);
      acc[j][0] = _mm256_fmadd_ps(d0, xj, acc[j][0]);
      acc[j][1] = _mm256_fmadd_ps(d1, xj, acc[j][1]);
    }
  }
  for (int j = 0; j < NR; ++j) {
    _mm256_storeu_ps(dw + j * ldw, _mm256_add_ps(_mm256_loadu_ps(dw + j * ldw), acc[j][0]));
    _mm256_storeu_ps(dw + j * ldw + 8, _mm256_add_ps(_mm256_loadu_ps(dw + j * ldw + 8), acc[j][1]));
  }
}

void outer_kernel(ConstView dz, ConstView x, float* dw) {
  const long rows = dz.rows(), k_len = x.rows();
  for (long n0 = 0; n0 < dz.cols(); n0 += kOuterChunk) {
    const long n_len = std::min(kOuterChunk, dz.cols() - n0);
    for (long p = 0; p < rows / kPanelRows; ++p)
      for_tiles(k_len, [&](auto width, long c) FLOWCALIB_INLINE {
        outer_tile<decltype(width)::value>(dz.data() + n0 * rows + p * kPanelRows, rows, x.data() + n0 * k_len + c, k_len,
                                           n_len, dw + c * rows + p * kPanelRows, rows);
      });
  }
}

#undef FLOWCALIB_INLINE
#pragma GCC pop_options
#else
void affine_kernel(const float*, long, long, long, const float*, ConstView, bool, float*) {}
void outer_kernel(ConstView, ConstView, float*) {}
#endif

}  // namespace

std::string dense_kernel() { return kernels_serve(kPanelRows) ? "avx2" : "blas"; }

void affine(ConstView w, const float* bias, ConstView x, bool relu, View y) {
  check_shapes("affine", w.rows(), w.cols(), x.rows(), x.cols(), y.rows(), y.cols());
  if (y.size() == 0) return;
  if (kernels_serve(w.rows())) return affine_kernel(w.data(), w.rows(), kPanelRows, w.rows(), bias, x, relu, y.data());
  if (bias) y.colwise() = Eigen::Map<const Eigen::VectorXf>(bias, w.rows());
  gemm(false, false, 1.0F, w, x, bias ? 1.0F : 0.0F, y);
  if (relu) y = (y.array() > 0.0F).select(y, 0.0F);  // NaN -> 0, as the kernel's max
}

namespace dense {

void pack_transposed(ConstView w, std::vector<float>& panels) {
  const long rows = w.cols(), k_len = w.rows();  // of W^T
  if (!kernels_serve(rows)) return panels.clear();
  panels.resize(static_cast<std::size_t>(rows * k_len));
  float* out = panels.data();
  for (long p = 0; p < rows / kPanelRows; ++p)
    for (long k = 0; k < k_len; ++k)
      for (long r = 0; r < kPanelRows; ++r) *out++ = w(k, p * kPanelRows + r);
}

void transposed_product(ConstView w, const std::vector<float>& panels, ConstView dz, View dx) {
  check_shapes("transposed_product", w.cols(), w.rows(), dz.rows(), dz.cols(), dx.rows(), dx.cols());
  if (panels.empty()) return gemm(true, false, 1.0F, w, dz, 0.0F, dx);
  affine_kernel(panels.data(), kPanelRows, kPanelRows * w.rows(), w.cols(), nullptr, dz, false, dx.data());
}

void add_outer_products(ConstView dz, ConstView x, View dw) {
  check_shapes("add_outer_products", dz.rows(), dz.cols(), x.cols(), x.rows(), dw.rows(), dw.cols());
  if (kernels_serve(dz.rows())) return outer_kernel(dz, x, dw.data());
  if (!kernels_serve(x.rows())) return gemm(false, true, 1.0F, dz, x, 1.0F, dw);
  Tensor transposed = Tensor::Zero(dw.cols(), dw.rows());  // a thin dW (a 3-wide output layer's) as dW^T += x dz^T
  outer_kernel(x, dz, transposed.data());
  dw += transposed.transpose();
}

}  // namespace dense
}  // namespace flowcalib::nn
