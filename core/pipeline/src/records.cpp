#include "flowcalib/pipeline/records.hpp"

#include <boost/dll/runtime_symbol_info.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include "flowcalib/config/config.hpp"
#include "flowcalib/data/point_files.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/pipeline/flow_chain.hpp"
#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/pipeline/record_cache.hpp"
#include "flowcalib/pipeline/samples.hpp"
#include "flowcalib/plugin/library_identity.hpp"
#include "flowcalib/util/atomic_file.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/interrupt.hpp"
#include "flowcalib/util/text.hpp"
#include "flowcalib/util/thread_pool.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// What each library that computes a sample is (library_identity: the same build gives the
// same key wherever it lies; a rebuilt layer or plugin does not reuse stale flows): core's
// layers from util to pipeline, found by a function of each, and the dataset, flow and
// feature plugins (with what their `identity` adds). eval and the runner above only fit and judge, so they are not part of it.
std::vector<std::string> computing_builds(const Experiment& e) {
  using boost::dll::symbol_location;
  const std::vector<boost::dll::fs::path> layers = {
      symbol_location(closest_match), symbol_location(fit_rigid_robust), symbol_location(apply_override),
      symbol_location(read_point_file), symbol_location(library_identity), boost::dll::this_line_location()};
  std::vector<std::string> builds = {"abi " + std::to_string(kPluginAbiVersion)};
  for (const auto& layer : layers) builds.push_back(library_identity(layer));
  const auto add = [&](const ModuleConfig& m) {
    if (m.library.empty()) return;
    builds.push_back(m.descriptor->name + " " + library_identity(m.library));
    if (m.descriptor->identity) builds.push_back(m.descriptor->name + " " + m.descriptor->identity(m.params));
  };
  add(e.dataset), add(e.flow);
  for (const auto& f : e.features) add(f);
  return builds;
}

}  // namespace

// The settings and the builds.
std::string upstream_key(const Experiment& e) {
  ConfigNode key = ConfigNode::map();
  const auto builds = computing_builds(e);
  key.child("code") = ConfigNode::scalar(join(builds, ";"));
  key.child("dataset") = e.dataset.params.node();
  key.child("sample") = e.sample.node();
  key.child("preprocessing") = e.preprocessing.node();
  key.child("injection") = e.injection.node();
  key.child("mode") = *e.evaluation.node().find("mode");
  key.child("seed") = ConfigNode::scalar(std::to_string(e.run.get_int("seed")));
  key.child("flow") = *e.resolved.find("flow");
  key.child("features") = *e.resolved.find("features");
  return key.to_yaml();
}

