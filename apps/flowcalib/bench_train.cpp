// `flowcalib bench train`: the time flowcalib_net takes to train on N samples (the issue's
// target: 5000 samples within 5 minutes on 2 cores). The samples are exact flows of static
// points seen by a sensor with injected angles (perceived_sample.hpp), with the features
// the pipeline gives the network: `geometric` and `flow_points` at their defaults.
#include <cstdio>
#include <thread>

#include "bench_args.hpp"
#include "flowcalib/pipeline/injection.hpp"
#include "flowcalib/plugin/registry.hpp"
#include "flowcalib/util/scratch_dir.hpp"
#include "flowcalib/util/thread_pool.hpp"
#include "perceived_sample.hpp"

namespace flowcalib::cli {

int bench_train(const BenchArgs& a) {
  const int samples = a.samples;
  int threads = a.threads;
  threads = threads_or_usable(threads);
  if (samples < 20) throw Error("--samples: at least 20");
  const PluginRegistry registry(PluginRegistry::default_search_path());
  const auto plugin = [&](PluginKind kind, const std::string& name, const std::string& params) {
    const auto& d = registry.find(kind, name);
    return std::pair{&d, Params(d.params, parse_yaml(params, "bench"), name)};
  };
  const auto [geometric_d, geometric_p] = plugin(PluginKind::Features, "geometric", "{}");
  const auto [points_d, points_p] = plugin(PluginKind::Features, "flow_points", "{}");
  const auto [net_d, net_p] = plugin(PluginKind::Detector, "flowcalib_net", a.params);
  const auto geometric = make_features(*geometric_d, geometric_p);
  const auto points = make_features(*points_d, points_p);
  Rng rng(mix(static_cast<std::uint64_t>(a.seed)));
  std::vector<DetectorSample> data;
  std::vector<SampleTruth> truths;
  const InjectionOptions injection;
  for (int i = 0; i < samples + samples / 5; ++i) {
    truths.push_back(draw_injection(injection, rng));
    data.push_back(perceived_sample(truths.back(), rng.uniform(-2.0, 2.0), rng, false));
    data.back().id = "scene-" + std::to_string(i / 20) + "/" + std::to_string(i);
    data.back().features["geometric"] = geometric->extract(data.back());
    data.back().features["flow_points"] = points->extract(data.back());
  }
  FitContext context;
  for (std::size_t i = 0; i < data.size(); ++i) {
    auto& set = static_cast<int>(i) < samples ? context.train : context.validation;
    set.samples.push_back(&data[i]);
    set.truths.push_back(truths[i]);
  }
  context.threads = threads;
  const ScratchDir scratch("flowcalib-bench-train");  // the trained model is not kept
  context.output_dir = scratch.path();
  int epochs = 0;
  context.log = [&](const std::string& line) {
    std::cerr << line << "\n";
    if (line.find(" epochs, best") != std::string::npos) epochs = std::stoi(line.substr(line.find(':') + 2));
  };
  const auto detector = make_detector(*net_d, net_p);
  const auto t0 = Clock::now();
  detector->fit(context);
  const double seconds = since(t0);
  emit({{"benchmark", "train"}, {"detector", "flowcalib_net"}, {"train_samples", samples},
        {"validation_samples", context.validation.samples.size()},
        {"points_per_sample", data[0].features["flow_points"].rows()}, {"threads", threads}, {"epochs", epochs},
        {"fit_seconds", seconds}, {"seconds_per_epoch", epochs > 0 ? seconds / epochs : 0.0}, {"target_seconds", 300}},
       a.out);
  return 0;
}

}  // namespace flowcalib::cli
