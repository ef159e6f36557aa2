// Adam (Kingma & Ba 2015) as torch.optim.Adam computes it, and AdamW (Loshchilov & Hutter
// 2019) with the decay decoupled from the gradient.
#include <algorithm>
#include <cmath>

#include "flowcalib/nn/nn.hpp"
#include "flowcalib/util/error.hpp"
#include "simd.hpp"

namespace flowcalib::nn {
namespace {

struct Update {
  float keep, l2, beta1, beta2, step, root_c2, eps;
};

// Element by element, vectorised for the CPU at hand. Built without fused multiply-adds and
// without errno for sqrt, every variant rounds each operation as IEEE does, so any cut among
// threads gives the same numbers.
FLOWCALIB_SIMD_CLONES void adam_update(float* __restrict value, const float* __restrict grad, float* __restrict m,
                                       float* __restrict v, long n, const Update& u) {
  for (long i = 0; i < n; ++i) {
    value[i] *= u.keep;                          // AdamW's decoupled decay
    const float g = grad[i] + u.l2 * value[i];  // torch.optim.Adam's L2 term
    m[i] = u.beta1 * m[i] + (1.0F - u.beta1) * g;
    v[i] = u.beta2 * v[i] + (1.0F - u.beta2) * g * g;
    value[i] -= u.step * m[i] / (std::sqrt(v[i]) / u.root_c2 + u.eps);
  }
}

}  // namespace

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
  Update u;
  const float c1 = 1.0F - std::pow(o_.beta1, static_cast<float>(t_));
  const float c2 = 1.0F - std::pow(o_.beta2, static_cast<float>(t_));
  u.keep = o_.decoupled ? 1.0F - o_.lr * o_.weight_decay : 1.0F;
  u.l2 = o_.decoupled ? 0.0F : o_.weight_decay;
  u.beta1 = o_.beta1, u.beta2 = o_.beta2, u.step = o_.lr / c1, u.root_c2 = std::sqrt(c2), u.eps = o_.eps;
  const int tasks = pool ? pool->threads() : 1;
  const auto update = [&](int task) {
    for (std::size_t i = 0; i < params_.size(); ++i) {
      auto& p = *params_[i];
      const auto [begin, end] = block_range(p.value.size(), tasks, task);
      adam_update(p.value.data() + begin, p.grad.data() + begin, m_[i].data() + begin, v_[i].data() + begin, end - begin, u);
    }
  };
  if (pool)
    pool->run(tasks, update);
  else
    update(0);
}

}  // namespace flowcalib::nn
