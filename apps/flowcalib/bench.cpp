// `flowcalib bench`: the speed figures docs/BENCHMARKS.md reports, as JSON.
//   bench synth     ray-cast sweeps per second of the synthetic world on T threads
//   bench nuscenes  index time and peak memory of the nuScenes reader on tables of
//                   v1.0-trainval size (written once into --dir, in a child process)
//   bench flow      accuracy and speed of the flow plugins on synthetic pairs (bench_flow.cpp)
//   bench train     flowcalib_net's training time on N samples (bench_train.cpp)
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <thread>

#include "bench_args.hpp"
#include "commands.hpp"
#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/plugin/registry.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/rng.hpp"
#include "flowcalib/util/thread_pool.hpp"

namespace flowcalib::cli {
namespace {

int bench_synth(const BenchArgs& a) {
  SyntheticOptions o;
  o.train_scenes = 1, o.test_scenes = 0, o.seconds = 12;
  const SyntheticDataset data(o);
  const int sweeps = a.sweeps;
  int threads = a.threads;
  threads = threads_or_usable(threads);
  const auto count = static_cast<int>(data.scenes()[0].sweeps.size());
  std::atomic<int> next{0};
  std::atomic<long> points{0};
  const auto t0 = Clock::now();
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&] {
      for (int i; (i = next++) < sweeps;) points += data.load_sweep(0, static_cast<std::size_t>(i % count)).size();
    });
  for (auto& t : pool) t.join();
  const double seconds = since(t0);
  emit({{"benchmark", "synth"}, {"sweeps", sweeps}, {"threads", threads}, {"seconds", seconds},
        {"sweeps_per_second", sweeps / seconds}, {"points_per_sweep", static_cast<double>(points) / sweeps}},
       a.out);
  return 0;
}

