#include "detect_verdict.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/geometry/motion_cues.hpp"
#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib::cli {
namespace {

// What each cue (motion_cues.hpp) is, and what one without evidence lacked.
constexpr std::array<const char*, 3> kCue = {"the direction of travel", "the turn axis", "the ground plane"};
constexpr std::array<const char*, 3> kAbsent = {"the car stood", "no turn", "none found"};

std::string unobservable_because(std::size_t axis, const CueCounts& cues) {
  if (!cues.known) return "the detector gave no evidence for it";
  std::vector<std::string> parts;
  for (std::size_t c = 0; c < 3; ++c)
    if (kCueReadsAxis[c][axis])
      parts.push_back(std::string(kCue[c]) + " (" +
                      (cues.with_evidence[c] == 0 ? std::string(kAbsent[c])
                                                  : "too weak in the " + std::to_string(cues.with_evidence[c]) + " that had some") +
                      ")");
  return "none of its " + std::to_string(cues.keyframes) + (cues.keyframes == 1 ? " keyframe" : " keyframes") +
         " had evidence enough from " + join(parts, " or ");
}

std::string signed_deg(double v) {
  if (!std::isfinite(v)) return "   n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+6.2f", v);
  return buf;
}

std::string keyframes_text(std::size_t n) { return std::to_string(n) + (n == 1 ? " keyframe" : " keyframes"); }

nlohmann::ordered_json number(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); }

// The estimate of `axis` at the keyframe before `time`: before a change point.
double estimate_before(const DriveOutcome& o, std::size_t axis, double time) {
  double before = AxisState::kNone;
  for (const auto& s : o.timeline)
    if (s.time < time) before = s.axes[axis].estimate_deg;
  return before;
}

}  // namespace

DriveVerdict judge_drive(const DriveOutcome& o, const Eigen::Isometry3d& extrinsic, AxisFrame frame, const CueCounts& cues) {
  DriveVerdict v;
  v.outcome = &o, v.frame = frame, v.published = extrinsic, v.corrected = extrinsic;
  SampleTruth correction;
  correction.frame = frame;
  for (std::size_t a = 0; a < 3; ++a) {
    const auto& s = o.timeline.back().axes[a];
    if (s.decision == AxisDecision::Misaligned) v.misaligned_axes.push_back(kAxisNames[a]);
    if (s.decision == AxisDecision::Misaligned && std::isfinite(s.estimate_deg))
      v.correction_deg[a] = correction.angles_deg[static_cast<Eigen::Index>(a)] = s.estimate_deg;
    if (s.decision == AxisDecision::Unobservable) v.unobservable_because[a] = unobservable_because(a, cues);
  }
  // injection.hpp's model: perceived = T true, so true = T^-1 used. The cues read rotation
  // only, and a knock turns a sensor on its mount: T turns about the sensor's origin, so the
  // corrected calibration keeps the published translation.
  auto about = injection_frame(frame, extrinsic);
  about.pivot = extrinsic.translation();
  v.corrected = injection_transform(correction, about).inverse() * extrinsic;
  return v;
}

