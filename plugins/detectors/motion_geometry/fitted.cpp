#include "fitted.hpp"

#include "flowcalib/config/params.hpp"
#include "flowcalib/nn/nn.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib::motion_geometry {
namespace {

constexpr const char* kKind = "motion_geometry";
constexpr int kVersion = 2;
constexpr const char* kAxisNames[3] = {"roll", "pitch", "yaw"};
constexpr const char* kThresholdNames[4] = {"roll", "pitch", "yaw", "global"};

}  // namespace

void save_fitted(const std::filesystem::path& file, const Fitted& f) {
  ConfigNode h = ConfigNode::map();
  for (int c = 0; c < 3; ++c) {
    auto& cue = h.child("noise").child(kCueNames[c]);
    cue.child("used") = ConfigNode::scalar(f.use_cue[static_cast<std::size_t>(c)] ? "true" : "false");
    for (int a = 0; a < 3; ++a) {
      const auto& n = f.noise[c][a];
      auto& axis = cue.child(kAxisNames[a]);
      axis.child("fitted") = ConfigNode::scalar(n.fitted ? "true" : "false");
      axis.child("bias") = ConfigNode::scalar(param_text(n.bias));
      axis.child("s") = ConfigNode::scalar(param_text(n.s));
      axis.child("floor") = ConfigNode::scalar(param_text(n.floor));
    }
  }
  for (std::size_t k = 0; k < 4; ++k) {
    h.child("thresholds").child(kThresholdNames[k]) = ConfigNode::scalar(param_text(f.thresholds[k]));
    h.child("platt").child(kThresholdNames[k]).child("a") = ConfigNode::scalar(param_text(f.platt[k].a));
    h.child("platt").child(kThresholdNames[k]).child("b") = ConfigNode::scalar(param_text(f.platt[k].b));
  }
  for (std::size_t a = 0; a < 3; ++a) h.child("sigma_scale").child(kAxisNames[a]) = ConfigNode::scalar(param_text(f.sigma_scale[a]));
  nn::save_model(file, {kKind, kVersion, h.to_yaml(), {}});
}

Fitted load_fitted(const std::filesystem::path& file) {
  const auto m = nn::load_model(file, kKind, kVersion);
  const ConfigNode h = parse_yaml(m.header, file.string());
  const auto value = [&](const std::string& path) -> const std::string& {
    const auto* n = h.find_path(path);
    if (!n || n->kind != ConfigNode::Kind::Scalar) throw Error(file.string() + ": the model's header has no '" + path + "'");
    return n->value;
  };
  const auto number = [&](const std::string& path) {
    try {
      std::size_t used = 0;
      const double v = std::stod(value(path), &used);
      if (used == value(path).size()) return v;
    } catch (const std::exception&) {
    }
    throw Error(file.string() + ": " + path + " '" + value(path) + "' is not a number");
  };
  // A number of the header within what a fitted model can hold (the fit's own grids lie well inside).
  const auto within = [&](const std::string& path, double low, double high, bool low_open) {
    const double v = number(path);
    if (!(low_open ? v > low : v >= low) || !(v <= high))
      throw Error(file.string() + ": " + path + " '" + value(path) + "' is not within " + param_text(low) + (low_open ? " (open)" : "") +
                  " and " + param_text(high));
    return v;
  };
  const auto flag = [&](const std::string& path) {
    if (value(path) != "true" && value(path) != "false") throw Error(file.string() + ": " + path + " '" + value(path) + "' is not true or false");
    return value(path) == "true";
  };
  Fitted f;
  for (int c = 0; c < 3; ++c) {
    const std::string cue = std::string("noise.") + kCueNames[c] + ".";
    f.use_cue[static_cast<std::size_t>(c)] = flag(cue + "used");
    for (int a = 0; a < 3; ++a) {
      const std::string axis = cue + kAxisNames[a] + ".";
      auto& n = f.noise[c][a];
      n.fitted = flag(axis + "fitted");
      n.bias = within(axis + "bias", -90, 90, false), n.s = within(axis + "s", 0, 1e3, true), n.floor = within(axis + "floor", 0, 90, false);
    }
  }
  for (std::size_t k = 0; k < 4; ++k) {
    f.thresholds[k] = within(std::string("thresholds.") + kThresholdNames[k], 0, 1, false);
    const auto platt = std::string("platt.") + kThresholdNames[k];
    f.platt[k] = {within(platt + ".a", -1e6, 1e6, false), within(platt + ".b", -1e6, 1e6, false)};
  }
  for (std::size_t a = 0; a < 3; ++a) f.sigma_scale[a] = within(std::string("sigma_scale.") + kAxisNames[a], 0, 1e3, true);
  return f;
}

}  // namespace flowcalib::motion_geometry
