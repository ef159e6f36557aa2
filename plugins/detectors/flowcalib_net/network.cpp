#include "network.hpp"

#include "flowcalib/util/error.hpp"

namespace flowcalib::flowcalib_net {

using nn::BatchNorm;
using nn::Linear;
using nn::Sequential;
using nn::Tensor;

namespace {

// Linear, BatchNorm, ReLU (the last two as one layer).
void add_block(Sequential& net, int in, int out, Rng& rng) {
  net.add(std::make_unique<Linear>(in, out, rng));
  net.add(std::make_unique<BatchNorm>(out, true));
}

Sequential head(int in, int width, int out, Rng& rng) {
  Sequential net;
  net.add(std::make_unique<Linear>(in, width, rng, true));
  net.add(std::make_unique<Linear>(width, out, rng));
  return net;
}

}  // namespace

Network::Network(const Shape& shape, Rng& rng) : shape_(shape) {
  if (!shape.geometric && !shape.learned) throw Error("flowcalib_net: no branch chosen");
  int rows = 0;
  if (shape.learned) {
    add_block(learned_, shape.channels, 64, rng);
    add_block(learned_, 64, 128, rng);
    learned_.add(std::make_unique<nn::MaxMeanPool>(shape.points));
    learned_rows_ = 256;
    rows += learned_rows_;
  }
  if (shape.geometric) {
    add_block(geometric_, shape.geometric_size, 256, rng);
    add_block(geometric_, 256, 128, rng);
    add_block(geometric_, 128, 128, rng);
    rows += 128;
  }
  global_head_ = head(rows, shape.head_width, 1, rng);
  axis_head_ = head(rows, shape.head_width, 3, rng);
}

const Tensor& Network::forward(const Batch& batch, ThreadPool& pool) {
  const Eigen::Index b = shape_.learned ? batch.learned.cols() / shape_.points : batch.geometric.cols();
  embedding_.resize((shape_.learned ? learned_rows_ : 0) + (shape_.geometric ? 128 : 0), b);
  if (shape_.learned) embedding_.topRows(learned_rows_) = learned_.forward(batch.learned, pool);
  if (shape_.geometric) embedding_.bottomRows(128) = geometric_.forward(batch.geometric, pool);
  logits_.resize(4, b);
  logits_.topRows(1) = global_head_.forward(embedding_, pool);
  logits_.bottomRows(3) = axis_head_.forward(embedding_, pool);
  return logits_;
}

void Network::backward(const Tensor& d_logits, ThreadPool& pool) {
  d_global_ = d_logits.topRows(1);
  d_axis_ = d_logits.bottomRows(3);
  d_embedding_ = global_head_.backward(d_global_, pool, true);
  d_embedding_ += axis_head_.backward(d_axis_, pool, true);
  if (shape_.learned) learned_.backward(d_embedding_.topRows(learned_rows_), pool, false);
  if (shape_.geometric) geometric_.backward(d_embedding_.bottomRows(128), pool, false);
}

std::vector<Sequential*> Network::parts() {
  std::vector<Sequential*> out;
  if (shape_.learned) out.push_back(&learned_);
  if (shape_.geometric) out.push_back(&geometric_);
  out.push_back(&global_head_);
  out.push_back(&axis_head_);
  return out;
}

void Network::set_training(bool training) {
  for (auto* p : parts()) p->set_training(training);
}

std::vector<nn::Parameter*> Network::parameters() {
  std::vector<nn::Parameter*> out;
  for (auto* p : parts())
    for (auto* q : p->parameters()) out.push_back(q);
  return out;
}

std::vector<Tensor*> Network::state() {
  std::vector<Tensor*> out;
  for (auto* p : parameters()) out.push_back(&p->value);
  for (auto* part : parts())
    for (auto* b : part->buffers()) out.push_back(b);
  return out;
}

std::vector<Tensor> Network::state_values() {
  std::vector<Tensor> out;
  for (auto* t : state()) out.push_back(*t);
  return out;
}

void Network::set_state(const std::vector<Tensor>& values) {
  const auto targets = state();
  if (values.size() != targets.size())
    throw Error("flowcalib_net: " + std::to_string(values.size()) + " tensors for a network of " + std::to_string(targets.size()));
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i].rows() != targets[i]->rows() || values[i].cols() != targets[i]->cols())
      throw Error("flowcalib_net: tensor " + std::to_string(i) + " is " + std::to_string(values[i].rows()) + " x " +
                  std::to_string(values[i].cols()) + ", the network's " + std::to_string(targets[i]->rows()) + " x " +
                  std::to_string(targets[i]->cols()));
    *targets[i] = values[i];
  }
}

}  // namespace flowcalib::flowcalib_net