// Tables shaped like v1.0-trainval: per scene 40 samples; per sample 10 LIDAR_TOP rows
// (a keyframe and 9 sweeps) and 68 of 11 camera and radar channels; 35 boxes a sample.
void write_trainval_tables(const std::filesystem::path& dir, int scenes) {
  std::filesystem::create_directories(dir);
  const auto tok = [](const char* kind, long a, long b = 0) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(mix(hash_string(kind), static_cast<std::uint64_t>(a))),
                  static_cast<unsigned long long>(mix(static_cast<std::uint64_t>(b), static_cast<std::uint64_t>(a))));
    return std::string(buf);
  };
  const auto open = [&](const char* name) {
    FILE* f = std::fopen((dir / (std::string(name) + ".json")).c_str(), "w");
    if (!f) throw Error((dir / name).string() + ": cannot write");
    std::fputs("[\n", f);
    return f;
  };
  const char* channels[12] = {"LIDAR_TOP", "CAM_FRONT", "CAM_FRONT_LEFT", "CAM_FRONT_RIGHT", "CAM_BACK", "CAM_BACK_LEFT",
                              "CAM_BACK_RIGHT", "RADAR_FRONT", "RADAR_FRONT_LEFT", "RADAR_FRONT_RIGHT", "RADAR_BACK_LEFT",
                              "RADAR_BACK_RIGHT"};
  FILE* sensor = open("sensor");
  for (int c = 0; c < 12; ++c)
    std::fprintf(sensor, "%s{\"token\": \"%s\", \"channel\": \"%s\", \"modality\": \"%s\"}\n", c ? "," : "", tok("sensor", c).c_str(),
                 channels[c], c == 0 ? "lidar" : c < 7 ? "camera" : "radar");
  std::fputs("]\n", sensor), std::fclose(sensor);
  FILE* calib = open("calibrated_sensor");
  FILE* scene = open("scene");
  FILE* sample = open("sample");
  FILE* sd = open("sample_data");
  FILE* ego = open("ego_pose");
  FILE* ann = open("sample_annotation");
  FILE* inst = open("instance");
  long sd_rows = 0, ann_rows = 0, inst_rows = 0;
  for (long s = 0; s < scenes; ++s) {
    for (int c = 0; c < 12; ++c)
      std::fprintf(calib, "%s{\"token\": \"%s\", \"sensor_token\": \"%s\", \"translation\": [0.94, 0.0, 1.84], "
                          "\"rotation\": [0.7071, 0.0, 0.0, -0.7071], \"camera_intrinsic\": []}\n",
                   s || c ? "," : "", tok("calib", s, c).c_str(), tok("sensor", c).c_str());
    std::fprintf(scene, "%s{\"token\": \"%s\", \"name\": \"scene-%04ld\", \"description\": \"\", \"log_token\": \"%s\", "
                        "\"nbr_samples\": 40, \"first_sample_token\": \"%s\", \"last_sample_token\": \"%s\"}\n",
                 s ? "," : "", tok("scene", s).c_str(), s, tok("log", s).c_str(), tok("sample", s, 0).c_str(),
                 tok("sample", s, 39).c_str());
    for (long k = 0; k < 40; ++k) {
      const long long t = 1'500'000'000'000'000LL + s * 100'000'000LL + k * 500'000LL;
      std::fprintf(sample, "%s{\"token\": \"%s\", \"timestamp\": %lld, \"scene_token\": \"%s\", \"prev\": \"%s\", \"next\": \"%s\"}\n",
                   s || k ? "," : "", tok("sample", s, k).c_str(), t, tok("scene", s).c_str(),
                   k ? tok("sample", s, k - 1).c_str() : "", k < 39 ? tok("sample", s, k + 1).c_str() : "");
      for (int r = 0; r < 78; ++r, ++sd_rows) {
        const int c = r < 10 ? 0 : 1 + (r - 10) % 11;
        const long long tr = t - (r < 10 ? (9 - r) * 50'000LL : (r % 7) * 70'000LL);
        std::fprintf(sd, "%s{\"token\": \"%s\", \"sample_token\": \"%s\", \"ego_pose_token\": \"%s\", \"calibrated_sensor_token\": \"%s\", "
                         "\"filename\": \"%s/%s/n015-2018-07-24-11-22-45+0800__%s__%lld.pcd.bin\", \"fileformat\": \"pcd\", "
                         "\"timestamp\": %lld, \"is_key_frame\": %s, \"prev\": \"%s\", \"next\": \"%s\", \"width\": 0, \"height\": 0}\n",
                     sd_rows ? "," : "", tok("sd", sd_rows).c_str(), tok("sample", s, k).c_str(), tok("ego", sd_rows).c_str(),
                     tok("calib", s, c).c_str(), r == 9 ? "samples" : "sweeps", channels[c], channels[c], tr, tr,
                     r == 9 ? "true" : "false", sd_rows ? tok("sd", sd_rows - 1).c_str() : "", tok("sd", sd_rows + 1).c_str());
        std::fprintf(ego, "%s{\"token\": \"%s\", \"timestamp\": %lld, \"translation\": [%.3f, %.3f, 0.0], "
                          "\"rotation\": [0.9999, 0.0, 0.0, 0.0141]}\n",
                     sd_rows ? "," : "", tok("ego", sd_rows).c_str(), tr, 0.1 * static_cast<double>(sd_rows % 1000), 1.0 * static_cast<double>(s));
      }
      for (int b = 0; b < 35; ++b, ++ann_rows)
        std::fprintf(ann, "%s{\"token\": \"%s\", \"sample_token\": \"%s\", \"instance_token\": \"%s\", \"visibility_token\": \"4\", "
                          "\"attribute_tokens\": [\"%s\"], \"translation\": [%.3f, %.3f, 1.0], \"size\": [1.9, 4.5, 1.6], "
                          "\"rotation\": [1.0, 0.0, 0.0, 0.0], \"prev\": \"%s\", \"next\": \"%s\", \"num_lidar_pts\": 10, \"num_radar_pts\": 0}\n",
                     ann_rows ? "," : "", tok("ann", ann_rows).c_str(), tok("sample", s, k).c_str(), tok("inst", s, b).c_str(),
                     tok("attr", b % 2).c_str(), 10.0 + b, 2.0 * k, k ? tok("ann", ann_rows - 35).c_str() : "",
                     k < 39 ? tok("ann", ann_rows + 35).c_str() : "");
    }
    for (int b = 0; b < 35; ++b, ++inst_rows)
      std::fprintf(inst, "%s{\"token\": \"%s\", \"category_token\": \"%s\", \"nbr_annotations\": 40, \"first_annotation_token\": \"\", "
                         "\"last_annotation_token\": \"\"}\n",
                   inst_rows ? "," : "", tok("inst", s, b).c_str(), tok("cat", b % 23).c_str());
  }
  for (FILE* f : {calib, scene, sample, sd, ego, ann, inst}) std::fputs("]\n", f), std::fclose(f);
  FILE* cat = open("category");
  for (int c = 0; c < 23; ++c)
    std::fprintf(cat, "%s{\"token\": \"%s\", \"name\": \"category.%d\", \"description\": \"\"}\n", c ? "," : "", tok("cat", c).c_str(), c);
  std::fputs("]\n", cat), std::fclose(cat);
  FILE* attr = open("attribute");
  std::fprintf(attr, "{\"token\": \"%s\", \"name\": \"vehicle.moving\", \"description\": \"\"},\n", tok("attr", 0).c_str());
  std::fprintf(attr, "{\"token\": \"%s\", \"name\": \"vehicle.parked\", \"description\": \"\"}\n]\n", tok("attr", 1).c_str());
  std::fclose(attr);
}

