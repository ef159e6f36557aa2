// Flow plugin `icp`: a rigid motion from PCL's ICP, flow = T x - x. Point-to-plane by
// default (normals from the local neighbourhood): point-to-point ICP on LiDAR rings and
// voxel centroids is biased by centimetres, as much as the signal of a 0.5 degree pitch.
// Without a hint it first aligns voxel-thinned clouds with a wide correspondence radius.
#include <pcl/features/normal_3d.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>

#include <cmath>

#include "flowcalib/error.hpp"
#include "flowcalib/plugin.hpp"
#include "flowcalib/preprocess.hpp"

namespace {

using namespace flowcalib;
using Cloud = pcl::PointCloud<pcl::PointNormal>;

struct IcpOptions {
  double max_correspondence = 0.6;
  double coarse_correspondence = 2.5;
  double coarse_voxel = 1.0;
  int max_iterations = 40;
  double transformation_epsilon = 1e-9;
  bool use_hint = true;
  int normal_neighbours = 12;
  bool point_to_plane = true;
  int min_points = 20;
};

Cloud::Ptr to_pcl(const Matrix3X& m, int normal_neighbours) {
  auto c = std::make_shared<Cloud>();
  c->resize(static_cast<std::size_t>(m.cols()));
  for (Eigen::Index i = 0; i < m.cols(); ++i) (*c)[static_cast<std::size_t>(i)].getVector3fMap() = m.col(i).cast<float>();
  if (normal_neighbours > 0) {
    pcl::NormalEstimation<pcl::PointNormal, pcl::PointNormal> ne;
    ne.setInputCloud(c);
    ne.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointNormal>>());
    ne.setKSearch(normal_neighbours);
    ne.compute(*c);
    for (auto& p : *c)  // a point without a normal (too few neighbours) still counts point-to-point
      if (!std::isfinite(p.normal_x)) p.normal_x = p.normal_y = p.normal_z = 0.0F;
  }
  return c;
}

class IcpFlow final : public FlowEstimator {
 public:
  explicit IcpFlow(const IcpOptions& o) : o_(o) {}

  PairFlow estimate(const Matrix3X& source, const Matrix3X& target, const FlowHint& hint) override {
    if (source.cols() < o_.min_points || target.cols() < o_.min_points)
      throw Error("icp: needs at least " + std::to_string(o_.min_points) + " points in each cloud, got " +
                  std::to_string(source.cols()) + " and " + std::to_string(target.cols()));
    Eigen::Matrix4d guess = Eigen::Matrix4d::Identity();
    int iterations = 0;
    if (o_.use_hint && hint.initial_motion) {
      guess = hint.initial_motion->matrix();
    } else {
      guess = align(voxel_downsample(source, o_.coarse_voxel), voxel_downsample(target, o_.coarse_voxel), guess,
                    o_.coarse_correspondence, iterations);
    }
    const Eigen::Matrix4d T = align(source, target, guess, o_.max_correspondence, iterations);
    PairFlow out;
    Eigen::Isometry3d iso(T);
    out.transform = iso;
    out.flow = ((iso.linear() * source).colwise() + iso.translation()) - source;
    out.iterations = iterations;
    return out;
  }

 private:
  Eigen::Matrix4d align(const Matrix3X& source, const Matrix3X& target, const Eigen::Matrix4d& guess,
                        double correspondence, int& iterations) const {
    std::unique_ptr<pcl::IterativeClosestPoint<pcl::PointNormal, pcl::PointNormal, double>> icp_ptr;
    if (o_.point_to_plane)
      icp_ptr = std::make_unique<pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal, double>>();
    else
      icp_ptr = std::make_unique<pcl::IterativeClosestPoint<pcl::PointNormal, pcl::PointNormal, double>>();
    auto& icp = *icp_ptr;
    const int k = o_.point_to_plane ? o_.normal_neighbours : 0;
    icp.setInputSource(to_pcl(source, k));
    icp.setInputTarget(to_pcl(target, k));
    icp.setMaxCorrespondenceDistance(correspondence);
    icp.setMaximumIterations(o_.max_iterations);
    icp.setTransformationEpsilon(o_.transformation_epsilon);
    icp.setEuclideanFitnessEpsilon(1e-12);
    Cloud aligned;
    icp.align(aligned, guess);
    iterations += icp.nr_iterations_;
    if (!icp.hasConverged()) return guess;
    return icp.getFinalTransformation();
  }

  IcpOptions o_;
};

PluginDescriptor describe() {
  const IcpOptions d;
  PluginDescriptor p;
  p.kind = PluginKind::Flow;
  p.name = "icp";
  p.description = "rigid flow from PCL ICP (point-to-plane) between consecutive frames (flow = T x - x)";
  p.params = {
      {"max_correspondence", ParamType::Double, param_text(d.max_correspondence), "correspondence radius of the fine stage, m", {}},
      {"coarse_correspondence", ParamType::Double, param_text(d.coarse_correspondence),
       "correspondence radius of the coarse stage (used without a hint), m", {}},
      {"coarse_voxel", ParamType::Double, param_text(d.coarse_voxel), "voxel size of the coarse stage, m", {}},
      {"max_iterations", ParamType::Int, std::to_string(d.max_iterations), "ICP iterations per stage", {}},
      {"transformation_epsilon", ParamType::Double, "1e-9", "stop when the transform changes less than this", {}},
      {"use_hint", ParamType::Bool, "true", "start from the previous step's motion when there is one", {}},
      {"point_to_plane", ParamType::Bool, "true", "point-to-plane error (false: PCL's point-to-point ICP)", {}},
      {"normal_neighbours", ParamType::Int, std::to_string(d.normal_neighbours), "neighbours per normal estimate", {}},
  };
  p.make_flow = [](const Params& params) -> std::unique_ptr<FlowEstimator> {
    IcpOptions o;
    o.max_correspondence = params.get_double("max_correspondence");
    o.coarse_correspondence = params.get_double("coarse_correspondence");
    o.coarse_voxel = params.get_double("coarse_voxel");
    o.max_iterations = params.get_int("max_iterations");
    o.transformation_epsilon = params.get_double("transformation_epsilon");
    o.use_hint = params.get_bool("use_hint");
    o.point_to_plane = params.get_bool("point_to_plane");
    o.normal_neighbours = params.get_int("normal_neighbours");
    if (o.normal_neighbours < 3) throw Error("icp.normal_neighbours must be >= 3");
    if (o.max_correspondence <= 0 || o.coarse_correspondence <= 0)
      throw Error("icp: correspondence radii must be > 0");
    if (o.max_iterations < 1) throw Error("icp: max_iterations must be >= 1");
    return std::make_unique<IcpFlow>(o);
  };
  return p;
}

}  // namespace

FLOWCALIB_PLUGIN(describe)
