// What a run tells about itself and how a user reaches it (issue 17): JSON and LaTeX
// escaped, long-form tables, provenance, the command line's help and exit codes, experiments
// from standard input, sweeps, comparisons that warn, plots as valid images.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cstring>

#include "flowcalib/eval/metrics.hpp"
#include "flowcalib/pipeline/experiment.hpp"
#include "flowcalib/plot/plots.hpp"
#include "flowcalib/runner/build_info.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

const std::string& kRun = test::kTinyExperiment;
fs::path experiment(const std::string& text) { return test::experiment_file(text); }

// Width and height of a PNG from its IHDR chunk; {0, 0} if the file is not a PNG.
std::pair<unsigned, unsigned> png_size(const fs::path& file) {
  const auto bytes = test::read(file);
  if (bytes.size() < 24 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || bytes.compare(12, 4, "IHDR") != 0) return {0, 0};
  const auto be32 = [&](std::size_t at) {
    unsigned v = 0;
    for (std::size_t i = 0; i < 4; ++i) v = v << 8 | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  return {be32(16), be32(20)};
}

}  // namespace

TEST_CASE("metrics JSON writes NaN as null and LaTeX escapes every special character") {
  Metrics m;
  m.auc = std::nan("");
  m.axes.push_back({"roll", 1, 0, 1, 0, std::nan(""), std::nan("")});
  const auto json = Json::parse(metrics_json(m).dump());
  CHECK(json["roc_auc"].is_null());
  CHECK(json["axes"][0]["angle_mae_deg"].is_null());
  CHECK(json["axes"][0]["axis"] == "roll");
  CHECK(latex_escape(R"(a_b 5% & #1 $x$ {y} ^ ~ \)") ==
        R"(a\_b 5\% \& \#1 \$x\$ \{y\} \textasciicircum{} \textasciitilde{} \textbackslash{})");
  const auto csv = to_long_csv({{"say \"hi\", there", {{"axes", "roll", "roc_auc", 0.5, NAN, NAN}}}});
  CHECK(csv == "variant,table,category,metric,value,ci95_low,ci95_high\n\"say \"\"hi\"\", there\",axes,roll,roc_auc,0.5,,\n");
}

TEST_CASE("a run records its provenance in metrics.json and log.txt, and the cache's share") {
  const auto file = experiment(kRun);
  const auto out = file.parent_path() / "run";
  REQUIRE(test::run_flowcalib("run " + file.string() + " --out " + out.string()).status == 0);
  const auto p = Json::parse(test::read(out / "default" / "metrics.json"))["provenance"];
  CHECK(p["flowcalib_version"] == build_info().version);
  CHECK(p["commit"] == build_info().commit);
  CHECK_THAT(p["command_line"].get<std::string>(), Catch::Contains(" run " + file.string() + " --out " + out.string()));
  CHECK_FALSE(p["host"].get<std::string>().empty());
  CHECK(p["started"].get<std::string>().size() == 20);  // 2026-12-17T08:01:02Z
  CHECK(p["threads"] == 2);
  CHECK(p["dataset"]["source"] == "synthetic");
  CHECK(p["dataset"]["splits"]["train"]["scenes"] == 2);
  CHECK(p["dataset"]["splits"]["test"]["names"] == Json::array({"synthetic-2"}));
  CHECK(p["cache"]["hit_rate"] == 0.0);
  CHECK(p["config"]["flow.plugin"] == "icp");
  CHECK_THAT(test::read(out / "log.txt"), Catch::StartsWith("flowcalib " + build_info().describe()) &&
                                            Catch::Contains("split train: 2 scenes: synthetic-0, synthetic-1\n") &&
                                            Catch::Contains("0 of 12 samples from the cache (hit rate 0.0 %)") &&
                                            Catch::Contains("done in ") && Catch::Contains(" (ended 20"));
  REQUIRE(test::run_flowcalib("run " + file.string() + " --out " + out.string()).status == 0);
  CHECK(Json::parse(test::read(out / "default" / "metrics.json"))["provenance"]["cache"]["hit_rate"] == 1.0);
  CHECK_THAT(test::read(out / "log.txt"), Catch::Contains("12 of 12 samples from the cache (hit rate 100.0 %)"));
  // The long-form tables, per variant and for the run.
  const auto long_csv = test::read(out / "tables_long.csv");
  CHECK_THAT(long_csv, Catch::StartsWith("variant,table,category,metric,value,ci95_low,ci95_high\ndefault,severity,aligned,correct,"));
  CHECK_THAT(long_csv, Catch::Contains("default,axes,yaw,roc_auc,"));
}

