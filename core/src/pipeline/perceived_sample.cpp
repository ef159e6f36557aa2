#include "flowcalib/perceived_sample.hpp"

#include "flowcalib/geometry.hpp"
#include "flowcalib/injection.hpp"

namespace flowcalib {

DetectorSample perceived_sample(const SampleTruth& truth, double yaw_rate_deg, Rng& rng, bool with_ground) {
  const Eigen::Matrix3d R_e = injection_rotation(truth);
  Matrix3X key(3, 300);
  for (Eigen::Index i = 0; i < key.cols(); ++i) key.col(i) << rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(0.3, 8);
  // Vehicle motion per step (frame k -> k+1) on a circular arc: chord at half the turn.
  const double th = yaw_rate_deg * kDegToRad, d = 1.2;
  Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
  D.linear() = rotation_from_rpy(0, 0, th);
  D.translation() = d * Eigen::Vector3d(std::cos(th / 2), std::sin(th / 2), 0);
  DetectorSample s;
  const int steps = 4;
  std::vector<Matrix3X> true_pos(steps + 1);
  true_pos[steps] = key;
  for (int k = steps - 1; k >= 0; --k) true_pos[k] = D * true_pos[k + 1];  // x_k = D x_{k+1}
  s.flow.anchor = R_e * key;
  for (int k = 0; k < steps; ++k) {
    Matrix3X u = R_e * (true_pos[k + 1] - true_pos[k]);
    for (Eigen::Index i = 0; i < u.cols(); ++i) u.col(i) += 0.01 * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    s.flow.steps.push_back(u);
    s.flow.dt.push_back(0.1);
  }
  if (with_ground)
    for (int k = 0; k <= steps; ++k) s.ground.push_back({(R_e.col(2) + 0.001 * Eigen::Vector3d(rng.normal(), rng.normal(), 0)).normalized(), 0.0, 1000});
  return s;
}

}  // namespace flowcalib
