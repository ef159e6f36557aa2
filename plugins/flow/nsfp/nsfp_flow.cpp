// Flow plugin `nsfp`: Neural Scene Flow Prior (Li et al., NeurIPS 2021). A coordinate MLP f
// is fitted per pair so that x + f(x) lands on the target cloud (truncated Chamfer loss); a
// second MLP g maps the warped points back (cycle term). The flow of the lowest-loss
// iteration is returned, evaluated on every source point.
#include <chrono>
#include <cmath>

#include "flowcalib/nn/chamfer.hpp"
#include "flowcalib/plugin/plugin.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/interrupt.hpp"
#include "nsfp_options.hpp"

namespace {

using namespace flowcalib;
using namespace flowcalib::nsfp;
using nn::Tensor;

Matrix3X draw_points(const Matrix3X& m, int count, Rng& rng) { return m(Eigen::all, draw_indices(m.cols(), count, rng)); }

struct Networks {
  nn::Sequential f, g;
};

class NsfpFlow final : public FlowEstimator {
 public:
  explicit NsfpFlow(const Options& o) : o_(o), pool_(o.threads) {}

  PairFlow estimate(const Matrix3X& source, const Matrix3X& target, const FlowHint& hint) override {
    check_pair("nsfp", source, target, o_.min_points);
    Rng rng(static_cast<std::uint64_t>(o_.seed));
    const Tensor x = draw_points(source, o_.points, rng).cast<float>();
    const auto to_target = fit_loss(draw_points(target, o_.points, rng));
    const auto to_source = o_.cycle ? fit_loss(x.cast<double>()) : nullptr;
    if (!(o_.warm_start && hint.initial_motion && net_)) net_ = fresh_networks(rng);
    auto& [f, g] = *net_;
    std::vector<nn::Parameter*> params = f.parameters();
    if (o_.cycle)
      for (auto* p : g.parameters()) params.push_back(p);
    nn::Adam adam(params, {.lr = static_cast<float>(o_.lr), .weight_decay = static_cast<float>(o_.weight_decay)});

    double best_loss = INFINITY, stop_best = INFINITY;
    std::vector<Tensor> best_f, best_g;
    nn::snapshot(f.parameters(), best_f);
    nn::snapshot(g.parameters(), best_g);
    int bad = 0, it = 0;
    Tensor d_warped, d_back, d_flow;
    for (; it < o_.max_iterations; ++it) {
      throw_if_interrupted();
      f.zero_grad();
      g.zero_grad();
      const Tensor warped = x + f.forward(x, pool_);  // pc1 + f(pc1)
      // Truncation would count an overflowing flow as a zero loss: check the flow itself.
      if (!warped.allFinite()) throw Error("nsfp: the loss turned non-finite at iteration " + std::to_string(it) + " (the flow overflowed)");
      double loss = to_target->loss(warped, d_warped, pool_);
      if (o_.cycle) {
        const Tensor back = warped - g.forward(warped, pool_);  // pc1 + f - g(pc1 + f)
        loss += to_source->loss(back, d_back, pool_);
        d_warped += d_back;
        d_warped += g.backward(-d_back, pool_, true);
      }
      if (!std::isfinite(loss)) throw Error("nsfp: the loss turned non-finite at iteration " + std::to_string(it));
      if (loss <= best_loss) {  // the reference keeps the flow of the best loss before the step
        best_loss = loss;
        nn::snapshot(f.parameters(), best_f);
        if (o_.cycle) nn::snapshot(g.parameters(), best_g);
      }
      // Early stopping as the reference's EarlyStopping(min_delta, patience).
      if (loss < stop_best - o_.min_delta) {
        stop_best = loss;
        bad = 0;
      } else if (++bad >= o_.patience) {
        ++it;
        break;
      }
      f.backward(d_warped, pool_, false);
      adam.step(&pool_);
    }
    nn::restore(f.parameters(), best_f);
    nn::restore(g.parameters(), best_g);
    PairFlow out;
    out.iterations = it;
    out.flow = flow_of(source);
    return out;
  }

 private:
  [[nodiscard]] std::unique_ptr<nn::FitLoss> fit_loss(const Matrix3X& fixed) const {
    if (o_.loss == Loss::DistanceTransform) return std::make_unique<nn::DistanceTransformTarget>(fixed, o_.truncate, o_.dt_cell);
    return std::make_unique<nn::ChamferTarget>(fixed, o_.truncate);
  }

