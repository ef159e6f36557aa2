#include "flowcalib/geometry/motion_cues.hpp"

#include <algorithm>
#include <cmath>

#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib {
namespace {

// Roll and pitch of a unit vector m = Ry(p) Rx(r) e_z = (cos r sin p, -sin r, cos r cos p).
void roll_pitch_from_up(const Eigen::Vector3d& m, double& roll, double& pitch) {
  roll = -std::asin(std::clamp(m.y(), -1.0, 1.0)) * kRadToDeg;
  pitch = std::atan2(m.x(), m.z()) * kRadToDeg;
}

void accumulate(CueReading& r, const std::array<double, 3>& angles, double w, std::array<bool, 3> axes) {
  for (std::size_t a = 0; a < 3; ++a)
    if (axes[a]) r.angle_deg[a] += w * angles[a];
  r.weight += w;
}

void normalise(CueReading& r) {
  if (r.weight > 0)
    for (auto& a : r.angle_deg) a /= r.weight;
}

}  // namespace

void CueOptions::validate() const {
  if (!(min_translation >= 0)) throw Error("min_translation: must be >= 0");
  if (!(min_rotation_deg >= 0)) throw Error("min_rotation_deg: must be >= 0");
  if (fit_iterations < 0) throw Error("fit_iterations: must be >= 0");
}

std::array<CueReading, 3> read_cues(const DetectorSample& s, const CueOptions& o) {
  std::array<CueReading, 3> cues;
  struct Step {
    Eigen::Isometry3d T;
  };
  std::vector<Step> steps;
  for (std::size_t k = 0; k < s.flow.steps.size(); ++k) {
    const Matrix3X src = s.flow.positions(k);
    if (src.cols() < 3) continue;
    steps.push_back({fit_rigid_robust(src, src + s.flow.steps[k], o.fit_iterations).transform});
  }
  for (const auto& step : steps) {  // translation: yaw and pitch
    const Eigen::Vector3d t = step.T.translation();
    if (t.norm() < o.min_translation) continue;
    const Eigen::Vector3d v = -(half_rotation(step.T.linear()).transpose() * t).normalized();
    if (v.x() <= 0) continue;  // reversing
    const double yaw = std::atan2(v.y(), v.x()) * kRadToDeg;
    const double pitch = -std::asin(std::clamp(v.z(), -1.0, 1.0)) * kRadToDeg;
    accumulate(cues[kTranslation], {0, pitch, yaw}, t.squaredNorm(), {false, true, true});
  }
  normalise(cues[kTranslation]);
  const double yaw = cues[kTranslation].weight > 0 ? cues[kTranslation].angle_deg[kYaw] * kDegToRad : 0.0;
  const Eigen::Matrix3d unyaw = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (const auto& step : steps) {  // rotation axis: roll and pitch
    const Eigen::AngleAxisd aa(step.T.linear());
    if (aa.angle() < o.min_rotation_deg * kDegToRad) continue;
    const Eigen::Vector3d axis = aa.axis().z() < 0 ? Eigen::Vector3d(-aa.axis()) : aa.axis();
    double roll = 0, pitch = 0;
    roll_pitch_from_up(unyaw * axis, roll, pitch);
    accumulate(cues[kRotationAxis], {roll, pitch, 0}, aa.angle() * aa.angle(), {true, true, false});
  }
  normalise(cues[kRotationAxis]);
  for (const auto& plane : s.ground) {  // ground normal: roll and pitch
    if (plane.inliers < 3) continue;
    double roll = 0, pitch = 0;
    roll_pitch_from_up(unyaw * plane.normal, roll, pitch);
    accumulate(cues[kGround], {roll, pitch, 0}, 1.0, {true, true, false});
  }
  normalise(cues[kGround]);
  return cues;
}

namespace {
constexpr std::array<std::array<std::size_t, 2>, 3> kBlockAngles = {{{kPitch, kYaw}, {kRoll, kPitch}, {kRoll, kPitch}}};
}  // namespace

Eigen::RowVectorXf cue_block(const std::array<CueReading, 3>& cues) {
  Eigen::RowVectorXf f(kCueBlockSize);
  for (std::size_t c = 0; c < 3; ++c) {
    const auto i = static_cast<Eigen::Index>(3 * c);
    f[i] = static_cast<float>(cues[c].angle_deg[kBlockAngles[c][0]]);
    f[i + 1] = static_cast<float>(cues[c].angle_deg[kBlockAngles[c][1]]);
    f[i + 2] = static_cast<float>(cues[c].weight);
  }
  return f;
}

std::array<CueReading, 3> cues_from_block(const Eigen::MatrixXf& block) {
  if (block.rows() != 1 || block.cols() != kCueBlockSize)
    throw Error("a motion_cues block is 1 x " + std::to_string(kCueBlockSize) + ", not " + std::to_string(block.rows()) + " x " +
                std::to_string(block.cols()));
  std::array<CueReading, 3> cues;
  for (std::size_t c = 0; c < 3; ++c) {
    const auto i = static_cast<Eigen::Index>(3 * c);
    cues[c].angle_deg[kBlockAngles[c][0]] = block(0, i);
    cues[c].angle_deg[kBlockAngles[c][1]] = block(0, i + 1);
    cues[c].weight = block(0, i + 2);
  }
  return cues;
}

}  // namespace flowcalib
