#include "flowcalib/runner.hpp"

#include <boost/dll/runtime_symbol_info.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include "flowcalib/dataset.hpp"
#include "flowcalib/drive_eval.hpp"
#include "flowcalib/error.hpp"
#include "flowcalib/flow_chain.hpp"
#include "flowcalib/injection.hpp"
#include "flowcalib/library_identity.hpp"
#include "flowcalib/record_cache.hpp"
#include "flowcalib/samples.hpp"
#include "flowcalib/thread_pool.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

class Log {
 public:
  explicit Log(const fs::path& file) : out_(file, std::ios::app) {}
  void operator()(const std::string& line) {
    std::lock_guard lock(mutex_);
    std::cerr << line << "\n";
    out_ << line << "\n";
    out_.flush();
  }

 private:
  std::mutex mutex_;
  std::ofstream out_;
};

// Everything that decides a sample's flow and features, as text to hash: the settings, the
// plugin ABI and what each library that runs them is (library_identity: the same build
// gives the same key wherever it lies; a rebuilt plugin does not reuse stale flows).
std::string upstream_key(const Experiment& e) {
  ConfigNode key = ConfigNode::map();
  std::vector<std::string> builds = {"abi " + std::to_string(kPluginAbiVersion), library_identity(boost::dll::this_line_location()),
                                     e.flow.descriptor->name + " " + library_identity(e.flow.library)};
  for (const auto& f : e.features) builds.push_back(f.descriptor->name + " " + library_identity(f.library));
  key.child("code") = ConfigNode::scalar(join(builds, ";"));
  key.child("dataset") = e.dataset.node();
  key.child("sample") = e.sample.node();
  key.child("preprocessing") = e.preprocessing.node();
  key.child("injection") = e.injection.node();
  key.child("mode") = *e.evaluation.node().find("mode");
  key.child("seed") = ConfigNode::scalar(std::to_string(e.run.get_int("seed")));
  key.child("flow") = *e.resolved.find("flow");
  key.child("features") = *e.resolved.find("features");
  return key.to_yaml();
}

int resolved_threads(const Experiment& e) {
  return threads_or_usable(e.run.get_int("threads"));
}

struct Workers {
  std::vector<std::unique_ptr<FlowEstimator>> flow;
  std::vector<std::vector<std::unique_ptr<FeatureExtractor>>> features;
};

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

