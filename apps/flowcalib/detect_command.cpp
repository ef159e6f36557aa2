// `flowcalib detect`: a fitted variant run on a log with nothing injected (a log folder, a
// folder of point files, a nuScenes scene, a KITTI sequence), each scene one drive through
// the drive stage (docs/DRIVE.md): a timeline CSV and a verdict with the estimated
// correction. The log's sweep rate sets the frames of a sample; the extrinsic is never guessed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "detect_verdict.hpp"
#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/plugin/registry.hpp"
#include "flowcalib/runner/drive_eval.hpp"
#include "flowcalib/runner/build_info.hpp"
#include "flowcalib/runner/provenance.hpp"
#include "flowcalib/util/atomic_file.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/scratch_dir.hpp"
#include "flowcalib/util/text.hpp"
#include "flowcalib/config/scalars.hpp"
#include "flowcalib/data/log_folder.hpp"
#include "flowcalib/data/sensor_identity.hpp"
#include "flowcalib/eval/metrics.hpp"
#include "flowcalib/geometry/motion_cues.hpp"

namespace flowcalib::cli {
namespace fs = std::filesystem;
namespace {

struct DetectArgs {
  fs::path model, out;
  std::string nuscenes, version, scene, kitti, sequence, log, points, poses, poses_format, times, extrinsic, sensor, drive_model;
  double rate = 0;
  int threads = 0;
  std::vector<std::string> overrides;
  std::string fail_on;  // "", misaligned or undecided
  bool shipped = false;  // the model is one that ships (no --model)
};

// The exit status a verdict gives (README, "Reading a verdict"): with --fail-on misaligned,
// 3 when a drive is misaligned; with --fail-on undecided, also 4 when one is not aligned.
constexpr int kExitMisaligned = 3, kExitNotAligned = 4;
int exit_code_of(AxisDecision worst, const std::string& fail_on) {
  if (fail_on.empty()) return 0;
  if (worst == AxisDecision::Misaligned) return kExitMisaligned;
  return fail_on == "undecided" && worst != AxisDecision::Aligned ? kExitNotAligned : 0;
}

// Of several drives, at their ends: misaligned when one is, aligned when all are, else undecided.
AxisDecision worst_of(const std::vector<DriveOutcome>& drives) {
  const auto is = [](AxisDecision d) { return [d](const DriveOutcome& o) { return o.timeline.back().overall() == d; }; };
  if (std::any_of(drives.begin(), drives.end(), is(AxisDecision::Misaligned))) return AxisDecision::Misaligned;
  return std::all_of(drives.begin(), drives.end(), is(AxisDecision::Aligned)) ? AxisDecision::Aligned : AxisDecision::Undecided;
}

// The corrected calibration of a drive in the input's own convention (Dataset::calibration_file),
// named as the dataset names it, numbered "K." when the log holds several drives; the name is
// recorded in the drive's entry of verdict.json.
void write_corrected_calibration(const Dataset& data, std::size_t scene, const DriveVerdict& v, std::size_t drive, std::size_t drives,
                                 const fs::path& out, nlohmann::ordered_json& entry) {
  const auto file = data.calibration_file(scene, v.corrected);
  if (!file) return;
  const auto name = (drives > 1 ? std::to_string(drive + 1) + "." : std::string()) + file->name;
  write_file_atomic(out / name, file->text);
  entry["corrected_calibration_file"] = name;
}

ConfigNode list_of(const std::vector<std::string>& items) {
  ConfigNode n;
  n.kind = ConfigNode::Kind::List;
  for (const auto& item : items) n.items.push_back(ConfigNode::scalar(item, {"flowcalib detect", 0}));
  return n;
}

// --extrinsic: "identity", six numbers x,y,z,roll,pitch,yaw, or a file of them.
std::vector<double> extrinsic_values(const std::string& text) {
  if (text == "identity") return std::vector<double>(6, 0.0);
  std::vector<double> values;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    item.erase(0, item.find_first_not_of(' ')), item.erase(item.find_last_not_of(' ') + 1);
    double v = 0;
    if (!scalar_double(item, v)) {
      if (fs::is_regular_file(text)) return read_extrinsic_file(text);
      throw CLI::ValidationError("--extrinsic", "'" + text + "' is neither x,y,z,roll,pitch,yaw (m, deg) nor a file of them, nor identity");
    }
    values.push_back(v);
  }
  extrinsic_from_values(values, "--extrinsic");  // six finite numbers, or a one-line error
  return values;
}

ConfigNode numbers(const std::vector<double>& values) {
  std::vector<std::string> items;
  for (const double v : values) items.push_back(param_text(v));
  return list_of(items);
}

// The dataset section of the log the flags name.
ConfigNode log_dataset(const DetectArgs& a) {
  ConfigNode d = ConfigNode::map({"flowcalib detect", 0});
  const auto set = [&](const char* key, const std::string& value) {
    if (!value.empty()) d.child(key) = ConfigNode::scalar(value, {"flowcalib detect", 0});
  };
  if (!a.nuscenes.empty()) {
    set("source", "nuscenes"), set("dataroot", a.nuscenes), set("version", a.version);
    if (!a.scene.empty()) d.child("scenes") = list_of({a.scene});
    return d;
  }
  if (!a.kitti.empty()) {
    set("source", "kitti_odometry"), set("root", a.kitti);
    if (a.sequence.empty()) throw Error("detect: --kitti needs --sequence NN");
    d.child("sequences") = list_of({a.sequence});
    return d;
  }
  set("source", "logs");
  if (!a.log.empty()) {
    d.child("logs") = list_of({a.log});
    d.child("test_logs") = list_of({log_folder_sources(a.log).name});
  } else {
    set("points", a.points), set("poses", a.poses), set("poses_format", a.poses_format), set("times", a.times);
    d.child("test_logs") = list_of({log_name_of_points(a.points)});
  }
  if (!a.extrinsic.empty()) d.child("extrinsic") = numbers(extrinsic_values(a.extrinsic));
  if (a.rate > 0) set("rate_hz", param_text(a.rate));
  return d;
}

// No extrinsic is guessed: a log folder without extrinsic.txt, or point files, need --extrinsic.
void require_extrinsic(const DetectArgs& a) {
  if (!a.extrinsic.empty()) return;
  const char* how = "give the LiDAR's calibration, sensor -> vehicle, as --extrinsic x,y,z,roll,pitch,yaw (m, deg), a file of them, "
                    "or --extrinsic identity on purpose";
  if (!a.points.empty()) throw CLI::ValidationError("--extrinsic", std::string("--points has no calibration beside it: ") + how);
  if (!a.log.empty() && is_log_folder(a.log) && !fs::exists(fs::path(a.log) / "extrinsic.txt"))
    throw CLI::ValidationError("--extrinsic", a.log + " has no extrinsic.txt: write it there, or " + how);
}

// The resolved config of `variant`: the variant folder's own config.resolved.yaml, or for
// runs from before variants kept theirs (and the shipped models), the run folder's.
ConfigNode resolved_variant(const fs::path& run_dir, const std::string& variant) {
  const auto own = run_dir / variant / "config.resolved.yaml";
  const auto file = fs::exists(own) ? own : run_dir / "config.resolved.yaml";
  std::ifstream in(file);
  if (!in) throw Error("--model: " + file.string() + " is missing (give a variant folder of a finished run, RUN_DIR/VARIANT)");
  std::vector<std::string> documents;
  std::vector<std::string> names;
  for (std::string line; std::getline(in, line);)
    if (line == "---") documents.emplace_back();
    else if (!documents.empty()) documents.back() += line + "\n";
  for (const auto& text : documents) {
    ConfigNode doc = parse_yaml(text, file.string());
    const auto* v = doc.find("variant");
    if (v == nullptr) throw Error(file.string() + ": a document without `variant`");
    if (v->value == variant) {
      doc.erase("variant");
      return doc;
    }
    names.push_back(v->value);
  }
  throw Error("--model: " + file.string() + " has no variant '" + variant + "' (it has: " + join(names) + ")");
}

// The models detect uses without --model: those that ship (models/README.md), one a
// synthetic twin of a sensor, where the command line finds them as installed and in the
// build tree; --sensor picks one, else the log's beams do, else the HDL-32E's is taken.
constexpr const char* kDefaultSensor = "hdl32e";
fs::path shipped_models() {
  return (fs::read_symlink("/proc/self/exe").parent_path() / FLOWCALIB_DATA_FROM_BINDIR / "models").lexically_normal();
}
std::string shipped_name(const std::string& sensor) { return "synthetic-" + sensor + "/default"; }

fs::path shipped_model(const std::string& sensor) {
  const auto model = shipped_models() / shipped_name(sensor);
  if (fs::is_directory(model)) return model;
  std::vector<std::string> sensors;
  if (fs::is_directory(shipped_models()))
    for (const auto& entry : fs::directory_iterator(shipped_models()))
      if (const auto name = entry.path().filename().string(); entry.is_directory() && name.starts_with("synthetic-"))
        sensors.push_back(name.substr(std::string("synthetic-").size()));
  std::sort(sensors.begin(), sensors.end());
  throw Error("detect: no shipped model for --sensor " + sensor + " in " + shipped_models().string() +
              (sensors.empty() ? " (none is there)" : " (there are: " + join(sensors) + ")"));
}

std::string variant_name(const fs::path& model) { return (model.filename().empty() ? model.parent_path() : model).filename().string(); }

// --model names a variant's folder; a run's own folder is answered with its variants.
void check_model_folder(const fs::path& model) {
  if (fs::exists(model / "model.fcm") || !fs::is_directory(model)) return;
  std::vector<std::string> variants;
  for (const auto& entry : fs::directory_iterator(model))
    if (entry.is_directory() && fs::exists(entry.path() / "model.fcm")) variants.push_back((model / entry.path().filename()).string());
  std::sort(variants.begin(), variants.end());
  if (!variants.empty())
    throw Error("--model: " + model.string() + " is a run's folder, not a variant's: give one of " + join(variants, ", "));
}

// The variant's config on the log: nothing injected, nothing cached, every keyframe kept,
// the detector's fitted model loaded.
ConfigNode detect_config(const DetectArgs& a) {
  check_model_folder(a.model);
  const auto variant_dir = a.model.filename().empty() ? a.model.parent_path() : a.model;
  ConfigNode config = resolved_variant(variant_dir.parent_path(), variant_name(a.model));
  ConfigNode dataset = log_dataset(a);
  if (const auto* fitted_on = config.find("dataset"); fitted_on != nullptr && dataset.find("source")->value == "logs")
    if (const auto* interval = fitted_on->find("keyframe_interval")) dataset.child("keyframe_interval") = *interval;  // the model's keyframes
  config.child("dataset") = dataset;
  auto& injection = config.child("injection");
  injection.child("mix") = parse_yaml("[1, 0, 0, 0, 0, 0, 0, 0]", "flowcalib detect");
  injection.child("aligned_max_deg") = ConfigNode::scalar("0");
  injection.child("exact_mix") = ConfigNode::scalar("false");
  config.child("evaluation").child("mode") = ConfigNode::scalar("keyframe");
  config.child("run").child("cache") = ConfigNode::scalar("false");
  config.child("run").child("threads") = ConfigNode::scalar(std::to_string(a.threads));
  config.child("sample").child("max_test_samples") = ConfigNode::scalar("0");
  config.child("sample").child("short_intervals") = ConfigNode::scalar("fewer_frames");  // a log of 2 Hz keyframes: 2 frames
  if (!a.drive_model.empty()) config.child("drive").child("calibration") = ConfigNode::scalar(a.drive_model, {"--drive-model", 0});
  const auto model = variant_dir / "model.fcm";
  if (!fs::exists(model)) throw Error("--model: " + model.string() + " is missing (the variant saved no fitted model)");
  config.child("detector").child("params").child("model") = ConfigNode::scalar(model.string());
  for (const auto& o : a.overrides) {
    if (const auto key = o.substr(0, o.find('=')); key == "dataset" || key.starts_with("dataset."))
      throw Error("detect: --set " + key + ": the log is the one the flags name (--log, --points, --nuscenes, --kitti); "
                  "detect takes no dataset.* override");
    apply_override(config, o);
  }
  return config;
}

// The provenance block of the model's metrics.json (what its run recorded), or an empty
// object: runs from before it, or a file that is not JSON.
nlohmann::ordered_json model_provenance(const fs::path& model) {
  std::ifstream in(model / "metrics.json");
  const auto json = in ? nlohmann::ordered_json::parse(in, nullptr, false) : nlohmann::ordered_json();
  const bool has = !json.is_discarded() && json.is_object() && json.contains("provenance") && json["provenance"].is_object();
  return has ? json["provenance"] : nlohmann::ordered_json::object();
}

// A module whose code is not the one the model was fitted with (a Python class edited, or
// another module of its name imported) would judge with a model fitted on other features.
void check_module_sources(const fs::path& model, const nlohmann::ordered_json& provenance, const Experiment& e) {
  if (!provenance.contains("sources")) return;  // runs from before
  const auto& fitted = provenance["sources"];
  for (const auto& [key, now] : module_sources(e)) {
    const auto then = fitted.contains(key) && fitted[key].is_string() ? fitted[key].get<std::string>() : std::string("none recorded");
    if (then != now)
      throw Error("detect: the " + key + " module is not the one " + (model / "model.fcm").string() + " was fitted with (" + now +
                  ", fitted with " + then + "): put that module back where the model's config imports it from");
  }
}

// The model's sweep rate, as its run recorded it, or 0.
double model_sweep_rate(const nlohmann::ordered_json& provenance) {
  const auto pointer = "/dataset/sweep_rate_hz"_json_pointer;
  return provenance.contains(pointer) && provenance[pointer].is_number() ? provenance[pointer].get<double>() : 0;
}

// Each log's rate and the frames of its samples: the model's, or as many sweeps as a
// keyframe interval holds where it holds fewer (2 on a log of keyframes only).
void note_log_rates(const Dataset& data, int model_frames, double model_rate, const Globals& g) {
  for (const auto& scene : data.scenes()) {
    const int sweeps = sweeps_per_keyframe_interval(scene.sweeps);
    const double seconds = scene.sweeps.empty() ? 0 : scene.sweeps.back().timestamp - scene.sweeps.front().timestamp;
    if (sweeps < 2)
      throw Error("detect: " + scene.name + " holds " + format_number(seconds) + " s of sweeps (" + std::to_string(scene.sweeps.size()) +
                  "): one keyframe interval, 0.5 s, is the least a log can be judged on");
    const double rate = sweep_rate_hz(scene.sweeps);
    std::string line = scene.name + ": " + format_number(rate, 1) + " Hz sweeps, " + std::to_string(sweeps) + " a keyframe interval";
    if (sweeps < model_frames) line += ": " + std::to_string(sweeps) + " frames a sample, where the model takes " + std::to_string(model_frames);
    if (model_rate > 0 && std::abs(rate - model_rate) > 0.1 * model_rate)
      line += " (the model was fitted on " + format_number(model_rate, 1) + " Hz sweeps)";
    g.note(line);
  }
}

// What each keyframe's cues read before the model's references are subtracted (the
// motion_cues block, motion_cues.hpp), and the ground plane's height below the vehicle's
// origin: where a log's zero goes, cue by cue (docs/RESULTS.md, "Real logs"). Empty without
// the block.
std::string cues_csv(const std::vector<SampleRecord>& records) {
  std::string csv;
  for (const auto& r : records) {
    const auto block = r.input.features.find("motion_cues");
    if (!r.skip_reason.empty() || block == r.input.features.end()) continue;
    const auto cues = cues_from_block(block->second);
    double height = 0;
    for (const auto& plane : r.input.ground) height += plane.offset / static_cast<double>(r.input.ground.size());
    const auto cell = [](double v) { return format_number(v, 4); };
    csv += csv_cell(r.scene) + "," + format_number(r.time, 3) + "," + cell(cues[kTranslation].angle_deg[kPitch]) + "," +
           cell(cues[kTranslation].angle_deg[kYaw]) + "," + cell(cues[kTranslation].weight) + "," + cell(cues[kRotationAxis].angle_deg[kRoll]) +
           "," + cell(cues[kRotationAxis].angle_deg[kPitch]) + "," + cell(cues[kRotationAxis].weight) + "," +
           cell(cues[kGround].angle_deg[kRoll]) + "," + cell(cues[kGround].angle_deg[kPitch]) + "," + cell(cues[kGround].weight) + "," +
           cell(height) + "\n";
  }
  if (csv.empty()) return csv;
  return "drive,time,translation_pitch_deg,translation_yaw_deg,translation_weight_m2,rotation_axis_roll_deg,rotation_axis_pitch_deg,"
         "rotation_axis_weight_rad2,ground_roll_deg,ground_pitch_deg,ground_frames,ground_offset_m\n" + csv;
}

// Per drive, how many of its keyframes each cue had evidence in (for why an axis stayed
// unobservable); none for a detector without the motion_cues block.
std::map<std::string, CueCounts> cue_counts(const std::vector<SampleRecord>& records) {
  std::map<std::string, CueCounts> counts;
  for (const auto& r : records) {
    const auto block = r.input.features.find("motion_cues");
    if (!r.skip_reason.empty() || block == r.input.features.end()) continue;
    const auto cues = cues_from_block(block->second);
    auto& c = counts[r.scene];
    c.known = true, ++c.keyframes;
    for (std::size_t k = 0; k < 3; ++k) c.with_evidence[k] += cues[k].weight > 0 ? 1 : 0;
  }
  return counts;
}

// verdict.json but for its drives: what judged the log, with what, and how.
nlohmann::ordered_json verdict_document(const DetectArgs& a, const Experiment& e, const nlohmann::ordered_json& fitted,
                                        const DriveCalibration& c, const std::string& file, const DriveOptions& o, const Globals& g) {
  const auto& build = build_info();
  auto input = nlohmann::ordered_json::object();
  for (const auto& [key, value] : flatten_config(e.resolved))
    if (key.starts_with("dataset.")) input[key.substr(8)] = value;
  auto provenance = nlohmann::ordered_json::object();
  for (const char* key : {"flowcalib_version", "commit", "modified", "host", "written", "dataset"})
    if (fitted.contains(key)) provenance[key] = fitted[key];
  auto stage = nlohmann::ordered_json::object();
  stage["file"] = file, stage["fitted_on"] = c.fitted_on;
  for (std::size_t k = 0; k < 3; ++k) {
    const auto r = decidable_range(o, c.floor_deg[k]);
    stage["floor_deg"][kAxisNames[k]] = c.floor_deg[k];
    stage["misaligned_above_deg"][kAxisNames[k]] = r.misaligned_above_deg;
    stage["aligned_below_deg"][kAxisNames[k]] = r.aligned_below_deg > 0 ? nlohmann::ordered_json(r.aligned_below_deg) : nlohmann::ordered_json(nullptr);
  }
  return {{"flowcalib", {{"version", build.version}, {"commit", build.commit}, {"modified", build.dirty}}},
          {"command_line", shell_command(g.argv)},
          {"written", utc_timestamp()},
          {"input", input},
          {"model", {{"folder", a.model.string()}, {"shipped", a.shipped}, {"provenance", provenance}}},
          {"drive_stage", stage},
          {"axes", injection_options(e.injection).frame == AxisFrame::Vehicle
                       ? "vehicle: roll about x forward, pitch about y left, yaw about z up"
                       : "lidar: roll, pitch and yaw about the sensor's own x, y and z"}};
}

// The log read for a model: the variant's experiment on it, and its scenes.
struct LogRun {
  Experiment e;
  std::unique_ptr<Dataset> data;
};
LogRun read_log_for(const DetectArgs& a, const PluginRegistry& registry) {
  LogRun run{resolve_experiment(detect_config(a), variant_name(a.model), registry), nullptr};
  run.data = make_dataset(*run.e.dataset.descriptor, run.e.dataset.params);
  return run;
}

// The preset whose beams are like those of the first, middle and last sweep of the log's
// first scene (sensor_identity.hpp), or the default where none is alike; says which and why.
std::string sensor_of_log(const Dataset& data, const Globals& g) {
  const auto& sweeps = data.scenes().front().sweeps;
  std::vector<PointCloud> clouds;
  for (const std::size_t k : {std::size_t{0}, sweeps.size() / 2, sweeps.size() - 1}) clouds.push_back(data.load_sweep(0, k));
  const auto pattern = beam_pattern(clouds);
  const auto beams = (pattern.rings > 0 ? std::to_string(pattern.rings) + " rings, " : std::string()) + "beams " +
                     format_number(pattern.spacing_deg, 2) + " deg apart above -8 deg, the highest at " + format_number(pattern.highest_deg, 1) +
                     " deg, in " + std::to_string(pattern.returns) + " returns of 3 sweeps";
  const auto preset = matching_preset(pattern);
  if (!preset) {
    g.note("note: no sensor preset has beams like this log's (" + beams + "): the " + std::string(kDefaultSensor) +
           " model is used; --sensor or --model names the right one (README, \"Your own logs\")");
    return kDefaultSensor;
  }
  const auto& names = sensor_preset_names();
  const auto& name = std::find_if(names.begin(), names.end(), [&](const auto& p) { return p.first == *preset; })->second;
  g.note("sensor: " + name + ", told from the log's beams (" + beams + "); --sensor names another");
  return name;
}

// The drive stage's floor, and what it lets the test decide however long the log (an axis
// whose floor is wider than the indifference zone can never be called aligned).
void note_drive_floor(const DriveCalibration& c, const DriveOptions& o, const std::string& file, const Globals& g) {
  std::vector<std::string> floors, above, below;
  for (std::size_t a = 0; a < 3; ++a) {
    const auto r = decidable_range(o, c.floor_deg[a]);
    floors.push_back(std::string(kAxisNames[a]) + " " + format_number(c.floor_deg[a], 2));
    above.push_back(format_number(r.misaligned_above_deg, 2));
    below.push_back(r.aligned_below_deg > 0 ? format_number(r.aligned_below_deg, 2) : "-");
  }
  const auto slash = [](const std::vector<std::string>& v) { return v[0] + " / " + v[1] + " / " + v[2]; };
  const bool never = std::find(below.begin(), below.end(), "-") != below.end();
  g.note("drive stage: " + file + (c.fitted_on.empty() ? "" : " (fitted on " + c.fitted_on + ")") + ": floor " + join(floors) +
         " deg; however long the log, an axis is called misaligned only above " + slash(above) + " deg and aligned only below " +
         slash(below) + " deg (docs/DRIVE.md section 2" + (never ? "; -: never, the floor is wider than the 0.4-0.5 deg zone allows" : "") +
         ")");
}

// A run's own folder or a variant's (its model, its resolved config) is no place for a
// verdict: its files would be replaced or mixed with detect's.
void refuse_run_folder(const fs::path& out) {
  for (const char* file : {"model.fcm", "config.resolved.yaml", "metrics.json"})
    if (fs::exists(out / file))
      throw Error("detect: --out " + out.string() + " holds a run's " + file + ": give a folder of its own for the verdict");
}

void detect(DetectArgs a, Globals& g) {
  refuse_run_folder(a.out);
  const PluginRegistry registry(PluginRegistry::default_search_path());
  a.shipped = a.model.empty();
  if (a.shipped) a.model = shipped_model(a.sensor.empty() ? kDefaultSensor : a.sensor);
  auto run = read_log_for(a, registry);
  if (a.shipped && a.sensor.empty()) {
    a.sensor = sensor_of_log(*run.data, g);
    if (a.sensor != kDefaultSensor) a.model = shipped_model(a.sensor), run = read_log_for(a, registry);
  }
  if (a.shipped)
    std::cout << "model: " << a.model.string() << " (shipped: " << shipped_name(a.sensor.empty() ? kDefaultSensor : a.sensor)
              << ", its PROVENANCE.md says what it was fitted on)\n";
  const auto& e = run.e;
  const auto& data = run.data;
  const auto provenance = model_provenance(a.model);
  check_module_sources(a.model, provenance, e);
  for (const auto& line : data->assumptions()) g.note("note: " + line);
  note_log_rates(*data, e.sample.get_int("frames"), model_sweep_rate(provenance), g);
  auto detector = make_detector(*e.detector.descriptor, e.detector.params);
  fs::create_directories(a.out);
  const auto log = [&g](const std::string& line) { g.note(line); };
  const ScratchDir scratch("flowcalib-detect");  // where the detector keeps the model it loaded: not --out, which may be anyone's
  FitContext context;
  context.output_dir = scratch.path();
  context.log = log;
  detector->fit(context);  // loads the model: no sample to fit on
  const auto records = compute_records(e, *data, {}, log, {std::nullopt, detector->reads_flow()});
  std::vector<DriveSample> samples;
  for (const auto& r : records)
    if (r.skip_reason.empty()) samples.push_back({r.scene, r.time, r.knock_time, r.truth, detector->predict(r.input)});
  for (const auto& [reason, n] : count_skips(records)) log("  skipped " + std::to_string(n) + " keyframes: " + reason);
  if (samples.empty())
    throw Error("detect: no keyframe to judge in the log (" + std::to_string(records.size()) +
                " keyframes with a full interval before them, all skipped or none: is the log shorter than one keyframe interval?)");
  const auto options = drive_options(e.drive);
  const auto calibration_file = options.calibration.empty() ? (a.model / "drive_model.yaml").string() : options.calibration;
  const auto calibration = load_drive_calibration(calibration_file);
  note_drive_floor(calibration, options, calibration_file, g);
  const auto drives = group_drives(samples);
  const double threshold = 0.5 * (options.aligned_max_deg + options.misaligned_min_deg);
  const auto frame = injection_options(e.injection).frame;
  const auto cues = cue_counts(records);
  std::vector<DriveOutcome> outcomes;
  outcomes.reserve(drives.size());
  std::string text;
  auto drive_verdicts = nlohmann::ordered_json::array();
  for (const auto& d : drives) {
    outcomes.push_back(monitor_drive(d, options, calibration, detector->estimates_angles()));
    const auto& scenes = data->scenes();
    const auto scene = std::find_if(scenes.begin(), scenes.end(), [&](const SceneInfo& s) { return s.name == d.name; });
    const auto found = cues.find(d.name);
    const auto v = judge_drive(outcomes.back(), scene->extrinsic, frame, found == cues.end() ? CueCounts{} : found->second);
    text += verdict_text(v, threshold);
    drive_verdicts.push_back(verdict_json(v, threshold));
    write_corrected_calibration(*data, static_cast<std::size_t>(scene - scenes.begin()), v, outcomes.size() - 1, drives.size(), a.out,
                                drive_verdicts.back());
  }
  const auto worst = worst_of(outcomes);
  auto json = verdict_document(a, e, provenance, calibration, calibration_file, options, g);
  json["verdict"] = to_string(worst);
  json["drives"] = drive_verdicts;
  write_file_atomic(a.out / "timeline.csv", timeline_csv(outcomes));
  write_file_atomic(a.out / "verdict.txt", text);
  write_file_atomic(a.out / "verdict.json", json.dump(2) + "\n");
  if (const auto cue_table = cues_csv(records); !cue_table.empty()) write_file_atomic(a.out / "cues.csv", cue_table);
  std::cout << text << "verdict: " << (a.out / "verdict.json").string() << ", timeline: " << (a.out / "timeline.csv").string() << "\n";
  g.exit_code = exit_code_of(worst, a.fail_on);
}

}  // namespace