TEST_CASE("every command answers --help with its options and exit 0, --version names the commit") {
  for (const auto* command : {"run", "validate", "status", "slurm", "detect", "synth", "compare", "plot", "flow", "picture",
                              "bench", "bench synth", "bench nuscenes", "bench flow", "bench train", "sections", "plugins",
                              "plugins describe"}) {
    const auto c = test::run_flowcalib(std::string(command) + " --help");
    INFO(command << "\n" << c.output);
    CHECK(c.status == 0);
    CHECK_THAT(c.output, Catch::Contains("Usage: flowcalib " + std::string(command)) && Catch::Contains("-h,--help"));
  }
  const auto version = test::run_flowcalib("--version");
  CHECK(version.status == 0);
  CHECK(version.output == "flowcalib " + build_info().describe() + "\n");
  const auto typo = test::run_flowcalib("runn x.yaml");
  CHECK(typo.status == 2);
  CHECK_THAT(typo.output, Catch::Contains("unknown command 'runn'; did you mean 'run'?"));
  const auto missing = test::run_flowcalib("run");
  CHECK(missing.status == 2);
  CHECK_THAT(missing.output, Catch::Contains("FILE is required"));
}

TEST_CASE("quiet (-q) keeps stderr to warnings, verbose (-v) adds what was loaded, and - reads the experiment from standard input") {
  const auto file = experiment(kRun);
  const auto dir = file.parent_path();
  const auto quiet = test::run_flowcalib("-q run " + file.string() + " --out " + (dir / "q").string());
  CHECK(quiet.status == 0);
  CHECK_THAT(quiet.output, Catch::StartsWith("## Variant default") && !Catch::Contains("computing"));  // the tables alone
  CHECK_THAT(test::read(dir / "q" / "log.txt"), Catch::Contains("computing 12 samples"));  // the log has every line
  const auto verbose = test::run_flowcalib("run " + file.string() + " -v --out " + (dir / "q").string());
  CHECK_THAT(verbose.output, Catch::Contains("variant default: flow ") && Catch::Contains("flowcalib_icp.so"));
  const auto piped = test::run_flowcalib("run - --out " + (dir / "stdin").string(), "cat " + file.string() + " |");
  INFO(piped.output);
  CHECK(piped.status == 0);
  CHECK(test::read(dir / "stdin" / "default" / "predictions.csv") == test::read(dir / "q" / "default" / "predictions.csv"));
  const auto bad = test::run_flowcalib("validate -", "printf 'name: x\\nflow: {plugin: icp\\n' |");
  CHECK(bad.status == 1);
  CHECK_THAT(bad.output, Catch::Contains("<stdin>:3: malformed YAML"));
}

TEST_CASE("sweeps (--sweep) expand a grid of variants named after their values") {
  Json names;
  const auto file = experiment(kRun);
  const auto c = test::run_flowcalib("validate " + file.string() + " --sweep sample.frames=2,3 --sweep 'detector.params.observable_sigma_deg=0.8,1.2'");
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK_THAT(c.output, Catch::Contains("4 variant(s): frames=2_observable_sigma_deg=0.8 frames=2_observable_sigma_deg=1.2 "
                                       "frames=3_observable_sigma_deg=0.8 frames=3_observable_sigma_deg=1.2"));
  std::vector<std::pair<std::string, ConfigNode>> base = {{"a", parse_yaml(kRun, "x")}};
  const auto grid = sweep_grid(base, {"flow.params.max_iterations=5,6", "features=[{plugin: motion_cues}, {plugin: geometric}]"});
  REQUIRE(grid.size() == 2);  // the second sweep has one value: commas inside brackets do not split
  CHECK(grid[1].first == "a_max_iterations=6_features=[{plugin: motion_cues}, {plugin: geometric}]");
  CHECK(grid[1].second.find_path("flow.params.max_iterations")->value == "6");
  CHECK_THROWS_WITH(sweep_grid(base, {"sample.frames"}), Catch::Contains("--sweep 'sample.frames': expected key.path=value"));
  CHECK_THROWS_WITH(sweep_grid(base, {"sample.frames=2,"}), Catch::Contains("an empty value"));
  const auto typo = test::run_flowcalib("validate " + file.string() + " --sweep sample.framez=2,3");
  CHECK(typo.status == 1);
  CHECK_THAT(typo.output, Catch::Contains("--sweep sample.framez") && Catch::Contains("did you mean 'sample.frames'"));
}