long peak_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

int bench_nuscenes(const BenchArgs& a) {
  const std::filesystem::path root = a.dir;
  const int scenes = a.scenes;
  const auto tables = root / "v1.0-trainval";
  double write_seconds = 0;
  if (!std::filesystem::exists(tables / "sample_data.json")) {
    const auto t0 = Clock::now();
    const pid_t child = fork();  // the writer's memory stays out of the reader's peak
    if (child == 0) {
      try {
        write_trainval_tables(tables, scenes);
        _exit(0);
      } catch (const std::exception& e) {
        std::cerr << "flowcalib: error: " << e.what() << "\n";
        _exit(1);
      }
    }
    int status = 0;
    waitpid(child, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw Error("bench: writing the tables failed");
    write_seconds = since(t0);
  }
  // Through the plugin, as a run reads them.
  const PluginRegistry registry(PluginRegistry::default_search_path());
  const auto& plugin = registry.find(PluginKind::Dataset, names_library(a.source) ? std::filesystem::absolute(a.source).string() : a.source);
  ConfigNode section = ConfigNode::map({"bench nuscenes", 0});
  section.child("dataroot") = ConfigNode::scalar(root.string());
  section.child("version") = ConfigNode::scalar("v1.0-trainval");
  const auto t0 = Clock::now();
  const auto data = make_dataset(plugin, Params(plugin.params, section, "dataset"));
  const double seconds = since(t0);
  long sweeps = 0;
  for (const auto& s : data->scenes()) sweeps += static_cast<long>(s.sweeps.size());
  std::uintmax_t bytes = 0;
  for (const auto& e : std::filesystem::directory_iterator(tables)) bytes += e.file_size();
  emit({{"benchmark", "nuscenes_index"}, {"source", a.source}, {"threads", usable_cpus()}, {"scenes", data->scenes().size()}, {"lidar_sweeps", sweeps}, {"table_bytes", bytes},
        {"write_seconds", write_seconds}, {"load_seconds", seconds}, {"peak_rss_mib", static_cast<double>(peak_rss_kib()) / 1024.0}},
       a.out);
  return 0;
}

}  // namespace

void add_bench_command(CLI::App& app, Globals&) {
  auto a = std::make_shared<BenchArgs>();
  auto* bench = app.add_subcommand("bench", "the speed figures of docs/BENCHMARKS.md, as JSON");
  bench->require_subcommand(1);
  const auto common = [&](CLI::App* cmd) {
    cmd->add_option("--out", a->out, "also write the JSON to this file")->check(not_empty());
    return cmd;
  };
  auto* synth = common(bench->add_subcommand("synth", "ray-cast sweeps per second of the synthetic world"));
  synth->add_option("--sweeps", a->sweeps, "sweeps to cast")->capture_default_str();
  synth->add_option("--threads", a->threads, "threads (0: every usable core)")->capture_default_str();
  synth->callback([a] { bench_synth(*a); });
  auto* nuscenes = common(bench->add_subcommand("nuscenes", "index time and peak memory of the nuScenes reader on tables of "
                                                            "v1.0-trainval size (written once into --dir)"));
  nuscenes->add_option("--dir", a->dir, "where the tables are written")->capture_default_str();
  nuscenes->add_option("--scenes", a->scenes, "scenes of the tables")->capture_default_str();
  nuscenes->add_option("--source", a->source, "the dataset plugin that reads them, or its .so (to compare builds)")->capture_default_str();
  nuscenes->callback([a] { bench_nuscenes(*a); });
  auto* flow = common(bench->add_subcommand("flow", "accuracy and speed of the flow plugins on synthetic pairs"));
  flow->add_option("--plugins", a->plugins, "plugins or run labels, comma-separated")->capture_default_str();
  flow->add_option("--pairs", a->pairs, "pairs of sweeps")->capture_default_str();
  flow->add_option("--threads", a->threads, "threads (0: every usable core)")->capture_default_str();
  flow->add_option("--seed", a->seed, "the world's seed")->capture_default_str();
  flow->add_option("--nsfp", a->nsfp, "params added to every nsfp run, as YAML (\"patience: 30\")");
  flow->callback([a] { bench_flow(*a); });
  auto* train = common(bench->add_subcommand("train", "flowcalib_net's training time on N samples"));
  train->add_option("--samples", a->samples, "training samples")->capture_default_str();
  train->add_option("--threads", a->threads, "threads (0: every usable core)")->capture_default_str();
  train->add_option("--seed", a->seed, "the samples' seed")->capture_default_str();
  train->add_option("--params", a->params, "flowcalib_net's params, as YAML")->capture_default_str();
  train->callback([a] { bench_train(*a); });
}

}  // namespace flowcalib::cli
