// `flowcalib detect`: a fitted variant run on a log with nothing injected (a nuScenes scene,
// a KITTI sequence, a folder of point files with poses), each scene one drive through the
// drive stage (docs/DRIVE.md): a timeline CSV and a verdict with the estimated correction.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/plugin/registry.hpp"
#include "flowcalib/runner/drive_eval.hpp"
#include "flowcalib/util/atomic_file.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"

namespace flowcalib::cli {
namespace fs = std::filesystem;
namespace {

struct DetectArgs {
  fs::path model, out;
  std::string nuscenes, version, scene, kitti, sequence, points, poses, poses_format, extrinsic;
  int keyframe_every = 0, threads = 0;
  std::vector<std::string> overrides;
};

ConfigNode list_of(const std::string& item) {
  ConfigNode n;
  n.kind = ConfigNode::Kind::List;
  n.items.push_back(ConfigNode::scalar(item));
  return n;
}

// The dataset section of the log the flags name.
ConfigNode log_dataset(const DetectArgs& a) {
  ConfigNode d = ConfigNode::map({"flowcalib detect", 0});
  const auto set = [&](const char* key, const std::string& value) {
    if (!value.empty()) d.child(key) = ConfigNode::scalar(value, {"flowcalib detect", 0});
  };
  if (!a.nuscenes.empty()) {
    set("source", "nuscenes"), set("dataroot", a.nuscenes), set("version", a.version);
    if (!a.scene.empty()) d.child("scenes") = list_of(a.scene);
  } else if (!a.kitti.empty()) {
    set("source", "kitti_odometry"), set("root", a.kitti);
    if (a.sequence.empty()) throw Error("detect: --kitti needs --sequence NN");
    d.child("sequences") = list_of(a.sequence);
  } else {
    set("source", "point_folder"), set("folder", a.points), set("poses", a.poses), set("poses_format", a.poses_format);
    if (a.poses.empty()) throw Error("detect: --points needs --poses FILE");
    if (!a.extrinsic.empty()) d.child("extrinsic") = parse_yaml("[" + a.extrinsic + "]", "--extrinsic");
    if (a.keyframe_every > 0) set("keyframe_every", std::to_string(a.keyframe_every));
  }
  return d;
}

// The resolved config of `variant` in the run folder's config.resolved.yaml.
ConfigNode resolved_variant(const fs::path& run_dir, const std::string& variant) {
  const auto file = run_dir / "config.resolved.yaml";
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

// The variant's config on the log: nothing injected, nothing cached, every keyframe kept,
// the detector's fitted model loaded.
Experiment detect_experiment(const DetectArgs& a, const PluginRegistry& registry) {
  const auto variant = a.model.filename().empty() ? a.model.parent_path().filename() : a.model.filename();
  const auto variant_dir = a.model.filename().empty() ? a.model.parent_path() : a.model;
  ConfigNode config = resolved_variant(variant_dir.parent_path(), variant.string());
  config.child("dataset") = log_dataset(a);
  auto& injection = config.child("injection");
  injection.child("mix") = parse_yaml("[1, 0, 0, 0, 0, 0, 0, 0]", "flowcalib detect");
  injection.child("aligned_max_deg") = ConfigNode::scalar("0");
  injection.child("exact_mix") = ConfigNode::scalar("false");
  config.child("evaluation").child("mode") = ConfigNode::scalar("keyframe");
  config.child("run").child("cache") = ConfigNode::scalar("false");
  config.child("run").child("threads") = ConfigNode::scalar(std::to_string(a.threads));
  config.child("sample").child("max_test_samples") = ConfigNode::scalar("0");
  const auto model = variant_dir / "model.fcm";
  if (!fs::exists(model)) throw Error("--model: " + model.string() + " is missing (the variant saved no fitted model)");
  config.child("detector").child("params").child("model") = ConfigNode::scalar(model.string());
  for (const auto& o : a.overrides) apply_override(config, o);
  return resolve_experiment(config, variant.string(), registry);
}

std::string signed_deg(double v) {
  if (!std::isfinite(v)) return "   n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+6.2f", v);
  return buf;
}

// The verdict of one drive, and the corrected extrinsic: the estimated rotation of the axes
// decided misaligned undone (injection.hpp's model: perceived = T true, so true = T^-1 used).
std::string verdict(const DriveOutcome& o, const Eigen::Isometry3d& extrinsic, AxisFrame frame, double threshold) {
  std::ostringstream out;
  const auto& end = o.timeline.back();
  out << o.drive->name << ": " << o.drive->keyframes.size() << " keyframes over " << format_number(o.drive->duration) << " s\n";
  SampleTruth correction;
  correction.frame = frame;
  std::vector<std::string> off;
  for (std::size_t a = 0; a < 3; ++a) {
    const auto& s = end.axes[a];
    char line[256];
    std::snprintf(line, sizeof line, "  %-5s %s deg [%s, %s]  P(|angle| > %.2f) %s  %-12s (since %.1f s, %d keyframes)\n",
                  kAxisNames[a], signed_deg(s.estimate_deg).c_str(), signed_deg(s.low_deg).c_str(), signed_deg(s.high_deg).c_str(),
                  threshold, std::isfinite(s.p_misaligned) ? std::to_string(s.p_misaligned).substr(0, 5).c_str() : "n/a",
                  to_string(s.decision), s.decided_at, s.keyframes);
    out << line;
    if (s.decision == AxisDecision::Misaligned && std::isfinite(s.estimate_deg))
      correction.angles_deg[static_cast<Eigen::Index>(a)] = s.estimate_deg, off.push_back(kAxisNames[a]);
    else if (s.decision == AxisDecision::Misaligned)
      off.push_back(kAxisNames[a]);
  }
  for (const auto& c : o.changes) {  // the estimate before: the axis's state at the keyframe before the alarm
    const auto axis = static_cast<std::size_t>(c.axis);
    double before = AxisState::kNone;
    for (const auto& s : o.timeline)
      if (s.time < c.detected_at) before = s.axes[axis].estimate_deg;
    out << "  change point: " << kAxisNames[axis] << " changed at " << c.changed_at << " s (found at " << c.detected_at
        << " s): " << signed_deg(before) << " deg before, " << signed_deg(end.axes[axis].estimate_deg) << " deg at the end\n";
  }
  out << "verdict: " << to_string(end.overall());
  if (!off.empty()) out << " (" << join(off) << "), first at " << o.detected_at << " s";
  out << "\n";
  if (correction.angles_deg.cwiseAbs().maxCoeff() > 0) {
    const Eigen::Isometry3d corrected = injection_transform(correction, injection_frame(frame, extrinsic)).inverse() * extrinsic;
    const Eigen::Quaterniond q(corrected.linear());
    char line[256];
    std::snprintf(line, sizeof line,
                  "correction: undo roll %+.3f, pitch %+.3f, yaw %+.3f deg about the %s axes; corrected sensor->vehicle "
                  "rotation (w, x, y, z) = (%.6f, %.6f, %.6f, %.6f)\n",
                  correction.angles_deg[0], correction.angles_deg[1], correction.angles_deg[2], to_string(frame), q.w(), q.x(), q.y(), q.z());
    out << line;
  }
  return out.str();
}

void detect(const DetectArgs& a, const Globals& g) {
  const PluginRegistry registry(PluginRegistry::default_search_path());
  const auto e = detect_experiment(a, registry);
  const auto data = make_dataset(*e.dataset.descriptor, e.dataset.params);
  auto detector = make_detector(*e.detector.descriptor, e.detector.params);
  fs::create_directories(a.out);
  const auto log = [&g](const std::string& line) { g.note(line); };
  FitContext context;
  context.output_dir = a.out;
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
  const auto calibration = load_drive_calibration((a.model / "drive_model.yaml").string());
  const auto options = drive_options(e.drive);
  const auto drives = group_drives(samples);
  std::vector<DriveOutcome> outcomes;
  std::string verdicts;
  const double threshold = 0.5 * (options.aligned_max_deg + options.misaligned_min_deg);
  const auto frame = injection_options(e.injection).frame;
  for (const auto& d : drives) {
    outcomes.push_back(monitor_drive(d, options, calibration, detector->estimates_angles()));
    const auto& scenes = data->scenes();
    const auto scene = std::find_if(scenes.begin(), scenes.end(), [&](const SceneInfo& s) { return s.name == d.name; });
    verdicts += verdict(outcomes.back(), scene->extrinsic, frame, threshold);
  }
  write_file_atomic(a.out / "timeline.csv", timeline_csv(outcomes));
  write_file_atomic(a.out / "verdict.txt", verdicts);
  std::cout << verdicts << "timeline: " << (a.out / "timeline.csv").string() << "\n";
}

}  // namespace

void add_detect_command(CLI::App& app, Globals& g) {
  auto a = std::make_shared<DetectArgs>();
  auto* detect_cmd = app.add_subcommand("detect", "judge a log with a fitted variant: each scene one drive through the drive "
                                                  "stage; writes OUT/timeline.csv and prints the verdict with the correction");
  detect_cmd->add_option("--model", a->model, "a variant folder of a run (RUN_DIR/VARIANT)")->required();
  detect_cmd->add_option("--out", a->out, "where timeline.csv and verdict.txt go")->required();
  auto* nuscenes = detect_cmd->add_option("--nuscenes", a->nuscenes, "a nuScenes dataroot")->group("Log (one of)");
  detect_cmd->add_option("--version", a->version, "its version (default v1.0-mini)")->needs(nuscenes)->group("Log (one of)");
  detect_cmd->add_option("--scene", a->scene, "only this scene")->needs(nuscenes)->group("Log (one of)");
  auto* kitti = detect_cmd->add_option("--kitti", a->kitti, "a KITTI odometry root")->group("Log (one of)");
  detect_cmd->add_option("--sequence", a->sequence, "its sequence, NN")->needs(kitti)->group("Log (one of)");
  auto* points = detect_cmd->add_option("--points", a->points, "a folder of point files in time order")->group("Log (one of)");
  detect_cmd->add_option("--poses", a->poses, "their poses, one a file: the vehicle in the world")->needs(points)->group("Log (one of)");
  detect_cmd->add_option("--poses-format", a->poses_format, "tum (time x y z qx qy qz qw) or kitti (3x4 [R|t], 10 Hz apart)")
      ->needs(points)->group("Log (one of)");
  detect_cmd->add_option("--extrinsic", a->extrinsic, "sensor->vehicle, metres and degrees")->type_name("x,y,z,r,p,y")->needs(points)->group("Log (one of)");
  detect_cmd->add_option("--keyframe-every", a->keyframe_every, "a keyframe every K point files")->needs(points)->group("Log (one of)");
  nuscenes->excludes(kitti)->excludes(points);
  kitti->excludes(points);
  detect_cmd->add_option("--threads", a->threads, "worker threads (0: every usable core)")->capture_default_str();
  detect_cmd->add_option("--set", a->overrides, "override a key of the variant's config: key.path=value")->type_name("KEY=VALUE")->allow_extra_args(false);
  detect_cmd->callback([a, nuscenes, kitti, points, &g] {
    if (nuscenes->count() + kitti->count() + points->count() == 0) throw CLI::RequiredError("one log: --nuscenes, --kitti or --points");
    detect(*a, g);
  });
}

}  // namespace flowcalib::cli