namespace {

int resolved_threads(const Experiment& e) {
  return threads_or_usable(e.run.get_int("threads"));
}

struct Workers {
  std::vector<std::unique_ptr<FlowEstimator>> flow;
  std::vector<std::vector<std::unique_ptr<FeatureExtractor>>> features;
};

// The fingerprint of the files a sample reads: its frames' point files and the dataset's index.
std::uint64_t sample_fingerprint(const Dataset& data, const SampleSpec& spec, std::uint64_t index_fingerprint) {
  std::vector<std::filesystem::path> files;
  for (const auto sweep : spec.frames)
    for (auto& f : data.sweep_files(spec.scene, sweep)) files.push_back(std::move(f));
  return mix(index_fingerprint, files_fingerprint(files));
}

SampleRecord process_sample(const Dataset& data, const SampleSpec& spec, const Experiment& e, const PreprocessOptions& pre,
                            const InjectionOptions& inj, const DriveTruth& truth, FlowEstimator& flow,
                            const std::vector<std::unique_ptr<FeatureExtractor>>& extractors) {
  const auto t0 = Clock::now();
  const auto& scene = data.scenes()[spec.scene];
  const auto since_start = [&](std::size_t sweep) { return scene.sweeps[sweep].timestamp - scene.sweeps.front().timestamp; };
  SampleRecord r;
  r.id = spec.id;
  r.split = spec.split;
  r.scene = scene.name;
  r.time = since_start(spec.keyframe);
  r.knock_time = truth.knock_time;
  r.truth = truth.at(r.time);
  const InjectionFrame axes = injection_frame(inj.frame, scene.extrinsic);
  r.input.axes = axes.axes;
  std::vector<Matrix3X> frames;
  for (const auto sweep : spec.frames) {  // a knock between two frames reaches only the later ones
    const Eigen::Isometry3d world_to_vehicle = scene.sweeps[sweep].ego_pose.inverse();
    std::vector<Box> boxes;
    for (const auto& b : data.boxes(spec.scene, sweep)) boxes.push_back(b.transformed(world_to_vehicle));
    const Eigen::Isometry3d injection = injection_transform(truth.at(since_start(sweep)), axes);
    auto frame = preprocess_sweep(data.load_sweep(spec.scene, sweep), scene.extrinsic, boxes, injection, pre, r.stats);
    if (frame.points.cols() < pre.min_points) {
      r.skip_reason = "fewer than " + std::to_string(pre.min_points) + " points after preprocessing";
      return r;
    }
    frames.push_back(std::move(frame.points));
    r.input.ground.push_back(frame.ground);
  }
  r.input.id = spec.id;
  std::vector<double> times;
  for (const auto sweep : spec.frames) times.push_back(scene.sweeps[sweep].timestamp);
  try {
    r.input.flow = chain_flow(flow, frames, times);
  } catch (const Error& err) {
    r.skip_reason = std::string("flow failed: ") + err.what();
    return r;
  }
  for (std::size_t f = 0; f < extractors.size(); ++f) {
    Eigen::MatrixXf block = extractors[f]->extract(r.input);
    if (!block.allFinite()) {
      r.skip_reason = "non-finite features from " + e.features[f].name;
      return r;
    }
    r.input.features[e.features[f].name] = std::move(block);
  }
  r.seconds = seconds_since(t0);
  return r;
}

// The combinations of `n` draws with injection.exact_mix (the mix's shares, shuffled by the
// run's seed and `stream`), or none to draw each from the mix.
std::vector<std::optional<std::size_t>> combinations_of(const Experiment& e, const InjectionOptions& inj, std::size_t n,
                                                        const std::string& stream) {
  std::vector<std::optional<std::size_t>> out(n);
  if (!inj.exact_mix) return out;
  Rng rng(mix(static_cast<std::uint64_t>(e.run.get_int("seed")), hash_string("exact_mix/" + stream)));
  const auto combinations = exact_combinations(inj, n, rng);
  for (std::size_t k = 0; k < n; ++k) out[k] = combinations[k];
  return out;
}

// What each sample's sweeps carry (evaluation.mode): in keyframe mode, and for the training
// and validation splits always, each sample draws its own error from the seed and its id;
// in drive and knock modes each test scene draws one from the seed and its name.
std::vector<DriveTruth> sample_truths(const Experiment& e, const Dataset& data, const InjectionOptions& inj,
                                      const std::vector<SampleSpec>& specs) {
  const auto mode = evaluation_mode(e.evaluation.get_string("mode"));
  const auto seed = static_cast<std::uint64_t>(e.run.get_int("seed"));
  const auto per_drive = [&](const SampleSpec& s) { return mode != EvaluationMode::Keyframe && s.split == "test"; };
  std::map<std::string, std::vector<std::size_t>> by_split;
  std::vector<std::size_t> drives;  // scenes of the test split, when they are drives
  for (std::size_t i = 0; i < specs.size(); ++i)
    if (!per_drive(specs[i])) by_split[specs[i].split].push_back(i);
    else if (drives.empty() || drives.back() != specs[i].scene) drives.push_back(specs[i].scene);
  std::vector<DriveTruth> out(specs.size());
  for (const auto& [split, members] : by_split) {
    const auto combinations = combinations_of(e, inj, members.size(), split);
    for (std::size_t k = 0; k < members.size(); ++k) {
      Rng rng(mix(seed, hash_string(specs[members[k]].id)));
      const auto t = combinations[k] ? draw_injection(inj, *combinations[k], rng) : draw_injection(inj, rng);
      out[members[k]] = {t, t};
    }
  }
  const auto combinations = combinations_of(e, inj, drives.size(), "drives");
  std::map<std::size_t, DriveTruth> of_scene;
  for (std::size_t k = 0; k < drives.size(); ++k) {
    const auto& scene = data.scenes()[drives[k]];
    Rng rng(mix(seed, hash_string("drive/" + scene.name)));
    of_scene[drives[k]] = draw_drive_truth(inj, mode, combinations[k], scene.sweeps.back().timestamp - scene.sweeps.front().timestamp, rng);
  }
  for (std::size_t i = 0; i < specs.size(); ++i)
    if (per_drive(specs[i])) out[i] = of_scene.at(specs[i].scene);
  return out;
}

// A line every `interval` seconds at most, and one at the end: units done of the total,
// the rate of those computed here (not found cached) and the time they leave.
class Progress {
 public:
  Progress(std::size_t total, std::string prefix, const std::function<void(const std::string&)>& log, double interval)
      : total_(total), prefix_(std::move(prefix)), log_(log), interval_(interval) {}

