#include "flowcalib/pipeline/injection.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "flowcalib/config/params.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib {

namespace {

const ParamTable<InjectionOptions>& table() {
  static const auto instance = [] {
    ParamTable<InjectionOptions> t;
    t.add("mix", [](auto& o) -> auto& { return o.mix; },
          "weights of aligned, roll, pitch, yaw, roll+pitch, roll+yaw, pitch+yaw, roll+pitch+yaw (paper's set)")
        .add("min_deg", [](auto& o) -> auto& { return o.min_deg; }, "smallest |angle| of a perturbed axis, degrees")
        .add("max_deg", [](auto& o) -> auto& { return o.max_deg; }, "largest |angle| of a perturbed axis, degrees")
        .add("aligned_max_deg", [](auto& o) -> auto& { return o.aligned_max_deg; }, "unperturbed axes draw U[-a, a] degrees")
        .add("exact_mix", [](auto& o) -> auto& { return o.exact_mix; },
             "each split holds the mix's proportions exactly (the mix itself when it sums to the split's size) "
             "instead of each sample drawing its combination")
        .add_enum("frame", [](auto& o) -> auto& { return o.frame; },
                  {{AxisFrame::Vehicle, "vehicle"}, {AxisFrame::Lidar, "lidar"}},
                  "axes of roll, pitch, yaw: the vehicle's (x forward, y left, z up; ours), or the LiDAR's own "
                  "through its origin (roll about its x, pitch about its y: the paper's naming, docs/PROTOCOL.md)")
        .add_enum("magnitude", [](auto& o) -> auto& { return o.magnitude; },
                  {{Magnitude::PerAxis, "per_axis"}, {Magnitude::PerSample, "per_sample"}},
                  "per_axis: each perturbed axis draws its own |angle| (ours); per_sample: one |angle| shared by "
                  "the sample's perturbed axes, signs independent (Eq. 1's single alpha_err)");
    return t;
  }();
  return instance;
}

}  // namespace

std::vector<ParamSpec> injection_param_specs() { return table().specs(); }

void InjectionOptions::validate() const {
  if (mix.size() != kCombinations.size())
    throw Error("mix: expected 8 weights (aligned, roll, pitch, yaw, roll+pitch, roll+yaw, pitch+yaw, roll+pitch+yaw), got " +
                std::to_string(mix.size()));
  for (const double w : mix)
    if (!(w >= 0)) throw Error("mix: weights must be >= 0");
  if (std::accumulate(mix.begin(), mix.end(), 0.0) <= 0) throw Error("mix: all weights are 0");
  if (!(0 <= aligned_max_deg && aligned_max_deg < min_deg && min_deg <= max_deg))
    throw Error("min_deg: aligned_max_deg " + param_text(aligned_max_deg) + ", min_deg " + param_text(min_deg) + ", max_deg " +
                param_text(max_deg) + ": needs 0 <= aligned_max_deg < min_deg <= max_deg");
}

InjectionOptions injection_options(const Params& p) { return table().read(p); }

SampleTruth draw_injection(const InjectionOptions& o, Rng& rng) {
  const double total = std::accumulate(o.mix.begin(), o.mix.end(), 0.0);
  double u = rng.uniform() * total;
  std::size_t combination = 0;
  while (combination + 1 < o.mix.size() && u >= o.mix[combination]) u -= o.mix[combination++];
  return draw_injection(o, combination, rng);
}

