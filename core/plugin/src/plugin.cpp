#include "flowcalib/plugin/plugin.hpp"

#include "flowcalib/util/error.hpp"

namespace flowcalib {

const char* to_string(PluginKind kind) {
  switch (kind) {
    case PluginKind::Flow: return "flow";
    case PluginKind::Features: return "features";
    case PluginKind::Detector: return "detector";
    case PluginKind::Dataset: return "dataset";
  }
  return "?";
}

void check_pair(const std::string& plugin, const Matrix3X& source, const Matrix3X& target, int min_points) {
  if (source.cols() < min_points || target.cols() < min_points)
    throw Error(plugin + ": needs at least " + std::to_string(min_points) + " points in each cloud, got " +
                std::to_string(source.cols()) + " and " + std::to_string(target.cols()));
  if (!source.allFinite() || !target.allFinite()) throw Error(plugin + ": non-finite point coordinates");
}

}  // namespace flowcalib