// The samples of the experiment: every keyframe's, the test split cut to
// sample.max_test_samples (the first in scene order) when that is set.
std::vector<SampleSpec> experiment_samples(const Experiment& e, const Dataset& data) {
  auto specs = build_samples(data, e.sample.get_int("frames"), e.sample.get_int("keyframe_stride"));
  const auto max_test = e.sample.get_int("max_test_samples");
  if (max_test > 0) {
    long test = 0;
    std::erase_if(specs, [&](const SampleSpec& s) { return s.split == "test" && ++test > max_test; });
  }
  return specs;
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
  std::vector<SampleRecord> records(shard ? 0 : specs.size());  // a shard keeps nothing in memory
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
        auto cached = cache ? load_record(file) : CachedRecord{};
        if (cached.record && cached.record->id != specs[i].id)
          cached = {std::nullopt, file.string() + " holds " + cached.record->id + ", not " + specs[i].id};
        if (!cached.problem.empty()) log("  cache: " + cached.problem + "; computing it again");
        SampleRecord record;
        if (cached.record) {
          record = std::move(*cached.record);
          ++resumed;
        } else {
          record = process_sample(data, specs[i], e, pre, inj, truths[i], *workers.flow[static_cast<std::size_t>(w)],
                                  workers.features[static_cast<std::size_t>(w)]);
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

namespace {

// The drive samples of `records` with their predictions.
std::vector<DriveRecord> drives_of(const std::vector<const SampleRecord*>& records, const std::vector<Prediction>& predictions) {
  std::vector<DriveSample> samples;
  for (std::size_t i = 0; i < records.size(); ++i)
    samples.push_back({records[i]->scene, records[i]->time, records[i]->knock_time, records[i]->truth, predictions[i]});
  return group_drives(samples);
}

// The drive stage (drive_eval.hpp): its calibration from the validation split's scenes (else
// the training split's), kept as drive_model.yaml for `flowcalib detect`; in drive and knock
// modes, the test drives monitored and scored (timeline.csv, drives.csv). The Markdown of
// its tables and the JSON of its metrics, empty in keyframe mode.
std::pair<std::string, std::string> run_drive_stage(const Experiment& e, const Detector& detector,
                                                    const std::vector<const SampleRecord*>& fitting, const std::string& fitted_on,
                                                    const std::vector<const SampleRecord*>& test, const std::vector<EvalRecord>& evals,
                                                    const fs::path& dir) {
  const auto options = drive_options(e.drive);
  std::vector<Prediction> predictions;
  for (const auto* r : fitting) predictions.push_back(detector.predict(r->input));
  const auto calibration = fit_drive_calibration(drives_of(fitting, predictions), options.tail_dof);
  write_file_atomic(dir / "drive_model.yaml", drive_calibration_yaml(calibration, fitted_on));
  const auto mode = e.evaluation.get_string("mode");
  if (mode == "keyframe") return {};
  predictions.clear();
  for (const auto& ev : evals) predictions.push_back(ev.prediction);
  const auto drives = drives_of(test, predictions);
  std::vector<DriveOutcome> outcomes;
  for (const auto& d : drives) outcomes.push_back(monitor_drive(d, options, calibration, detector.estimates_angles()));
  write_file_atomic(dir / "timeline.csv", timeline_csv(outcomes));
  write_file_atomic(dir / "drives.csv", drives_csv(outcomes));
  const auto metrics = evaluate_drives(outcomes, mode);
  return {to_markdown(drive_tables(metrics)), drive_metrics_json(metrics)};
}

RunSummary run_variant(const Experiment& e, const std::vector<SampleRecord>& records, const fs::path& dir, Log& log) {
  RunSummary result;
  result.label = e.variant;
  FitContext context;
  context.output_dir = dir;
  context.threads = resolved_threads(e);
  context.log = [&log](const std::string& line) { log(line); };
  std::vector<const SampleRecord*> test, train, validation;
  const auto skips = count_skips(records);
  double seconds = 0;
  PreprocessStats stats;
  for (const auto& r : records) {
    stats.add(r.stats);
    if (!r.skip_reason.empty()) continue;
    auto& set = r.split == "train" ? context.train : context.validation;
    if (r.split == "train" || r.split == "val") set.samples.push_back(&r.input), set.truths.push_back(r.truth);
    if (r.split == "train") train.push_back(&r);
    if (r.split == "val") validation.push_back(&r);
    if (r.split == "test") test.push_back(&r), seconds += r.seconds;
  }
  result.train_samples = static_cast<long>(context.train.samples.size());
  result.test_samples = static_cast<long>(test.size());
  for (const auto& [reason, n] : skips) result.skipped += n;
  if (test.empty()) throw Error("variant '" + e.variant + "': no test sample left (" + std::to_string(result.skipped) + " skipped)");

  auto detector = make_detector(*e.detector.descriptor, e.detector.params);
  const auto t_fit = Clock::now();
  fs::create_directories(dir);
  try {
    detector->fit(context);
  } catch (const std::exception& ex) {
    throw Error("detector '" + e.detector.descriptor->name + "' failed to fit: " + ex.what());
  }
  result.fit_seconds = seconds_since(t_fit);
  std::vector<EvalRecord> evals;
  std::string csv =
      "id,combination,severity,axis_frame,roll_true,pitch_true,yaw_true,misaligned_true,p_global,misaligned_pred,"
      "p_roll,p_pitch,p_yaw,roll_pred,pitch_pred,yaw_pred,roll_pred_deg,pitch_pred_deg,yaw_pred_deg,"
      "roll_sigma_deg,pitch_sigma_deg,yaw_sigma_deg\n";
  const auto t_predict = Clock::now();
  for (const auto* r : test) {
    EvalRecord ev{r->id, r->truth, detector->predict(r->input)};
    const auto& p = ev.prediction;
    char line[1024];
    std::snprintf(line, sizeof line,
                  "%s,%s,%s,%s,%.4f,%.4f,%.4f,%d,%.6f,%d,%.6f,%.6f,%.6f,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n",
                  r->id.c_str(), combination_name(r->truth).c_str(), severity_name(r->truth).c_str(), to_string(r->truth.frame),
                  r->truth.angles_deg[0], r->truth.angles_deg[1], r->truth.angles_deg[2], r->truth.misaligned(),
                  p.p_global, p.misaligned, p.p_axis[0], p.p_axis[1], p.p_axis[2], p.axis_misaligned[0],
                  p.axis_misaligned[1], p.axis_misaligned[2], p.angle_deg[0], p.angle_deg[1], p.angle_deg[2],
                  p.sigma_deg[0], p.sigma_deg[1], p.sigma_deg[2]);
    csv += line;
    evals.push_back(std::move(ev));
  }
  const double predict_seconds = seconds_since(t_predict);
  result.metrics = evaluate(evals, e.evaluation.get_int("calibration_bins"));
  result.seconds_per_sample = (seconds + predict_seconds) / static_cast<double>(test.size());
  const bool on_validation = !validation.empty();
  const auto [drive_tables_md, drive_json] =
      run_drive_stage(e, *detector, on_validation ? validation : train, on_validation ? "val" : "train", test, evals, dir);
  result.drive_tables = drive_tables_md;

  write_file_atomic(dir / "predictions.csv", csv);
  write_file_atomic(dir / "tables.md", "# " + e.name + " / " + e.variant + "\n\n" + tables_markdown(result.metrics) + drive_tables_md);
  write_file_atomic(dir / "tables.csv", tables_csv(result.metrics));
  write_file_atomic(dir / "tables.tex", tables_latex(result.metrics));
  std::string summary = "{\n  \"variant\": \"" + e.variant + "\",\n  \"train_samples\": " + std::to_string(result.train_samples) +
                        ",\n  \"test_samples\": " + std::to_string(result.test_samples) + ",\n  \"skipped\": {";
  bool first = true;
  for (const auto& [reason, n] : skips) summary += (first ? "" : ", ") + std::string("\"") + reason + "\": " + std::to_string(n), first = false;
  summary += "},\n  \"points\": {\"input\": " + std::to_string(stats.input) + ", \"invalid_dropped\": " +
             std::to_string(stats.invalid) + ", \"ego\": " + std::to_string(stats.ego) + ", \"range\": " +
             std::to_string(stats.range) + ", \"in_boxes\": " + std::to_string(stats.boxes) + ", \"ground\": " +
             std::to_string(stats.ground) + ", \"kept\": " + std::to_string(stats.output) + "},\n  \"fit_seconds\": " +
             std::to_string(result.fit_seconds) + ",\n  \"seconds_per_test_sample\": " +
             std::to_string(result.seconds_per_sample) + ",\n  \"metrics\": " + metrics_json(result.metrics) +
             (drive_json.empty() ? "" : ",\n  \"drive\": " + drive_json + "\n") + "}\n";
  write_file_atomic(dir / "metrics.json", summary);
  log("variant " + e.variant + ": " + std::to_string(result.train_samples) + " train, " + std::to_string(result.test_samples) +
      " test samples, " + std::to_string(result.skipped) + " skipped" +
      (stats.invalid ? ", " + std::to_string(stats.invalid) + " invalid points dropped" : ""));
  return result;
}

}  // namespace

std::vector<Experiment> load_experiment(const RunRequest& request) {
  if (!fs::exists(request.file)) throw Error(request.file.string() + ": no such experiment file");
  const ConfigNode root = load_config_file(request.file);
  const auto overridden = [&](ConfigNode config) {  // the command line has the last word, after the variant's
    for (const auto& o : request.overrides) apply_override(config, o);
    return config;
  };
  auto dirs = PluginRegistry::default_search_path();
  for (auto& d : experiment_plugin_paths(overridden(root))) dirs.push_back(d);
  const PluginRegistry registry(dirs);
  std::vector<Experiment> out;
  bool found = !request.variant.has_value();
  std::vector<std::string> names;
  for (auto& [name, config] : expand_variants(root)) {
    names.push_back(name);
    if (request.variant && *request.variant != name) continue;
    found = true;
    out.push_back(resolve_experiment(overridden(config), name, registry));
    const auto& e = out.back();  // plugins check their own constraints when made
    (void)make_flow(*e.flow.descriptor, e.flow.params);
    for (const auto& f : e.features) (void)make_features(*f.descriptor, f.params);
    const auto detector = make_detector(*e.detector.descriptor, e.detector.params);
    for (const auto& needed : detector->required_features()) {
      std::vector<std::string> listed;
      for (const auto& f : e.features) listed.push_back(f.name);
      if (std::find(listed.begin(), listed.end(), needed) == listed.end())
        throw Error("variant '" + name + "': detector '" + e.detector.descriptor->name + "' needs the feature block '" +
                    needed + "', which `features` does not list (it lists: " + (listed.empty() ? "none" : join(listed)) + ")");
    }
    (void)make_dataset(e.dataset);
  }
  if (!found) throw Error("--variant '" + *request.variant + "': no such variant; the file has: " + join(names));
  return out;
}

namespace {

// The cache folder's manifest, for `flowcalib status`: which variants its units serve, how
// many there are and, when shards write them, in how many shards.
void write_manifest(const fs::path& dir, const std::string& experiment, const std::vector<std::string>& variants,
                    std::size_t samples, int shards) {
  std::string names;
  for (const auto& v : variants) names += (names.empty() ? "\"" : ", \"") + v + "\"";
  fs::create_directories(dir);
  write_file_atomic(dir / "manifest.json", "{\"experiment\": \"" + experiment + "\", \"variants\": [" + names +
                                               "], \"samples\": " + std::to_string(samples) +
                                               ", \"shards\": " + std::to_string(shards) + "}\n");
}

}  // namespace

std::vector<RunSummary> run_experiment(const RunRequest& request) {
  const auto t0 = Clock::now();
  const auto experiments = load_experiment(request);
  const fs::path out = request.out_dir.empty() ? fs::path("runs") / experiments.front().name : request.out_dir;
  fs::create_directories(out);
  const auto& shard = request.shard;
  Log log(out / (shard ? "log.shard-" + std::to_string(shard->index) + "-of-" + std::to_string(shard->count) + ".txt" : "log.txt"));
  log("experiment " + experiments.front().name + " -> " + out.string() + (shard ? ", shard " + shard->label() : ""));
  std::string resolved;
  for (const auto& e : experiments) resolved += "---\n" + e.resolved.to_yaml();
  write_file_atomic(out / "config.resolved.yaml", resolved);

  std::vector<std::string> keys;  // each variant's upstream hash: variants that share one share the units
  std::map<std::string, std::vector<std::string>> variants_of;
  std::map<std::string, bool> flows_read;  // by a detector of a variant of that hash
  for (const auto& e : experiments) {
    keys.push_back(hash_hex(hash_string(upstream_key(e))));
    variants_of[keys.back()].push_back(e.variant);
    flows_read[keys.back()] |= make_detector(*e.detector.descriptor, e.detector.params)->reads_flow();
  }
  std::map<std::string, std::vector<SampleRecord>> computed;
  std::vector<RunSummary> results;
  std::string tables;
  std::set<std::string> noted;
  for (std::size_t v = 0; v < experiments.size(); ++v) {
    const auto& e = experiments[v];
    const auto& key = keys[v];
    for (const auto& note : e.notes)
      if (noted.insert(note).second) log("note: " + note);
    const fs::path cache = out / "cache" / key;
    if (!computed.count(key)) {
      const auto data = make_dataset(e.dataset);
      if (e.run.get_bool("cache") && (shard || !fs::exists(cache / "manifest.json")))
        write_manifest(cache, e.name, variants_of[key], experiment_samples(e, *data).size(), shard ? shard->count : 1);
      computed[key] = compute_records(e, *data, cache, [&](const std::string& l) { log(l); }, {shard, flows_read[key]});
    } else if (!shard) {
      log("variant " + e.variant + " reuses the flows of " + key);
    }
    if (shard) continue;
    results.push_back(run_variant(e, computed[key], out / e.variant, log));
    tables += "## Variant " + e.variant + "\n\n" + tables_markdown(results.back().metrics) + results.back().drive_tables;
    if (std::count(keys.begin() + static_cast<long>(v) + 1, keys.end(), key) == 0) computed.erase(key);  // no later variant needs them
  }
  if (shard) {
    log("shard " + shard->label() + " done in " + std::to_string(static_cast<int>(seconds_since(t0))) +
        " s; once every shard is done, the same command without --shard fits and writes the tables");
    return {};
  }
  if (results.size() > 1) tables += "## Variants side by side\n\n" + to_markdown({comparison_table(results)});
  write_file_atomic(out / "tables.md", "# " + experiments.front().name + "\n\n" + tables);
  log("done in " + std::to_string(static_cast<int>(seconds_since(t0))) + " s; tables in " + (out / "tables.md").string());
  if (request.print_tables) std::cout << tables << std::flush;
  return results;
}

}  // namespace flowcalib
