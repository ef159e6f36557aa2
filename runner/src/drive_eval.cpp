#include "flowcalib/runner/drive_eval.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib {
namespace {

std::string num(double v, int digits = 4) { return std::isfinite(v) ? format_number(v, digits) : ""; }  // CSV: empty when none

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return AxisState::kNone;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(at));
  return i + 1 < v.size() ? v[i] + (at - static_cast<double>(i)) * (v[i + 1] - v[i]) : v[i];
}

const std::vector<ParamSpec>& calibration_specs() {
  static const std::vector<ParamSpec> specs = {
      {"correlation", ParamType::DoubleList, "[0, 0, 0]", "per-axis lag-1 autocorrelation of keyframe errors", {}},
      {"floor_deg", ParamType::DoubleList, "[0, 0, 0]", "per-axis spread of a drive's systematic error", {}},
      {"prior", ParamType::DoubleList, "[0.5, 0.5, 0.5]", "share of misaligned axes the probabilities assume", {}},
      {"fitted_on", ParamType::String, "\"\"", "what the floor was fitted on", {}},
  };
  return specs;
}

}  // namespace

std::vector<DriveRecord> group_drives(const std::vector<DriveSample>& samples) {
  std::vector<DriveRecord> drives;
  std::map<std::string, std::size_t> index;
  for (const auto& s : samples) {
    auto [it, fresh] = index.try_emplace(s.drive, drives.size());
    if (fresh) drives.push_back({s.drive, s.knock_time, 0, {}});
    drives[it->second].keyframes.push_back({s.time, s.truth, s.prediction});
  }
  for (auto& d : drives) {
    std::sort(d.keyframes.begin(), d.keyframes.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
    d.duration = d.keyframes.back().time;
  }
  return drives;
}

DriveCalibration fit_drive_calibration(const std::vector<DriveRecord>& drives, double tail_dof) {
  DriveCalibration c;
  for (std::size_t a = 0; a < 3; ++a) {
    const auto at = static_cast<Eigen::Index>(a);
    std::vector<std::pair<std::vector<double>, std::vector<double>>> errors;  // per drive: errors, sigmas
    double perturbed = 0, keyframes = 0;
    for (const auto& d : drives) {
      errors.emplace_back();
      for (const auto& k : d.keyframes) {
        const auto& p = k.prediction;
        perturbed += k.truth.perturbed[a], keyframes += 1;
        if (p.observable[a] && std::isfinite(p.sigma_deg[a]) && p.sigma_deg[a] > 0)
          errors.back().first.push_back(p.angle_deg[a] - k.truth.angles_deg[at]), errors.back().second.push_back(p.sigma_deg[a]);
      }
    }
    if (keyframes > 0) c.prior[a] = std::clamp(perturbed / keyframes, 0.01, 0.99);
    std::erase_if(errors, [](const auto& drive) { return drive.first.size() < 2; });
    std::vector<FusedEstimate> fused;
    for (const auto& [e, s] : errors) fused.push_back(robust_fusion(e, s, tail_dof));
    // Lag-1 autocorrelation of the errors over sigma, about each drive's own mean.
    double lagged = 0, squares = 0;
    for (std::size_t d = 0; d < errors.size(); ++d) {
      const auto& [e, s] = errors[d];
      for (std::size_t i = 0; i < e.size(); ++i) {
        const double z = (e[i] - fused[d].mean) / s[i];
        squares += z * z;
        if (i > 0) lagged += z * (e[i - 1] - fused[d].mean) / s[i - 1];
      }
    }
    c.correlation[a] = squares > 0 ? std::clamp(lagged / squares, 0.0, 0.99) : 0.0;
    // The floor: what the drives' mean errors spread beyond their correlated standard errors.
    double excess = 0;
    for (std::size_t d = 0; d < errors.size(); ++d)
      excess += fused[d].mean * fused[d].mean -
                fused[d].sigma * fused[d].sigma * correlated_mean_inflation(errors[d].first.size(), c.correlation[a]);
    c.floor_deg[a] = errors.empty() ? 0.0 : std::sqrt(std::max(0.0, excess / static_cast<double>(errors.size())));
  }
  return c;
}

std::string drive_calibration_yaml(const DriveCalibration& c, const std::string& fitted_on) {
  const auto list = [](const std::array<double, 3>& v) {
    return "[" + param_text(v[0]) + ", " + param_text(v[1]) + ", " + param_text(v[2]) + "]";
  };
  return "# The drive stage's calibration (docs/DRIVE.md section 5), per axis roll, pitch, yaw.\ncorrelation: " +
         list(c.correlation) + "\nfloor_deg: " + list(c.floor_deg) + "\nprior: " + list(c.prior) + "\nfitted_on: " + nlohmann::json(fitted_on).dump() + "\n";  // JSON's string is YAML's
}

DriveCalibration load_drive_calibration(const std::string& file) {
  const Params p(calibration_specs(), load_yaml_file(file, "drive_model.yaml"), file);
  DriveCalibration c;
  const auto floor = p.get_doubles("floor_deg"), prior = p.get_doubles("prior"), correlation = p.get_doubles("correlation");
  if (floor.size() != 3 || prior.size() != 3 || correlation.size() != 3)
    throw Error(file + ": correlation, floor_deg and prior need 3 values each (roll, pitch, yaw)");
  for (std::size_t a = 0; a < 3; ++a) {
    if (!(correlation[a] >= 0 && correlation[a] < 1)) throw Error(file + ": correlation: " + param_text(correlation[a]) + " is not in [0, 1)");
    c.correlation[a] = correlation[a];
    if (!(floor[a] >= 0 && floor[a] <= 90)) throw Error(file + ": floor_deg: " + param_text(floor[a]) + " is not within 0 and 90 degrees");
    if (!(prior[a] > 0 && prior[a] < 1)) throw Error(file + ": prior: " + param_text(prior[a]) + " is not in (0, 1)");
    c.floor_deg[a] = floor[a], c.prior[a] = prior[a];
  }
  c.fitted_on = p.get_string("fitted_on");
  return c;
}

DriveOutcome monitor_drive(const DriveRecord& drive, const DriveOptions& options, const DriveCalibration& calibration,
                           bool estimates) {
  DriveOutcome out;
  out.drive = &drive;
  DriveMonitor monitor(options, calibration, estimates);
  for (const auto& k : drive.keyframes) {
    out.timeline.push_back(monitor.add(k.time, k.prediction));
    const double from = std::isfinite(drive.knock_time) ? drive.knock_time : -std::numeric_limits<double>::infinity();
    if (std::isnan(out.detected_at) && k.time >= from && out.timeline.back().overall() == AxisDecision::Misaligned)
      out.detected_at = k.time;
  }
  out.changes = monitor.changes();
  return out;
}

DriveMetrics evaluate_drives(const std::vector<DriveOutcome>& outcomes, const std::string& mode) {
  DriveMetrics m;
  m.mode = mode;
  const auto row = [&](std::vector<DriveMetrics::Row>& rows, const std::string& name) -> DriveMetrics::Row& {
    for (auto& r : rows)
      if (r.category == name) return r;
    rows.push_back({name, std::vector<long>(m.horizons.size()), std::vector<long>(m.horizons.size())});
    return rows.back();
  };
  for (const auto* name : {"hard", "medium", "easy", "total"}) row(m.severity, name);
  for (std::size_t c = 1; c < kCombinations.size(); ++c) row(m.combination, kCombinations[c]);
  std::vector<double> detect_times, knock_delays, decision_delays;
  for (const auto& o : outcomes) {
    const auto& d = *o.drive;
    const auto& truth = d.final_truth();
    const bool knocked = std::isfinite(d.knock_time);
    ++m.drives;
    m.driven_hours += d.duration / 3600;
    // A change point is the knock's when it is on a knocked axis (knock drives start aligned)
    // and not before the knock; any other is false.
    const auto genuine = [&](const ChangePoint& c) {
      return knocked && c.detected_at >= d.knock_time && truth.perturbed[static_cast<std::size_t>(c.axis)];
    };
    m.false_changes += std::count_if(o.changes.begin(), o.changes.end(), [&](const ChangePoint& c) { return !genuine(c); });
    if (!truth.misaligned()) {
      ++m.aligned, m.aligned_hours += d.duration / 3600;
      m.false_alarm_drives += std::any_of(o.timeline.begin(), o.timeline.end(),
                                          [](const DriveState& s) { return s.overall() == AxisDecision::Misaligned; });
    } else {
      ++m.misaligned;
      const double start = knocked ? d.knock_time : 0.0, driven = d.duration - start;
      const double delay = o.detected_at - start;  // NaN when never detected
      if (std::isfinite(delay)) detect_times.push_back(delay);
      for (auto* r : {&row(m.severity, severity_name(truth)), &row(m.severity, "total"), &row(m.combination, combination_name(truth))})
        for (std::size_t h = 0; h < m.horizons.size(); ++h)
          if (driven >= m.horizons[h] - 1e-9) ++r->trials[h], r->detected[h] += delay <= m.horizons[h] + 1e-9;
      const auto& end = o.timeline.back();
      bool wrong = false, right = true;
      for (std::size_t a = 0; a < 3; ++a) {
        const bool said = end.axes[a].decision == AxisDecision::Misaligned;
        wrong |= said && !truth.perturbed[a];
        right &= said == truth.perturbed[a];
      }
      m.wrong_axis_drives += wrong, m.right_axes_drives += right;
    }
    if (knocked) {
      ++m.knocks;
      const auto found = std::find_if(o.changes.begin(), o.changes.end(), genuine);
      if (found != o.changes.end()) ++m.knocks_found, knock_delays.push_back(found->detected_at - d.knock_time);
      if (std::isfinite(o.detected_at)) decision_delays.push_back(o.detected_at - d.knock_time);
      for (std::size_t k = 0; k < o.timeline.size(); ++k)
        if (d.keyframes[k].time < d.knock_time && o.timeline[k].overall() == AxisDecision::Misaligned) {
          ++m.early_alarm_drives;
          break;
        }
    }
    const auto& end = o.timeline.back();
    for (std::size_t a = 0; a < 3; ++a)
      if (std::isfinite(end.axes[a].estimate_deg)) {
        const double t = truth.angles_deg[static_cast<Eigen::Index>(a)];
        ++m.end_observed[a], m.end_angle_mae[a] += std::abs(end.axes[a].estimate_deg - t);
        m.end_covered[a] += end.axes[a].low_deg <= t && t <= end.axes[a].high_deg;
      }
  }
  for (std::size_t a = 0; a < 3; ++a) m.end_angle_mae[a] = m.end_observed[a] ? m.end_angle_mae[a] / static_cast<double>(m.end_observed[a]) : AxisState::kNone;
  m.median_detect_s = quantile(detect_times, 0.5), m.p90_detect_s = quantile(detect_times, 0.9);
  m.median_knock_delay_s = quantile(knock_delays, 0.5), m.median_decision_delay_s = quantile(decision_delays, 0.5);
  return m;
}

std::vector<Table> drive_tables(const DriveMetrics& m) {
  std::vector<std::string> header = {"Drives"};
  for (const double h : m.horizons) header.push_back("by " + format_number(h, 0) + " s %"), header.push_back("95 % CI");
  const std::string since = m.mode == "knock" ? " since the knock" : "";
  Table t4{"Table 4: misaligned drives detected by time driven" + since + " (drives at least that long)", header, {}};
  const auto add_rows = [&](const std::vector<DriveMetrics::Row>& rows) {
    for (const auto& r : rows) {
      if (r.trials.front() == 0) continue;
      std::vector<std::string> cells = {r.category};
      for (std::size_t h = 0; h < m.horizons.size(); ++h) {
        const Rate rate = wilson_rate(r.detected[h], r.trials[h]);
        cells.push_back(format_number(rate.percent) + " (" + std::to_string(r.detected[h]) + "/" + std::to_string(r.trials[h]) + ")");
        cells.push_back(std::isfinite(rate.percent) ? "[" + format_number(rate.low) + ", " + format_number(rate.high) + "]" : "n/a");
      }
      t4.rows.push_back(cells);
    }
  };
  add_rows(m.severity);
  add_rows(m.combination);
  const Rate fa = wilson_rate(m.false_alarm_drives, m.aligned);
  Table summary{"Drive summary (" + m.mode + " mode)", {"Quantity", "Value"}, {}};
  const auto add = [&](const std::string& k, const std::string& v) { summary.rows.push_back({k, v}); };
  add("drives (misaligned / aligned)", std::to_string(m.drives) + " (" + std::to_string(m.misaligned) + " / " + std::to_string(m.aligned) + ")");
  add("false alarms: aligned drives ever called misaligned", std::to_string(m.false_alarm_drives) + "/" + std::to_string(m.aligned) + " = " + format_rate(fa) + " %");
  add("false alarms per hour of aligned driving", m.aligned_hours > 0 ? format_number(static_cast<double>(m.false_alarm_drives) / m.aligned_hours) : "n/a");
  add("median / 90th percentile time to detect (s)", format_number(m.median_detect_s) + " / " + format_number(m.p90_detect_s));
  add("misaligned drives ending with exactly their axes", std::to_string(m.right_axes_drives) + "/" + std::to_string(m.misaligned));
  add("misaligned drives ending with a wrong axis called", std::to_string(m.wrong_axis_drives) + "/" + std::to_string(m.misaligned));
  for (std::size_t a = 0; a < 3; ++a)
    add(std::string(kAxisNames[a]) + ": angle MAE at the end (deg), 95 % interval coverage",
        format_number(m.end_angle_mae[a], 3) + " over " + std::to_string(m.end_observed[a]) + " drives, " +
            std::to_string(m.end_covered[a]) + "/" + std::to_string(m.end_observed[a]) + " covered");
  if (m.mode == "knock") {
    add("knocked drives called misaligned before their knock", std::to_string(m.early_alarm_drives) + "/" + std::to_string(m.knocks));
    add("knocks found by a change point", std::to_string(m.knocks_found) + "/" + std::to_string(m.knocks));
    add("median delay of the change point / of the misaligned decision (s)",
        format_number(m.median_knock_delay_s) + " / " + format_number(m.median_decision_delay_s));
  }
  add("false change points (not a knocked axis after its knock), per hour of driving", std::to_string(m.false_changes) + ", " +
      (m.driven_hours > 0 ? format_number(static_cast<double>(m.false_changes) / m.driven_hours) : "n/a"));
  return {t4, summary};
}

nlohmann::ordered_json drive_metrics_json(const DriveMetrics& m) {
  const auto rows = [&](const std::vector<DriveMetrics::Row>& rs) {
    auto out = nlohmann::ordered_json::array();
    for (const auto& r : rs) {
      auto by = nlohmann::ordered_json::array();
      for (std::size_t h = 0; h < m.horizons.size(); ++h)
        by.push_back({{"seconds", m.horizons[h]}, {"detected", r.detected[h]}, {"drives", r.trials[h]}});
      out.push_back({{"category", r.category}, {"by", by}});
    }
    return out;
  };
  return {{"mode", m.mode}, {"drives", m.drives}, {"misaligned", m.misaligned}, {"aligned", m.aligned},
          {"aligned_hours", m.aligned_hours}, {"false_alarm_drives", m.false_alarm_drives},
          {"wrong_axis_drives", m.wrong_axis_drives}, {"right_axes_drives", m.right_axes_drives},
          {"median_detect_s", m.median_detect_s}, {"p90_detect_s", m.p90_detect_s}, {"end_angle_mae_deg", m.end_angle_mae},
          {"end_observed", m.end_observed}, {"end_covered", m.end_covered}, {"knocks", m.knocks},
          {"knocks_found", m.knocks_found}, {"early_alarm_drives", m.early_alarm_drives},
          {"median_knock_delay_s", m.median_knock_delay_s}, {"median_decision_delay_s", m.median_decision_delay_s},
          {"false_changes", m.false_changes}, {"driven_hours", m.driven_hours}, {"severity", rows(m.severity)},
          {"combination", rows(m.combination)}};
}

std::vector<LongRow> drive_long_rows(const DriveMetrics& m) {
  std::vector<LongRow> out;
  for (const auto* rows : {&m.severity, &m.combination})
    for (const auto& r : *rows)
      for (std::size_t h = 0; h < m.horizons.size(); ++h) {
        if (r.trials[h] == 0) continue;
        const Rate rate = wilson_rate(r.detected[h], r.trials[h]);
        out.push_back({"drive_detection", r.category, "detected_by_" + format_number(m.horizons[h], 0) + "s_percent", rate.percent,
                       rate.low, rate.high});
      }
  const Rate fa = wilson_rate(m.false_alarm_drives, m.aligned);
  out.push_back({"drive_summary", "aligned", "false_alarm_percent", fa.percent, fa.low, fa.high});
  out.push_back({"drive_summary", "misaligned", "median_detect_s", m.median_detect_s, NAN, NAN});
  out.push_back({"drive_summary", "misaligned", "p90_detect_s", m.p90_detect_s, NAN, NAN});
  for (std::size_t a = 0; a < 3; ++a)
    out.push_back({"drive_summary", kAxisNames[a], "end_angle_mae_deg", m.end_angle_mae[a], NAN, NAN});
  return out;
}

std::string timeline_csv(const std::vector<DriveOutcome>& outcomes) {
  std::string csv = "drive,time";
  for (const auto* axis : kAxisNames)
    for (const auto* col : {"_deg", "_low_deg", "_high_deg", "_p_misaligned", "_decision", "_keyframes"}) csv += std::string(",") + axis + col;
  csv += ",decision,change\n";
  for (const auto& o : outcomes)
    for (std::size_t k = 0; k < o.timeline.size(); ++k) {
      const auto& s = o.timeline[k];
      csv += csv_cell(o.drive->name) + "," + num(s.time, 3);
      for (const auto& a : s.axes)
        csv += "," + num(a.estimate_deg) + "," + num(a.low_deg) + "," + num(a.high_deg) + "," + num(a.p_misaligned, 6) + "," +
               to_string(a.decision) + "," + std::to_string(a.keyframes);
      std::string changed;
      for (const auto& c : o.changes)
        if (c.detected_at == s.time) changed += (changed.empty() ? "" : " ") + std::string(kAxisNames[static_cast<std::size_t>(c.axis)]) + "@" + num(c.changed_at, 3);
      csv += std::string(",") + to_string(s.overall()) + "," + changed + "\n";
    }
  return csv;
}

std::string drives_csv(const std::vector<DriveOutcome>& outcomes) {
  std::string csv = "drive,combination,severity,roll_true,pitch_true,yaw_true,knock_time,duration,detected_at";
  for (const auto* axis : kAxisNames) csv += std::string(",") + axis + "_deg," + axis + "_decision";
  csv += ",decision,changes\n";
  for (const auto& o : outcomes) {
    const auto& d = *o.drive;
    const auto& t = d.final_truth();
    const auto& end = o.timeline.back();
    csv += csv_cell(d.name) + "," + combination_name(t) + "," + severity_name(t) + "," + num(t.angles_deg[0]) + "," + num(t.angles_deg[1]) +
           "," + num(t.angles_deg[2]) + "," + num(d.knock_time, 3) + "," + num(d.duration, 3) + "," + num(o.detected_at, 3);
    for (const auto& a : end.axes) csv += "," + num(a.estimate_deg) + "," + to_string(a.decision);
    csv += std::string(",") + to_string(end.overall()) + "," + std::to_string(o.changes.size()) + "\n";
  }
  return csv;
}

}  // namespace flowcalib
