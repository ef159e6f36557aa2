// Detector plugin `motion_geometry`: the analytic baseline. Reads roll, pitch and yaw from
// the rigid motion in the flow and from the ground plane (flowcalib/geometry/motion_cues.hpp), as the
// `motion_cues` feature block holds them (so a run need not keep the flows), fuses
// the cues by their fitted noise (noise_model.hpp), and turns each estimate into
// P(|angle| > threshold). Nothing is learned but biases, noise scales and decision
// thresholds, all fit on the training split and kept as the variant's model.fcm (fitted.hpp). It reasons about the vehicle's axes and answers
// about the run's (axis_frame.hpp).
#include <cmath>
#include <functional>

#include "fitted.hpp"
#include "flowcalib/eval/metrics.hpp"
#include "flowcalib/geometry/axis_frame.hpp"
#include "flowcalib/geometry/motion_cues.hpp"
#include "flowcalib/nn/nn.hpp"
#include "flowcalib/plugin/plugin.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"

namespace {

using namespace flowcalib;
using namespace flowcalib::motion_geometry;

struct Options {
  std::array<bool, 3> use_cue = {true, true, true};
  std::string cue_block = "motion_cues";
  double threshold_deg = 0.45;
  double observable_sigma_deg = 1.0;
  std::string model;  // a fitted model.fcm to use instead of fitting
  bool calibrate = false;
  bool refit_references = false;  // with model: each cue's reference from the training split
  NoiseFit noise_fit = NoiseFit::Capped;

  void validate() const {  // an Error "KEY: what is wrong" for the first broken constraint
    if (!(threshold_deg > 0)) throw Error("threshold_deg: must be > 0");
    if (!(observable_sigma_deg > 0)) throw Error("observable_sigma_deg: must be > 0");
    nn::check_model_param(model, "model");
    if (refit_references && model.empty()) throw Error("refit_references: needs model: PATH, the model whose references it refits");
  }
};

class MotionGeometry final : public Detector {
 public:
  explicit MotionGeometry(Options o) : o_(std::move(o)) {}

  [[nodiscard]] std::vector<std::string> required_features() const override { return {o_.cue_block}; }
  [[nodiscard]] bool reads_flow() const override { return false; }
  [[nodiscard]] bool estimates_angles() const override { return true; }

  void fit(const FitContext& context) override {
    if (o_.model.empty()) {
      fit_noise_and_thresholds(context.train, context.validation, context.log);
    } else {
      fitted_ = load_fitted(o_.model);
      if (fitted_.use_cue != o_.use_cue)
        throw Error(o_.model + ": the model was fitted with other cues (use_translation, use_rotation_axis, use_ground) than this variant's");
      context.log("  motion_geometry: loaded " + o_.model + (o_.refit_references ? "" : "; nothing fitted"));
      if (o_.refit_references) refit_references(context.train, context.log);
    }
    save_fitted(context.output_dir / "model.fcm", fitted_);
  }

  [[nodiscard]] Prediction predict(const DetectorSample& sample) const override {
    Prediction p = fuse(cues_of(sample));
    for (std::size_t a = 0; a < 3; ++a) p.axis_misaligned[a] = p.p_axis[a] >= fitted_.thresholds[a];
    p.misaligned = p.p_global >= fitted_.thresholds[3];
    return prediction_in_axes(p, sample.axes);
  }

 private:
  void fit_noise_and_thresholds(const LabelledSamples& train, const LabelledSamples& validation,
                                const std::function<void(const std::string&)>& log) {
    const auto& samples = train.samples;
    if (samples.empty()) throw Error("motion_geometry: no training samples (to test on a dataset without any, give model: PATH of a fitted variant)");
    fitted_.use_cue = o_.use_cue;
    const auto residuals_of = residuals(train);
    std::vector<std::string> unfitted;
    for (int c = 0; c < 3; ++c)
      for (int a = 0; a < 3; ++a) {
        if (!kCueReadsAxis[c][a]) continue;
        const auto& [residuals, weights] = residuals_of[c][a];
        fitted_.noise[c][a] = fit_noise_model(residuals, weights, o_.noise_fit);
        if (o_.use_cue[static_cast<std::size_t>(c)] && !fitted_.noise[c][a].fitted)
          unfitted.push_back(std::string(kCueNames[c]) + " " + kAxisNames[a] + " (" + std::to_string(residuals.size()) + ")");
      }
    if (!unfitted.empty())
      log("  motion_geometry: fewer than " + std::to_string(kMinNoiseSamples) + " training samples with evidence for " + join(unfitted) +
          ": those cues are not used on those axes (an axis no cue reads is unobservable)");
    if (o_.calibrate) calibrate(validation.samples.empty() ? train : validation);
    const auto [scores, labels] = outputs(train);
    for (std::size_t k = 0; k < 4; ++k) fitted_.thresholds[k] = best_threshold(scores[k], labels[k]);
  }

