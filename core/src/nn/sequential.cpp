#include "flowcalib/error.hpp"
#include "flowcalib/nn.hpp"

namespace flowcalib::nn {
namespace {

ConstView columns(const Tensor& t, std::pair<long, long> range) {
  return {t.data() + range.first * t.rows(), t.rows(), range.second - range.first};
}

}  // namespace

void Sequential::prepare(Eigen::Index cols, ThreadPool& pool) {
  if (layers_.empty()) throw Error("nn::Sequential: no layers");
  if (cols == 0) throw Error("nn::Sequential: empty input");
  const int blocks = static_cast<int>((cols + kBlockColumns - 1) / kBlockColumns);
  const int workers = std::min(pool.threads(), blocks);
  if (blocks != blocks_ || workers != workers_) {
    blocks_ = blocks, workers_ = workers;
    for (auto& l : layers_) l->set_blocks(blocks, workers);
  }
}

const Tensor& Sequential::forward(const Tensor& x, ThreadPool& pool) {
  prepare(x.cols(), pool);
  cols_ = x.cols(), in_rows_ = x.rows();
  std::vector<const Tensor*> last(static_cast<std::size_t>(blocks_));
  pool.run(blocks_, [&](int block) {
    ConstView h = columns(x, block_range(x.cols(), blocks_, block));
    const Tensor* y = nullptr;
    for (auto& l : layers_) {
      y = &l->forward(h, block);
      new (&h) ConstView(y->data(), y->rows(), y->cols());  // Eigen::Map rebinds by placement
    }
    last[static_cast<std::size_t>(block)] = y;
  });
  out_.resize(last[0]->rows(), x.cols());
  for (int block = 0; block < blocks_; ++block) {
    const auto [begin, end] = block_range(x.cols(), blocks_, block);
    out_.middleCols(begin, end - begin) = *last[static_cast<std::size_t>(block)];
  }
  return out_;
}

const Tensor& Sequential::backward(const Tensor& dy, ThreadPool& pool, bool need_dx) {
  if (dy.cols() != cols_ || dy.rows() != out_.rows()) throw Error("nn::Sequential: gradient shape differs from the output");
  dx_.resize(need_dx ? in_rows_ : 0, need_dx ? cols_ : 0);
  // Task b runs on worker b % threads (ThreadPool's contract): the worker owns its partials.
  pool.run(blocks_, [&](int block) {
    const int worker = block % pool.threads();
    const auto range = block_range(cols_, blocks_, block);
    ConstView g = columns(dy, range);
    for (auto l = layers_.rbegin(); l != layers_.rend(); ++l) {
      const bool first = std::next(l) == layers_.rend();
      const Tensor& dx = (*l)->backward(g, block, worker, need_dx || !first);
      if (first) {
        if (need_dx) dx_.middleCols(range.first, range.second - range.first) = dx;
      } else {
        new (&g) ConstView(dx.data(), dx.rows(), dx.cols());
      }
    }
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
  for (int l = 0; l < hidden_layers; ++l) net.add(std::make_unique<Linear>(l == 0 ? in : width, width, rng, true));
  net.add(std::make_unique<Linear>(hidden_layers == 0 ? in : width, out, rng));
  return net;
}

void snapshot(const std::vector<Parameter*>& params, std::vector<Tensor>& values) {
  values.resize(params.size());
  for (std::size_t i = 0; i < params.size(); ++i) values[i] = params[i]->value;  // reuses the storage
}

void restore(const std::vector<Parameter*>& params, const std::vector<Tensor>& values) {
  if (params.size() != values.size())
    throw Error("nn::restore: " + std::to_string(values.size()) + " tensors for " + std::to_string(params.size()) + " parameters");
  for (std::size_t i = 0; i < params.size(); ++i) params[i]->value = values[i];
}

}  // namespace flowcalib::nn