std::vector<std::size_t> exact_combinations(const InjectionOptions& o, std::size_t n, Rng& rng) {
  const double total = std::accumulate(o.mix.begin(), o.mix.end(), 0.0);
  std::vector<std::size_t> count(o.mix.size());
  std::vector<std::pair<double, std::size_t>> remainder;  // (share left over, combination)
  std::size_t given = 0;
  for (std::size_t c = 0; c < o.mix.size(); ++c) {
    const double share = o.mix[c] * static_cast<double>(n) / total;
    count[c] = static_cast<std::size_t>(std::floor(share));
    given += count[c];
    remainder.emplace_back(share - std::floor(share), c);
  }
  std::stable_sort(remainder.begin(), remainder.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (std::size_t i = 0; given < n; ++i, ++given) ++count[remainder[i].second];
  std::vector<std::size_t> out;
  for (std::size_t c = 0; c < count.size(); ++c) out.insert(out.end(), count[c], c);
  for (std::size_t i = out.size(); i > 1; --i)
    std::swap(out[i - 1], out[std::min(i - 1, static_cast<std::size_t>(rng.uniform() * static_cast<double>(i)))]);
  return out;
}

SampleTruth draw_injection(const InjectionOptions& o, std::size_t combination, Rng& rng) {
  if (combination >= kCombinations.size()) throw Error("injection: no combination " + std::to_string(combination));
  // Combination c >= 1 names its axes by position: 1 r, 2 p, 3 y, 4 rp, 5 ry, 6 py, 7 rpy.
  static constexpr std::array<std::array<bool, 3>, 8> kAxes = {{{false, false, false},
                                                                {true, false, false},
                                                                {false, true, false},
                                                                {false, false, true},
                                                                {true, true, false},
                                                                {true, false, true},
                                                                {false, true, true},
                                                                {true, true, true}}};
  SampleTruth t;
  t.perturbed = kAxes[combination];
  t.frame = o.frame;
  const double shared = o.magnitude == Magnitude::PerSample ? rng.uniform(o.min_deg, o.max_deg) : 0.0;
  for (int a = 0; a < 3; ++a) {
    if (t.perturbed[static_cast<std::size_t>(a)]) {
      const double sign = rng.chance(0.5) ? 1.0 : -1.0;
      t.angles_deg[a] = sign * (o.magnitude == Magnitude::PerSample ? shared : rng.uniform(o.min_deg, o.max_deg));
    } else {
      t.angles_deg[a] = rng.uniform(-o.aligned_max_deg, o.aligned_max_deg);
    }
  }
  return t;
}

Eigen::Matrix3d injection_rotation(const SampleTruth& t) { return rotation_from_rpy(t.angles_deg * kDegToRad); }

InjectionFrame injection_frame(AxisFrame frame, const Eigen::Isometry3d& extrinsic) {
  if (frame == AxisFrame::Vehicle) return {};
  return {extrinsic.linear(), extrinsic.translation()};
}

Eigen::Isometry3d injection_transform(const SampleTruth& t, const InjectionFrame& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = f.axes * injection_rotation(t) * f.axes.transpose();
  T.translation() = f.pivot - T.linear() * f.pivot;
  return T;
}

EvaluationMode evaluation_mode(const std::string& name) {
  std::vector<std::string> known;
  for (const auto& [mode, label] : evaluation_mode_names())
    if (label == name) return mode;
    else known.push_back(label);
  throw Error("evaluation.mode: '" + name + "' is not one of " + join(known));
}

DriveTruth draw_drive_truth(const InjectionOptions& o, EvaluationMode mode, std::optional<std::size_t> combination,
                            double duration, Rng& rng) {
  DriveTruth d;
  if (mode == EvaluationMode::Keyframe) throw Error("draw_drive_truth: a keyframe-mode sample draws its own error");
  const SampleTruth drawn = combination ? draw_injection(o, *combination, rng) : draw_injection(o, rng);
  if (mode == EvaluationMode::Drive) return {drawn, drawn};
  d.before = draw_injection(o, 0, rng);
  d.after = d.before;
  if (!drawn.misaligned()) return d;
  for (std::size_t a = 0; a < 3; ++a)
    if (drawn.perturbed[a]) d.after.perturbed[a] = true, d.after.angles_deg[static_cast<Eigen::Index>(a)] = drawn.angles_deg[static_cast<Eigen::Index>(a)];
  d.knock_time = rng.uniform(0.25, 0.75) * duration;
  return d;
}

}  // namespace flowcalib
