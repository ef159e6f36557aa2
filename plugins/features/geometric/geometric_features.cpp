// Feature plugin `geometric` (paper III-D "Geometric Features"; docs/PROTOCOL.md section 5):
// statistics of all flow vectors of a sample, pooled over its steps, each vector with the
// position it starts from. In this order:
//   0-1    |u|: mean, std                                         (the paper's magnitude)
//   2-13   per plane yz, xz, xy (in that order), 4 each: in-plane |u| mean, std and
//          c = p x u in the plane (Eq. 2) mean, std               (the paper's rotation)
//   with scalars: all, 7 of ours (the paper counts 21 scalars but names only the 14 above):
//   14-16  mean of u_x, u_y, u_z
//   17-19  std of u_x, u_y, u_z
//   20     mean u_z / mean |u_xy| (vertical drift per metre driven: in effect a pitch cue)
//   then   per plane yz, xz, xy: histogram of psi = atan2(u_n, u_m) over `bins` bins of
//          360/bins degrees from -180, normalised to sum 1         (the paper's angle)
// 14 + 3 * bins values with scalars: paper, 21 + 3 * bins with all.
#include <algorithm>
#include <cmath>

#include "flowcalib/plugin/plugin.hpp"
#include "flowcalib/util/error.hpp"

namespace {

using namespace flowcalib;

constexpr int kPaperScalars = 14, kAllScalars = 21;

class GeometricFeatures final : public FeatureExtractor {
 public:
  GeometricFeatures(int bins, int scalars) : bins_(bins), scalars_(scalars) {}

  [[nodiscard]] Eigen::MatrixXf extract(const DetectorSample& sample) const override {
    const FlowField& flow = sample.flow;
    constexpr int kPlanes[3][2] = {{1, 2}, {0, 2}, {0, 1}};  // (m, n) axes of yz, xz, xy
    Eigen::VectorXd f = Eigen::VectorXd::Zero(kAllScalars + 3 * bins_);
    Eigen::ArrayXd sum = Eigen::ArrayXd::Zero(21), sq = Eigen::ArrayXd::Zero(21);
    double n = 0, drift_z = 0, drift_xy = 0;
    for (std::size_t k = 0; k < flow.steps.size(); ++k) {
      const Matrix3X p = flow.positions(k);
      const Matrix3X& u = flow.steps[k];
      for (Eigen::Index i = 0; i < u.cols(); ++i) {
        const Eigen::Vector3d ui = u.col(i), pi = p.col(i);
        Eigen::ArrayXd v = Eigen::ArrayXd::Zero(21);
        v[0] = ui.norm();
        for (int q = 0; q < 3; ++q) {
          const int m = kPlanes[q][0], nn = kPlanes[q][1];
          v[1 + 2 * q] = std::hypot(ui[m], ui[nn]);
          v[2 + 2 * q] = pi[m] * ui[nn] - pi[nn] * ui[m];
          const double psi = std::atan2(ui[nn], ui[m]);
          const int b = std::clamp(static_cast<int>((psi + M_PI) / (2 * M_PI) * bins_), 0, bins_ - 1);
          f[kAllScalars + q * bins_ + b] += 1;
        }
        v.segment<3>(7) = ui.array();
        sum += v, sq += v * v;
        drift_z += ui.z(), drift_xy += ui.head<2>().norm();
        n += 1;
      }
    }
    if (n < 2) throw Error("geometric: a sample needs at least 2 flow vectors");
    const Eigen::ArrayXd mean = sum / n;
    const Eigen::ArrayXd stdev = (sq / n - mean * mean).max(0.0).sqrt();
    f[0] = mean[0], f[1] = stdev[0];
    for (int q = 0; q < 3; ++q) {
      f[2 + 4 * q] = mean[1 + 2 * q], f[3 + 4 * q] = stdev[1 + 2 * q];
      f[4 + 4 * q] = mean[2 + 2 * q], f[5 + 4 * q] = stdev[2 + 2 * q];
    }
    for (int c = 0; c < 3; ++c) f[14 + c] = mean[7 + c], f[17 + c] = stdev[7 + c];
    f[20] = drift_xy > 1e-9 ? drift_z / drift_xy : 0.0;
    f.tail(3 * bins_) /= n;
    Eigen::RowVectorXf out(scalars_ + 3 * bins_);
    out << f.head(scalars_).transpose().cast<float>(), f.tail(3 * bins_).transpose().cast<float>();
    return out;
  }

 private:
  int bins_, scalars_;
};

PluginDescriptor describe() {
  PluginDescriptor p;
  p.kind = PluginKind::Features;
  p.name = "geometric";
  p.description =
      "the paper's hand-crafted flow statistics: magnitude, p x u and angle histograms (14 + 3*bins values; "
      "scalars: all adds 7 of ours)";
  p.params = {{"bins", ParamType::Int, "72", "angle histogram bins per plane (72: 5 degrees, the paper's)", {}},
              {"scalars", ParamType::String, "paper",
               "paper: the 14 scalars the paper names; all: 21, with our mean and std of u_x, u_y, u_z and "
               "the vertical drift per metre driven",
               {"paper", "all"}}};
  p.make_features = [](const Params& params) -> std::unique_ptr<FeatureExtractor> {
    const int bins = params.get_int("bins");
    if (bins < 4 || bins > 3600) throw Error(params.context() + ".bins: " + std::to_string(bins) + " is outside [4, 3600]");
    return std::make_unique<GeometricFeatures>(bins, params.get_string("scalars") == "all" ? kAllScalars : kPaperScalars);
  };
  return p;
}

}  // namespace

FLOWCALIB_PLUGIN(describe)
