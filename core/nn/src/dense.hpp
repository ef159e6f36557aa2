#pragma once
// The Linear layer's three products, through the toolkit's own AVX2 kernels where the
// output has a multiple of 16 rows and the CPU has AVX2 and FMA (and OpenBLAS does not run
// AVX-512 kernels), else through gemm (BLAS). The kernels read the activations where they lie
// (a point's features are one contiguous column), so nothing but the small weight matrix is
// ever repacked. The forward kernel starts from the bias and applies the ReLU before storing.
// The backward applies the ReLU's mask to d(loss)/dy and sums the bias gradient in one pass,
// then d(loss)/dx, which asks for the layer's stored input on the way, then dW.
#include <vector>

#include "flowcalib/nn/nn.hpp"

namespace flowcalib::nn {
// Throws an Error naming `what` unless (m x k) by (kb x n) into (rows x cols) fits.
void check_product_shapes(const char* what, long m, long k, long kb, long n, long rows, long cols);
}  // namespace flowcalib::nn

namespace flowcalib::nn::dense {

// W^T in the kernels' 16-row panels, for d(loss)/dx; empty where the fallback serves.
void pack_transposed(ConstView w, std::vector<float>& panels);
// The gradients of a block: dz = d(loss)/dy becomes d(loss)/dz in place, zero where relu_y
// (the ReLU's output, when given) is not positive; db += dz's row sums; dx = W^T dz unless dx
// is empty, with `panels` from pack_transposed(w); dw += dz x^T.
void gradients(ConstView w, const std::vector<float>& panels, View dz, const float* relu_y, ConstView x, View dw, float* db,
               View dx);

}  // namespace flowcalib::nn::dense
