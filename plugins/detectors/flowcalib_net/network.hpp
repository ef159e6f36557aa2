#pragma once
// The FlowCalib detection network (paper III-D and III-E; docs/PROTOCOL.md section 6):
//   learned branch:   flow vectors -> [1x1 conv 64, BN, ReLU] -> [1x1 conv 128, BN, ReLU]
//                     -> max and mean over the sample's points (256)
//   geometric branch: standardised `geometric` features -> [Linear, BN, ReLU] x (256, 128, 128)
//   the embeddings concatenated -> global head Linear, ReLU, Linear (1 logit)
//                               -> axis head   Linear, ReLU, Linear (3 logits: roll, pitch, yaw)
#include "flowcalib/nn/nn.hpp"

namespace flowcalib::flowcalib_net {

struct Shape {
  bool geometric = true, learned = true;
  int geometric_size = 0;        // values of the geometric block
  int points = 0, channels = 0;  // rows and columns of the learned block
  int head_width = 128;
};

// One batch: the geometric features (geometric_size x B) and the flow vectors, a sample's
// `points` columns after another (channels x B * points).
struct Batch {
  nn::Tensor geometric, learned;
};

class Network {
 public:
  Network(const Shape& shape, Rng& rng);
  // Logits, 4 x B: the global one, then roll, pitch, yaw. `batch` must outlive backward.
  const nn::Tensor& forward(const Batch& batch, ThreadPool& pool);
  void backward(const nn::Tensor& d_logits, ThreadPool& pool);
  void set_training(bool training);
  [[nodiscard]] std::vector<nn::Parameter*> parameters();
  // Everything a trained network is: parameter values, then BatchNorm's running statistics.
  [[nodiscard]] std::vector<nn::Tensor> state_values();
  void set_state(const std::vector<nn::Tensor>& values);  // an Error if a shape differs
  [[nodiscard]] const Shape& shape() const { return shape_; }

 private:
  [[nodiscard]] std::vector<nn::Sequential*> parts();
  [[nodiscard]] std::vector<nn::Tensor*> state();
  Shape shape_;
  nn::Sequential learned_, geometric_, global_head_, axis_head_;
  int learned_rows_ = 0;
  nn::Tensor embedding_, logits_, d_global_, d_axis_, d_embedding_;
};

}  // namespace flowcalib::flowcalib_net
