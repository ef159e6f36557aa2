// `flowcalib detect`: a fitted variant run on a log with nothing injected (a nuScenes scene,
// a KITTI sequence, a folder of point files with poses), each scene one drive through the
// drive stage (docs/DRIVE.md): a timeline CSV and a verdict with the estimated correction.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "flowcalib/atomic_file.hpp"
#include "flowcalib/drive_eval.hpp"
#include "flowcalib/error.hpp"
#include "flowcalib/injection.hpp"
#include "flowcalib/registry.hpp"

namespace flowcalib::cli {
namespace fs = std::filesystem;
namespace {

constexpr const char* kUsage =
    "detect --model RUN_DIR/VARIANT (--nuscenes ROOT [--version V] [--scene NAME] | --kitti ROOT --sequence NN | "
    "--points DIR --poses FILE [--extrinsic x,y,z,roll,pitch,yaw] [--keyframe-every K]) --out DIR [--threads N] [--set key=value]";

struct DetectArgs {
  fs::path model, out;
  ConfigNode dataset = ConfigNode::map({"flowcalib detect", 0});
  std::vector<std::string> overrides;
  std::string threads = "0";
};

ConfigNode list_of(const std::string& item) {
  ConfigNode n;
  n.kind = ConfigNode::Kind::List;
  n.items.push_back(ConfigNode::scalar(item));
  return n;
}

DetectArgs parse_detect(const Args& args) {
  DetectArgs a;
  auto& d = a.dataset;
  std::string source;
  const auto set_source = [&](const std::string& s) {
    if (!source.empty()) throw Error("detect: give one log: --nuscenes, --kitti or --points");
    source = s;
    d.child("source") = ConfigNode::scalar(s);
  };
  for (std::size_t i = 0; i < args.size(); ++i) {
    const auto& flag = args[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw Error(flag + ": expects a value");
      return args[++i];
    };
    if (flag == "--model") a.model = value();
    else if (flag == "--out") a.out = value();
    else if (flag == "--threads") a.threads = std::to_string(int_flag(flag, value()));
    else if (flag == "--set") a.overrides.push_back(value());
    else if (flag == "--nuscenes") set_source("nuscenes"), d.child("dataroot") = ConfigNode::scalar(value());
    else if (flag == "--version") d.child("version") = ConfigNode::scalar(value());
    else if (flag == "--scene") {
      const auto name = value();
      d.child("scenes") = list_of(name);
    } else if (flag == "--kitti") set_source("kitti_odometry"), d.child("root") = ConfigNode::scalar(value());
    else if (flag == "--sequence") {
      const auto seq = value();
      d.child("sequences") = list_of(seq);
    } else if (flag == "--points") set_source("point_folder"), d.child("folder") = ConfigNode::scalar(value());
    else if (flag == "--poses") d.child("poses") = ConfigNode::scalar(value());
    else if (flag == "--extrinsic") d.child("extrinsic") = parse_yaml("[" + value() + "]", flag);
    else if (flag == "--keyframe-every") d.child("keyframe_every") = ConfigNode::scalar(std::to_string(int_flag(flag, value())));
    else throw Error("detect: unknown argument '" + flag + "'; usage: " + kUsage);
  }
  if (a.model.empty() || a.out.empty() || source.empty()) throw Error(std::string("usage: ") + kUsage);
  return a;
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
  config.child("dataset") = a.dataset;
  auto& injection = config.child("injection");
  injection.child("mix") = parse_yaml("[1, 0, 0, 0, 0, 0, 0, 0]", "flowcalib detect");
  injection.child("aligned_max_deg") = ConfigNode::scalar("0");
  injection.child("exact_mix") = ConfigNode::scalar("false");
  config.child("evaluation").child("mode") = ConfigNode::scalar("keyframe");
  config.child("run").child("cache") = ConfigNode::scalar("false");
  config.child("run").child("threads") = ConfigNode::scalar(a.threads);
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

}  // namespace

int detect(const Args& args) {
  const auto a = parse_detect(args);
  const PluginRegistry registry(PluginRegistry::default_search_path());
  const auto e = detect_experiment(a, registry);
  const auto data = make_dataset(e.dataset);
  auto detector = make_detector(*e.detector.descriptor, e.detector.params);
  fs::create_directories(a.out);
  const auto log = [](const std::string& line) { std::cerr << line << "\n"; };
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
  return 0;
}

}  // namespace flowcalib::cli