  Networks fresh_networks(Rng& rng) const {
    Networks n{nn::make_mlp(3, o_.filter_size, o_.layer_size, 3, rng), nn::make_mlp(3, o_.filter_size, o_.layer_size, 3, rng)};
    return n;
  }

  // f on every source point, in chunks to bound the activations kept for backward.
  Matrix3X flow_of(const Matrix3X& source) {
    constexpr Eigen::Index chunk = 8192;
    Matrix3X flow(3, source.cols());
    for (Eigen::Index c = 0; c < source.cols(); c += chunk) {
      const Eigen::Index n = std::min(chunk, source.cols() - c);
      const Tensor in = source.middleCols(c, n).cast<float>();
      flow.middleCols(c, n) = net_->f.forward(in, pool_).cast<double>();
    }
    return flow;
  }

  Options o_;
  ThreadPool pool_;
  std::optional<Networks> net_;
};

const ParamTable<Options>& table() {
  static const auto instance = [] {
    ParamTable<Options> t;
    t.add("points", [](auto& o) -> auto& { return o.points; }, "points drawn from each cloud for the fit")
        .add("filter_size", [](auto& o) -> auto& { return o.filter_size; }, "MLP width")
        .add("layer_size", [](auto& o) -> auto& { return o.layer_size; }, "Linear + ReLU layers before the output layer")
        .add("lr", [](auto& o) -> auto& { return o.lr; }, "Adam learning rate")
        .add("weight_decay", [](auto& o) -> auto& { return o.weight_decay; }, "Adam L2 weight decay")
        .add("max_iterations", [](auto& o) -> auto& { return o.max_iterations; }, "iteration limit per pair")
        .add("patience", [](auto& o) -> auto& { return o.patience; },
             "early stopping: iterations without a loss drop of min_delta (the reference's KITTI run uses 70)")
        .add("min_delta", [](auto& o) -> auto& { return o.min_delta; }, "early stopping: the drop that counts")
        .add("truncate", [](auto& o) -> auto& { return o.truncate; }, "squared distances at or beyond this count as 0, m^2")
        .add("cycle", [](auto& o) -> auto& { return o.cycle; }, "fit the backward network and its cycle term")
        .add_enum("loss", [](auto& o) -> auto& { return o.loss; },
                  {{Loss::Chamfer, "chamfer"}, {Loss::DistanceTransform, "distance_transform"}},
                  "fit loss: the reference's Chamfer, or a distance transform of the target (Li et al. 2023)")
        .add("dt_cell", [](auto& o) -> auto& { return o.dt_cell; }, "distance-transform grid cell, m")
        .add("warm_start", [](auto& o) -> auto& { return o.warm_start; },
             "start from the previous pair's networks when the flow chain continues (changes results)")
        .add("threads", [](auto& o) -> auto& { return o.threads; },
             "threads of the fit (<= 0: one per usable CPU; 1 when run.threads already fills the cores)")
        .add("seed", [](auto& o) -> auto& { return o.seed; }, "seed of the initialisation and the point draw")
        .add("min_points", [](auto& o) -> auto& { return o.min_points; }, "fewer points in either cloud is an error");
    return t;
  }();
  return instance;
}

PluginDescriptor describe() {
  PluginDescriptor p;
  p.kind = PluginKind::Flow;
  p.name = "nsfp";
  p.description = "Neural Scene Flow Prior: a coordinate MLP fitted per pair (Li et al. 2021)";
  p.params = table().specs();
  p.make_flow = [](const Params& params) -> std::unique_ptr<FlowEstimator> {
    return std::make_unique<NsfpFlow>(table().read(params));
  };
  return p;
}

}  // namespace

void flowcalib::nsfp::Options::validate() const {
  if (points < 1) throw Error("points: must be >= 1");
  if (filter_size < 1) throw Error("filter_size: must be >= 1");
  if (layer_size < 1) throw Error("layer_size: must be >= 1");
  if (!(lr > 0)) throw Error("lr: must be > 0");
  if (!(weight_decay >= 0)) throw Error("weight_decay: must be >= 0");
  if (max_iterations < 1) throw Error("max_iterations: must be >= 1");
  if (patience < 1) throw Error("patience: must be >= 1");
  if (!(min_delta >= 0)) throw Error("min_delta: must be >= 0");
  if (!(truncate > 0)) throw Error("truncate: must be > 0");
  if (!(dt_cell > 0)) throw Error("dt_cell: must be > 0");
  if (min_points < 1) throw Error("min_points: must be >= 1");
}

FLOWCALIB_PLUGIN(describe)