void add_detect_command(CLI::App& app, Globals& g) {
  auto a = std::make_shared<DetectArgs>();
  auto* detect_cmd = app.add_subcommand("detect", "judge a log with a fitted variant: each scene one drive through the drive "
                                                  "stage; writes OUT/verdict.json, timeline.csv and the corrected calibration, and prints the verdict");
  detect_cmd->add_option("--model", a->model,
                         std::string("a variant folder of a run (RUN_DIR/VARIANT); default: the model that ships for the log's sensor "
                                     "(--sensor), as ") + shipped_name(kDefaultSensor));
  detect_cmd->add_option("--sensor", a->sensor,
                         "without --model: the shipped model of this sensor's synthetic twin, hdl32e (nuScenes' LiDAR, 20 Hz), "
                         "hdl64e (KITTI's, 10 Hz), os1_64 or vlp16 (10 Hz); default: the one whose beams are like the log's, "
                         "else hdl32e")
      ->excludes("--model");
  detect_cmd->add_option("--drive-model", a->drive_model,
                         "the drive stage's floor, correlation and prior from this drive_model.yaml (one fitted on known-good "
                         "drives of the car: README, \"Your own logs\"), not the model's")
      ->check(CLI::ExistingFile);
  detect_cmd->add_option("--out", a->out, "where verdict.json, verdict.txt, timeline.csv and cues.csv go, and the corrected "
                                          "calibration in the input's convention: extrinsic.corrected.txt (a log folder, --points), "
                                          "calibrated_sensor.corrected.json (nuScenes), calib.corrected.txt (KITTI)")
      ->required()->check(not_empty());
  detect_cmd->add_option("--fail-on", a->fail_on,
                         "make the exit status say the verdict: misaligned (exit 3 when a drive is misaligned) or undecided "
                         "(also exit 4 when one is not aligned); without it detect exits 0 whatever it finds")
      ->check(CLI::IsMember({"misaligned", "undecided"}));
  const auto* group = "Log (one of)";
  auto* log = detect_cmd->add_option("--log", a->log, "a log folder: points/, and poses.tum, times.txt, extrinsic.txt where it has them")->group(group);
  auto* points = detect_cmd->add_option("--points", a->points, "or a folder of point files in time order (.bin, .pcd.bin, .pcd)")->group(group);
  detect_cmd->add_option("--poses", a->poses, "their poses, one a file: the vehicle in the world (optional)")->needs(points)->group(group);
  detect_cmd->add_option("--poses-format", a->poses_format, "tum (time x y z qx qy qz qw) or kitti (3x4 [R|t], no times)")
      ->needs(points)->group(group);
  detect_cmd->add_option("--times", a->times, "their times, one a line, seconds (optional)")->needs(points)->group(group);
  auto* extrinsic = detect_cmd->add_option("--extrinsic", a->extrinsic,
                                           "the LiDAR's calibration, sensor -> vehicle: x,y,z metres and roll,pitch,yaw degrees, "
                                           "R = Rz(yaw) Ry(pitch) Rx(roll), rotating about the vehicle's fixed axes x forward, y left, "
                                           "z up; or a file of the six; or identity. Required with --points, and with --log when the "
                                           "folder has no extrinsic.txt (it wins over the file)")
                        ->type_name("x,y,z,r,p,y|FILE|identity")->check(not_empty())->group(group);
  auto* rate = detect_cmd->add_option("--rate", a->rate, "sweeps a second, where neither times nor TUM poses give them (default 10)")
                   ->group(group);
  auto* nuscenes = detect_cmd->add_option("--nuscenes", a->nuscenes, "or a nuScenes dataroot")->group(group);
  detect_cmd->add_option("--nuscenes-version", a->version, "its version folder (default v1.0-mini)")->needs(nuscenes)->group(group);
  detect_cmd->add_option("--scene", a->scene, "only this scene")->needs(nuscenes)->group(group);
  auto* kitti = detect_cmd->add_option("--kitti", a->kitti, "or a KITTI odometry root")->group(group);
  detect_cmd->add_option("--sequence", a->sequence, "its sequence, NN")->needs(kitti)->group(group);
  for (auto* source : {log, points, nuscenes, kitti})
    for (auto* other : {log, points, nuscenes, kitti})
      if (source != other) source->excludes(other);
  for (auto* option : {extrinsic, rate})
    for (auto* other : {nuscenes, kitti}) option->excludes(other);
  detect_cmd->add_option("--threads", a->threads, "worker threads (0: every usable core)")->capture_default_str();
  detect_cmd->add_option("--set", a->overrides, "override a key of the variant's config: key.path=value")->type_name("KEY=VALUE")->allow_extra_args(false);
  detect_cmd->callback([a, log, points, nuscenes, kitti, &g] {
    if (log->count() + points->count() + nuscenes->count() + kitti->count() == 0)
      throw CLI::RequiredError("one log: --log, --points, --nuscenes or --kitti");
    require_extrinsic(*a);
    detect(*a, g);
  });
}

}  // namespace flowcalib::cli
