#include "flowcalib/runner/runner.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>

#include <nlohmann/json.hpp>

#include "flowcalib/data/dataset.hpp"
#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/pipeline/samples.hpp"
#include "flowcalib/plot/plots.hpp"
#include "flowcalib/runner/drive_eval.hpp"
#include "flowcalib/runner/provenance.hpp"
#include "flowcalib/runner/run_files.hpp"
#include "flowcalib/runner/run_lock.hpp"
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

// log.txt gets every line; stderr those the verbosity asks for (details only with -v).
class Log {
 public:
  Log(const fs::path& file, Verbosity verbosity) : fd_(open_own_file(file, O_WRONLY | O_CREAT | O_APPEND)), verbosity_(verbosity) {}
  ~Log() { ::close(fd_); }
  Log(const Log&) = delete;
  Log& operator=(const Log&) = delete;
  void operator()(const std::string& line) { write(line, verbosity_ != Verbosity::Quiet); }
  void detail(const std::string& line) { write(line, verbosity_ == Verbosity::Verbose); }
  void record(const std::string& line) { write(line, false); }  // log.txt only: the caller prints it

 private:
  void write(const std::string& line, bool echo) {
    std::lock_guard lock(mutex_);
    if (echo) std::cerr << line << "\n";
    const auto text = line + "\n";
    for (std::size_t done = 0; done < text.size();) {  // a line lost to a full disk does not stop the run
      const auto n = ::write(fd_, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
  }
  std::mutex mutex_;
  int fd_;
  Verbosity verbosity_;
};

int resolved_threads(const Experiment& e) { return threads_or_usable(e.run.get_int("threads")); }

}  // namespace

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
// modes, the test drives monitored and scored (timeline.csv, drives.csv): its tables, empty
// in keyframe mode.
struct DriveStageOutput {
  std::string markdown;
  nlohmann::ordered_json json;  // null in keyframe mode
  std::vector<LongRow> long_rows;
};
// The drive stage's calibration and what it was fitted on: drive.calibration's file where one
// is given; else fitted on the validation split's drives (else the training split's); with
// none (a detector loaded with `model:`, a dataset of test scenes only), the drive_model.yaml
// beside the loaded model, as detect uses it; else the defaults (no floor, no correlation).
std::pair<DriveCalibration, std::string> drive_calibration_of(const Experiment& e, const DriveOptions& options,
                                                              const std::vector<DriveRecord>& fitting, const std::string& fitted_on,
                                                              Log& log) {
  if (!options.calibration.empty()) {
    log("  drive stage: drive.calibration, " + options.calibration);
    return {load_drive_calibration(options.calibration), "drive.calibration: " + options.calibration};
  }
  if (!fitting.empty()) return {fit_drive_calibration(fitting, options.tail_dof), fitted_on};
  const auto* model = e.detector.params.node().find("model");
  const auto file = model != nullptr && !model->value.empty() ? fs::path(model->value).parent_path() / "drive_model.yaml" : fs::path();
  if (file.empty() || !fs::exists(file)) {
    log("  drive stage: nothing to fit it on and no drive_model.yaml beside a loaded model: no floor, no correlation");
    return {{}, "nothing"};
  }
  log("  drive stage: nothing to fit it on; " + file.string() + ", the loaded model's");
  return {load_drive_calibration(file.string()), "the loaded model's"};
}

DriveStageOutput run_drive_stage(const Experiment& e, const Detector& detector,
                                                    const std::vector<const SampleRecord*>& fitting, const std::string& fitted_on,
                                                    const std::vector<const SampleRecord*>& test, const std::vector<EvalRecord>& evals,
                                                    const fs::path& dir, Log& log) {
  const auto options = drive_options(e.drive);
  std::vector<Prediction> predictions;
  std::vector<DriveRecord> fitting_drives;  // none where drive.calibration gives the stage's
  if (options.calibration.empty()) {
    for (const auto* r : fitting) predictions.push_back(detector.predict(r->input));
    fitting_drives = drives_of(fitting, predictions);
  }
  const auto [calibration, source] = drive_calibration_of(e, options, fitting_drives, fitted_on, log);
  write_file_atomic(dir / "drive_model.yaml", drive_calibration_yaml(calibration, source));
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
  return {to_markdown(drive_tables(metrics)), drive_metrics_json(metrics), drive_long_rows(metrics)};
}

RunSummary run_variant(const Experiment& e, const std::vector<SampleRecord>& records, const fs::path& dir, const RunOrigin& origin,
                       Log& log) {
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
    if (!r.skip_reason.empty()) log.detail("  skipped " + r.id + ": " + r.skip_reason);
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
  if (test.empty()) {
    const auto commonest = std::max_element(skips.begin(), skips.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    throw Error("variant '" + e.variant + "': no test sample left (" + std::to_string(result.skipped) + " skipped" +
                (commonest == skips.end() ? std::string()
                                          : "; the commonest reason, " + std::to_string(commonest->second) + " of them: " + commonest->first) +
                ")");
  }

  auto detector = make_detector(*e.detector.descriptor, e.detector.params);
  const auto t_fit = Clock::now();
  fs::create_directories(dir);
  try {
    detector->fit(context);
  } catch (const Interrupted&) {
    throw;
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
  // Probabilities in full (%.17g reads back as the same double): a detector sure of itself
  // gives many within 1e-6 of 1, and fewer digits would tie them and move the ROC curve.
  for (const auto* r : test) {
    throw_if_interrupted();
    EvalRecord ev{r->id, r->truth, detector->predict(r->input)};
    const auto& p = ev.prediction;
    char line[1024];
    std::snprintf(line, sizeof line,
                  "%s,%s,%s,%s,%.4f,%.4f,%.4f,%d,%.17g,%d,%.17g,%.17g,%.17g,%d,%d,%d,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n",
                  csv_cell(r->id).c_str(), combination_name(r->truth).c_str(), severity_name(r->truth).c_str(), to_string(r->truth.frame),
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
  const auto drive = run_drive_stage(e, *detector, on_validation ? validation : train, on_validation ? "val" : "train", test, evals, dir, log);
  result.drive_tables = drive.markdown;

  write_file_atomic(dir / "config.resolved.yaml", "---\n" + e.resolved.to_yaml());  // the variant's own, whatever the run folder's lists
  write_file_atomic(dir / "predictions.csv", csv);
  write_file_atomic(dir / "tables.md", "# " + e.name + " / " + e.variant + "\n\n" + tables_markdown(result.metrics) + drive.markdown);
  write_file_atomic(dir / "tables.csv", tables_csv(result.metrics));
  write_file_atomic(dir / "tables.tex", tables_latex(result.metrics));
  auto skipped = nlohmann::ordered_json::object();
  for (const auto& [reason, n] : skips) skipped[reason] = n;
  CacheUse cache{static_cast<long>(records.size()), 0};
  for (const auto& r : records) cache.resumed += r.from_cache;
  nlohmann::ordered_json summary = {
      {"variant", e.variant},
      {"train_samples", result.train_samples},
      {"test_samples", result.test_samples},
      {"skipped", skipped},
      {"points", {{"input", stats.input}, {"invalid_dropped", stats.invalid}, {"ego", stats.ego}, {"range", stats.range},
                  {"in_boxes", stats.boxes}, {"ground", stats.ground}, {"kept", stats.output}}},
      {"fit_seconds", result.fit_seconds},
      {"seconds_per_test_sample", result.seconds_per_sample},
      {"metrics", metrics_json(result.metrics)}};
  if (!drive.json.is_null()) summary["drive"] = drive.json;
  summary["provenance"] = provenance_json(origin, e, context.threads, cache);
  write_file_atomic(dir / "metrics.json", summary.dump(2) + "\n");
  result.long_rows = long_rows(result.metrics);
  result.long_rows.insert(result.long_rows.end(), drive.long_rows.begin(), drive.long_rows.end());
  write_file_atomic(dir / "tables_long.csv", to_long_csv({{e.variant, result.long_rows}}));
  log("variant " + e.variant + ": " + std::to_string(result.train_samples) + " train, " + std::to_string(result.test_samples) +
      " test samples, " + std::to_string(result.skipped) + " skipped" +
      (stats.invalid ? ", " + std::to_string(stats.invalid) + " invalid points dropped" : "") + "; " +
      std::to_string(cache.resumed) + " of " + std::to_string(cache.samples) + " samples from the cache (hit rate " +
      format_number(cache.samples ? 100.0 * static_cast<double>(cache.resumed) / static_cast<double>(cache.samples) : 0.0, 1) + " %)");
  return result;
}

// The dataset of `e`, read once for every variant whose dataset section is the same (the
// nuScenes tables of v1.0-trainval take seconds and gigabytes to index); the first to read
// it notes how long that took.
std::shared_ptr<const Dataset> shared_dataset(Experiment& e, std::map<std::string, std::shared_ptr<const Dataset>>& datasets) {
  auto& data = datasets[e.dataset.params.node().to_yaml()];
  if (!data) {
    const auto t0 = Clock::now();
    data = make_dataset(*e.dataset.descriptor, e.dataset.params);
    e.notes.push_back("dataset " + e.dataset.name + ": " + std::to_string(data->scenes().size()) + " scenes read in " +
                      format_number(seconds_since(t0), 2) + " s, for every variant with this dataset section");
  }
  return data;
}

// Keyframe intervals that give no sample, said rather than silently lost: a log of 2 Hz
// keyframes holds 2 sweeps an interval, fewer than the 5 frames of the paper's samples.
std::optional<std::string> short_interval_note(const Dataset& data, int frames) {
  const auto scenes = short_intervals(data, frames);
  if (scenes.empty()) return std::nullopt;
  int total = 0;
  std::vector<std::string> named;
  for (const auto& [scene, n] : scenes) {
    total += n;
    if (named.size() < 4) named.push_back(scene + ": " + std::to_string(n));
  }
  if (scenes.size() > named.size()) named.push_back("...");
  return "sample.frames " + std::to_string(frames) + ": " + std::to_string(total) + " keyframe intervals hold fewer sweeps and give no sample (" +
         join(named) + "); a log of 2 Hz keyframes needs sample.frames: 2 or sample.short_intervals: fewer_frames";
}

}  // namespace

std::vector<Experiment> load_experiment(const RunRequest& request) {
  if (request.file != "-" && !fs::exists(request.file)) throw Error(request.file.string() + ": no such experiment file");
  const auto overridden = [&](ConfigNode config) {  // the command line has the last word, after the variant's
    for (const auto& o : request.overrides) apply_override(config, o);
    return config;
  };
  // Before the variants are expanded too, so that `--set variants.NAME.key=value` reaches them.
  const ConfigNode file = load_config_file(request.file);
  for (const auto& o : request.overrides) check_override_target(file, o);
  const ConfigNode root = overridden(file);
  auto dirs = PluginRegistry::default_search_path();
  for (auto& d : experiment_plugin_paths(root)) dirs.push_back(d);
  const PluginRegistry registry(dirs);
  std::vector<Experiment> out;
  bool found = !request.variant.has_value();
  const auto sweep_variants = [&](std::vector<std::pair<std::string, ConfigNode>> variants, const std::vector<std::string>& sweeps) {
    for (auto& [name, config] : variants) config = overridden(config);
    return sweep_grid(std::move(variants), sweeps);
  };
  std::vector<std::string> names;
  std::map<std::string, std::shared_ptr<const Dataset>> datasets;
  for (auto& [name, config] : sweep_variants(expand_variants(root), request.sweeps)) {
    names.push_back(name);
    if (request.variant && *request.variant != name) continue;
    found = true;
    out.push_back(resolve_experiment(config, name, registry));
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
    // Fail before computing: a dataset with no test scene ends every run after its flows.
    out.back().data = shared_dataset(out.back(), datasets);
    const auto& data = out.back().data;
    out.back().split_scenes = scenes_by_split(*data);
    const auto splits = split_summary(out.back().split_scenes);
    if (out.back().split_scenes.at("test").empty()) throw Error("variant '" + name + "': the dataset has no test scene (" + splits + ")");
    out.back().notes.push_back("splits: " + splits);
    for (const auto& assumption : data->assumptions()) out.back().notes.push_back("dataset: " + assumption);
    if (e.sample.get_string("short_intervals") == "skip")
      if (const auto note = short_interval_note(*data, e.sample.get_int("frames"))) out.back().notes.push_back(*note);
    for (const auto& format : e.evaluation.get_strings("plots")) {
      try {
        (void)plot_format(format);
      } catch (const Error& err) {
        throw Error("variant '" + name + "': evaluation.plots: " + err.what());
      }
    }
  }
  if (!found) throw Error("--variant '" + *request.variant + "': no such variant; the file has: " + join(names));
  if (constexpr std::size_t kMany = 100; names.size() > kMany)
    out.front().notes.push_back(std::to_string(names.size()) + " variants: each is fitted and tabled on its own (more than " +
                                std::to_string(kMaxVariants) + " are refused)");
  return out;
}

namespace {

// The cache folder's manifest, for `flowcalib status`: which variants its units serve, how
// many there are and, when shards write them, in how many shards.
void write_manifest(const fs::path& dir, const std::string& experiment, const std::vector<std::string>& variants,
                    std::size_t samples, int shards) {
  fs::create_directories(dir);
  const nlohmann::ordered_json manifest = {{"experiment", experiment}, {"variants", variants}, {"samples", samples}, {"shards", shards}};
  write_file_atomic(dir / "manifest.json", manifest.dump() + "\n");
}

}  // namespace

namespace {

// "split train: 8 scenes: a, b, ...", one line a split.
std::vector<std::string> split_lines(const Experiment& e) {
  std::vector<std::string> lines;
  for (const std::string split : {"train", "val", "test"}) {
    const auto& scenes = e.split_scenes.at(split);
    lines.push_back("split " + split + ": " + std::to_string(scenes.size()) + " scenes" +
                    (scenes.empty() ? "" : ": " + join(scenes)));
  }
  return lines;
}

// evaluation.plots of the run, into OUT/plots. A figure that cannot be drawn is a warning:
// the tables it would show are written already.
void write_run_plots(const Experiment& e, const fs::path& out, Log& log) {
  PlotOptions options;
  options.formats.clear();
  for (const auto& f : e.evaluation.get_strings("plots")) options.formats.push_back(plot_format(f));
  options.calibration_bins = e.evaluation.get_int("calibration_bins");
  if (options.formats.empty()) return;
  try {
    const auto files = write_plots({out}, out / "plots", options);
    log("plots: " + std::to_string(files.size()) + " files in " + (out / "plots").string());
  } catch (const std::exception& ex) {
    log("warning: plots not written: " + std::string(ex.what()));
  }
}

}  // namespace

namespace {

// The run proper: samples computed (or a shard's), then each variant fitted and evaluated
// into OUT/.incomplete/VARIANT, moved over the variant's folder only once every variant is
// done, so that a run that fails leaves the previous results whole and in step with their
// config.resolved.yaml, which is written with them.
std::vector<RunSummary> run_experiments(const std::vector<Experiment>& experiments, const RunRequest& request, const fs::path& out,
                                        const RunOrigin& origin, Log& log) {
  const auto t0 = Clock::now();
  const auto& shard = request.shard;
  const fs::path staging = out / ".incomplete";
  if (!shard) fs::remove_all(staging), remove_stale_temporaries(out);  // what a failed or killed run before this one left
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
  std::set<std::string> noted;
  for (std::size_t v = 0; v < experiments.size(); ++v) {
    const auto& e = experiments[v];
    const auto& key = keys[v];
    for (const auto& note : e.notes)
      if (noted.insert(note).second) log("note: " + note);
    for (const auto& line : split_lines(e))  // whole, for the record: the note above shows the first few names
      if (noted.insert(line).second) log.detail(line);
    log.detail("variant " + e.variant + ": flow " + e.flow.library.string() + ", detector " + e.detector.library.string() +
               ", cache " + (out / "cache" / key).string());
    const fs::path cache = out / "cache" / key;
    if (!computed.count(key)) {
      const auto& data = *e.data;
      if (e.run.get_bool("cache") && (shard || !fs::exists(cache / "manifest.json")))
        write_manifest(cache, e.name, variants_of[key], experiment_samples(e, data).size(), shard ? shard->count : 1);
      computed[key] = compute_records(e, data, cache, [&](const std::string& l) { log(l); }, {shard, flows_read[key]});
    } else if (!shard) {
      log("variant " + e.variant + " reuses the flows of " + key);
    }
    if (shard) continue;
    results.push_back(run_variant(e, computed[key], staging / e.variant, origin, log));
    if (std::count(keys.begin() + static_cast<long>(v) + 1, keys.end(), key) == 0) computed.erase(key);  // no later variant needs them
  }
  if (shard) {
    log("shard " + shard->label() + " done in " + std::to_string(static_cast<int>(seconds_since(t0))) +
        " s; once every shard is done, the same command without --shard fits and writes the tables");
    return {};
  }
  for (const auto& e : experiments) {
    fs::remove_all(out / e.variant);
    fs::rename(staging / e.variant, out / e.variant);
  }
  fs::remove_all(staging);
  const auto tables = write_run_files(out, experiments, request.variant.has_value());
  write_run_plots(experiments.front(), out, log);
  log("done in " + std::to_string(static_cast<int>(seconds_since(t0))) + " s (ended " + utc_timestamp() + "); tables in " +
      (out / "tables.md").string());
  if (request.print_tables) std::cout << tables << std::flush;
  return results;
}

// A link planted in the run folder under a name the run writes would take its writes
// elsewhere (the log appended to another file, the cache kept in another folder).
void refuse_planted_links(const fs::path& out, const std::vector<Experiment>& experiments) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(out, ec)) {
    const auto name = entry.path().filename().string();
    const bool ours = is_run_folder_name(name) || std::any_of(experiments.begin(), experiments.end(), [&](const Experiment& e) { return e.variant == name; });
    if (ours && entry.is_symlink()) throw planted_link(entry.path());
  }
}

}  // namespace

std::vector<RunSummary> run_experiment(const RunRequest& request) {
  const auto experiments = load_experiment(request);  // a file that does not check touches nothing
  const fs::path out = request.out_dir.empty() ? fs::path("runs") / experiments.front().name : request.out_dir;
  if (std::error_code ec; fs::exists(out, ec) && !fs::is_directory(out, ec)) throw Error(out.string() + ": a file, not a run folder (--out)");
  fs::create_directories(out);
  refuse_planted_links(out, experiments);
  const auto& shard = request.shard;
  const RunLock lock(out, shard ? RunLock::Mode::Shared : RunLock::Mode::Alone);
  Log log(out / (shard ? "log.shard-" + std::to_string(shard->index) + "-of-" + std::to_string(shard->count) + ".txt" : "log.txt"),
          request.verbosity);
  const auto origin = RunOrigin::now(request.command_line);
  log(provenance_line(origin, resolved_threads(experiments.front())));
  log("experiment " + experiments.front().name + " -> " + out.string() + (shard ? ", shard " + shard->label() : ""));
  try {
    return run_experiments(experiments, request, out, origin, log);
  } catch (const std::exception& ex) {
    log.record(std::string("error: ") + ex.what() + " (the results already in " + out.string() + " are as they were)");
    throw;
  }
}

}  // namespace flowcalib