TEST_CASE("compare warns when its columns come from different datasets or protocols, and --diff lists the keys") {
  const auto file = experiment(kRun);
  const auto dir = file.parent_path();
  REQUIRE(test::run_flowcalib("-q run " + file.string() + " --out " + (dir / "a").string()).status == 0);
  REQUIRE(test::run_flowcalib("-q run " + file.string() + " --set dataset.seed=5 --out " + (dir / "b").string()).status == 0);
  const auto same = test::run_flowcalib("compare " + (dir / "a").string() + " " + (dir / "a").string());
  CHECK_THAT(same.output, !Catch::Contains("warning"));
  // Which figures a run draws is no part of its protocol.
  REQUIRE(test::run_flowcalib("-q run " + file.string() + " --set 'evaluation.plots=[pdf]' --out " + (dir / "pdf").string()).status == 0);
  const auto figures = test::run_flowcalib("compare " + (dir / "a").string() + " " + (dir / "pdf").string());
  CHECK_THAT(figures.output, !Catch::Contains("warning"));
  const auto c = test::run_flowcalib("compare " + (dir / "a").string() + " " + (dir / "b").string() + " --diff --out " + (dir / "cmp").string());
  INFO(c.output);
  CHECK(c.status == 0);
  CHECK_THAT(c.output, Catch::Contains("compare: warning: the columns come from different datasets (they differ in dataset.seed)"));
  CHECK_THAT(c.output, Catch::Contains("| dataset.seed | 1 | 5 |"));
  CHECK(fs::exists(dir / "cmp" / "comparison_long.csv"));
}

TEST_CASE("plots: the four figures as PNG of their size, SVG and PDF, evaluation.plots chooses or turns them off") {
  const auto file = experiment(kRun + "variants: {a: {}, b: {detector.params.observable_sigma_deg: 0.8}}\n");
  const auto dir = file.parent_path();
  REQUIRE(test::run_flowcalib("-q run " + file.string() + " --out " + (dir / "run").string()).status == 0);
  for (const auto* figure : {"roc", "reliability", "angle_error", "detection_vs_angle"}) {
    const auto png = dir / "run" / "plots" / (std::string(figure) + ".png");
    INFO(png);
    const auto [w, h] = png_size(png);
    CHECK(w >= 760);
    CHECK(h >= 400);
    CHECK_THAT(test::read(dir / "run" / "plots" / (std::string(figure) + ".svg")), Catch::Contains("<svg"));
  }
  CHECK(png_size(dir / "run" / "plots" / "roc.png") == std::pair<unsigned, unsigned>{880, 760});  // 2 x 2 panels and a title
  // The figures' numbers are the run's: predictions.csv keeps every probability in full.
  const auto reread = evaluate(read_predictions(dir / "run" / "b" / "predictions.csv"));
  const auto metrics = Json::parse(test::read(dir / "run" / "b" / "metrics.json"))["metrics"];
  CHECK(reread.auc == metrics["roc_auc"].get<double>());
  CHECK(reread.ece == metrics["ece"].get<double>());
  CHECK(reread.axes[2].auc == metrics["axes"][2]["roc_auc"].get<double>());
  const auto pdf = test::run_flowcalib("plot " + (dir / "run" / "a").string() + " --format pdf --out " + (dir / "pdf").string());
  INFO(pdf.output);
  CHECK(pdf.status == 0);
  CHECK_THAT(test::read(dir / "pdf" / "roc.pdf"), Catch::StartsWith("%PDF-"));
  CHECK_FALSE(fs::exists(dir / "pdf" / "roc.png"));
  REQUIRE(test::run_flowcalib("-q run " + file.string() + " --set 'evaluation.plots=[]' --out " + (dir / "none").string()).status == 0);
  CHECK_FALSE(fs::exists(dir / "none" / "plots"));
  const auto bad = test::run_flowcalib("validate " + file.string() + " --set 'evaluation.plots=[png, gif]'");
  CHECK(bad.status == 1);
  CHECK_THAT(bad.output, Catch::Contains("evaluation.plots: plot format 'gif' is not one of: png, svg, pdf"));
  const auto broken = dir / "broken";
  fs::create_directories(broken / "v");
  test::write(broken / "v" / "metrics.json", "{}");
  test::write(broken / "v" / "predictions.csv", "id,combination\nx,aligned\n");
  const auto refused = test::run_flowcalib("plot " + (broken / "v").string());
  CHECK(refused.status == 1);
  CHECK_THAT(refused.output, Catch::Contains("predictions.csv"));
}

