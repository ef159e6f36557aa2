// PCL's point-to-point ICP, kept as the reference method (icp.method: pcl_point_to_point).
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>

#include "icp_options.hpp"

namespace flowcalib::icp {

Alignment align_pcl_point_to_point(const Matrix3X& source, const Matrix3X& target, const Eigen::Isometry3d& guess,
                                   double radius, const Options& o, ThreadPool& /*pool*/) {
  using Cloud = pcl::PointCloud<pcl::PointXYZ>;
  const auto to_pcl = [](const Matrix3X& m) {
    auto c = std::make_shared<Cloud>();
    c->resize(static_cast<std::size_t>(m.cols()));
    for (Eigen::Index i = 0; i < m.cols(); ++i) (*c)[static_cast<std::size_t>(i)].getVector3fMap() = m.col(i).cast<float>();
    return c;
  };
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ, double> icp;
  icp.setInputSource(to_pcl(source));
  icp.setInputTarget(to_pcl(target));
  icp.setMaxCorrespondenceDistance(radius);
  icp.setMaximumIterations(o.max_iterations);
  icp.setTransformationEpsilon(1e-10);
  Cloud aligned;
  icp.align(aligned, guess.matrix());
  if (!icp.hasConverged()) require_overlap(0, 0, source.cols(), radius, o);  // PCL stops without enough correspondences
  Alignment a;
  a.iterations = o.max_iterations;
  a.transform = Eigen::Isometry3d(icp.getFinalTransformation());
  return a;
}

}  // namespace flowcalib::icp
