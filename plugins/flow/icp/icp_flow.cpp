// Flow plugin `icp`: a rigid motion between two frames, flow = T x - x. Point-to-plane by
// default: point-to-point ICP on LiDAR rings and voxel centroids is biased by centimetres,
// as much as the signal of a 0.5 degree pitch over a metre of travel. Without a hint it
// first aligns voxel-thinned clouds with a wide correspondence radius.
#include "flowcalib/error.hpp"
#include "flowcalib/plugin.hpp"
#include "flowcalib/preprocess.hpp"
#include "icp_options.hpp"

namespace {

using namespace flowcalib;
using namespace flowcalib::icp;

class IcpFlow final : public FlowEstimator {
 public:
  explicit IcpFlow(const Options& o) : o_(o) {}

  PairFlow estimate(const Matrix3X& source, const Matrix3X& target, const FlowHint& hint) override {
    if (source.cols() < o_.min_points || target.cols() < o_.min_points)
      throw Error("icp: needs at least " + std::to_string(o_.min_points) + " points in each cloud, got " +
                  std::to_string(source.cols()) + " and " + std::to_string(target.cols()));
    const auto align = o_.method == Method::PointToPlane ? align_point_to_plane : align_pcl_point_to_point;
    Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();
    int iterations = 0;
    if (o_.use_hint && hint.initial_motion) {
      guess = *hint.initial_motion;
    } else {
      const auto coarse = align(voxel_downsample(source, o_.coarse_voxel), voxel_downsample(target, o_.coarse_voxel),
                                guess, o_.coarse_correspondence, o_);
      guess = coarse.transform;
      iterations += coarse.iterations;
    }
    const auto fine = align(source, target, guess, o_.max_correspondence, o_);
    PairFlow out;
    out.transform = fine.transform;
    out.flow = ((fine.transform.linear() * source).colwise() + fine.transform.translation()) - source;
    out.iterations = iterations + fine.iterations;
    return out;
  }

 private:
  Options o_;
};

PluginDescriptor describe() {
  const Options d;
  PluginDescriptor p;
  p.kind = PluginKind::Flow;
  p.name = "icp";
  p.description = "rigid flow from point-to-plane ICP (or PCL's point-to-point) between consecutive frames";
  p.params = {
      {"method", ParamType::String, "point_to_plane", "ICP error metric", {"point_to_plane", "pcl_point_to_point"}},
      {"max_correspondence", ParamType::Double, param_text(d.max_correspondence), "correspondence radius of the fine stage, m", {}},
      {"coarse_correspondence", ParamType::Double, param_text(d.coarse_correspondence),
       "correspondence radius of the coarse stage (used without a hint), m", {}},
      {"coarse_voxel", ParamType::Double, param_text(d.coarse_voxel), "voxel size of the coarse stage, m", {}},
      {"max_iterations", ParamType::Int, std::to_string(d.max_iterations), "ICP iterations per stage", {}},
      {"robust_kernel", ParamType::Double, param_text(d.robust_kernel), "Tukey kernel width on point-to-plane residuals, m", {}},
      {"normal_neighbours", ParamType::Int, std::to_string(d.normal_neighbours), "neighbours per target normal", {}},
      {"use_hint", ParamType::Bool, "true", "start from the previous step's motion when there is one", {}},
  };
  p.make_flow = [](const Params& params) -> std::unique_ptr<FlowEstimator> {
    Options o;
    o.method = params.get_string("method") == "point_to_plane" ? Method::PointToPlane : Method::PclPointToPoint;
    o.max_correspondence = params.get_double("max_correspondence");
    o.coarse_correspondence = params.get_double("coarse_correspondence");
    o.coarse_voxel = params.get_double("coarse_voxel");
    o.max_iterations = params.get_int("max_iterations");
    o.robust_kernel = params.get_double("robust_kernel");
    o.normal_neighbours = params.get_int("normal_neighbours");
    o.use_hint = params.get_bool("use_hint");
    if (o.max_correspondence <= 0 || o.coarse_correspondence <= 0) throw Error("icp: correspondence radii must be > 0");
    if (o.max_iterations < 1) throw Error("icp.max_iterations must be >= 1");
    if (o.robust_kernel <= 0) throw Error("icp.robust_kernel must be > 0");
    if (o.normal_neighbours < 3) throw Error("icp.normal_neighbours must be >= 3");
    return std::make_unique<IcpFlow>(o);
  };
  return p;
}

}  // namespace

FLOWCALIB_PLUGIN(describe)
