#include "flowcalib/error.hpp"
#include "flowcalib/nn.hpp"

namespace flowcalib::nn {
namespace {

ConstView columns(const Tensor& t, std::pair<long, long> range) {
  return {t.data() + range.first * t.rows(), t.rows(), range.second - range.first};
}

// Runs `step` through the layers (forwards or backwards) on every block and gathers the
// blocks' last results into `out`, `cols` columns in all.
template <typename Step>
void run_blocks(const Tensor& in, int blocks, ThreadPool& pool, Tensor& out, Step step) {
  std::vector<const Tensor*> last(static_cast<std::size_t>(blocks));
  pool.run(blocks, [&](int block) { last[static_cast<std::size_t>(block)] = step(columns(in, block_range(in.cols(), blocks, block)), block); });
  if (!last[0]) {
    out.resize(0, 0);
    return;
  }
  out.resize(last[0]->rows(), in.cols());
  for (int block = 0; block < blocks; ++block) {
    const auto [begin, end] = block_range(in.cols(), blocks, block);
    out.middleCols(begin, end - begin) = *last[static_cast<std::size_t>(block)];
  }
}

}  // namespace

void Sequential::prepare(Eigen::Index cols, ThreadPool& pool) {
  if (layers_.empty()) throw Error("nn::Sequential: no layers");
  if (cols == 0) throw Error("nn::Sequential: empty input");
  const int blocks = static_cast<int>(std::min<Eigen::Index>(pool.threads(), cols));
  if (blocks != blocks_) {
    blocks_ = blocks;
    for (auto& l : layers_) l->set_blocks(blocks);
  }
}

const Tensor& Sequential::forward(const Tensor& x, ThreadPool& pool) {
  prepare(x.cols(), pool);
  cols_ = x.cols();
  run_blocks(x, blocks_, pool, out_, [&](ConstView h, int block) {
    const Tensor* y = nullptr;
    for (auto& l : layers_) {
      y = &l->forward(h, block);
      new (&h) ConstView(y->data(), y->rows(), y->cols());  // Eigen::Map rebinds by placement
    }
    return y;
  });
  return out_;
}

const Tensor& Sequential::backward(const Tensor& dy, ThreadPool& pool, bool need_dx) {
  if (dy.cols() != cols_ || dy.rows() != out_.rows()) throw Error("nn::Sequential: gradient shape differs from the output");
  run_blocks(dy, blocks_, pool, dx_, [&](ConstView g, int block) {
    const Tensor* dx = nullptr;
    for (auto l = layers_.rbegin(); l != layers_.rend(); ++l) {
      const bool first = std::next(l) == layers_.rend();
      dx = &(*l)->backward(g, block, need_dx || !first);
      if (first && !need_dx) return static_cast<const Tensor*>(nullptr);
      new (&g) ConstView(dx->data(), dx->rows(), dx->cols());
    }
    return dx;
  });
  for (auto& l : layers_) l->reduce_gradients();
  return dx_;
}

std::vector<Parameter*> Sequential::parameters() const {
  std::vector<Parameter*> out;
  for (const auto& l : layers_)
    for (auto* p : l->parameters()) out.push_back(p);
  return out;
}

void Sequential::zero_grad() {
  for (auto* p : parameters()) p->grad.setZero();
}

Sequential make_mlp(int in, int width, int hidden_layers, int out, Rng& rng) {
  Sequential net;
  for (int l = 0; l < hidden_layers; ++l) {
    net.add(std::make_unique<Linear>(l == 0 ? in : width, width, rng));
    net.add(std::make_unique<ReLU>());
  }
  net.add(std::make_unique<Linear>(hidden_layers == 0 ? in : width, out, rng));
  return net;
}

std::vector<Tensor> snapshot(const std::vector<Parameter*>& params) {
  std::vector<Tensor> out;
  out.reserve(params.size());
  for (const auto* p : params) out.push_back(p->value);
  return out;
}

void restore(const std::vector<Parameter*>& params, const std::vector<Tensor>& values) {
  if (params.size() != values.size()) throw Error("nn::restore: " + std::to_string(values.size()) + " tensors for " + std::to_string(params.size()) + " parameters");
  for (std::size_t i = 0; i < params.size(); ++i) params[i]->value = values[i];
}

}  // namespace flowcalib::nn
