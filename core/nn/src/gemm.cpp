// Matrix products through OpenBLAS, kept single-threaded: the toolkit parallelises over
// column blocks itself. Debian 12's OpenBLAS 0.3.21 does not recognise AMD Zen 4 or 5 and runs
// its AVX2 (Haswell) kernels there, half the speed of its AVX-512 (SkylakeX) ones on the
// same cores. So on a CPU with the AVX-512 subsets those kernels use, OPENBLAS_CORETYPE is
// set to SKYLAKEX (unless the user set it) when this library loads, before any OpenBLAS in
// the process initialises (plugins load Ceres and PCL, which bring their own), and OpenBLAS
// is opened at the first product rather than linked.
#include <cblas.h>
#include <dlfcn.h>

#include <cstdlib>

#include "dense.hpp"
#include "flowcalib/nn/nn.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib::nn {
namespace {

using Sgemm = decltype(&cblas_sgemm);

struct Blas {
  Sgemm sgemm = nullptr;
  std::string kernel;

  Blas() {
    void* lib = dlopen("libopenblas.so.0", RTLD_NOW | RTLD_LOCAL);
    if (!lib) throw Error(std::string("nn: cannot load OpenBLAS (libopenblas.so.0, Debian libopenblas0): ") + dlerror());
    sgemm = reinterpret_cast<Sgemm>(dlsym(lib, "cblas_sgemm"));
    const auto set_threads = reinterpret_cast<decltype(&openblas_set_num_threads)>(dlsym(lib, "openblas_set_num_threads"));
    const auto core = reinterpret_cast<char* (*)()>(dlsym(lib, "openblas_get_corename"));
    if (!sgemm || !set_threads) throw Error("nn: libopenblas.so.0 lacks cblas_sgemm or openblas_set_num_threads");
    set_threads(1);
    kernel = core ? core() : "unknown";
  }
};

__attribute__((constructor)) void choose_openblas_kernel() {
#if defined(__x86_64__) && defined(__GNUC__)
  __builtin_cpu_init();  // constructors may run before the compiler's own CPU probe
  if (!std::getenv("OPENBLAS_CORETYPE") && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl"))
    setenv("OPENBLAS_CORETYPE", "SKYLAKEX", 0);
#endif
}

const Blas& blas() {
  static const Blas instance;
  return instance;
}

}  // namespace

std::string gemm_kernel() { return blas().kernel; }

void check_product_shapes(const char* what, long m, long k, long kb, long n, long rows, long cols) {
  if (k != kb || rows != m || cols != n)
    throw Error(std::string("nn::") + what + ": shapes do not match (" + std::to_string(m) + "x" + std::to_string(k) +
                " by " + std::to_string(kb) + "x" + std::to_string(n) + " into " + std::to_string(rows) + "x" +
                std::to_string(cols) + ")");
}

void gemm(bool transpose_a, bool transpose_b, float alpha, ConstView a, ConstView b, float beta, Eigen::Ref<Tensor> c) {
  const auto m = transpose_a ? a.cols() : a.rows(), k = transpose_a ? a.rows() : a.cols();
  const auto n = transpose_b ? b.rows() : b.cols(), kb = transpose_b ? b.cols() : b.rows();
  check_product_shapes("gemm", m, k, kb, n, c.rows(), c.cols());
  if (m == 0 || n == 0) return;
  if (beta == 0.0F) {  // one pass over C: OpenBLAS zeroes C a column at a time, a memset call each
    c.setZero();
    beta = 1.0F;
  }
  if (k == 0) {
    c *= beta;
    return;
  }
  blas().sgemm(CblasColMajor, transpose_a ? CblasTrans : CblasNoTrans, transpose_b ? CblasTrans : CblasNoTrans,
               static_cast<int>(m), static_cast<int>(n), static_cast<int>(k), alpha, a.data(),
               static_cast<int>(a.rows()), b.data(), static_cast<int>(b.rows()), beta, c.data(), static_cast<int>(c.outerStride()));
}

}  // namespace flowcalib::nn