  void unit_done(bool computed) {
    const std::size_t n = ++done_, c = computed ? ++computed_ : computed_.load();
    const double t = seconds_since(start_);
    std::unique_lock lock(mutex_, std::defer_lock);
    if (n == total_) lock.lock();  // the last line is never skipped
    else if (!lock.try_lock() || t - last_ < interval_) return;
    last_ = t;
    const double rate = t > 0 ? static_cast<double>(c) / t : 0;  // units a second
    const std::string eta = n == total_ ? "0 s"
                            : rate > 0  ? std::to_string(std::lround(static_cast<double>(total_ - n) / rate)) + " s"
                                        : "unknown";
    char line[200];
    std::snprintf(line, sizeof line, "  %ssamples %zu/%zu (%zu cached), %.0f s, %.2f/min, eta %s", prefix_.c_str(), n, total_,
                  n - c, t, rate * 60, eta.c_str());
    log_(line);
  }

 private:
  std::size_t total_;
  std::string prefix_;
  const std::function<void(const std::string&)>& log_;
  double interval_;
  Clock::time_point start_ = Clock::now();
  std::atomic<std::size_t> done_{0}, computed_{0};
  std::mutex mutex_;
  double last_ = 0;
};

}  // namespace

std::vector<SampleSpec> experiment_samples(const Experiment& e, const Dataset& data) {
  auto specs = build_samples(data, e.sample.get_int("frames"), e.sample.get_int("keyframe_stride"),
                             e.sample.get_string("short_intervals") == "fewer_frames");
  const auto max_test = e.sample.get_int("max_test_samples");
  if (max_test > 0) {
    long test = 0;
    std::erase_if(specs, [&](const SampleSpec& s) { return s.split == "test" && ++test > max_test; });
  }
  return specs;
}

Shard Shard::parse(const std::string& text) {
  const auto slash = text.find('/');
  const auto number = [&](const std::string& part) {
    std::size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (part.empty() || used != part.size()) throw Error("--shard '" + text + "': expected K/N, two integers");
    return v;
  };
  if (slash == std::string::npos) throw Error("--shard '" + text + "': expected K/N (shard K of N, 0 <= K < N)");
  const Shard s{number(text.substr(0, slash)), number(text.substr(slash + 1))};
  if (s.count < 1 || s.index < 0 || s.index >= s.count)
    throw Error("--shard '" + text + "': need 0 <= K < N (shard K of N)");
  if (s.count > kMaxShards)
    throw Error("--shard '" + text + "': at most " + std::to_string(kMaxShards) + " shards (N); a shard of a few samples is already small");
  return s;
}

std::string Shard::label() const { return std::to_string(index) + "/" + std::to_string(count); }