std::string verdict_text(const DriveVerdict& v, double threshold) {
  const auto& o = *v.outcome;
  std::ostringstream out;
  out << o.drive->name << ": " << keyframes_text(o.drive->keyframes.size()) << " over " << format_number(o.drive->duration) << " s\n";
  for (std::size_t a = 0; a < 3; ++a) {
    const auto& s = o.timeline.back().axes[a];
    char line[256];
    std::snprintf(line, sizeof line, "  %-5s %s deg [%s, %s]  P(|angle| > %.2f) %s  %-12s (since %.1f s, %s)\n", kAxisNames[a],
                  signed_deg(s.estimate_deg).c_str(), signed_deg(s.low_deg).c_str(), signed_deg(s.high_deg).c_str(), threshold,
                  std::isfinite(s.p_misaligned) ? std::to_string(s.p_misaligned).substr(0, 5).c_str() : "n/a", to_string(s.decision),
                  s.decided_at, keyframes_text(static_cast<std::size_t>(s.keyframes)).c_str());
    out << line;
    if (!v.unobservable_because[a].empty()) out << "        unobservable: " << v.unobservable_because[a] << "\n";
  }
  const auto& end = o.timeline.back();
  for (const auto& c : o.changes) {
    const auto axis = static_cast<std::size_t>(c.axis);
    out << "  change point: " << kAxisNames[axis] << " changed at " << c.changed_at << " s (found at " << c.detected_at
        << " s): " << signed_deg(estimate_before(o, axis, c.detected_at)) << " deg before, " << signed_deg(end.axes[axis].estimate_deg)
        << " deg at the end\n";
  }
  out << "verdict: " << to_string(end.overall());
  if (!v.misaligned_axes.empty()) out << " (" << join(v.misaligned_axes) << "), first at " << o.detected_at << " s";
  out << "\n";
  if (v.correction_deg != std::array<double, 3>{0, 0, 0}) {
    const Eigen::Quaterniond q(v.corrected.linear());
    char line[256];
    std::snprintf(line, sizeof line,
                  "correction: undo roll %+.3f, pitch %+.3f, yaw %+.3f deg about the %s axes; corrected sensor->vehicle "
                  "rotation (w, x, y, z) = (%.6f, %.6f, %.6f, %.6f)\n",
                  v.correction_deg[0], v.correction_deg[1], v.correction_deg[2], to_string(v.frame), q.w(), q.x(), q.y(), q.z());
    out << line;
  }
  return out.str();
}

nlohmann::ordered_json verdict_json(const DriveVerdict& v, double threshold) {
  const auto& o = *v.outcome;
  const auto& end = o.timeline.back();
  auto axes = nlohmann::ordered_json::object();
  for (std::size_t a = 0; a < 3; ++a) {
    const auto& s = end.axes[a];
    axes[kAxisNames[a]] = {{"estimate_deg", number(s.estimate_deg)},
                           {"interval_deg", {number(s.low_deg), number(s.high_deg)}},
                           {"p_misaligned", number(s.p_misaligned)},
                           {"decision", to_string(s.decision)},
                           {"decided_at_s", number(s.decided_at)},
                           {"segment_start_s", number(s.segment_start)},
                           {"keyframes", s.keyframes},
                           {"unobservable_because", v.unobservable_because[a].empty() ? nlohmann::ordered_json(nullptr)
                                                                                       : nlohmann::ordered_json(v.unobservable_because[a])}};
  }
  auto changes = nlohmann::ordered_json::array();
  for (const auto& c : o.changes) {
    const auto axis = static_cast<std::size_t>(c.axis);
    changes.push_back({{"axis", kAxisNames[axis]},
                       {"changed_at_s", c.changed_at},
                       {"detected_at_s", c.detected_at},
                       {"estimate_before_deg", number(estimate_before(o, axis, c.detected_at))},
                       {"estimate_at_end_deg", number(end.axes[axis].estimate_deg)}});
  }
  return {{"drive", o.drive->name},
          {"keyframes", o.drive->keyframes.size()},
          {"duration_s", o.drive->duration},
          {"verdict", to_string(end.overall())},
          {"misaligned_axes", v.misaligned_axes},
          {"first_misaligned_at_s", number(o.detected_at)},
          {"p_threshold_deg", threshold},
          {"axes", axes},
          {"change_points", changes},
          {"correction", {{"about", std::string(to_string(v.frame)) + " axes"},
                          {"undo_deg", {{"roll", v.correction_deg[0]}, {"pitch", v.correction_deg[1]}, {"yaw", v.correction_deg[2]}}}}},
          {"published_calibration", calibration_json(v.published)},
          {"corrected_calibration", calibration_json(v.corrected)}};
}

nlohmann::ordered_json calibration_json(const Eigen::Isometry3d& e) {
  const Eigen::Vector3d t = e.translation(), rpy = rpy_from_rotation(e.linear()) * (180.0 / M_PI);
  const Eigen::Quaterniond q(e.linear());
  return {{"x_m", t.x()}, {"y_m", t.y()}, {"z_m", t.z()}, {"roll_deg", rpy.x()}, {"pitch_deg", rpy.y()}, {"yaw_deg", rpy.z()},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

}  // namespace flowcalib::cli
