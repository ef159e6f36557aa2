#include "flowcalib/runner/drive_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "flowcalib/util/error.hpp"

namespace flowcalib {
namespace {

double logit(double p) { return std::log(p / (1 - p)); }
double normal_cdf(double x) { return 0.5 * std::erfc(-x / M_SQRT2); }

// The weighted median: the start of the reweighting, robust to any one outlier.
double weighted_median(const std::vector<double>& values, const std::vector<double>& weights) {
  std::vector<std::size_t> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  const double half = 0.5 * std::accumulate(weights.begin(), weights.end(), 0.0);
  double sum = 0;
  for (const auto i : order)
    if ((sum += weights[i]) >= half) return values[i];
  return values[order.back()];
}

}  // namespace

const char* to_string(AxisDecision decision) {
  switch (decision) {
    case AxisDecision::Unobservable: return "unobservable";
    case AxisDecision::Undecided: return "undecided";
    case AxisDecision::Aligned: return "aligned";
    case AxisDecision::Misaligned: return "misaligned";
  }
  return "?";
}

AxisDecision DriveState::overall() const {
  bool all_aligned = true, all_unobservable = true;
  for (const auto& a : axes) {
    if (a.decision == AxisDecision::Misaligned) return AxisDecision::Misaligned;
    all_aligned &= a.decision == AxisDecision::Aligned;
    all_unobservable &= a.decision == AxisDecision::Unobservable;
  }
  return all_aligned ? AxisDecision::Aligned : all_unobservable ? AxisDecision::Unobservable : AxisDecision::Undecided;
}

FusedEstimate robust_fusion(const std::vector<double>& values, const std::vector<double>& sigmas, double dof) {
  if (values.empty() || values.size() != sigmas.size()) throw Error("robust_fusion: needs as many sigmas as values, at least one");
  std::vector<double> precision(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) precision[i] = 1.0 / (sigmas[i] * sigmas[i]);
  double mean = weighted_median(values, precision), information = 0;
  for (int iteration = 0; iteration < 50; ++iteration) {
    double weighted = 0;
    information = 0;
    for (std::size_t i = 0; i < values.size(); ++i) {
      const double r = (values[i] - mean) / sigmas[i];
      const double w = precision[i] * (dof + 1) / (dof + r * r);
      information += w, weighted += w * values[i];
    }
    const double next = weighted / information;
    const bool converged = std::abs(next - mean) < 1e-10;
    mean = next;
    if (converged) break;
  }
  return {mean, std::sqrt(1.0 / information)};
}

double correlated_mean_inflation(std::size_t n, double phi) {
  double sum = 1, power = 1;
  for (std::size_t k = 1; k < n && power > 1e-9; ++k) sum += 2 * (1 - static_cast<double>(k) / static_cast<double>(n)) * (power *= phi);
  return sum;
}

DecidableRange decidable_range(const DriveOptions& o, double floor_deg) {
  // The statistic of section 2 with s = the floor, set equal to each decision's level and
  // solved for |mean|: past the indifference zone its square term, within it the linear one.
  const double lo = o.aligned_max_deg, hi = o.misaligned_min_deg, mid = 0.5 * (lo + hi), f2 = floor_deg * floor_deg;
  const double up = std::log((1 - o.miss) / o.false_alarm), down = std::log((1 - o.false_alarm) / o.miss);
  DecidableRange r;
  r.misaligned_above_deg = lo + std::sqrt(2 * f2 * up) >= hi ? lo + std::sqrt(2 * f2 * up) : mid + f2 * up / (hi - lo);
  r.aligned_below_deg = hi - std::sqrt(2 * f2 * down) <= lo ? hi - std::sqrt(2 * f2 * down) : mid - f2 * down / (hi - lo);
  return r;
}

DriveMonitor::DriveMonitor(DriveOptions options, DriveCalibration calibration, bool estimates)
    : o_(options), c_(calibration), estimates_(estimates) {
  validate_in("drive", o_);
}

const DriveState& DriveMonitor::add(double time, const Prediction& p) {
  if (!std::isfinite(time) || (added_ > 0 && time <= state_.time))
    throw Error("drive: keyframe times must be finite and increasing, got " + std::to_string(time));
  for (int a = 0; a < 3; ++a) {
    const auto ua = static_cast<std::size_t>(a);
    auto& axis = state_.axes[ua];
    if (std::isnan(axis.segment_start)) axis.segment_start = time;
    std::optional<Evidence> e;
    if (estimates_) {
      if (p.observable[ua] && std::isfinite(p.angle_deg[ua]) && std::isfinite(p.sigma_deg[ua]) && p.sigma_deg[ua] > 0)
        e = Evidence{time, p.angle_deg[ua], p.sigma_deg[ua]};
    } else if (std::isfinite(p.p_axis[ua])) {
      const double q = std::clamp(p.p_axis[ua], 1e-6, 1 - 1e-6);
      e = Evidence{time, o_.evidence_weight * (logit(q) - logit(c_.prior[ua])), AxisState::kNone};
    }
    if (e) {
      if (change_detected(a, *e)) state_.axes[ua].segment_start = changes_.back().changed_at;
      segments_[ua].evidence.push_back(*e);
    }
    update_axis(a, time);
  }
  state_.time = time;
  ++added_;
  return state_;
}

// The CUSUM's increment for a change in `direction` (+1 up, -1 down), clipped: for
// estimates, the log-likelihood ratio of a shift by change_deg from the segment's fused
// estimate; for probabilities, the keyframe's log-odds (docs/DRIVE.md section 4).
double DriveMonitor::change_score(int axis, const Evidence& e, double direction) const {
  const auto& segment = segments_[static_cast<std::size_t>(axis)];  // fused before `e` joins it
  double score = direction * e.value;
  if (estimates_) {
    // A keyframe's error drifts with the others (lag-1 correlation phi): judge it by the
    // long-run spread sigma^2 (1 + phi) / (1 - phi), so a slow drift is not a knock.
    const double phi = c_.correlation[static_cast<std::size_t>(axis)];
    const double scale = std::hypot(e.sigma * std::sqrt((1 + phi) / (1 - phi)), segment.spread), d = o_.change_deg / scale;
    score = d * direction * (e.value - segment.mean) / scale - 0.5 * d * d;
  }
  return std::clamp(score, -o_.change_clip, o_.change_clip);
}

// Estimates: a generalised likelihood ratio of a shift, over its start and its size
// (docs/DRIVE.md section 4). For each start k, the shift delta of the keyframes since k from
// the segment's fused estimate (their weighted median, so one wild keyframe does not set it;
// |delta| >= change_deg) and its log-likelihood ratio, the sum of each keyframe's
// (delta r_i - delta^2 / 2) / V_i clipped to +-change_clip, so that one keyframe adds at most
// change_clip and a shift larger than change_deg counts at its own size. V_i is the keyframe's
// long-run spread sigma_i^2 (1 + phi) / (1 - phi), so a slow drift is not a knock. The start
// of the likeliest change where its ratio reaches change_threshold.
std::optional<std::size_t> DriveMonitor::shift_start(int axis, const Evidence& next) const {
  const auto& segment = segments_[static_cast<std::size_t>(axis)];  // fused before `next` joins it
  const double phi = c_.correlation[static_cast<std::size_t>(axis)];
  std::vector<double> residuals, weights;  // of the keyframes since k
  double best = 0;
  std::optional<std::size_t> start;
  for (std::size_t k = segment.evidence.size() + 1; k-- > 0;) {
    const Evidence& e = k == segment.evidence.size() ? next : segment.evidence[k];
    const double spread = std::hypot(e.sigma * std::sqrt((1 + phi) / (1 - phi)), segment.spread);
    residuals.push_back(e.value - segment.mean), weights.push_back(1 / (spread * spread));
    const double median = weighted_median(residuals, weights);
    const double shift = std::copysign(std::max(std::abs(median), o_.change_deg), median);
    double ratio = 0;
    for (std::size_t i = 0; i < residuals.size(); ++i)
      ratio += std::clamp((shift * residuals[i] - 0.5 * shift * shift) * weights[i], -o_.change_clip, o_.change_clip);
    if (ratio > best) best = ratio, start = k;
  }
  return best >= o_.change_threshold ? start : std::nullopt;
}

bool DriveMonitor::change_detected(int axis, const Evidence& next) {
  auto& s = segments_[static_cast<std::size_t>(axis)];
  if (static_cast<int>(s.evidence.size()) < o_.change_min_keyframes) return false;
  const bool glr = estimates_ && o_.change_detector == ChangeDetector::Glr;
  const std::optional<std::size_t> start = glr ? shift_start(axis, next) : cusum_start(axis, next);
  if (!start) return false;
  const double changed_at = *start < s.evidence.size() ? s.evidence[*start].time : next.time;
  s.evidence.erase(s.evidence.begin(), s.evidence.begin() + static_cast<long>(*start));
  s.cusum_up = s.cusum_down = 0;
  changes_.push_back({axis, next.time, changed_at});
  state_.axes[static_cast<std::size_t>(axis)].decision = AxisDecision::Undecided;
  state_.axes[static_cast<std::size_t>(axis)].decided_at = AxisState::kNone;
  return true;
}

// Page's two-sided CUSUM of change_score; for probabilities watched only toward the other
// state (they measure the state, not a departure from it). The start of its run where it
// alarms.
std::optional<std::size_t> DriveMonitor::cusum_start(int axis, const Evidence& next) {
  auto& s = segments_[static_cast<std::size_t>(axis)];
  const auto decision = state_.axes[static_cast<std::size_t>(axis)].decision;
  const auto step = [&](bool watch, double& g, std::size_t& start, double direction) {
    if (!watch) return (g = 0, false);
    if (g <= 0) start = s.evidence.size();
    g = std::max(0.0, g + change_score(axis, next, direction));
    return g >= o_.change_threshold;
  };
  if (step(estimates_ || decision == AxisDecision::Aligned, s.cusum_up, s.up_start, +1)) return s.up_start;
  if (step(estimates_ || decision == AxisDecision::Misaligned, s.cusum_down, s.down_start, -1)) return s.down_start;
  return std::nullopt;
}

void DriveMonitor::update_axis(int axis, double time) {
  const auto ua = static_cast<std::size_t>(axis);
  auto& segment = segments_[ua];
  const auto& evidence = segment.evidence;
  AxisState& a = state_.axes[ua];
  const double lo = o_.aligned_max_deg, hi = o_.misaligned_min_deg, mid = 0.5 * (lo + hi);
  a.keyframes = static_cast<int>(evidence.size());
  AxisDecision decision = AxisDecision::Unobservable;
  if (!evidence.empty()) {
    if (estimates_) {
      std::vector<double> values, sigmas;
      for (const auto& e : evidence) values.push_back(e.value), sigmas.push_back(e.sigma);
      const auto fused = robust_fusion(values, sigmas, o_.tail_dof);
      segment.mean = fused.mean;
      segment.spread = fused.sigma * std::sqrt(correlated_mean_inflation(evidence.size(), c_.correlation[ua]));
      const double s = std::hypot(segment.spread, c_.floor_deg[ua]);  // the drive's own systematic error stays
      a.estimate_deg = fused.mean;
      a.low_deg = fused.mean - 1.959964 * s, a.high_deg = fused.mean + 1.959964 * s;
      a.p_misaligned = normal_cdf((fused.mean - mid) / s) + normal_cdf((-fused.mean - mid) / s);
      // Generalised likelihood ratio of the composite hypotheses: |mean| under its likeliest
      // angle of H1 (|angle| >= hi) over its likeliest of H0 (|angle| <= lo).
      const double m = std::abs(fused.mean), off_h0 = std::max(0.0, m - lo), off_h1 = std::max(0.0, hi - m);
      a.log_ratio = (off_h0 * off_h0 - off_h1 * off_h1) / (2 * s * s);
    } else {
      a.log_ratio = 0;
      for (const auto& e : evidence) a.log_ratio += e.value;
      a.p_misaligned = 1.0 / (1.0 + std::exp(-(a.log_ratio + logit(c_.prior[ua]))));
    }
    // A segment decides once it holds change_min_keyframes of evidence: a keyframe's tails
    // are heavier than its sigma says, and a few of them in a row are no drive.
    const bool enough = a.keyframes >= o_.change_min_keyframes;
    decision = !enough                                                      ? AxisDecision::Undecided
               : a.log_ratio >= std::log((1 - o_.miss) / o_.false_alarm)   ? AxisDecision::Misaligned
               : a.log_ratio <= std::log(o_.miss / (1 - o_.false_alarm)) ? AxisDecision::Aligned
                                                                          : AxisDecision::Undecided;
  }
  if (decision != a.decision || std::isnan(a.decided_at)) a.decided_at = time;
  a.decision = decision;
}

}  // namespace flowcalib