TEST_CASE("plot draws a detect folder's timeline: a panel an axis, decisions and change points, and a broken timeline is named") {
  const auto dir = test::temp_dir("timeline-plot");
  fs::create_directories(dir / "out"), fs::create_directories(dir / "bad");
  const std::string header = "drive,time,roll_deg,roll_low_deg,roll_high_deg,roll_p_misaligned,roll_decision,roll_keyframes,"
                             "pitch_deg,pitch_low_deg,pitch_high_deg,pitch_p_misaligned,pitch_decision,pitch_keyframes,"
                             "yaw_deg,yaw_low_deg,yaw_high_deg,yaw_p_misaligned,yaw_decision,yaw_keyframes,decision,change\n";
  std::string rows;
  for (int k = 1; k <= 8; ++k) {  // pitch decided misaligned from 2 s, yaw unobservable, a roll change point at 3.5 s
    const auto t = std::to_string(0.5 * k);
    rows += "\"drive, one\"," + t + ",0.1,-0.5,0.7,0.2,undecided," + std::to_string(k) + "," + (k < 4 ? "0.6" : "1.2") +
            ",0.2,1.6,0.9," + (k < 4 ? "undecided" : "misaligned") + "," + std::to_string(k) + ",,,,0.5,unobservable,0," +
            (k < 4 ? "undecided" : "misaligned") + "," + (k == 8 ? "roll@3.500" : "") + "\n";
  }
  test::write(dir / "out" / "timeline.csv", header + rows);
  test::write(dir / "out" / "verdict.json", R"({"verdict": "misaligned", "drives": [{"drive": "drive, one", "p_threshold_deg": 0.45}]})");
  const auto c = test::run_flowcalib("plot " + (dir / "out").string() + " --format png,svg --out " + (dir / "plots").string());
  INFO(c.output);
  REQUIRE(c.status == 0);
  CHECK(png_size(dir / "plots" / "timeline.png") == std::pair<unsigned, unsigned>{880, 722});  // 3 panels, title and legend
  const auto svg = test::read(dir / "plots" / "timeline.svg");
  CHECK_THAT(svg, Catch::Contains("<svg"));
  CHECK_FALSE(fs::exists(dir / "plots" / "roc.png"));
  // Bad timelines: a cell that is not a number, a change that names no axis, a detect folder beside a run.
  test::write(dir / "bad" / "verdict.json", "{}");
  test::write(dir / "bad" / "timeline.csv", header + "d,0.5,x" + std::string(19, ',') + "\n");
  const auto bad = test::run_flowcalib("plot " + (dir / "bad").string() + " --out " + (dir / "p2").string());
  CHECK(bad.status == 1);
  CHECK_THAT(bad.output, Catch::Contains("timeline.csv:2: 'x' is not a number"));
  test::write(dir / "bad" / "timeline.csv", header + "d,0.5" + std::string(20, ',') + "tilt@1\n");
  CHECK_THAT(test::run_flowcalib("plot " + (dir / "bad").string() + " --out " + (dir / "p2").string()).output,
             Catch::Contains("change 'tilt@1' is not AXIS@TIME"));
  const auto two = test::run_flowcalib("plot " + (dir / "out").string() + " " + (dir / "bad").string() + " --out " + (dir / "p3").string());
  CHECK(two.status == 1);
  CHECK_THAT(two.output, Catch::Contains("a detect folder's timeline is drawn alone"));
}

TEST_CASE("a plugin library path in an experiment file is relative to the file, plugins describe takes a .so") {
  const auto file = experiment(kRun);
  const auto library = fs::path(FLOWCALIB_TEST_PLUGIN_DIR) / "flowcalib_test_zero_flow.so";
  const auto relative = fs::relative(library, file.parent_path());
  const auto nested = file.parent_path() / "sub";
  fs::create_directories(nested);
  const auto c = test::run_flowcalib("validate " + file.string() + " --set flow.plugin=" + library.string());
  CHECK(c.status == 0);
  test::write(file, kRun + "variants: {zero: {flow: {plugin: " + relative.string() + "}}}\n");
  const auto from_elsewhere = test::run_flowcalib("validate " + file.string(), "cd " + nested.string() + " &&");
  INFO(from_elsewhere.output);
  CHECK(from_elsewhere.status == 0);
  const auto describe = test::run_flowcalib("plugins describe " + library.string());
  INFO(describe.output);
  CHECK(describe.status == 0);
  CHECK_THAT(describe.output, Catch::Contains("(flow plugin, " + library.string() + ")"));
  const auto missing = test::run_flowcalib("plugins describe nowhere/flowcalib_x.so");
  CHECK(missing.status == 1);
  CHECK_THAT(missing.output, Catch::Contains("flowcalib_x.so' does not exist"));
}
