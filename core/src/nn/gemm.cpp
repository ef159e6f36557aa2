// Matrix products through OpenBLAS, kept single-threaded: the toolkit parallelises over
// column blocks itself, which on this kind of machine beats BLAS's own threading and keeps
// the results independent of BLAS's thread scheduling.
#include <cblas.h>

#include <mutex>

#include "flowcalib/error.hpp"
#include "flowcalib/nn.hpp"

namespace flowcalib::nn {

void gemm(bool transpose_a, bool transpose_b, float alpha, ConstView a, ConstView b, float beta, Tensor& c) {
  static std::once_flag single_threaded;
  std::call_once(single_threaded, [] { openblas_set_num_threads(1); });
  const auto m = transpose_a ? a.cols() : a.rows(), k = transpose_a ? a.rows() : a.cols();
  const auto n = transpose_b ? b.rows() : b.cols(), kb = transpose_b ? b.cols() : b.rows();
  if (k != kb || c.rows() != m || c.cols() != n)
    throw Error("nn::gemm: shapes do not match (" + std::to_string(m) + "x" + std::to_string(k) + " by " +
                std::to_string(kb) + "x" + std::to_string(n) + " into " + std::to_string(c.rows()) + "x" +
                std::to_string(c.cols()) + ")");
  if (m == 0 || n == 0) return;
  if (k == 0) {
    c *= beta;
    return;
  }
  cblas_sgemm(CblasColMajor, transpose_a ? CblasTrans : CblasNoTrans, transpose_b ? CblasTrans : CblasNoTrans,
              static_cast<int>(m), static_cast<int>(n), static_cast<int>(k), alpha, a.data(),
              static_cast<int>(a.rows()), b.data(), static_cast<int>(b.rows()), beta, c.data(), static_cast<int>(m));
}

}  // namespace flowcalib::nn
