// One RANSAC plane with PCL (`preprocessing.ground: ransac_plane`, ours); the paper's UNION scheme is ground_union.cpp.
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_perpendicular_plane.h>

#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/pipeline/preprocess.hpp"

namespace flowcalib {

// Eigen objects allocated here are freed inside Debian's prebuilt PCL and the other way
// round, so both must allocate alike: plain malloc, which glibc aligns to 16 bytes on 64-bit
// machines. Eigen picks that itself in a release build, but not under AddressSanitizer, hence
// EIGEN_MALLOC_ALREADY_ALIGNED=1 on core (CMakeLists); it is right only while Eigen asks for
// no more than 16 bytes, as PCL's build does (no -mavx).
static_assert(EIGEN_DEFAULT_ALIGN_BYTES <= 16, "PCL's Eigen allocates with 16-byte alignment: build core without -mavx");
static_assert(EIGEN_MALLOC_ALREADY_ALIGNED == 1, "Eigen must allocate with plain malloc, as Debian's PCL frees");

Plane fit_ground(const Matrix3X& points, const PreprocessOptions& o, std::vector<bool>& inlier) {
  // PCL prints its failures ("No samples could be selected!") raw on stderr; a plane not found
  // is handled below, so its console stays quiet.
  static const bool quiet = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)quiet;
  inlier.assign(static_cast<std::size_t>(points.cols()), false);
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->resize(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    (*cloud)[static_cast<std::size_t>(i)].getVector3fMap() = points.col(i).cast<float>();
  // PCL seeds its generators with a constant unless asked to be random: deterministic.
  auto model = std::make_shared<pcl::SampleConsensusModelPerpendicularPlane<pcl::PointXYZ>>(cloud);
  model->setAxis(Eigen::Vector3f::UnitZ());
  model->setEpsAngle(o.ground_max_tilt_deg * kDegToRad);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model, o.ground_threshold);
  ransac.setMaxIterations(o.ground_iterations);
  Plane plane;
  if (!ransac.computeModel()) return plane;
  std::vector<int> inliers;
  ransac.getInliers(inliers);
  Eigen::VectorXf coefficients, refined;
  ransac.getModelCoefficients(coefficients);
  model->optimizeModelCoefficients(inliers, coefficients, refined);
  model->selectWithinDistance(refined, o.ground_threshold, inliers);
  Eigen::Vector3d n = refined.head<3>().cast<double>();
  double d = refined[3];
  const double norm = n.norm();
  n /= norm, d /= norm;
  if (n.z() < 0) n = -n, d = -d;
  plane.normal = n;
  plane.offset = d;
  plane.inliers = static_cast<Eigen::Index>(inliers.size());
  for (const int i : inliers) inlier[static_cast<std::size_t>(i)] = true;
  return plane;
}

}  // namespace flowcalib
