#include "flowcalib/data/sensor_identity.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace flowcalib {
namespace {

constexpr double kMinRange = 5.0;        // metres
constexpr double kLowestDeg = -8.0;      // the pattern is read above this elevation
constexpr double kBinDeg = 0.02;         // the elevation histogram's bins
constexpr int kPeakHalfWidth = 8;        // a beam is a bin no other within 0.16 degrees outnumbers (presets' beams are 0.33 or more apart)
constexpr std::size_t kMinReturns = 500;
constexpr double kSpacingLogTolerance = 0.5;  // a factor of 1.65
constexpr double kHighestToleranceDeg = 3.0;

double degrees(double radians) { return radians * 180.0 / M_PI; }

// The median gap between neighbouring peaks of the histogram of elevations (sorted).
double median_beam_gap(const std::vector<double>& elevations) {
  std::map<long, int> bins;
  for (const double e : elevations) ++bins[std::lround(std::floor(e / kBinDeg))];
  int busiest = 0;
  for (const auto& [bin, n] : bins) busiest = std::max(busiest, n);
  const int least = std::max(3, busiest / 20);  // a beam that sees little (the sky) still counts
  std::vector<double> peaks;
  for (const auto& [bin, n] : bins) {
    if (n < least) continue;
    bool highest = true;
    for (long d = -kPeakHalfWidth; d <= kPeakHalfWidth && highest; ++d) {
      const auto other = bins.find(bin + d);
      highest = d == 0 || other == bins.end() || other->second < n || (other->second == n && d > 0);
    }
    if (highest) peaks.push_back((static_cast<double>(bin) + 0.5) * kBinDeg);
  }
  if (peaks.size() < 3) return 0;
  std::vector<double> gaps;
  for (std::size_t i = 1; i < peaks.size(); ++i) gaps.push_back(peaks[i] - peaks[i - 1]);
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<long>(gaps.size() / 2), gaps.end());
  return gaps[gaps.size() / 2];
}

struct PresetBeams {
  SensorPreset preset;
  int beams;
  double spacing_deg, highest_deg;
};

std::vector<PresetBeams> preset_beams() {
  std::vector<PresetBeams> out;
  for (const auto& [preset, name] : sensor_preset_names()) {
    SyntheticOptions o;
    SensorChoice choice;
    choice.preset = preset;
    apply_sensor(choice, o);
    const auto& l = o.lidar;
    out.push_back({preset, l.beams, (l.max_elevation_deg - l.min_elevation_deg) / (l.beams - 1), l.max_elevation_deg});
  }
  return out;
}

}  // namespace

BeamPattern beam_pattern(const std::vector<PointCloud>& sweeps) {
  BeamPattern p;
  std::set<int> rings;
  std::vector<double> elevations;
  for (const auto& sweep : sweeps) {
    for (const auto r : sweep.ring) rings.insert(r);
    for (Eigen::Index i = 0; i < sweep.size(); ++i) {
      const Eigen::Vector3d x = sweep.points.col(i);
      const double e = degrees(std::atan2(x.z(), x.head<2>().norm()));
      if (x.norm() >= kMinRange && e >= kLowestDeg && std::isfinite(e)) elevations.push_back(e);
    }
  }
  p.rings = static_cast<int>(rings.size());
  p.returns = elevations.size();
  if (elevations.empty()) return p;
  std::sort(elevations.begin(), elevations.end());
  p.highest_deg = elevations[std::min(elevations.size() - 1, elevations.size() * 999 / 1000)];
  p.spacing_deg = median_beam_gap(elevations);
  return p;
}

std::optional<SensorPreset> matching_preset(const BeamPattern& pattern) {
  if (pattern.returns < kMinReturns || !(pattern.spacing_deg > 0)) return std::nullopt;
  std::optional<SensorPreset> best;
  double best_distance = 2.0;  // the sum of the two normalised differences, each at most 1
  for (const auto& p : preset_beams()) {
    if (pattern.rings > 0 && pattern.rings != p.beams) continue;
    const double spacing = std::abs(std::log(pattern.spacing_deg / p.spacing_deg)) / kSpacingLogTolerance;
    const double highest = std::abs(pattern.highest_deg - p.highest_deg) / kHighestToleranceDeg;
    if (spacing <= 1 && highest <= 1 && spacing + highest < best_distance) best = p.preset, best_distance = spacing + highest;
  }
  return best;
}

}  // namespace flowcalib
