// Flow plugin `ceres_rigid`: one rigid motion per pair solved with Ceres, flow = T x - x.
// Point-to-plane residuals n_j . (R(w) x_i + t - y_j) against the target's PCA normals,
// under a robust loss, with correspondences re-found in an outer loop (an ICP whose inner
// solve is a non-linear least-squares problem). Without a hint a coarse round on voxel
// centroids with a wide radius comes first.
#include <ceres/ceres.h>

#include <numeric>

#include "flowcalib/geometry/kdtree.hpp"
#include "flowcalib/geometry/rigid_registration.hpp"
#include "flowcalib/plugin/plugin.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/thread_pool.hpp"

namespace {

using namespace flowcalib;

enum class RobustLoss { Huber, Cauchy, None };

struct Options {
  double max_correspondence = 0.3;     // m, fine rounds
  double coarse_correspondence = 2.5;  // m, coarse rounds (no hint)
  double coarse_voxel = 1.0;           // m
  double max_speed = 25.0;             // m/s: the coarse radius covers max_speed x dt (ours)
  int outer_iterations = 15;           // correspondence rounds per stage
  int solver_iterations = 2;           // Levenberg-Marquardt steps per round (the residuals are linear)
  RobustLoss loss = RobustLoss::Cauchy;
  double loss_scale = 0.1;             // m, the robust loss's scale (narrowing to it from the radius without a hint)
  int normal_neighbours = 20;
  double source_voxel = 0.2;           // m: the fine rounds use one source point per voxel (0: all)
  bool use_hint = true;
  int min_points = 20;
  int threads = 0;                     // <= 0: one per usable CPU

  void validate() const {  // an Error "KEY: what is wrong" for the first broken constraint
    if (!(max_correspondence > 0)) throw Error("max_correspondence: must be > 0");
    if (!(coarse_correspondence > 0)) throw Error("coarse_correspondence: must be > 0");
    if (!(coarse_voxel >= 0)) throw Error("coarse_voxel: must be >= 0");
    if (!(max_speed >= 0)) throw Error("max_speed: must be >= 0");
    if (outer_iterations < 1) throw Error("outer_iterations: must be >= 1");
    if (solver_iterations < 1) throw Error("solver_iterations: must be >= 1");
    if (!(loss_scale > 0)) throw Error("loss_scale: must be > 0");
    if (normal_neighbours < 3) throw Error("normal_neighbours: must be >= 3");
    if (!(source_voxel >= 0)) throw Error("source_voxel: must be >= 0");
    if (min_points < 6) throw Error("min_points: must be >= 6 (a motion has 6 unknowns)");
  }
};

// The point-to-plane residual of one source point, linearised about the round's motion T:
// with p = T x and the increment (w, t), r = n . (p + w x p + t - y), so J = [p x n, n].
// Each round re-finds y and n; a point with no match has n = 0 and adds nothing.
class PointToPlane final : public ceres::SizedCostFunction<1, 6> {
 public:
  Eigen::Vector3d p = Eigen::Vector3d::Zero(), y = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
  bool Evaluate(double const* const* parameters, double* residual, double** jacobians) const override {
    const Eigen::Map<const Eigen::Vector3d> w(parameters[0]), t(parameters[0] + 3);
    const Eigen::Vector3d pxn = p.cross(n);
    residual[0] = n.dot(p - y) + pxn.dot(w) + n.dot(t);
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 1, 6>> J(jacobians[0]);
      J << pxn.transpose(), n.transpose();
    }
    return true;
  }
};

Eigen::Isometry3d increment(const double* delta) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w(delta[0], delta[1], delta[2]);
  if (w.norm() > 0) T.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  T.translation() << delta[3], delta[4], delta[5];
  return T;
}

class CeresRigidFlow final : public FlowEstimator {
 public:
  explicit CeresRigidFlow(const Options& o) : o_(o), pool_(o.threads) {}

  PairFlow estimate(const Matrix3X& source, const Matrix3X& target, const FlowHint& hint) override {
    check_pair("ceres_rigid", source, target, o_.min_points);
    const RigidStages stages{o_.use_hint, o_.coarse_voxel, o_.coarse_correspondence, o_.max_correspondence, o_.source_voxel, o_.max_speed};
    return register_rigid(source, target, hint, stages,
                          [&](const Matrix3X& s, const Matrix3X& t, const Eigen::Isometry3d& guess, double radius,
                              bool from_far, int& rounds) { return align(s, t, guess, radius, from_far, rounds); });
  }

