// `flowcalib bench flow`: each flow plugin on consecutive sweeps of the synthetic world with
// their true static flow (the ego motion; motion distortion off, moving objects and the
// car's own returns removed, ground kept: about 30k points a sweep). Scene-flow metrics as
// FlowNet3D and NSFP report them; for nsfp also ms per iteration at N = 2048 and 8192 beside
// the floor that this machine's measured FP32 GEMM rate sets.
#include <algorithm>
#include <cstdio>
#include <sstream>

#include "bench_args.hpp"
#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/nn/nn.hpp"
#include "flowcalib/pipeline/preprocess.hpp"
#include "flowcalib/plugin/registry.hpp"

namespace flowcalib::cli {
namespace {

struct Pair {
  Matrix3X source, target, truth;  // truth: the static flow of each source point
  Eigen::Isometry3d motion = Eigen::Isometry3d::Identity();  // the true source -> target motion
};

// sweeps: consecutive sweeps as recorded; near: the same without the ground (RANSAC) and
// beyond 35 m, the scene-flow benchmarks' protocol that NSFP was published on; rigid: the
// source and the same points moved by the true motion (a clean rigid pair, as the reference
// NSFP's figure of about 1 cm EPE).
enum class PairKind { Sweeps, Near, Rigid };
const char* to_string(PairKind k) { return k == PairKind::Rigid ? "rigid" : k == PairKind::Near ? "near" : "sweeps"; }

struct Run {
  std::string label, plugin, params;
  int points = 0;  // clouds subsampled to this many points first; 0 keeps all
  PairKind kind = PairKind::Sweeps;
};

Pair rigid_copy(const Pair& p) { return {p.source, p.source + p.truth, p.truth, p.motion}; }

std::vector<Eigen::Index> near_non_ground(const Matrix3X& points) {
  std::vector<bool> ground;
  fit_ground(points, PreprocessOptions{}, ground);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    if (!ground[static_cast<std::size_t>(i)] && points.col(i).head<2>().norm() < 35.0) keep.push_back(i);
  return keep;
}

Pair near_copy(const Pair& p) {
  const auto s = near_non_ground(p.source);
  return {p.source(Eigen::all, s), p.target(Eigen::all, near_non_ground(p.target)), p.truth(Eigen::all, s), p.motion};
}

Matrix3X vehicle_frame(const SyntheticDataset& data, std::size_t sweep) {
  const auto& scene = data.scenes()[0];
  PointCloud cloud = data.load_sweep(0, sweep);
  drop_invalid(cloud);
  const Matrix3X p = (scene.extrinsic.linear() * cloud.points).colwise() + scene.extrinsic.translation();
  const PreprocessOptions defaults;
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    if (!in_ego_box(p.col(i), defaults)) keep.push_back(i);  // no moving objects: every other point is static
  return p(Eigen::all, keep);
}

std::vector<Pair> make_pairs(int count, std::uint64_t seed) {
  SyntheticOptions o;
  o.seed = seed;
  o.train_scenes = 1, o.test_scenes = 0, o.seconds = 2.0 + 0.05 * count;
  o.lidar.motion_distortion = false;
  o.moving_objects = 0, o.pedestrians = 0, o.cyclists = 0;
  o.lidar.azimuth_steps = 1350;  // about 30k static points a sweep once the car's own returns are cut
  const SyntheticDataset data(o);
  const auto& sweeps = data.scenes()[0].sweeps;
  std::vector<Pair> pairs;
  for (int k = 0; k < count; ++k) {
    const auto i = static_cast<std::size_t>(20 + k);  // from 1 s on, as chain_flow does: later -> earlier
    Pair p{vehicle_frame(data, i + 1), vehicle_frame(data, i), {}, sweeps[i].ego_pose.inverse() * sweeps[i + 1].ego_pose};
    p.truth = ((p.motion.linear() * p.source).colwise() + p.motion.translation()) - p.source;
    pairs.push_back(std::move(p));
  }
  return pairs;
}

Pair subsample(const Pair& p, int n, Rng& rng) {
  const auto s = draw_indices(p.source.cols(), n, rng);
  return {p.source(Eigen::all, s), p.target(Eigen::all, draw_indices(p.target.cols(), n, rng)), p.truth(Eigen::all, s), p.motion};
}

struct Scores {
  double epe = 0, acc_strict = 0, acc_relaxed = 0, outliers = 0, seconds = 0, iterations = 0, points = 0;
  double rotation_deg = 0, translation_m = 0;  // of the motion fitted to the flow
  double first_seconds = 0;                    // the first pair, started without a hint
};

// EPE3D; Acc3DS: error < 5 cm or < 5 %; Acc3DR: < 10 cm or < 10 %; outliers: > 30 cm or > 10 %.
void score(const Matrix3X& flow, const Matrix3X& truth, Scores& s) {
  const Eigen::ArrayXd err = (flow - truth).colwise().norm().transpose().array();
  const Eigen::ArrayXd rel = err / truth.colwise().norm().transpose().array().max(1e-9);
  const auto n = static_cast<double>(err.size());
  s.epe += err.mean();
  s.acc_strict += ((err < 0.05) || (rel < 0.05)).cast<double>().sum() / n;
  s.acc_relaxed += ((err < 0.1) || (rel < 0.1)).cast<double>().sum() / n;
  s.outliers += ((err > 0.3) || (rel > 0.1)).cast<double>().sum() / n;
  s.points += n;
}

std::unique_ptr<FlowEstimator> instantiate(const PluginRegistry& registry, const std::string& plugin, const std::string& yaml) {
  const auto& d = registry.find(PluginKind::Flow, plugin);
  return make_flow(d, Params(d.params, parse_yaml(yaml, "bench flow"), "flow.params"));
}

// The pairs in sequence, each started from the previous pair's motion as chain_flow does.
Scores run_pairs(FlowEstimator& estimator, const std::vector<Pair>& pairs) {
  Scores s;
  FlowHint hint;
  for (const auto& p : pairs) {
    const auto t0 = Clock::now();
    const PairFlow f = estimator.estimate(p.source, p.target, hint);
    if (&p == &pairs.front()) s.first_seconds = since(t0);
    s.seconds += since(t0);
    s.iterations += f.iterations;
    score(f.flow, p.truth, s);
    hint.initial_motion = f.transform ? *f.transform : fit_rigid_robust(p.source, p.source + f.flow).transform;
    const Eigen::Isometry3d error = *hint.initial_motion * p.motion.inverse();
    s.rotation_deg += Eigen::AngleAxisd(error.linear()).angle() * kRadToDeg;
    s.translation_m += (hint.initial_motion->translation() - p.motion.translation()).norm();
  }
  const auto n = static_cast<double>(pairs.size());
  for (double* v : {&s.epe, &s.acc_strict, &s.acc_relaxed, &s.outliers, &s.seconds, &s.iterations, &s.points,
                    &s.rotation_deg, &s.translation_m})
    *v /= n;
  return s;
}

// This machine's FP32 GEMM rate, one column block per task on every thread of `pool`:
// C (m x n) = A (m x k) B (k x n) in blocks of `block` columns, through BLAS (nn::gemm) or
// the Linear layer's own kernel (nn::affine, without bias), repeated for at least half a second.
double gemm_gflops(long m, long k, long n, long block, bool own_kernel, ThreadPool& pool) {
  const nn::Tensor a = nn::Tensor::Random(m, k), b = nn::Tensor::Random(k, n);
  const int blocks = static_cast<int>((n + block - 1) / block);
  std::vector<nn::Tensor> c(static_cast<std::size_t>(blocks));
  const auto once = [&] {
    pool.run(blocks, [&](int i) {
      const auto [c0, c1] = block_range(n, blocks, i);
      auto& out = c[static_cast<std::size_t>(i)];
      out.resize(m, c1 - c0);
      const nn::ConstView a_view(a.data(), m, k), b_view(b.data() + c0 * k, k, c1 - c0);
      if (own_kernel)
        nn::affine(a_view, nullptr, b_view, false, nn::View(out.data(), m, c1 - c0));
      else
        nn::gemm(false, false, 1, a_view, b_view, 0, out);
    });
  };
  once();
  long reps = 0;
  const auto t0 = Clock::now();
  do {
    once();
    ++reps;
  } while (since(t0) < 0.5);
  return 2.0 * static_cast<double>(m * k * n * reps) / since(t0) / 1e9;
}

// One nsfp fit of exactly `iterations` iterations on n points.
double nsfp_seconds(const PluginRegistry& registry, const Pair& pair, int n, int iterations, int threads) {
  const std::string params = "{points: " + std::to_string(n) + ", max_iterations: " + std::to_string(iterations) +
                             ", patience: 1000000, threads: " + std::to_string(threads) + "}";
  auto nsfp = instantiate(registry, "nsfp", params);
  const auto t0 = Clock::now();
  nsfp->estimate(pair.source, pair.target, {});
  return since(t0);
}

}  // namespace

int bench_flow(const BenchArgs& a) {
  const int count = a.pairs;
  const int threads_flag = a.threads;
  const auto seed = static_cast<std::uint64_t>(a.seed);
  if (count < 0) throw Error("--pairs must be >= 0 (0: the nsfp iteration figures only)");
  std::vector<std::string> wanted;
  std::stringstream list(a.plugins);
  for (std::string name; std::getline(list, name, ',');) wanted.push_back(name);
  // A run is selected when a listed name starts its label: "nsfp" takes every nsfp run and
  // the per-iteration figures, "nsfp_2048_rigid" one run.
  const auto selected = [&](const std::string& label) {
    return std::any_of(wanted.begin(), wanted.end(), [&](const std::string& w) { return label.starts_with(w); });
  };
  ThreadPool pool(threads_flag);
  const int threads = pool.threads();
  const std::string extra = a.nsfp;  // e.g. "patience: 30": added to every nsfp run
  const std::string t = ", threads: " + std::to_string(threads) + (extra.empty() ? "" : ", " + extra);
  const std::vector<Run> runs = {
      {"icp_sweeps", "icp", "{}", 0, PairKind::Sweeps},
      {"icp_rigid", "icp", "{}", 0, PairKind::Rigid},
      {"ceres_rigid_sweeps", "ceres_rigid", "{}", 0, PairKind::Sweeps},
      {"ceres_rigid_rigid", "ceres_rigid", "{}", 0, PairKind::Rigid},
      {"nsfp_2048_rigid", "nsfp", "{points: 2048" + t + "}", 2048, PairKind::Rigid},
      {"nsfp_2048_rigid_warm", "nsfp", "{points: 2048, warm_start: true" + t + "}", 2048, PairKind::Rigid},
      {"nsfp_2048_rigid_fast", "nsfp", "{points: 2048, warm_start: true, patience: 50" + t + "}", 2048, PairKind::Rigid},
      {"nsfp_8192_rigid", "nsfp", "{points: 8192" + t + "}", 8192, PairKind::Rigid},
      {"nsfp_8192_rigid_warm", "nsfp", "{points: 8192, warm_start: true" + t + "}", 8192, PairKind::Rigid},
      {"nsfp_8192_rigid_fast", "nsfp", "{points: 8192, warm_start: true, patience: 50" + t + "}", 8192, PairKind::Rigid},
      {"nsfp_2048_near", "nsfp", "{points: 2048" + t + "}", 2048, PairKind::Near}};
  const PluginRegistry registry(PluginRegistry::default_search_path());
  const auto pairs = make_pairs(std::max(count, 1), seed);
  nlohmann::ordered_json json = {{"benchmark", "flow"}, {"pairs", count}, {"threads", threads},
                         {"data", "synthetic, seed " + std::to_string(seed) + ", consecutive 20 Hz sweeps, no motion distortion, static points"},
                         {"runs", nlohmann::ordered_json::array()}};
  for (const auto& r : runs) {
    if (count == 0 || !selected(r.label)) continue;
    Rng rng(seed);
    std::vector<Pair> input;
    for (const auto& p : pairs) {
      const Pair base = r.kind == PairKind::Near ? near_copy(p) : p;
      const Pair drawn = r.points > 0 ? subsample(base, r.points, rng) : base;
      input.push_back(r.kind == PairKind::Rigid ? rigid_copy(drawn) : drawn);
    }
    auto estimator = instantiate(registry, r.plugin, r.params);
    const Scores s = run_pairs(*estimator, input);
    json["runs"].push_back({{"label", r.label}, {"plugin", r.plugin}, {"pairs", to_string(r.kind)}, {"params", r.params},
                            {"points", s.points}, {"epe3d_m", s.epe}, {"acc3d_strict", s.acc_strict},
                            {"acc3d_relaxed", s.acc_relaxed}, {"outliers", s.outliers}, {"seconds_per_pair", s.seconds},
                            {"seconds_first_pair", s.first_seconds}, {"iterations_per_pair", s.iterations},
                            {"rotation_error_deg", s.rotation_deg}, {"translation_error_m", s.translation_m}});
    std::cerr << "  " << r.label << ": EPE " << s.epe << " m, " << s.seconds << " s per pair\n";
  }
  if (selected("nsfp_iteration")) {
    json["blas_kernel"] = nn::gemm_kernel();
    json["dense_kernel"] = nn::dense_kernel();
    json["nsfp_iteration"] = nlohmann::ordered_json::array();
    for (const int n : {2048, 8192}) {
      Rng rng(seed);
      const Pair p = subsample(pairs[0], n, rng);
      // The difference of a long and a short fit leaves out set-up and the final flow. Fits
      // and GEMM rates alternate over five repeats, so that both meet the same spells of a
      // busy machine; the least fit time and the best rate are the least disturbed, and each
      // repeat's own ratio shows the spread.
      const int short_run = 10, long_run = 70, repeats = 5;
      // Not timed: the first fit of a process also pays one-time set-up (OpenBLAS loading, the
      // allocator's first pages), which the difference would charge to its iterations.
      nsfp_seconds(registry, p, n, short_run, threads);
      const double flop = 2.0 * 3.0 * 2.0 * (3 * 128 + 7 * 128 * 128 + 128 * 3) * n;  // f and g, forward + backward
      double ms = INFINITY, square = 0, layer = 0, own = 0;
      std::vector<double> ratios;
      for (int repeat = 0; repeat < repeats; ++repeat) {
        const double ms_r = 1e3 * (nsfp_seconds(registry, p, n, long_run, threads) - nsfp_seconds(registry, p, n, short_run, threads)) /
                            (long_run - short_run);
        // The best of a large square product and the network's own layer shape, the latter
        // through BLAS and through the layer's own kernel.
        const double square_r = gemm_gflops(2048, 2048, 2048, 1024, false, pool);
        const double layer_r = gemm_gflops(128, 128, n, nn::Sequential::kBlockColumns, false, pool);
        const double own_r = gemm_gflops(128, 128, n, nn::Sequential::kBlockColumns, true, pool);
        ms = std::min(ms, ms_r), square = std::max(square, square_r), layer = std::max(layer, layer_r);
        own = std::max(own, own_r);
        ratios.push_back(ms_r / (flop / std::max({square_r, layer_r, own_r}) / 1e6));
      }
      const double rate = std::max({square, layer, own});
      json["nsfp_iteration"].push_back({{"points", n}, {"ms_per_iteration", ms}, {"gemm_gflops", rate},
                                        {"gemm_gflops_square_2048", square}, {"gemm_gflops_layer", layer},
                                        {"gemm_gflops_layer_own_kernel", own}, {"gflop_per_iteration", flop / 1e9},
                                        {"floor_ms", flop / rate / 1e6}, {"ratio_to_floor", ms / (flop / rate / 1e6)},
                                        {"ratio_per_repeat", ratios}});
    }
  }
  emit(json, a.out);
  return 0;
}

}  // namespace flowcalib::cli
