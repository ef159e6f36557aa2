#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

const char* to_string(AxisFrame frame) { return frame == AxisFrame::Lidar ? "lidar" : "vehicle"; }

std::string combination_name(const SampleTruth& t) {
  std::string name;
  for (std::size_t a = 0; a < 3; ++a)
    if (t.perturbed[a]) {
      if (!name.empty()) name += '+';
      name += kAxisNames[a];
    }
  return name.empty() ? "aligned" : name;
}

std::string severity_name(const SampleTruth& t) {
  if (!t.misaligned()) return "aligned";
  const double worst = t.angles_deg.cwiseAbs().maxCoeff();
  return worst <= 1.0 ? "hard" : worst <= 2.0 ? "medium" : "easy";
}

PointCloud PointCloud::select(const std::vector<Eigen::Index>& indices) const {
  PointCloud out;
  out.points.resize(3, static_cast<Eigen::Index>(indices.size()));
  for (std::size_t i = 0; i < indices.size(); ++i) out.points.col(static_cast<Eigen::Index>(i)) = points.col(indices[i]);
  const auto pick = [&](const auto& channel, auto& into) {
    if (channel.empty()) return;
    into.reserve(indices.size());
    for (const auto i : indices) into.push_back(channel[static_cast<std::size_t>(i)]);
  };
  pick(intensity, out.intensity);
  pick(ring, out.ring);
  pick(time, out.time);
  return out;
}

void PointCloud::transform(const Eigen::Isometry3d& T) {
  points = (T.linear() * points).colwise() + T.translation();
}

bool Box::contains(const Eigen::Vector3d& p, double margin) const {
  const Eigen::Vector3d local = rotation.conjugate() * (p - center);
  return (local.array().abs() <= (0.5 * size.array() + margin)).all();
}

Box Box::transformed(const Eigen::Isometry3d& T) const {
  Box out = *this;
  out.center = T * center;
  out.rotation = Eigen::Quaterniond(T.linear()) * rotation;
  return out;
}

Matrix3X FlowField::positions(std::size_t k) const {
  Matrix3X p = anchor;
  for (std::size_t j = k; j < steps.size(); ++j) p -= steps[j];
  return p;
}

}  // namespace flowcalib
