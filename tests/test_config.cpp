#include <catch2/catch.hpp>

#include "flowcalib/config/config.hpp"
#include "flowcalib/config/params.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;

TEST_CASE("_base_ includes resolve relative to the including file, maps merge, lists replace") {
  const auto dir = test::temp_dir("config");
  std::filesystem::create_directories(dir / "sub" / "_base");
  test::write(dir / "sub" / "_base" / "common.yaml", "a: {x: 1, y: 2}\nlist: [1, 2, 3]\nkeep: yes\n");
  test::write(dir / "sub" / "exp.yaml", "_base_: _base/common.yaml\na: {y: 5, z: 6}\nlist: [9]\n");
  const auto root = load_config_file(dir / "sub" / "exp.yaml");
  CHECK(root.find_path("a.x")->value == "1");
  CHECK(root.find_path("a.y")->value == "5");
  CHECK(root.find_path("a.z")->value == "6");
  REQUIRE(root.find("list")->items.size() == 1);
  CHECK(root.find("list")->items[0].value == "9");
  CHECK(root.find("keep")->value == "yes");
  CHECK(root.find("_base_") == nullptr);
  CHECK(root.find_path("a.y")->origin.str() == (dir / "sub" / "exp.yaml").string() + ":2");
}

TEST_CASE("a _base_ the file system refuses is an Error naming the including line and its reason") {
  const auto dir = test::temp_dir("config_refused");
  std::filesystem::create_symlink("loop", dir / "loop");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {std::string(300, 'a'), "exp.yaml:2: _base_ file '" + (dir / std::string(300, 'a')).string() + "': File name too long"},
      {"loop/base.yaml", "exp.yaml:2: _base_ file '" + (dir / "loop/base.yaml").string() + "': Too many levels of symbolic links"},
      {"exp.yaml/base.yaml", "exp.yaml:2: _base_ file '" + (dir / "exp.yaml/base.yaml").string() + "' does not exist"}};
  for (const auto& [base, expected] : cases) {
    test::write(dir / "exp.yaml", "a: 1\n_base_: " + base + "\n");
    INFO(base);
    CHECK_THROWS_AS(load_config_file(dir / "exp.yaml"), Error);
    CHECK_THROWS_WITH(load_config_file(dir / "exp.yaml"), Catch::EndsWith(expected));
  }
  CHECK_THROWS_AS(load_config_file(dir / std::string(300, 'b')), Error);
  CHECK_THROWS_WITH(load_config_file(dir / std::string(300, 'b')), Catch::EndsWith(": File name too long"));
}

TEST_CASE("a module that names another plugin replaces the one it overrides, params and all") {
  ConfigNode root = parse_yaml("detector: {plugin: flowcalib_net, params: {head_width: 64}}", "f.yaml");
  root.merge(parse_yaml("detector: {plugin: flowcalib_net, params: {seed: 2}}", "variant"));
  CHECK(root.find_path("detector.params.head_width")->value == "64");
  CHECK(root.find_path("detector.params.seed")->value == "2");
  root.merge(parse_yaml("detector: {plugin: motion_geometry}", "variant"));
  CHECK(root.find_path("detector.plugin")->value == "motion_geometry");
  CHECK(root.find_path("detector.params") == nullptr);
}

TEST_CASE("a command-line override sets a path and its value is type-checked") {
  ConfigNode root = parse_yaml("flow: {plugin: icp, params: {max_iterations: 10}}", "f.yaml");
  apply_override(root, "flow.params.max_iterations=25");
  apply_override(root, "flow.params.new.deep=1.5");
  CHECK(root.find_path("flow.params.max_iterations")->value == "25");
  CHECK(root.find_path("flow.params.new.deep")->value == "1.5");
  CHECK_THROWS_WITH(apply_override(root, "novalue"), Catch::Contains("key.path=value"));

  const std::vector<ParamSpec> specs = {{"max_iterations", ParamType::Int, "40", "iterations", {}}};
  ConfigNode bad = parse_yaml("max_iterations: 10", "f.yaml");
  apply_override(bad, "max_iterations=lots");
  CHECK_THROWS_WITH(Params(specs, bad, "flow.params"),
                    Catch::Contains("--set max_iterations") && Catch::Contains("'lots' is not an integer"));
}

