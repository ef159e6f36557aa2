// Feature plugin `flow_points`: the learned branch's input (paper III-D, "Global Flow
// Features"). The flow vectors of all steps of a sample, pooled as `geometric` pools them,
// drawn without replacement to a fixed count; a row per vector: u_x, u_y, u_z, and with
// `positions` also the point it starts from, x, y, z. A sample with fewer vectors repeats
// draws to fill the count. The draw is seeded by `seed` and the vector count, so the same
// flow gives the same rows.
#include "flowcalib/util/error.hpp"
#include "flowcalib/plugin/plugin.hpp"
#include "flowcalib/util/rng.hpp"

namespace {

using namespace flowcalib;

struct Options {
  int points = 1024;
  bool positions = false;
  int seed = 0;

  void validate() const {
    if (points < 1 || points > 1 << 20) throw Error("points: " + std::to_string(points) + " is outside [1, 1048576]");
  }
};

class FlowPoints final : public FeatureExtractor {
 public:
  explicit FlowPoints(const Options& o) : o_(o) {}

  [[nodiscard]] Eigen::MatrixXf extract(const DetectorSample& sample) const override {
    const FlowField& flow = sample.flow;
    std::vector<std::pair<std::size_t, Eigen::Index>> vectors;  // (step, point)
    for (std::size_t k = 0; k < flow.steps.size(); ++k)
      for (Eigen::Index i = 0; i < flow.steps[k].cols(); ++i) vectors.emplace_back(k, i);
    if (vectors.empty()) throw Error("flow_points: the sample has no flow vectors");
    const auto n = static_cast<std::ptrdiff_t>(vectors.size());
    Rng rng(mix(static_cast<std::uint64_t>(o_.seed), static_cast<std::uint64_t>(n)));
    auto chosen = draw_indices(n, o_.points, rng);
    while (static_cast<int>(chosen.size()) < o_.points) chosen.push_back(static_cast<std::ptrdiff_t>(rng.uniform() * static_cast<double>(n)));
    std::vector<Matrix3X> start;
    if (o_.positions)
      for (std::size_t k = 0; k < flow.steps.size(); ++k) start.push_back(flow.positions(k));
    Eigen::MatrixXf out(o_.points, o_.positions ? 6 : 3);
    for (int r = 0; r < o_.points; ++r) {
      const auto [k, i] = vectors[static_cast<std::size_t>(chosen[static_cast<std::size_t>(r)])];
      out.row(r).head<3>() = flow.steps[k].col(i).transpose().cast<float>();
      if (o_.positions) out.row(r).tail<3>() = start[k].col(i).transpose().cast<float>();
    }
    return out;
  }

 private:
  Options o_;
};

const ParamTable<Options>& table() {
  static const auto t = ParamTable<Options>()
                            .add("points", [](auto& o) -> auto& { return o.points; }, "flow vectors per sample")
                            .add("positions", [](auto& o) -> auto& { return o.positions; },
                                 "append each vector's start point (x, y, z) to its row")
                            .add("seed", [](auto& o) -> auto& { return o.seed; }, "seed of the draw");
  return t;
}

PluginDescriptor describe() {
  PluginDescriptor p;
  p.kind = PluginKind::Features;
  p.name = "flow_points";
  p.description = "a fixed count of a sample's flow vectors (optionally with positions), for a learned branch";
  p.params = table().specs();
  p.make_features = [](const Params& params) -> std::unique_ptr<FeatureExtractor> {
    return std::make_unique<FlowPoints>(table().read(params));
  };
  return p;
}

}  // namespace

FLOWCALIB_PLUGIN(describe)
