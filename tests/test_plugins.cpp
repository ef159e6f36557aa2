#include <catch2/catch.hpp>

#include "flowcalib/plugin/library_identity.hpp"
#include "flowcalib/plugin/registry.hpp"
#include "flowcalib/util/error.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;
namespace fs = std::filesystem;

namespace {
fs::path drop_in(const std::string& library, const std::string& folder) {
  const auto dir = test::temp_dir(folder);
  fs::copy_file(fs::path(FLOWCALIB_TEST_PLUGIN_DIR) / library, dir / library);
  return dir;
}
}  // namespace

TEST_CASE("the shipped plugins load from shared libraries in the build's plugin folder") {
  const PluginRegistry registry({FLOWCALIB_PLUGIN_DIR});
  CHECK(registry.find(PluginKind::Flow, "icp").description.find("ICP") != std::string::npos);
  CHECK(registry.find(PluginKind::Features, "geometric").kind == PluginKind::Features);
  const auto& detector = registry.find(PluginKind::Detector, "motion_geometry");
  CHECK(registry.library_of(detector).filename() == "flowcalib_motion_geometry.so");
  CHECK_FALSE(detector.params.empty());
  for (const auto* name : {"synthetic", "nuscenes", "kitti_odometry", "logs", "point_folder"})
    CHECK(registry.find(PluginKind::Dataset, name).make_dataset);
  CHECK(registry.problems().empty());
}

TEST_CASE("a dataset plugin makes its scenes from the dataset section, and checks its options") {
  const PluginRegistry registry({FLOWCALIB_PLUGIN_DIR});
  const auto& d = registry.find(PluginKind::Dataset, "synthetic");
  ConfigNode section = ConfigNode::map();
  section.child("train_scenes") = ConfigNode::scalar("2");
  section.child("test_scenes") = ConfigNode::scalar("1");
  section.child("seconds") = ConfigNode::scalar("2");
  const auto data = make_dataset(d, Params(d.params, section, "dataset"));
  REQUIRE(data->scenes().size() == 3);
  CHECK(data->scenes()[2].split == "test");
  CHECK(data->load_sweep(0, 0).size() > 1000);
  section.child("seconds") = ConfigNode::scalar("0.5");
  CHECK_THROWS_WITH(make_dataset(d, Params(d.params, section, "dataset")),
                    "plugin 'synthetic': dataset.seconds: 0.5 is below 1 s, too short for a keyframe interval");
}

TEST_CASE("a plugin dropped into a folder of the user's is loaded by name and works") {
  const auto dir = drop_in("flowcalib_test_zero_flow.so", "dropin");
  const PluginRegistry registry({FLOWCALIB_PLUGIN_DIR, dir});
  const auto& d = registry.find(PluginKind::Flow, "test_zero_flow");
  CHECK(registry.library_of(d) == fs::weakly_canonical(dir / "flowcalib_test_zero_flow.so"));
  const Params params(d.params, ConfigNode(), "flow.params");
  auto flow = make_flow(d, params);
  const Matrix3X pts = Matrix3X::Random(3, 10);
  CHECK(flow->estimate(pts, pts, {}).flow.isZero());
}

TEST_CASE("an unknown plugin name lists the plugins that exist") {
  const PluginRegistry registry({FLOWCALIB_PLUGIN_DIR});
  CHECK_THROWS_WITH(registry.find(PluginKind::Flow, "nsfp_typo"),
                    Catch::Contains("unknown flow plugin 'nsfp_typo'") && Catch::Contains("available: ceres_rigid, icp, nsfp"));
}

TEST_CASE("a plugin folder that does not exist is an error naming it") {
  CHECK_THROWS_WITH(PluginRegistry({"/no/such/plugin/folder"}), Catch::Contains("'/no/such/plugin/folder' does not exist"));
}

TEST_CASE("a library that is not a plugin, or of another ABI, is a clear error naming the file") {
  const auto dir = drop_in("flowcalib_not_a_plugin.so", "notplugin");
  CHECK_THROWS_WITH(PluginRegistry::load_library(dir / "flowcalib_not_a_plugin.so"),
                    Catch::Contains("flowcalib_not_a_plugin.so: not a FlowCalib plugin"));
  const PluginRegistry scanned({dir});
  REQUIRE(scanned.problems().size() == 1);
  CHECK_THROWS_WITH(scanned.find(PluginKind::Flow, "anything"), Catch::Contains("not a FlowCalib plugin"));

  const auto abi = drop_in("flowcalib_test_wrong_abi.so", "abi");
  CHECK_THROWS_WITH(PluginRegistry::load_library(abi / "flowcalib_test_wrong_abi.so"),
                    Catch::Contains("flowcalib_test_wrong_abi.so: plugin ABI version " + std::to_string(kPluginAbiVersion + 100)) &&
                        Catch::Contains("needs " + std::to_string(kPluginAbiVersion)));
}

TEST_CASE("a plugin whose factory throws is reported with its name") {
  const auto dir = drop_in("flowcalib_test_throwing.so", "throwing");
  const PluginRegistry registry({dir});
  const auto& d = registry.find(PluginKind::Detector, "test_throwing");
  CHECK_THROWS_WITH(make_detector(d, Params(d.params, ConfigNode(), "detector.params")),
                    Catch::Contains("plugin 'test_throwing' failed to start: out of coffee"));
}

TEST_CASE("a library's identity is its build-id, wherever it lies, a file without one is keyed on its bytes") {
  const fs::path core = fs::path(FLOWCALIB_BUILD_DIR) / "lib" / "libflowcalib_util.so";
  const auto id = library_identity(core);
  REQUIRE(id.rfind("build-id:", 0) == 0);
  CHECK(id.size() == std::string("build-id:").size() + 40);  // GNU ld's default: a SHA-1
  CHECK(id.find_first_not_of("0123456789abcdef", 9) == std::string::npos);
  const auto dir = test::temp_dir("identity");
  fs::copy_file(core, dir / "copy.so");
  CHECK(library_identity(dir / "copy.so") == id);
  test::write(dir / "script.so", "not an ELF file");
  const auto content = library_identity(dir / "script.so");
  CHECK(content.rfind("content:", 0) == 0);
  test::write(dir / "script.so", "not an ELF file either");
  CHECK(library_identity(dir / "script.so") != content);
  CHECK_THROWS_WITH(library_identity(dir / "none.so"), Catch::Contains("none.so: cannot read the library"));
}
