// Adam (Kingma & Ba 2015) as torch.optim.Adam computes it, and AdamW (Loshchilov & Hutter
// 2019) with the decay decoupled from the gradient.
#include <algorithm>
#include <cmath>

#include "flowcalib/error.hpp"
#include "flowcalib/nn.hpp"

namespace flowcalib::nn {

void AdamOptions::validate() const {
  if (!(lr > 0)) throw Error("adam: lr must be > 0, got " + std::to_string(lr));
  if (!(beta1 >= 0 && beta1 < 1)) throw Error("adam: beta1 must be in [0, 1), got " + std::to_string(beta1));
  if (!(beta2 >= 0 && beta2 < 1)) throw Error("adam: beta2 must be in [0, 1), got " + std::to_string(beta2));
  if (!(eps > 0)) throw Error("adam: eps must be > 0");
  if (!(weight_decay >= 0)) throw Error("adam: weight_decay must be >= 0, got " + std::to_string(weight_decay));
}

Adam::Adam(std::vector<Parameter*> params, const AdamOptions& options) : params_(std::move(params)), o_(options) {
  o_.validate();
  reset();
}

void Adam::reset() {
  m_.clear();
  v_.clear();
  for (const auto* p : params_) {
    m_.push_back(Tensor::Zero(p->value.rows(), p->value.cols()));
    v_.push_back(Tensor::Zero(p->value.rows(), p->value.cols()));
  }
  t_ = 0;
}

void Adam::step(ThreadPool* pool) {
  ++t_;
  const float c1 = 1.0F - std::pow(o_.beta1, static_cast<float>(t_));
  const float c2 = 1.0F - std::pow(o_.beta2, static_cast<float>(t_));
  const float step = o_.lr / c1, root_c2 = std::sqrt(c2);
  const int tasks = pool ? pool->threads() : 1;
  // Element by element, but Eigen's vectorised square root is not the correctly rounded one
  // its scalar tail uses: the cuts fall on multiples of 16 values, so that every value
  // goes the same way on any number of threads.
  constexpr Eigen::Index kCut = 16;
  const auto update = [&](int task) {
    for (std::size_t i = 0; i < params_.size(); ++i) {
      auto& p = *params_[i];
      const auto [first, last] = block_range((p.value.size() + kCut - 1) / kCut, tasks, task);
      const Eigen::Index begin = first * kCut, end = std::min(last * kCut, p.value.size());
      const auto range = [&](Tensor& t) { return Eigen::Map<Eigen::ArrayXf>(t.data() + begin, end - begin); };
      auto value = range(p.value), g = range(p.grad), m = range(m_[i]), v = range(v_[i]);
      if (o_.decoupled)
        value *= 1.0F - o_.lr * o_.weight_decay;
      else if (o_.weight_decay > 0)
        g += o_.weight_decay * value;
      m = o_.beta1 * m + (1.0F - o_.beta1) * g;
      v = o_.beta2 * v + (1.0F - o_.beta2) * g.square();
      value -= step * m / (v.sqrt() / root_c2 + o_.eps);
    }
  };
  if (pool)
    pool->run(tasks, update);
  else
    update(0);
}

}  // namespace flowcalib::nn
