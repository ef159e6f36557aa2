#pragma once
// The four plugin kinds (README: writing a plugin) and the descriptor a plugin library exports.
#include <boost/dll/alias.hpp>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flowcalib/config/params.hpp"
#include "flowcalib/data/dataset.hpp"
#include "flowcalib/geometry/types.hpp"

namespace flowcalib {

// Bump when any type below or in types.hpp or dataset.hpp changes layout.
inline constexpr int kPluginAbiVersion = 8;  // 8: PluginDescriptor::identity

enum class PluginKind { Flow, Features, Detector, Dataset };
const char* to_string(PluginKind kind);

// Scene flow between two clouds. Core chains it over a sample's frames (flow_chain.hpp).
class FlowEstimator {
 public:
  virtual ~FlowEstimator() = default;
  virtual PairFlow estimate(const Matrix3X& source, const Matrix3X& target, const FlowHint& hint) = 0;
};

// What every flow estimator checks first: at least `min_points` points in each cloud and
// finite coordinates; an Error starting with `plugin` otherwise.
void check_pair(const std::string& plugin, const Matrix3X& source, const Matrix3X& target, int min_points);

// One named feature block per sample (the block is named after the plugin), from the
// sample's flow and ground planes (its `features` are not filled yet).
class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  [[nodiscard]] virtual Eigen::MatrixXf extract(const DetectorSample& sample) const = 0;
};

// Samples with what was injected into each (truths parallel to samples).
struct LabelledSamples {
  std::vector<const DetectorSample*> samples;
  std::vector<SampleTruth> truths;
};

struct FitContext {
  LabelledSamples train, validation;    // the dataset's train and val splits (val may be empty)
  std::filesystem::path output_dir;     // the variant's run folder: where to keep a trained model
  int threads = 1;                      // run.threads, resolved
  std::function<void(const std::string&)> log = [](const std::string&) {};
};

// Decides, per sample, whether the LiDAR is misaligned and on which axes.
class Detector {
 public:
  virtual ~Detector() = default;
  // The feature plugins the detector reads (by name), checked before a run starts.
  [[nodiscard]] virtual std::vector<std::string> required_features() const { return {}; }
  // Whether fit() or predict() read DetectorSample::flow. A run keeps every sample's flow in
  // memory only for detectors that do (about 0.7 MB a sample); say false when the features,
  // ground planes and axes are all yours reads.
  [[nodiscard]] virtual bool reads_flow() const { return true; }
  // Whether predictions carry angle estimates with sigmas where `observable` is set. The
  // drive stage (drive_monitor.hpp) fuses those; it accumulates the p_axis of the others.
  [[nodiscard]] virtual bool estimates_angles() const { return false; }
  // Fits whatever the detector learns.
  virtual void fit(const FitContext& context) = 0;
  [[nodiscard]] virtual Prediction predict(const DetectorSample& sample) const = 0;
};

struct PluginDescriptor {
  int abi_version = kPluginAbiVersion;
  PluginKind kind = PluginKind::Flow;
  std::string name;
  std::string description;
  std::vector<ParamSpec> params;
  // Exactly the one of the plugin's kind is set.
  std::function<std::unique_ptr<FlowEstimator>(const Params&)> make_flow;
  std::function<std::unique_ptr<FeatureExtractor>(const Params&)> make_features;
  std::function<std::unique_ptr<Detector>(const Params&)> make_detector;
  // A dataset plugin's params are the keys of the experiment's `dataset` section besides
  // `source` (its name); it reads every scene before it returns (dataset.hpp).
  std::function<std::unique_ptr<Dataset>(const Params&)> make_dataset;
  // What else decides a flow or feature plugin's output beside its library and params (the
  // source of a Python module, say), as text for the cache key; unset: nothing.
  std::function<std::string(const Params&)> identity;
};

// The descriptor of a dataset plugin whose factory reads its options from `params`.
inline PluginDescriptor dataset_descriptor(std::string name, std::string description, std::vector<ParamSpec> params,
                                           std::function<std::unique_ptr<Dataset>(const Params&)> make) {
  PluginDescriptor d;
  d.kind = PluginKind::Dataset;
  d.name = std::move(name);
  d.description = std::move(description);
  d.params = std::move(params);
  d.make_dataset = std::move(make);
  return d;
}

}  // namespace flowcalib

// Exports a plugin's descriptor; `make_descriptor` is a function returning a
// PluginDescriptor. Use once per plugin library, at namespace scope.
#define FLOWCALIB_PLUGIN(make_descriptor)                                          \
  namespace flowcalib_plugin_exports {                                             \
  int abi_version() { return ::flowcalib::kPluginAbiVersion; }                     \
  const ::flowcalib::PluginDescriptor& descriptor() {                              \
    static const ::flowcalib::PluginDescriptor d = make_descriptor();              \
    return d;                                                                      \
  }                                                                                \
  }                                                                                \
  BOOST_DLL_ALIAS(flowcalib_plugin_exports::abi_version, flowcalib_plugin_abi)     \
  BOOST_DLL_ALIAS(flowcalib_plugin_exports::descriptor, flowcalib_plugin_descriptor)