TEST_CASE("an override KEY=null takes a key out: an inherited variant, a setting back to its default") {
  const auto dir = test::temp_dir("config-null");
  test::write(dir / "base.yaml", std::string(test::kTinyExperiment) + "variants: {a: {}, b: {detector.params.observable_sigma_deg: 0.8}}\n");
  test::write(dir / "exp.yaml", "_base_: base.yaml\nname: derived\n");
  ConfigNode root = load_config_file(dir / "exp.yaml");
  apply_override(root, "variants.b=null");
  apply_override(root, "run.threads=~");
  CHECK(root.find_path("variants.b") == nullptr);
  CHECK(root.find_path("variants.a") != nullptr);
  CHECK(root.find_path("run.threads") == nullptr);
  CHECK_THROWS_WITH(check_override_target(root, "variants.c=null"), Catch::Contains("--set variants.c=null: there is no such key to take out"));
  const auto typo = test::run_flowcalib("validate " + (dir / "exp.yaml").string() + " --set variants.c=null");
  CHECK(typo.status == 1);
  CHECK_THAT(typo.output, Catch::Contains("--set variants.c=null: there is no such key to take out"));
  const auto v = test::run_flowcalib("validate " + (dir / "exp.yaml").string() + " --set variants.b=null");
  INFO(v.output);
  CHECK(v.status == 0);
  CHECK_THAT(v.output, Catch::Contains("1 variant(s): a"));
}

TEST_CASE("malformed YAML is reported with its file and line") {
  const auto dir = test::temp_dir("config");
  test::write(dir / "bad.yaml", "a: 1\nb: [1, 2\nc: 3\n");
  try {
    load_config_file(dir / "bad.yaml");
    FAIL("no error");
  } catch (const Error& e) {
    const std::string what = e.what();
    CHECK_THAT(what, Catch::Contains("bad.yaml:") && Catch::Contains("malformed YAML"));
    CHECK(what.find('\n') == std::string::npos);
  }
}

TEST_CASE("Params fill defaults, check types and suggest the closest key") {
  const std::vector<ParamSpec> specs = {
      {"voxel", ParamType::Double, "0.3", "voxel size", {}},
      {"enabled", ParamType::Bool, "true", "on or off", {}},
      {"mode", ParamType::String, "fast", "mode", {"fast", "exact"}},
      {"mix", ParamType::DoubleList, "[1, 2]", "weights", {}},
  };
  const Params p(specs, parse_yaml("voxel: 0.5", "f.yaml"), "preprocessing");
  CHECK(p.get_double("voxel") == 0.5);
  CHECK(p.get_bool("enabled"));
  CHECK(p.get_string("mode") == "fast");
  CHECK(p.get_doubles("mix") == std::vector<double>{1, 2});
  CHECK_THROWS_WITH(Params(specs, parse_yaml("voxle: 0.5", "f.yaml"), "preprocessing"),
                    Catch::Contains("f.yaml:1") && Catch::Contains("unknown key 'preprocessing.voxle'") &&
                        Catch::Contains("did you mean 'preprocessing.voxel'"));
  CHECK_THROWS_WITH(Params(specs, parse_yaml("enabled: maybe", "f.yaml"), "pre"), Catch::Contains("is not true or false"));
  CHECK_THROWS_WITH(Params(specs, parse_yaml("mode: slow", "f.yaml"), "pre"), Catch::Contains("not one of: fast, exact"));
  CHECK_THROWS_WITH(Params(specs, parse_yaml("mix: 3", "f.yaml"), "pre"), Catch::Contains("expected a list"));
  CHECK_THROWS_WITH(Params(specs, parse_yaml("voxel: .nan", "f.yaml"), "pre"), Catch::Contains("is not a number"));
}

TEST_CASE("closest_match finds the nearest spelling") {
  CHECK(closest_match("detecter", {"dataset", "detector", "features"}) == "detector");
  CHECK(closest_match("x", {}).empty());
}

// Issue 31: eleven levels of ten aliases each ("billion laughs") took validate to 5 GB.
TEST_CASE("YAML whose aliases expand past a million values is refused at once") {
  std::string text = "l0: &l0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int level = 1; level <= 10; ++level) {
    text += "l" + std::to_string(level) + ": &l" + std::to_string(level) + " [";
    for (int k = 0; k < 10; ++k) text += (k ? ", *l" : "*l") + std::to_string(level - 1);
    text += "]\n";
  }
  CHECK_THROWS_WITH(parse_yaml(text, "bomb.yaml"), Catch::Contains("bomb.yaml: more than 1000000 values or 64 MB once its aliases are expanded"));
  std::string wide = "a: &a " + std::string(1 << 20, 'x') + "\nb: [*a";  // a megabyte, seventy times
  for (int i = 0; i < 70; ++i) wide += ", *a";
  CHECK_THROWS_WITH(parse_yaml(wide + "]\n", "wide.yaml"), Catch::Contains("wide.yaml: more than"));
  CHECK(parse_yaml("a: &a {x: 1}\nb: *a\n", "ok.yaml").find("b")->find("x")->value == "1");  // aliases themselves are fine
}
