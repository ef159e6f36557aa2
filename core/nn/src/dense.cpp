// The Linear layer's products. A kernel holds a tile of 16 output rows (two AVX2 vectors) by
// up to 6 columns in 12 accumulators, beside 2 weight vectors and a broadcast: 15 of the 16
// registers. A tile's sums run over k in order, so the numbers do not depend on the thread
// count or the block a column falls in.
#include "dense.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <string>
#include <type_traits>

#include "flowcalib/util/error.hpp"
#include "simd.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define FLOWCALIB_AVX2_KERNELS 1
#endif

namespace flowcalib::nn {
namespace {

constexpr long kPanelRows = 16;
constexpr long kTileColumns = 6;
constexpr long kOuterChunk = 32;  // columns summed in registers before dW is updated in memory

// The kernels are AVX2: where OpenBLAS runs its AVX-512 kernels they are the slower, and BLAS
// takes the products. FLOWCALIB_DENSE_KERNEL=avx2 or =blas overrides the choice (auto).
bool kernels_chosen() {
  const char* choice = std::getenv("FLOWCALIB_DENSE_KERNEL");
  const std::string c = choice ? choice : "auto";
  if (c != "auto" && c != "avx2" && c != "blas")
    throw Error("FLOWCALIB_DENSE_KERNEL: '" + c + "' is none of auto, avx2 and blas");
#ifdef FLOWCALIB_AVX2_KERNELS
  if (c == "blas" || !__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return false;
  if (c == "avx2") return true;
  std::string core = gemm_kernel();
  for (auto& ch : core) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return core != "skylakex" && core != "cooperlake" && core != "sapphirerapids";
#else
  return false;
#endif
}

// The fallback's d(loss)/dz: y > 0 ? g : 0 in place (NaN in y -> 0), and its row sums into db.
FLOWCALIB_SIMD_CLONES void relu_gradient_row_sums(const float* __restrict y, float* __restrict g, float* __restrict db,
                                                  long rows, long cols) {
  for (long j = 0; j < cols; ++j)
    for (long i = 0; i < rows; ++i) {
      const long k = j * rows + i;
      g[k] = y[k] > 0.0F ? g[k] : 0.0F;
      db[i] += g[k];
    }
}

FLOWCALIB_SIMD_CLONES void add_row_sums(const float* __restrict dy, float* __restrict db, long rows, long cols) {
  for (long j = 0; j < cols; ++j)
    for (long i = 0; i < rows; ++i) db[i] += dy[j * rows + i];
}

bool kernels_serve(long rows) {
  static const bool chosen = kernels_chosen();
  return chosen && rows % kPanelRows == 0;
}

#ifdef FLOWCALIB_AVX2_KERNELS
// The kernels are compiled for AVX2 and FMA (called only where the CPU has them).
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2,fma"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2,fma")
#endif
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

// acc[j] += sum_t v_t s_t[j] for t < steps: v_t the 16 floats at v + t * v_step, s_t[j] the
// float at s + t * s_step + j * s_stride. Both kernels' inner loop.
template <int NR>
FLOWCALIB_INLINE inline void multiply_add(__m256 (&acc)[NR][2], const float* v, long v_step, const float* s, long s_step,
                                          long s_stride, long steps) {
  for (long t = 0; t < steps; ++t) {
    const __m256 v0 = _mm256_loadu_ps(v + t * v_step), v1 = _mm256_loadu_ps(v + t * v_step + 8);
    for (int j = 0; j < NR; ++j) {
      const __m256 sj = _mm256_broadcast_ss(s + t * s_step + j * s_stride);
      acc[j][0] = _mm256_fmadd_ps(v0, sj, acc[j][0]);
      acc[j][1] = _mm256_fmadd_ps(v1, sj, acc[j][1]);
    }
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
  multiply_add<NR>(acc, a, lda, x, 1, k_len, k_len);
  const __m256 zero = _mm256_setzero_ps();
  for (int j = 0; j < NR; ++j) {
    if (relu) acc[j][0] = _mm256_max_ps(acc[j][0], zero), acc[j][1] = _mm256_max_ps(acc[j][1], zero);  // NaN -> 0
    _mm256_storeu_ps(y + j * ldy, acc[j][0]);
    _mm256_storeu_ps(y + j * ldy + 8, acc[j][1]);
  }
}

// Asks for n floats from p into L2, a cache line at a time.
FLOWCALIB_INLINE inline void prefetch_l2(const float* p, long n) {
  for (long i = 0; i < n; i += 16) _mm_prefetch(reinterpret_cast<const char*>(p + i), _MM_HINT_T1);
}

// y (rows x n) = act(A x + b), A's panel p (rows 16p..16p+15) at a + p * panel_stride. Asks
// for ahead[0, ahead_floats) into L2 on the way, a few lines a tile, so that the requests
// never come in a burst.
void affine_kernel(const float* a, long lda, long panel_stride, long rows, const float* bias, ConstView x, bool relu,
                   float* y, const float* ahead = nullptr, long ahead_floats = 0) {
  const long k_len = x.rows();
  const long tiles = rows / kPanelRows * ((x.cols() + kTileColumns - 1) / kTileColumns);
  const long per_tile = 16 * ((ahead_floats / 16 + tiles) / std::max(tiles, 1L));  // floats, whole lines
  long asked = 0;
  for (long p = 0; p < rows / kPanelRows; ++p)
    for_tiles(x.cols(), [&](auto width, long c) FLOWCALIB_INLINE {
      if (asked < ahead_floats) prefetch_l2(ahead + asked, std::min(per_tile, ahead_floats - asked)), asked += per_tile;
      affine_tile<decltype(width)::value>(a + p * panel_stride, lda, x.data() + c * k_len, k_len,
                                          bias ? bias + p * kPanelRows : nullptr, relu, y + c * rows + p * kPanelRows, rows);
    });
}

// db += dz's row sums, 32 columns summed in registers at a time. With relu_y, dz = d(loss)/dy
// first becomes d(loss)/dz in place, zero where relu_y is not positive (NaN -> 0, as
// y > 0 ? dz : 0).
void row_sums_kernel(float* dz, const float* relu_y, long rows, long cols, float* db) {
  const __m256 zero = _mm256_setzero_ps();
  for (long n0 = 0; n0 < cols; n0 += kOuterChunk)
    for (long p = 0; p < rows / kPanelRows; ++p) {
      __m256 s0 = zero, s1 = zero;
      for (long n = n0; n < std::min(n0 + kOuterChunk, cols); ++n) {
        float* d = dz + n * rows + p * kPanelRows;
        __m256 d0 = _mm256_loadu_ps(d), d1 = _mm256_loadu_ps(d + 8);
        if (relu_y) {
          const float* y = relu_y + n * rows + p * kPanelRows;
          d0 = _mm256_and_ps(d0, _mm256_cmp_ps(_mm256_loadu_ps(y), zero, _CMP_GT_OQ));
          d1 = _mm256_and_ps(d1, _mm256_cmp_ps(_mm256_loadu_ps(y + 8), zero, _CMP_GT_OQ));
          _mm256_storeu_ps(d, d0);
          _mm256_storeu_ps(d + 8, d1);
        }
        s0 = _mm256_add_ps(s0, d0), s1 = _mm256_add_ps(s1, d1);
      }
      _mm256_storeu_ps(db + p * kPanelRows, _mm256_add_ps(_mm256_loadu_ps(db + p * kPanelRows), s0));
      _mm256_storeu_ps(db + p * kPanelRows + 8, _mm256_add_ps(_mm256_loadu_ps(db + p * kPanelRows + 8), s1));
    }
}

// dw[:, j] += sum_n dz[:, n] x[j, n] for 16 rows of dw and NR of its columns; dz's and x's
// columns ldz and ldx apart, dw's ldw.
template <int NR>
FLOWCALIB_INLINE inline void outer_tile(const float* dz, long ldz, const float* x, long ldx, long n_len, float* dw, long ldw) {
  __m256 acc[NR][2];
  for (int j = 0; j < NR; ++j) acc[j][0] = acc[j][1] = _mm256_setzero_ps();
  multiply_add<NR>(acc, dz, ldz, x, ldx, 1, n_len);
  for (int j = 0; j < NR; ++j) {
    _mm256_storeu_ps(dw + j * ldw, _mm256_add_ps(_mm256_loadu_ps(dw + j * ldw), acc[j][0]));
    _mm256_storeu_ps(dw + j * ldw + 8, _mm256_add_ps(_mm256_loadu_ps(dw + j * ldw + 8), acc[j][1]));
  }
}

// dw += dz x^T over chunks of columns, dz (rows x cols).
void outer_kernel(const float* dz, long rows, long cols, ConstView x, float* dw) {
  const long k_len = x.rows();
  for (long n0 = 0; n0 < cols; n0 += kOuterChunk) {
    const long n_len = std::min(kOuterChunk, cols - n0);
    for (long p = 0; p < rows / kPanelRows; ++p)
      for_tiles(k_len, [&](auto width, long c) FLOWCALIB_INLINE {
        outer_tile<decltype(width)::value>(dz + n0 * rows + p * kPanelRows, rows, x.data() + n0 * k_len + c, k_len, n_len,
                                           dw + c * rows + p * kPanelRows, rows);
      });
  }
}

#undef FLOWCALIB_INLINE
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif
#else
void affine_kernel(const float*, long, long, long, const float*, ConstView, bool, float*, const float* = nullptr, long = 0) {}
void row_sums_kernel(float*, const float*, long, long, float*) {}
void outer_kernel(const float*, long, long, ConstView, float*) {}
#endif

}  // namespace

std::string dense_kernel() { return kernels_serve(kPanelRows) ? "avx2" : "blas"; }

void affine(ConstView w, const float* bias, ConstView x, bool relu, View y) {
  check_product_shapes("affine", w.rows(), w.cols(), x.rows(), x.cols(), y.rows(), y.cols());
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

void gradients(ConstView w, const std::vector<float>& panels, View dz, const float* relu_y, ConstView x, View dw, float* db,
               View dx) {
  check_product_shapes("gradients (dW)", dz.rows(), dz.cols(), x.cols(), x.rows(), dw.rows(), dw.cols());
  if (dx.size() > 0) check_product_shapes("gradients (dx)", w.cols(), w.rows(), dz.rows(), dz.cols(), dx.rows(), dx.cols());
  const bool kernels = kernels_serve(dz.rows()) && x.rows() > 0;
  if (kernels)
    row_sums_kernel(dz.data(), relu_y, dz.rows(), dz.cols(), db);
  else if (relu_y)
    relu_gradient_row_sums(relu_y, dz.data(), db, dz.rows(), dz.cols());
  else
    add_row_sums(dz.data(), db, dz.rows(), dz.cols());
  const ConstView masked(dz.data(), dz.rows(), dz.cols());
  // x was stored in the forward pass and is far from the core by now: the d(loss)/dx product
  // asks for it on the way, for the dW product after it.
  if (dx.size() > 0 && !panels.empty())
    affine_kernel(panels.data(), kPanelRows, kPanelRows * w.rows(), w.cols(), nullptr, masked, false, dx.data(), x.data(), x.size());
  else if (dx.size() > 0)
    gemm(true, false, 1.0F, w, masked, 0.0F, dx);
  if (kernels) return outer_kernel(dz.data(), dz.rows(), dz.cols(), x, dw.data());
  if (!kernels_serve(x.rows())) return gemm(false, true, 1.0F, masked, x, 1.0F, dw);
  Tensor transposed = Tensor::Zero(dw.cols(), dw.rows());  // a thin dW (a 3-wide output layer's) as dW^T += x dz^T
  outer_kernel(x.data(), x.rows(), x.cols(), masked, transposed.data());
  dw += transposed.transpose();
}

}  // namespace dense
}  // namespace flowcalib::nn