std::vector<SampleRecord> compute_records(const Experiment& e, const Dataset& data, const fs::path& cache_dir,
                                          const std::function<void(const std::string&)>& log, const ComputeOptions& options) {
  const auto& shard = options.shard;
  const bool cache = e.run.get_bool("cache");
  if (shard && !cache) throw Error("--shard needs run.cache: true (a shard's work is kept only in the cache)");
  const auto specs = experiment_samples(e, data);
  const auto pre = preprocess_options(e.preprocessing);
  const auto inj = injection_options(e.injection);
  const auto truths = sample_truths(e, data, inj, specs);
  const int threads = resolved_threads(e);
  std::vector<std::size_t> units;  // this process's share of the samples
  for (std::size_t i = 0; i < specs.size(); ++i)
    if (!shard || shard->owns(i)) units.push_back(i);
  Workers workers;
  for (int t = 0; t < threads; ++t) {
    workers.flow.push_back(make_flow(*e.flow.descriptor, e.flow.params));
    workers.features.emplace_back();
    for (const auto& f : e.features) workers.features.back().push_back(make_features(*f.descriptor, f.params));
  }
  if (cache) fs::create_directories(cache_dir);
  if (cache && remove_stale_temporaries(cache_dir) > 0) log("  cache: removed the temporary files of a run killed mid-write");
  std::vector<SampleRecord> records(shard ? 0 : specs.size());  // a shard keeps nothing in memory
  const std::uint64_t index_fingerprint = files_fingerprint(data.index_files());
  std::atomic<std::size_t> next{0}, resumed{0};
  std::mutex error_mutex;
  std::string first_error;
  const std::string prefix = shard ? "shard " + shard->label() + ": " : "";
  Progress progress(units.size(), prefix, log, 10.0);
  const auto work = [&](int w) {
    for (std::size_t u; (u = next++) < units.size();) {
      const std::size_t i = units[u];
      const fs::path file = cache_dir / (std::to_string(i) + ".rec");
      bool computed = false;
      try {
        throw_if_interrupted();
        const std::uint64_t fingerprint = sample_fingerprint(data, specs[i], index_fingerprint);
        auto cached = cache ? load_record(file) : CachedRecord{};
        if (cached.record && cached.record->id != specs[i].id)
          cached = {std::nullopt, file.string() + " holds " + cached.record->id + ", not " + specs[i].id};
        else if (cached.record && cached.record->data_fingerprint != fingerprint)
          cached = {std::nullopt, file.string() + " was computed from other data (a file " + specs[i].id + " reads has changed size or time)"};
        if (!cached.problem.empty()) log("  cache: " + cached.problem + "; computing it again");
        SampleRecord record;
        if (cached.record) {
          record = std::move(*cached.record);
          record.from_cache = true;
          ++resumed;
        } else {
          record = process_sample(data, specs[i], e, pre, inj, truths[i], *workers.flow[static_cast<std::size_t>(w)],
                                  workers.features[static_cast<std::size_t>(w)]);
          record.data_fingerprint = fingerprint;
          if (cache) save_record(file, record);
          computed = true;
        }
        if (!options.keep_flows) record.input.flow = FlowField{};
        if (!shard) records[i] = std::move(record);
      } catch (const std::exception& ex) {
        std::lock_guard lock(error_mutex);
        if (first_error.empty()) first_error = specs[i].id + ": " + ex.what();
        next = units.size();
      }
      progress.unit_done(computed);
    }
  };
  log(std::string(shard ? "shard " + shard->label() + ": computing " : "computing ") + std::to_string(units.size()) +
      (shard ? " of " + std::to_string(specs.size()) : std::string()) + " samples on " + std::to_string(threads) +
      " threads (flow: " + e.flow.descriptor->name + ")");
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(work, t);
  for (auto& t : pool) t.join();
  throw_if_interrupted();  // as itself, not as the sample it stopped
  if (!first_error.empty()) throw Error(first_error);
  if (resumed > 0) log("  " + prefix + std::to_string(resumed.load()) + " samples resumed from " + cache_dir.string());
  return records;
}

std::map<std::string, long> count_skips(const std::vector<SampleRecord>& records) {
  std::map<std::string, long> skips;
  for (const auto& r : records)
    if (!r.skip_reason.empty()) ++skips[r.skip_reason];
  return skips;
}

}  // namespace flowcalib