 private:
  // With `anneal` (a start that may be far off), the robust loss narrows from the radius to loss_scale over the rounds,
  // so that a far start still converges.
  Eigen::Isometry3d align(const Matrix3X& source, const Matrix3X& target, const Eigen::Isometry3d& guess, double radius,
                          bool anneal, int& rounds) const {
    const KdTree tree(target);
    const LazyNormals normals(tree, static_cast<std::size_t>(o_.normal_neighbours));
    std::vector<PointToPlane> residuals(static_cast<std::size_t>(source.cols()));
    double delta[6] = {0, 0, 0, 0, 0, 0};
    ceres::Problem::Options po;
    po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    // Ceres holds a pointer to the loss, so one LossFunctionWrapper is reset each round.
    const auto make_loss = [&](double scale) -> ceres::LossFunction* {
      if (o_.loss == RobustLoss::Huber) return new ceres::HuberLoss(scale);
      if (o_.loss == RobustLoss::Cauchy) return new ceres::CauchyLoss(scale);
      return nullptr;
    };
    double scale = anneal ? std::max(radius, o_.loss_scale) : o_.loss_scale;
    ceres::LossFunctionWrapper loss(make_loss(scale), ceres::TAKE_OWNERSHIP);
    for (auto& r : residuals) problem.AddResidualBlock(&r, &loss, delta);
    ceres::Solver::Options solver;
    solver.linear_solver_type = ceres::DENSE_QR;
    solver.max_num_iterations = o_.solver_iterations;
    solver.logging_type = ceres::SILENT;
    solver.num_threads = 1;  // our pool finds the correspondences; Ceres' own threads only contend with it
    Eigen::Isometry3d T = guess;
    const int blocks = pool_.threads();
    std::vector<long> matched(static_cast<std::size_t>(blocks));
    for (int round = 0; round < o_.outer_iterations; ++round, scale = std::max(o_.loss_scale, 0.7 * scale)) {
      ++rounds;
      pool_.run(blocks, [&](int block) {
        const auto [begin, end] = block_range(source.cols(), blocks, block);
        long count = 0;
        for (Eigen::Index i = begin; i < end; ++i) {
          auto& r = residuals[static_cast<std::size_t>(i)];
          r.p = T * Eigen::Vector3d(source.col(i));
          const auto [j, d2] = tree.nearest(r.p, radius * radius);
          r.n = j >= 0 ? normals(j) : Eigen::Vector3d::Zero();  // unit, or zero where no plane is fixed
          const bool ok = r.n.squaredNorm() > 0.5;
          r.y = ok ? Eigen::Vector3d(target.col(j)) : r.p;
          count += ok ? 1 : 0;
        }
        matched[static_cast<std::size_t>(block)] = count;
      });
      if (std::accumulate(matched.begin(), matched.end(), 0L) < 6)
        throw Error("ceres_rigid: fewer than 6 correspondences within " + std::to_string(radius) + " m");
      loss.Reset(make_loss(scale), ceres::TAKE_OWNERSHIP);
      std::fill(std::begin(delta), std::end(delta), 0.0);
      ceres::Solver::Summary summary;
      ceres::Solve(solver, &problem, &summary);
      T = increment(delta) * T;
      const Eigen::Vector3d w(delta[0], delta[1], delta[2]), t(delta[3], delta[4], delta[5]);
      if (scale <= o_.loss_scale && w.norm() < 1e-5 && t.norm() < 1e-4) break;  // 6e-4 deg, 0.1 mm
    }
    return T;
  }

  Options o_;
  mutable ThreadPool pool_;
};

const ParamTable<Options>& table() {
  static const auto instance = [] {
    ParamTable<Options> t;
    t.add("max_correspondence", [](auto& o) -> auto& { return o.max_correspondence; }, "correspondence radius of the fine rounds, m")
        .add("coarse_correspondence", [](auto& o) -> auto& { return o.coarse_correspondence; },
             "correspondence radius of the coarse rounds (used without a hint), m")
        .add("max_speed", [](auto& o) -> auto& { return o.max_speed; },
             "the fastest the vehicle travels, m/s: without a hint the coarse radius is at least this times the pair's time gap")
        .add("coarse_voxel", [](auto& o) -> auto& { return o.coarse_voxel; }, "voxel size of the coarse rounds, m")
        .add("outer_iterations", [](auto& o) -> auto& { return o.outer_iterations; }, "correspondence rounds per stage")
        .add("solver_iterations", [](auto& o) -> auto& { return o.solver_iterations; }, "Ceres iterations per round")
        .add_enum("loss", [](auto& o) -> auto& { return o.loss; },
                  {{RobustLoss::Cauchy, "cauchy"}, {RobustLoss::Huber, "huber"}, {RobustLoss::None, "none"}},
                  "robust loss on the point-to-plane residuals")
        .add("loss_scale", [](auto& o) -> auto& { return o.loss_scale; },
             "robust loss scale at the end of a stage (it narrows from the radius), m")
        .add("normal_neighbours", [](auto& o) -> auto& { return o.normal_neighbours; }, "neighbours per target normal")
        .add("source_voxel", [](auto& o) -> auto& { return o.source_voxel; },
             "the fine rounds use one source point per voxel of this size, m (0: every point)")
        .add("use_hint", [](auto& o) -> auto& { return o.use_hint; }, "start from the previous step's motion when there is one")
        .add("threads", [](auto& o) -> auto& { return o.threads; }, "threads of the normals and correspondences (<= 0: one per usable CPU; 1 when run.threads fills the cores)")
        .add("min_points", [](auto& o) -> auto& { return o.min_points; }, "fewer points in either cloud is an error");
    return t;
  }();
  return instance;
}

PluginDescriptor describe() {
  PluginDescriptor p;
  p.kind = PluginKind::Flow;
  p.name = "ceres_rigid";
  p.description = "rigid flow from point-to-plane least squares in Ceres, correspondences re-found each round";
  p.params = table().specs();
  p.make_flow = [](const Params& params) -> std::unique_ptr<FlowEstimator> {
    return std::make_unique<CeresRigidFlow>(table().read(params));
  };
  return p;
}

}  // namespace

FLOWCALIB_PLUGIN(describe)
