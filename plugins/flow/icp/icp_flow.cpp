// Flow plugin `icp`: a rigid motion between two frames, flow = T x - x. Point-to-plane by
// default: point-to-point ICP on LiDAR rings and voxel centroids is biased by centimetres,
// as much as the signal of a 0.5 degree pitch over a metre of travel. Without a hint it
// first aligns voxel-thinned clouds with a wide correspondence radius.
#include "flowcalib/util/error.hpp"
#include "flowcalib/geometry/rigid_registration.hpp"
#include "flowcalib/plugin/plugin.hpp"
#include "icp_options.hpp"

namespace {

using namespace flowcalib;
using namespace flowcalib::icp;

class IcpFlow final : public FlowEstimator {
 public:
  explicit IcpFlow(const Options& o) : o_(o), pool_(o.threads) {}

  PairFlow estimate(const Matrix3X& source, const Matrix3X& target, const FlowHint& hint) override {
    check_pair("icp", source, target, o_.min_points);
    const auto align = o_.method == Method::PointToPlane ? align_point_to_plane : align_pcl_point_to_point;
    const RigidStages stages{o_.use_hint, o_.coarse_voxel, o_.coarse_correspondence, o_.max_correspondence, o_.source_voxel, o_.max_speed};
    return register_rigid(source, target, hint, stages,
                          [&](const Matrix3X& s, const Matrix3X& t, const Eigen::Isometry3d& guess, double radius,
                              bool /*from_far: the Tukey kernel always narrows from the radius*/, int& iterations) {
                            const auto a = align(s, t, guess, radius, o_, pool_);
                            iterations += a.iterations;
                            return a.transform;
                          });
  }

 private:
  Options o_;
  ThreadPool pool_;
};

const ParamTable<Options>& table() {
  static const auto instance = [] {
    ParamTable<Options> t;
    t.add_enum("method", [](auto& o) -> auto& { return o.method; },
               {{Method::PointToPlane, "point_to_plane"}, {Method::PclPointToPoint, "pcl_point_to_point"}},
               "ICP error metric")
        .add("max_correspondence", [](auto& o) -> auto& { return o.max_correspondence; },
             "correspondence radius of the fine stage, m")
        .add("coarse_correspondence", [](auto& o) -> auto& { return o.coarse_correspondence; },
             "correspondence radius of the coarse stage (used without a hint), m")
        .add("max_speed", [](auto& o) -> auto& { return o.max_speed; },
             "the fastest the vehicle travels, m/s: without a hint the coarse radius is at least this times the pair's time gap")
        .add("coarse_voxel", [](auto& o) -> auto& { return o.coarse_voxel; }, "voxel size of the coarse stage, m")
        .add("max_iterations", [](auto& o) -> auto& { return o.max_iterations; }, "ICP iterations per stage")
        .add("robust_kernel", [](auto& o) -> auto& { return o.robust_kernel; },
             "Tukey kernel width on point-to-plane residuals at the end of a stage, m")
        .add("normal_neighbours", [](auto& o) -> auto& { return o.normal_neighbours; }, "neighbours per target normal")
        .add("source_voxel", [](auto& o) -> auto& { return o.source_voxel; },
             "the fine stage aligns one source point per voxel of this size, m (0: every point)")
        .add("threads", [](auto& o) -> auto& { return o.threads; },
             "threads per estimate (<= 0: one per usable CPU; 1 when run.threads already fills the cores)")
        .add("use_hint", [](auto& o) -> auto& { return o.use_hint; }, "start from the previous step's motion when there is one");
    return t;
  }();
  return instance;
}

PluginDescriptor describe() {
  PluginDescriptor p;
  p.kind = PluginKind::Flow;
  p.name = "icp";
  p.description = "rigid flow from point-to-plane ICP (or PCL's point-to-point) between consecutive frames";
  p.params = table().specs();
  p.make_flow = [](const Params& params) -> std::unique_ptr<FlowEstimator> {
    return std::make_unique<IcpFlow>(table().read(params));
  };
  return p;
}

}  // namespace

void flowcalib::icp::Options::validate() const {
  if (!(max_correspondence > 0)) throw Error("max_correspondence: must be > 0");
  if (!(coarse_correspondence > 0)) throw Error("coarse_correspondence: must be > 0");
  if (!(coarse_voxel >= 0)) throw Error("coarse_voxel: must be >= 0");
  if (!(max_speed >= 0)) throw Error("max_speed: must be >= 0");
  if (max_iterations < 1) throw Error("max_iterations: must be >= 1");
  if (!(robust_kernel > 0)) throw Error("robust_kernel: must be > 0");
  if (normal_neighbours < 3) throw Error("normal_neighbours: must be >= 3");
  if (!(source_voxel >= 0)) throw Error("source_voxel: must be >= 0");
  if (min_points < 1) throw Error("min_points: must be >= 1");
}

FLOWCALIB_PLUGIN(describe)