  // Each cue's reading minus the truth, per axis it sees, with the evidence's weight, over
  // the samples of `set` where the cue has any.
  using Residuals = std::pair<std::vector<double>, std::vector<double>>;
  [[nodiscard]] std::array<std::array<Residuals, 3>, 3> residuals(const LabelledSamples& set) const {
    std::array<std::array<Residuals, 3>, 3> out;
    for (std::size_t i = 0; i < set.samples.size(); ++i) {
      const auto truth = truth_in_vehicle_axes(set.truths[i], set.samples[i]->axes);
      const auto readings = cues_of(*set.samples[i]);
      for (std::size_t c = 0; c < 3; ++c)
        for (std::size_t a = 0; a < 3; ++a)
          if (kCueReadsAxis[c][a] && readings[c].weight > 0) {
            out[c][a].first.push_back(readings[c].angle_deg[a] - truth.angles_deg[static_cast<Eigen::Index>(a)]);
            out[c][a].second.push_back(readings[c].weight);
          }
    }
    return out;
  }

  // The loaded model's references (its noise models' biases: what each cue reads of an
  // aligned sensor) re-estimated on `train`, as fit_noise_model does (the median residual):
  // the zero of one's own car from its known-good drives, the scales and thresholds kept.
  void refit_references(const LabelledSamples& train, const std::function<void(const std::string&)>& log) {
    const auto residuals_of = residuals(train);
    std::vector<std::string> changed, kept;
    for (std::size_t c = 0; c < 3; ++c)
      for (std::size_t a = 0; a < 3; ++a) {
        auto& n = fitted_.noise[c][a];
        if (!kCueReadsAxis[c][a] || !n.fitted || !o_.use_cue[c]) continue;
        const std::string name = std::string(kCueNames[c]) + " " + kAxisNames[a];
        const auto& residuals = residuals_of[c][a].first;
        if (residuals.size() < kMinReferenceSamples) {
          kept.push_back(name + " (" + std::to_string(residuals.size()) + ")");
          continue;
        }
        const double before = n.bias;
        n.bias = median(residuals);
        changed.push_back(name + " " + format_number(before, 2) + " -> " + format_number(n.bias, 2));
      }
    log("  motion_geometry: references refitted on " + std::to_string(train.samples.size()) + " training samples: " +
        (changed.empty() ? "none" : join(changed)) +
        (kept.empty() ? "" : "; the model's kept where fewer than " + std::to_string(kMinReferenceSamples) + " had evidence: " + join(kept)));
  }

  // fn(fused prediction, truth), both about the vehicle's axes, for each sample of `set`.
  template <class Fn>
  void each_fused(const LabelledSamples& set, Fn fn) const {
    for (std::size_t i = 0; i < set.samples.size(); ++i)
      fn(fuse(cues_of(*set.samples[i])), truth_in_vehicle_axes(set.truths[i], set.samples[i]->axes));
  }

  // Each output's probability and label over `set`: roll, pitch, yaw, global.
  [[nodiscard]] std::pair<std::array<std::vector<double>, 4>, std::array<std::vector<bool>, 4>> outputs(const LabelledSamples& set) const {
    std::array<std::vector<double>, 4> scores;
    std::array<std::vector<bool>, 4> labels;
    each_fused(set, [&](const Prediction& p, const SampleTruth& t) {
      for (std::size_t a = 0; a < 3; ++a) scores[a].push_back(p.p_axis[a]), labels[a].push_back(t.perturbed[a]);
      scores[3].push_back(p.p_global), labels[3].push_back(t.misaligned());
    });
    return {scores, labels};
  }

  // Sigma scales so that error / sigma has a standard deviation of 1 per axis, then Platt
  // scaling of the axes' probabilities, then of the global one, each on `set`.
  void calibrate(const LabelledSamples& set) {
    std::array<std::vector<double>, 3> z;
    each_fused(set, [&](const Prediction& p, const SampleTruth& t) {
      for (std::size_t a = 0; a < 3; ++a)
        if (std::isfinite(p.sigma_deg[a])) z[a].push_back((p.angle_deg[a] - t.angles_deg[static_cast<Eigen::Index>(a)]) / p.sigma_deg[a]);
    });
    for (std::size_t a = 0; a < 3; ++a) fitted_.sigma_scale[a] = fit_sigma_scale(z[a]);
    const auto [axis_scores, axis_labels] = outputs(set);
    for (std::size_t a = 0; a < 3; ++a) fitted_.platt[a] = fit_platt(axis_scores[a], axis_labels[a]);
    const auto [scores, labels] = outputs(set);  // the global probability is made from the calibrated axes'
    fitted_.platt[3] = fit_platt(scores[3], labels[3]);
  }

  [[nodiscard]] std::array<CueReading, 3> cues_of(const DetectorSample& s) const {
    const auto block = s.features.find(o_.cue_block);
    if (block == s.features.end()) throw Error("motion_geometry: sample " + s.id + " has no '" + o_.cue_block + "' features");
    try {
      return cues_from_block(block->second);
    } catch (const Error& e) {
      throw Error("motion_geometry: sample " + s.id + ": " + e.what());
    }
  }

