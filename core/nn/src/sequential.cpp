#include <utility>

#include "flowcalib/nn/nn.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib::nn {
namespace {

template <class M>
ConstView columns(const M& t, std::pair<long, long> range) {
  return {t.data() + range.first * t.rows(), t.rows(), range.second - range.first};
}

}  // namespace

void Sequential::split_stretches() {
  stretches_.clear();
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    const bool local = layers_[i]->column_local();
    if (local && !stretches_.empty() && stretches_.back().local) {
      stretches_.back().end = i + 1;
      continue;
    }
    Stretch s;
    s.begin = i, s.end = i + 1, s.local = local;
    stretches_.push_back(std::move(s));
  }
}

const Tensor& Sequential::forward_local(Stretch& s, const Tensor& x, ThreadPool& pool) {
  const int blocks = static_cast<int>((x.cols() + kBlockColumns - 1) / kBlockColumns);
  const int workers = std::min(pool.threads(), blocks);
  if (blocks != s.blocks || workers != s.workers) {
    s.blocks = blocks, s.workers = workers;
    for (std::size_t i = s.begin; i < s.end; ++i) layers_[i]->set_blocks(blocks, workers);
  }
  std::vector<const Tensor*> last(static_cast<std::size_t>(blocks));
  pool.run(blocks, [&](int block) {
    ConstView h = columns(x, block_range(x.cols(), blocks, block));
    const Tensor* y = nullptr;
    for (std::size_t i = s.begin; i < s.end; ++i) {
      y = &layers_[i]->forward(h, block);
      new (&h) ConstView(y->data(), y->rows(), y->cols());  // Eigen::Map rebinds by placement
    }
    last[static_cast<std::size_t>(block)] = y;
  });
  s.out.resize(last[0]->rows(), x.cols());
  for (int block = 0; block < blocks; ++block) {
    const auto [begin, end] = block_range(x.cols(), blocks, block);
    s.out.middleCols(begin, end - begin) = *last[static_cast<std::size_t>(block)];
  }
  return s.out;
}

const Tensor& Sequential::forward(const Tensor& x, ThreadPool& pool) {
  if (layers_.empty()) throw Error("nn::Sequential: no layers");
  if (x.cols() == 0) throw Error("nn::Sequential: empty input");
  if (stretches_.empty()) split_stretches();
  const Tensor* h = &x;
  for (auto& s : stretches_) {
    s.cols = h->cols(), s.in_rows = h->rows();
    if (!s.local) layers_[s.begin]->set_pool(pool);
    h = s.local ? &forward_local(s, *h, pool)
                : &layers_[s.begin]->forward(ConstView(h->data(), h->rows(), h->cols()), 0);
  }
  output_ = h;
  return *h;
}

void Sequential::backward_local(Stretch& s, ThreadPool& pool, bool need_dx) {
  if (blocks_.size() < static_cast<std::size_t>(pool.threads())) blocks_.resize(static_cast<std::size_t>(pool.threads()));
  const ConstView dy = std::as_const(whole_).current();
  View dx = need_dx ? whole_.spare(s.in_rows, s.cols) : View(nullptr, 0, 0);
  // Task b runs on worker b % threads (ThreadPool's contract): the worker owns its partials.
  pool.run(s.blocks, [&](int block) {
    const int worker = block % pool.threads();
    auto& g = blocks_[static_cast<std::size_t>(worker)];
    const auto range = block_range(s.cols, s.blocks, block);
    g.assign(columns(dy, range));
    for (std::size_t i = s.end; i-- > s.begin;) layers_[i]->backward(g, block, worker, need_dx || i > s.begin);
    if (need_dx) dx.middleCols(range.first, range.second - range.first) = std::as_const(g).current();
  });
  if (need_dx) whole_.flip();
}

const Tensor& Sequential::backward(const Tensor& dy, ThreadPool& pool, bool need_dx) {
  if (output_ == nullptr) throw Error("nn::Sequential: backward before forward");
  if (dy.cols() != output_->cols() || dy.rows() != output_->rows())
    throw Error("nn::Sequential: gradient shape differs from the output");
  whole_.assign(ConstView(dy.data(), dy.rows(), dy.cols()));
  for (std::size_t k = stretches_.size(); k-- > 0;) {
    auto& s = stretches_[k];
    const bool dx = need_dx || k > 0;
    if (s.local) {
      backward_local(s, pool, dx);
    } else {
      layers_[s.begin]->set_pool(pool);
      layers_[s.begin]->backward(whole_, 0, 0, dx);
    }
  }
  pool.run(pool.threads(), [&](int task) {
    for (auto& l : layers_) l->reduce_gradients(task, pool.threads());
  });
  if (!need_dx) return empty_;
  dx_ = std::as_const(whole_).current();
  return dx_;
}

std::vector<Parameter*> Sequential::parameters() const {
  std::vector<Parameter*> out;
  for (const auto& l : layers_)
    for (auto* p : l->parameters()) out.push_back(p);
  return out;
}

std::vector<Tensor*> Sequential::buffers() const {
  std::vector<Tensor*> out;
  for (const auto& l : layers_)
    for (auto* b : l->buffers()) out.push_back(b);
  return out;
}

void Sequential::set_training(bool training) {
  for (auto& l : layers_) l->set_training(training);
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
