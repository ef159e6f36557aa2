#pragma once
// The Linear layer's three products, through the toolkit's own AVX2 kernels where the
// output has a multiple of 16 rows and the CPU has AVX2 and FMA, else through gemm (BLAS).
// The kernels read the activations where they lie (a point's features are one contiguous
// column), so nothing but the small weight matrix is ever repacked; they start from the
// bias and apply the ReLU before storing, so a forward layer is a single pass over its output.
#include <vector>

#include "flowcalib/nn.hpp"

namespace flowcalib::nn::dense {

// W^T in the kernels' 16-row panels, for d(loss)/dx; empty where the fallback serves.
void pack_transposed(ConstView w, std::vector<float>& panels);
// dx = W^T dz, with `panels` from pack_transposed(w).
void transposed_product(ConstView w, const std::vector<float>& panels, ConstView dz, View dx);
// dw += dz x^T.
void add_outer_products(ConstView dz, ConstView x, View dw);

}  // namespace flowcalib::nn::dense