  [[nodiscard]] Prediction fuse(const std::array<CueReading, 3>& cues) const {
    Prediction p;
    double p_aligned = 1.0;
    for (int a = 0; a < 3; ++a) {
      const auto ua = static_cast<std::size_t>(a);
      double information = 0, weighted = 0;
      for (int c = 0; c < 3; ++c) {
        const auto& r = cues[static_cast<std::size_t>(c)];
        const auto& n = fitted_.noise[c][a];
        if (!o_.use_cue[static_cast<std::size_t>(c)] || !kCueReadsAxis[c][a] || !n.fitted || r.weight <= 0) continue;
        const double inv = 1.0 / n.variance(r.weight);
        information += inv;
        weighted += inv * (r.angle_deg[ua] - n.bias);
      }
      if (information <= 0) {  // nothing reads this axis in this sample
        p.angle_deg[ua] = 0, p.sigma_deg[ua] = NAN, p.p_axis[ua] = 0.5;
        p_aligned *= 0.5;
        continue;
      }
      const double evidence_sigma = std::sqrt(1.0 / information);  // observability is about evidence, before calibration
      const double mean = weighted / information, sigma = evidence_sigma * fitted_.sigma_scale[ua];
      const auto cdf = [&](double x) { return 0.5 * std::erfc(-(x - mean) / (sigma * M_SQRT2)); };
      p.angle_deg[ua] = mean;
      p.sigma_deg[ua] = sigma;
      p.observable[ua] = evidence_sigma <= o_.observable_sigma_deg;
      p.p_axis[ua] = fitted_.platt[ua].apply(std::clamp(1.0 - (cdf(o_.threshold_deg) - cdf(-o_.threshold_deg)), 0.0, 1.0));
      p_aligned *= 1.0 - p.p_axis[ua];
    }
    p.p_global = fitted_.platt[3].apply(1.0 - p_aligned);
    return p;
  }

  Options o_;
  Fitted fitted_;
};

const ParamTable<Options>& table() {
  static const auto instance = [] {
    ParamTable<Options> t;
    t.add("use_translation", [](auto& o) -> auto& { return o.use_cue[kTranslation]; },
          "read yaw and pitch from the direction of travel")
        .add("use_rotation_axis", [](auto& o) -> auto& { return o.use_cue[kRotationAxis]; },
             "read roll and pitch from the yaw axis while turning")
        .add("use_ground", [](auto& o) -> auto& { return o.use_cue[kGround]; },
             "read roll and pitch from the ground plane preprocessing fitted")
        .add("threshold_deg", [](auto& o) -> auto& { return o.threshold_deg; },
             "an axis counts as misaligned above this |angle|, degrees")
        .add("observable_sigma_deg", [](auto& o) -> auto& { return o.observable_sigma_deg; },
             "an axis is observable when its sigma (before calibrate's scale) is below this: above, it carries too little to count")
        .add("model", [](auto& o) -> auto& { return o.model; }, "a fitted model.fcm (a variant's) to use instead of fitting")
        .add("refit_references", [](auto& o) -> auto& { return o.refit_references; },
             "with model: re-estimate each cue's reference (what it reads of an aligned sensor) on the training split, "
             "keeping the model's noise scales and thresholds: the zero of one's own car from known-good drives (ours)")
        .add("calibrate", [](auto& o) -> auto& { return o.calibrate; },
             "scale each axis's sigma so that error / sigma has a standard deviation of 1, then Platt-scale each "
             "probability, on the validation split (else the training split); ours, off by default")
        .add_enum("noise_fit", [](auto& o) -> auto& { return o.noise_fit; },
                  {{NoiseFit::Capped, "capped"}, {NoiseFit::Gaussian, "gaussian"}},
                  "how residuals count when fitting the noise models: capped at 25 variances each (the figures in "
                  "docs so far), or the plain Gaussian likelihood (sigmas right for weak evidence too; docs/DRIVE.md)")
        .add("cue_block", [](auto& o) -> auto& { return o.cue_block; },
             "the feature block (plugin motion_cues) to read the cues from; the cues' own settings are its");
    return t;
  }();
  return instance;
}

PluginDescriptor describe() {
  PluginDescriptor p;
  p.kind = PluginKind::Detector;
  p.name = "motion_geometry";
  p.description =
      "analytic baseline: angles from the flow's rigid motion (translation direction, rotation axis) and the "
      "ground plane, fused by fitted noise; roll is seen only when turning or from the ground";
  p.params = table().specs();
  p.make_detector = [](const Params& params) -> std::unique_ptr<Detector> {
    return std::make_unique<MotionGeometry>(table().read(params));
  };
  return p;
}

}  // namespace

FLOWCALIB_PLUGIN(describe)
