#pragma once
// Training of the FlowCalib network: AdamW on the two heads' BCE losses with logits (the
// paper's III-E "Implementation Details"); standardised inputs, mini-batches and early
// stopping on the validation loss are ours: the paper gives no training schedule.
#include <functional>
#include <string>
#include <vector>

#include "flowcalib/plugin/plugin.hpp"
#include "network.hpp"

namespace flowcalib::flowcalib_net {

struct TrainOptions {
  int batch_size = 32;
  int max_epochs = 100;
  int patience = 10;          // epochs without a validation loss lower by min_delta
  double min_delta = 1e-4;
  float lr = 8e-3F, weight_decay = 1e-4F;
  bool balance_classes = false;  // pos_weight = negatives / positives per output (ours; false is plain BCE)
  int seed = 0;
};

// Per-feature mean and 1/std of the training inputs; a constant feature keeps scale 1.
struct Standardizer {
  Eigen::VectorXf mean, inv_std;
  void fit(const std::vector<const nn::Tensor*>& columns);  // each a features x n block
  [[nodiscard]] nn::Tensor apply(const nn::Tensor& x) const;
};

// The network's inputs of a set of samples, standardised, and their labels.
struct Inputs {
  std::vector<nn::Tensor> geometric;  // geometric_size x 1 each
  std::vector<nn::Tensor> learned;    // channels x points each
  nn::Tensor targets;                 // 4 x samples: misaligned, roll, pitch, yaw
  [[nodiscard]] std::size_t size() const { return static_cast<std::size_t>(targets.cols()); }
};

struct Scaling {
  Standardizer geometric, learned;
};

struct FeatureNames {
  std::vector<std::string> geometric = {"geometric"};  // their one-row blocks side by side
  std::string learned = "flow_points";
};

// A sample's block of a feature plugin; an Error names the sample and the plugin if absent.
const Eigen::MatrixXf& feature_block(const DetectorSample& s, const std::string& name);

// The geometric branch's blocks of a sample side by side; an Error names a block not of one row.
Eigen::RowVectorXf geometric_row(const DetectorSample& s, const FeatureNames& names);

// The raw (unstandardised) feature blocks of a sample, checked against the shape; an Error
// names the sample, the block and what is wrong.
nn::Tensor geometric_input(const DetectorSample& s, const FeatureNames& names, const Shape& shape);
nn::Tensor learned_input(const DetectorSample& s, const FeatureNames& names, const Shape& shape);

Inputs make_inputs(const LabelledSamples& set, const FeatureNames& names, const Shape& shape, const Scaling& scaling);
Batch make_batch(const Inputs& inputs, const std::vector<std::size_t>& rows, const Shape& shape);

struct TrainReport {
  int epochs = 0, best_epoch = 0;
  double best_validation_loss = 0;
  std::string curve_csv;  // epoch,train_loss,validation_loss,seconds
};

// Trains `net` in place and leaves it with the parameters of the lowest validation loss.
TrainReport train(Network& net, const Inputs& train_set, const Inputs& validation, const TrainOptions& o, ThreadPool& pool,
                  const std::function<void(const std::string&)>& log);

// The two heads' losses, each BCE with logits averaged over its entries, summed; their
// gradient into `grad` when given.
double detection_loss(const nn::Tensor& logits, const nn::Tensor& targets, const Eigen::Vector4f& pos_weight, nn::Tensor* grad);

}  // namespace flowcalib::flowcalib_net
