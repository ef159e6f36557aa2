#pragma once
// The three plugin kinds (DESIGN.md section 4) and the descriptor a plugin library exports.
#include <boost/dll/alias.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flowcalib/params.hpp"
#include "flowcalib/types.hpp"

namespace flowcalib {

// Bump when any type below or in types.hpp changes layout.
inline constexpr int kPluginAbiVersion = 1;

enum class PluginKind { Flow, Features, Detector };
const char* to_string(PluginKind kind);

struct PairFlow {
  Matrix3X flow;                               // one vector per source point, source -> target
  std::optional<Eigen::Isometry3d> transform;  // set by rigid estimators: flow = T x - x
  int iterations = 0;
};

struct FlowHint {
  // A guess of the motion source -> target (e.g. the previous step's), when there is one.
  std::optional<Eigen::Isometry3d> initial_motion;
};

// Scene flow between two clouds. Core chains it over a sample's frames (flow_chain.hpp).
class FlowEstimator {
 public:
  virtual ~FlowEstimator() = default;
  virtual PairFlow estimate(const Matrix3X& source, const Matrix3X& target, const FlowHint& hint) = 0;
};

// One named feature block per sample (the block is named after the plugin).
class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  [[nodiscard]] virtual Eigen::MatrixXf extract(const FlowField& flow) const = 0;
};

// Decides, per sample, whether the LiDAR is misaligned and on which axes.
class Detector {
 public:
  virtual ~Detector() = default;
  // Fits whatever the detector learns on the training split (truths parallel to samples).
  virtual void fit(const std::vector<const DetectorSample*>& samples, const std::vector<SampleTruth>& truths) = 0;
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
};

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
