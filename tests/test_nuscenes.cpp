#include <catch2/catch.hpp>

#include <algorithm>
#include <cctype>
#include <map>
#include <set>

#include "flowcalib/config/config.hpp"
#include "flowcalib/data/nuscenes_writer.hpp"
#include "flowcalib/data/point_files.hpp"
#include "flowcalib/data/synthetic_world.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/rng.hpp"
#include "flowcalib/util/thread_pool.hpp"
#include "nuscenes_dataset.hpp"
#include "table_rows.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;
namespace fs = std::filesystem;

namespace {

const fs::path kData = fs::path(FLOWCALIB_SOURCE_DIR) / "tests/data";
const std::string kKeyframeFile = "n015-2018-07-24-11-22-45+0800__LIDAR_TOP__1532402927647951.pcd.bin";

NuScenesOptions fixture_options(const fs::path& root) {
  NuScenesOptions o;
  o.dataroot = root.string();
  o.version = "v1.01-fixture";
  return o;
}

// A copy of the Lyft fixture that a test may break.
fs::path fixture_copy() {
  const auto root = test::temp_dir("lyft");
  fs::copy(kData / "lyft-schema", root, fs::copy_options::recursive);
  return root;
}

// Replaces every occurrence.
void replace_in(const fs::path& file, const std::string& from, const std::string& to) {
  std::ifstream in(file);
  std::string s((std::istreambuf_iterator<char>(in)), {});
  REQUIRE(s.find(from) != std::string::npos);
  for (auto at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  test::write(file, s);
}

// The real keyframe as a one-sample nuScenes database, with the pose and calibration of
// its frame.json (scene-0061 of v1.0-mini).
fs::path keyframe_database() {
  const auto root = test::temp_dir("nuscenes");
  fs::create_directories(root / "samples/LIDAR_TOP");
  fs::create_directories(root / "v1.0-mini");
  fs::copy_file(kData / "nuscenes-keyframe" / kKeyframeFile, root / "samples/LIDAR_TOP" / kKeyframeFile);
  const auto v = root / "v1.0-mini";
  test::write(v / "scene.json", R"([{"token": "s0", "name": "scene-0061", "log_token": "l0", "nbr_samples": 1,
    "first_sample_token": "k0", "last_sample_token": "k0", "description": ""}])");
  test::write(v / "sample.json", R"([{"token": "k0", "timestamp": 1532402927647951, "scene_token": "s0", "prev": "", "next": ""}])");
  test::write(v / "sensor.json", R"([{"token": "t0", "channel": "LIDAR_TOP", "modality": "lidar"},
    {"token": "t1", "channel": "CAM_FRONT", "modality": "camera"}])");
  test::write(v / "calibrated_sensor.json", R"([{"token": "c0", "sensor_token": "t0",
    "translation": [0.9437130093574524, 0.0, 1.8402299880981445],
    "rotation": [0.7077955162816507, -0.006492242208333184, 0.01064621441113813, -0.7063073042356349],
    "camera_intrinsic": []}])");
  test::write(v / "ego_pose.json", R"([{"token": "e0", "timestamp": 1532402927647951,
    "translation": [411.3039245605469, 1180.890380859375, 0.0],
    "rotation": [0.5720320410411693, -0.0016977767772939092, 0.011798001871126104, -0.8201446591008074]}])");
  test::write(v / "sample_data.json", R"([{"token": "d0", "sample_token": "k0", "ego_pose_token": "e0",
    "calibrated_sensor_token": "c0", "filename": "samples/LIDAR_TOP/)" + kKeyframeFile + R"(",
    "fileformat": "pcd", "timestamp": 1532402927647951, "is_key_frame": true, "prev": "", "next": "",
    "width": 0, "height": 0}])");
  test::write(v / "category.json", R"([{"token": "g0", "name": "vehicle.car", "description": ""}])");
  test::write(v / "attribute.json", R"([{"token": "a0", "name": "vehicle.parked", "description": ""},
    {"token": "a1", "name": "vehicle.moving", "description": ""}])");
  test::write(v / "instance.json", R"([{"token": "i0", "category_token": "g0", "nbr_annotations": 1,
    "first_annotation_token": "b0", "last_annotation_token": "b0"}])");
  test::write(v / "sample_annotation.json", R"([{"token": "b0", "sample_token": "k0", "instance_token": "i0",
    "translation": [420.0, 1185.0, 1.0], "size": [1.9, 4.5, 1.6], "rotation": [1, 0, 0, 0],
    "attribute_tokens": ["a1"], "num_lidar_pts": 10, "num_radar_pts": 0, "visibility_token": "", "prev": "", "next": ""}])");
  return root;
}

}  // namespace

TEST_CASE("the real keyframe reads through the nuScenes reader with the pose and extrinsic of frame.json") {
  NuScenesOptions o;
  o.dataroot = keyframe_database().string();
  const NuScenesDataset data(o);
  REQUIRE(data.scenes().size() == 1);
  const auto& scene = data.scenes()[0];
  CHECK(scene.name == "scene-0061");
  REQUIRE(scene.sweeps.size() == 1);
  CHECK(scene.sweeps[0].keyframe);
  CHECK(scene.sweeps[0].timestamp == Approx(1532402927.647951));
  CHECK(data.load_sweep(0, 0).size() == 34688);
  const Eigen::Quaterniond ego = quaternion_from_wxyz({0.5720320410411693, -0.0016977767772939092, 0.011798001871126104, -0.8201446591008074});
  CHECK((scene.sweeps[0].ego_pose.linear() - ego.toRotationMatrix()).norm() < 1e-12);
  CHECK((scene.sweeps[0].ego_pose.translation() - Eigen::Vector3d(411.3039245605469, 1180.890380859375, 0)).norm() < 1e-9);
  CHECK(scene.extrinsic.translation().z() == Approx(1.8402299880981445));
  CHECK(rpy_from_rotation(scene.extrinsic.linear()).z() * kRadToDeg == Approx(-89.88).margin(0.05));
  const auto boxes = data.boxes(0, 0);
  REQUIRE(boxes.size() == 1);
  CHECK(boxes[0].size.x() == Approx(4.5));  // nuScenes stores [w, l, h]
  CHECK(boxes[0].moving);
  CHECK(boxes[0].category == "vehicle.car");
}

TEST_CASE("the schema tables parse, and the point file they name but do not include is a clear error") {
  const NuScenesDataset data(fixture_options(kData / "lyft-schema"));
  REQUIRE(data.scenes().size() == 1);
  const auto& s = data.scenes()[0];
  REQUIRE(s.sweeps.size() == 1);
  CHECK(s.extrinsic.translation().x() == Approx(1.1970962545449502));
  CHECK(s.sweeps[0].ego_pose.translation().x() == Approx(458.4931161174909));
  CHECK(data.boxes(0, 0).size() == 4);
  CHECK_THROWS_WITH(data.load_sweep(0, 0), Catch::Contains("lidar/host-a101_lidar1_1240710385903083166.bin: no such point file"));
}

TEST_CASE("bad nuScenes databases give errors naming the table or token") {
  SECTION("a missing table") {
    const auto root = fixture_copy();
    fs::remove(root / "v1.01-fixture/attribute.json");
    CHECK_THROWS_WITH(NuScenesDataset(fixture_options(root)), Catch::Contains("attribute.json: missing table 'attribute'"));
  }
  SECTION("a token that points nowhere") {
    const auto root = fixture_copy();
    replace_in(root / "v1.01-fixture/sample_data.json", "b14dc8ee452c4c2c86de52ab585c19841660b231c3026ec51a392fbd3ee80ee3",
               "0000");
    CHECK_THROWS_WITH(NuScenesDataset(fixture_options(root)),
                      Catch::Contains("sample_data 694595c9") && Catch::Contains("ego_pose_token '0000' points nowhere"));
  }
  // nuscenes_table (fuzzer): a row of 7 fields, one given twice in place of
  // calibrated_sensor_token, was taken for a whole row, and its missing extrinsic was read.
  SECTION("a field given twice in place of one missing") {
    const auto root = fixture_copy();
    replace_in(root / "v1.01-fixture/sample_data.json",
               R"("calibrated_sensor_token": "82130f5d48b806b62fec95989081337218fbf338ebcc95115d8afcebb305630c")",
               R"("filename": "lidar/again.bin")");
    CHECK_THROWS_WITH(NuScenesDataset(fixture_options(root)),
                      Catch::Contains("sample_data.json: row") && Catch::Contains("no field 'calibrated_sensor_token'"));
    const auto again = fixture_copy();
    replace_in(again / "v1.01-fixture/sample_annotation.json", R"("rotation": [)", R"("translation": [1, 2, 3], "unused": [)");
    CHECK_THROWS_WITH(NuScenesDataset(fixture_options(again)), Catch::Contains("no field 'rotation'"));
  }
  SECTION("NaN or an overflow in a pose") {
    const auto root = fixture_copy();
    replace_in(root / "v1.01-fixture/ego_pose.json", "458.4931161174909", "1e999");
    CHECK_THROWS_WITH(NuScenesDataset(fixture_options(root)), Catch::Contains("ego_pose.json"));
    const auto again = fixture_copy();
    replace_in(again / "v1.01-fixture/ego_pose.json", "458.4931161174909", "NaN");
    CHECK_THROWS_WITH(NuScenesDataset(fixture_options(again)), Catch::Contains("ego_pose.json: row"));
  }
  SECTION("a scene with no LIDAR_TOP data") {
    auto o = fixture_options(kData / "lyft-schema");
    o.channel = "LIDAR_REAR";
    CHECK_THROWS_WITH(NuScenesDataset(o), Catch::Contains("no scene has LIDAR_REAR data"));
    o.scenes = {"host-a101-lidar0-1240710366399037786-1240710391298976894"};
    CHECK_THROWS_WITH(NuScenesDataset(o), Catch::Contains("has no LIDAR_REAR data"));
    o.scenes = {"scene-9999"};
    CHECK_THROWS_WITH(NuScenesDataset(o), Catch::Contains("no scene 'scene-9999'"));
  }
}

TEST_CASE("sweeps between keyframes get boxes interpolated between the two annotations") {
  // Two keyframes 0.5 s apart, a sweep halfway: centre linear, heading slerped.
  const auto root = keyframe_database();
  const auto v = root / "v1.0-mini";
  test::write(v / "sample.json", R"([{"token": "k0", "timestamp": 1000000, "scene_token": "s0", "prev": "", "next": "k1"},
    {"token": "k1", "timestamp": 1500000, "scene_token": "s0", "prev": "k0", "next": ""}])");
  test::write(v / "ego_pose.json", R"([{"token": "e0", "timestamp": 1000000, "translation": [0, 0, 0], "rotation": [1, 0, 0, 0]},
    {"token": "e1", "timestamp": 1250000, "translation": [2, 0, 0], "rotation": [1, 0, 0, 0]},
    {"token": "e2", "timestamp": 1500000, "translation": [4, 0, 0], "rotation": [1, 0, 0, 0]}])");
  const std::string file = "samples/LIDAR_TOP/" + kKeyframeFile;
  const auto row = [&](const char* token, const char* sample, const char* pose, int t, bool key) {
    return std::string(R"({"token": ")") + token + R"(", "sample_token": ")" + sample + R"(", "ego_pose_token": ")" + pose +
           R"(", "calibrated_sensor_token": "c0", "filename": ")" + file + R"(", "timestamp": )" + std::to_string(t) +
           R"(, "is_key_frame": )" + (key ? "true" : "false") + R"(, "prev": "", "next": ""})";
  };
  test::write(v / "sample_data.json", "[" + row("d0", "k0", "e0", 1000000, true) + "," + row("d1", "k1", "e1", 1250000, false) +
                                          "," + row("d2", "k1", "e2", 1500000, true) + "]");
  const double h = std::sqrt(0.5);
  test::write(v / "sample_annotation.json", R"([{"token": "b0", "sample_token": "k0", "instance_token": "i0",
    "translation": [10, 0, 1], "size": [2, 4, 1.5], "rotation": [1, 0, 0, 0], "attribute_tokens": [], "prev": "", "next": "b1"},
    {"token": "b1", "sample_token": "k1", "instance_token": "i0", "translation": [14, 2, 1], "size": [2, 4, 1.5],
    "rotation": [)" + std::to_string(h) + ", 0, 0, " + std::to_string(h) + R"(], "attribute_tokens": [], "prev": "b0", "next": ""}])");
  NuScenesOptions o;
  o.dataroot = root.string();
  const NuScenesDataset data(o);
  REQUIRE(data.scenes()[0].sweeps.size() == 3);
  CHECK_FALSE(data.scenes()[0].sweeps[1].keyframe);
  const auto mid = data.boxes(0, 1);
  REQUIRE(mid.size() == 1);
  CHECK((mid[0].center - Eigen::Vector3d(12, 1, 1)).norm() < 1e-9);
  CHECK(rpy_from_rotation(mid[0].rotation.toRotationMatrix()).z() * kRadToDeg == Approx(45.0));
  CHECK(data.boxes(0, 2)[0].center.x() == Approx(14.0));
}

TEST_CASE("a synthetic dataset written in the nuScenes layout reads back the same") {
  SyntheticOptions so;
  so.train_scenes = 2, so.test_scenes = 0, so.seconds = 2, so.lidar.azimuth_steps = 360;  // a coarse LiDAR: sweeps compared, not fitted
  const SyntheticDataset synthetic(so);
  const auto root = test::temp_dir("synth");
  const auto stats = write_nuscenes(synthetic, root);
  CHECK(stats.scenes == 2);
  CHECK(stats.keyframes == 8);
  CHECK(stats.sweeps == 62);  // 31 a scene: the sweeps after the last keyframe belong to none
  NuScenesOptions o;
  o.dataroot = root.string();
  o.version = "v1.0-synthetic";
  const NuScenesDataset read(o);
  REQUIRE(read.scenes().size() == 2);
  NuScenesOptions misspelt = o;  // a split naming a scene the log does not have fails at once
  misspelt.test_scene_names = {"synthetic-1", "synthetic-9"};
  CHECK_THROWS_WITH(NuScenesDataset(misspelt), Catch::Contains("dataset.test_scene_names: no scene 'synthetic-9'") && Catch::Contains("did you mean 'synthetic-"));
  for (std::size_t s = 0; s < 2; ++s) {
    const auto& a = synthetic.scenes()[s];
    const auto& b = read.scenes()[s];
    CHECK(a.name == b.name);
    REQUIRE(b.sweeps.size() == 31);
    CHECK((a.extrinsic.matrix() - b.extrinsic.matrix()).norm() < 1e-12);
    for (std::size_t i = 0; i < b.sweeps.size(); ++i) {
      CHECK(a.sweeps[i].keyframe == b.sweeps[i].keyframe);
      CHECK(a.sweeps[i].timestamp == Approx(b.sweeps[i].timestamp).margin(1e-6));
      CHECK((a.sweeps[i].ego_pose.matrix() - b.sweeps[i].ego_pose.matrix()).norm() < 1e-12);
    }
    const auto pa = synthetic.load_sweep(s, 10), pb = read.load_sweep(s, 10);
    REQUIRE(pa.size() == pb.size());
    CHECK((pa.points - pb.points).cwiseAbs().maxCoeff() < 1e-5);  // float32 on disk
    CHECK(pa.ring == pb.ring);
    const auto ba = synthetic.boxes(s, 10), bb = read.boxes(s, 10);  // a keyframe: exact
    REQUIRE(ba.size() == bb.size());
    for (std::size_t k = 0; k < ba.size(); ++k) {
      const auto match = std::find_if(bb.begin(), bb.end(), [&](const Box& x) { return (x.center - ba[k].center).norm() < 1e-9; });
      REQUIRE(match != bb.end());
      CHECK((match->size - ba[k].size).norm() < 1e-12);
      CHECK(match->moving == ba[k].moving);
    }
  }
  // Ground truth: the static flow of sweep 0 to sweep 1, NaN inside moving boxes.
  const auto flow = read_point_file(root / "ground_truth/flow/synthetic-0/0.bin");
  CHECK(flow.size() == synthetic.load_sweep(0, 0).size());
  CHECK(fs::exists(root / "ground_truth/poses.json"));
  CHECK(fs::exists(root / "ground_truth/extrinsic.json"));
  for (const auto* table : {"attribute", "calibrated_sensor", "category", "ego_pose", "instance", "log", "map", "sample",
                            "sample_annotation", "sample_data", "scene", "sensor", "visibility"})
    CHECK(fs::exists(root / "v1.0-synthetic" / (std::string(table) + ".json")));
}

TEST_CASE("versions the devkit splits use its scene lists, official val is our test split") {
  CHECK(nuscenes_official_split("v1.0-trainval", "scene-0003") == "val");
  CHECK(nuscenes_official_split("v1.0-trainval", "scene-0092") == "val");
  CHECK(nuscenes_official_split("v1.0-trainval", "scene-1073") == "val");
  CHECK(nuscenes_official_split("v1.0-trainval", "scene-0001") == "train");
  CHECK(nuscenes_official_split("v1.0-trainval", "scene-1110") == "train");
  CHECK(nuscenes_official_split("v1.0-mini", "scene-0916") == "val");
  CHECK(nuscenes_official_split("v1.0-mini", "scene-0061") == "train");
  CHECK(nuscenes_official_split("v1.0-test", "scene-0077") == "test");
  CHECK_FALSE(nuscenes_official_split("v1.0-synthetic", "scene-0003"));
  CHECK_FALSE(nuscenes_official_split("v1.0-trainval", "scene-12x"));

  NuScenesOptions o;
  const auto root = keyframe_database();
  o.dataroot = root.string();
  CHECK(NuScenesDataset(o).scenes()[0].split != "test");  // scene-0061 is official train
  replace_in(root / "v1.0-mini/scene.json", "scene-0061", "scene-0103");
  CHECK(NuScenesDataset(o).scenes()[0].split == "test");
  o.official_splits = false;
  o.test_fraction = 0;
  CHECK(NuScenesDataset(o).scenes()[0].split != "test");
}

// The fields and cross-references the devkit's NuScenes() constructor reads (its
// schema_nuscenes.md and __make_reverse_index__), checked on the tables `synth` writes.
TEST_CASE("written tables carry every field and reference the devkit reads") {
  SyntheticOptions so;
  so.train_scenes = 1, so.test_scenes = 0, so.seconds = 1;
  const auto root = test::temp_dir("synth-schema");
  write_nuscenes(SyntheticDataset(so), root);
  const std::map<std::string, std::vector<std::string>> fields = {
      {"attribute", {"token", "name", "description"}},
      {"calibrated_sensor", {"token", "sensor_token", "translation", "rotation", "camera_intrinsic"}},
      {"category", {"token", "name", "description"}},
      {"ego_pose", {"token", "timestamp", "rotation", "translation"}},
      {"instance", {"token", "category_token", "nbr_annotations", "first_annotation_token", "last_annotation_token"}},
      {"log", {"token", "logfile", "vehicle", "date_captured", "location"}},
      {"map", {"token", "log_tokens", "category", "filename"}},
      {"sample", {"token", "timestamp", "scene_token", "next", "prev"}},
      {"sample_annotation", {"token", "sample_token", "instance_token", "attribute_tokens", "visibility_token",
                             "translation", "size", "rotation", "num_lidar_pts", "num_radar_pts", "next", "prev"}},
      {"sample_data", {"token", "sample_token", "ego_pose_token", "calibrated_sensor_token", "filename", "fileformat",
                       "width", "height", "timestamp", "is_key_frame", "next", "prev"}},
      {"scene", {"token", "name", "description", "log_token", "nbr_samples", "first_sample_token", "last_sample_token"}},
      {"sensor", {"token", "channel", "modality"}},
      {"visibility", {"token", "level", "description"}}};
  std::map<std::string, ConfigNode> tables;
  std::map<std::string, std::set<std::string>> tokens;
  for (const auto& [table, names] : fields) {
    const auto file = root / "v1.0-synthetic" / (table + ".json");
    std::ifstream in(file);
    auto node = parse_yaml(std::string((std::istreambuf_iterator<char>(in)), {}), file.string());
    REQUIRE(node.kind == ConfigNode::Kind::List);
    REQUIRE_FALSE(node.items.empty());
    for (const auto& row : node.items) {
      for (const auto& f : names) {
        INFO(table << "." << f);
        CHECK(row.find(f) != nullptr);
      }
      tokens[table].insert(row.find("token")->value);
    }
    tables[table] = std::move(node);
  }
  const auto refers = [&](const std::string& table, const std::string& field, const std::string& target) {
    for (const auto& row : tables[table].items) {
      const auto* value = row.find(field);
      const auto check = [&](const std::string& token) {
        INFO(table << "." << field << " = " << token);
        const bool chain_end = token.empty() && (field == "prev" || field == "next");
        CHECK((chain_end || tokens[target].count(token) == 1));
      };
      if (value->kind == ConfigNode::Kind::List)
        for (const auto& item : value->items) check(item.value);
      else
        check(value->value);
    }
  };
  refers("calibrated_sensor", "sensor_token", "sensor");
  refers("instance", "category_token", "category");
  refers("instance", "first_annotation_token", "sample_annotation");
  refers("map", "log_tokens", "log");
  refers("sample", "scene_token", "scene");
  refers("sample", "next", "sample");
  refers("sample_annotation", "sample_token", "sample");
  refers("sample_annotation", "instance_token", "instance");
  refers("sample_annotation", "attribute_tokens", "attribute");
  refers("sample_annotation", "visibility_token", "visibility");
  refers("sample_data", "sample_token", "sample");
  refers("sample_data", "ego_pose_token", "ego_pose");
  refers("sample_data", "calibrated_sensor_token", "calibrated_sensor");
  refers("sample_data", "next", "sample_data");
  refers("scene", "log_token", "log");
  refers("scene", "first_sample_token", "sample");
  for (const auto& row : tables["sample_data"].items)
    CHECK(fs::exists(root / row.find("filename")->value));
}

namespace {

// The (token, n) of every row of `text` read in chunks of `bytes`.
std::vector<std::pair<std::string, long>> chunked_rows(const std::string& text, std::size_t bytes) {
  const auto file = test::temp_dir("table_rows") / "t.json";
  test::write(file, text);
  ThreadPool pool(2);
  using Rows = std::vector<std::pair<std::string, long>>;
  std::vector<std::pair<std::string, long>> out;
  for (auto& part : nuscenes::read_table<Rows>(file, pool, [](auto& r, Rows& rows) {
         rows.emplace_back(std::string(std::string_view(r["token"].get_string())), static_cast<long>(r["n"].get_int64()));
       }, bytes))
    out.insert(out.end(), part.begin(), part.end());
  CHECK(test::read(file) == text);  // the brackets went into the private mapping, never the file
  return out;
}

}  // namespace

TEST_CASE("a table read in chunks of whole rows gives every row once, in order, in any layout") {
  std::vector<std::pair<std::string, long>> expected;
  // Rows separated by "\n," and ",\n" are bracketed in place; by a lone ',' (closing_first:
  // "\n},{"), copied.
  std::string one_per_line = "[\n", pretty = "[\n", one_line = "[", closing_first = "[";
  for (long i = 0; i < 200; ++i) {
    // Strings with braces, escaped quotes and a '{' after an escaped backslash: no row starts there.
    const std::string token = "t" + std::to_string(i) + (i % 3 ? "{x}" : "\\\"{") + (i % 5 ? "" : "\\\\");
    expected.emplace_back("t" + std::to_string(i) + (i % 3 ? "{x}" : "\"{") + (i % 5 ? "" : "\\"), i);
    const std::string row = "{\"token\": \"" + token + "\", \"v\": [1, [2, 3]], \"n\": " + std::to_string(i) + "}";
    one_per_line += (i ? "," : "") + row + "\n";
    pretty += std::string(i ? ",\n" : "") + "{\n\"token\": \"" + token + "\",\n\"v\": [\n1,\n[\n2,\n3\n]\n],\n\"n\": " + std::to_string(i) + "\n}";
    one_line += (i ? ", " : "") + row;
    closing_first += std::string(i ? "," : "") + row.substr(0, row.size() - 1) + "\n}";
  }
  one_per_line += "]\n", pretty += "\n]", one_line += "]", closing_first += "]";
  for (const auto& text : {one_per_line, pretty, one_line, closing_first})
    for (const std::size_t bytes : {std::size_t{7}, std::size_t{64}, std::size_t{1000}, std::size_t{1} << 20}) {
      INFO(bytes << " bytes a chunk, layout: " << text.substr(0, 30));
      CHECK(chunked_rows(text, bytes) == expected);
    }
  CHECK(chunked_rows("  [ ]  ", 4).empty());
  CHECK_THROWS_WITH(chunked_rows("", 64), Catch::Contains("t.json: empty, not a JSON array of rows"));
  CHECK_THROWS_WITH(chunked_rows("{\"token\": \"a\", \"n\": 1}", 64), Catch::Contains("t.json: not a JSON array of rows"));
  CHECK_THROWS_WITH(chunked_rows(one_per_line.substr(0, one_per_line.size() / 2), 64),
                    Catch::Contains("t.json: truncated: the array of rows does not end in ']'"));
  CHECK_THROWS_WITH(chunked_rows("[\n{\"token\": \"a\", \"n\": 1}\n{\"token\": \"b\", \"n\": 2}\n]", 8),
                    Catch::Contains("t.json: rows not separated by ','"));
  for (const std::size_t bytes : {std::size_t{8}, std::size_t{1} << 20}) {  // a ',' no row precedes: in any chunk
    INFO(bytes << " bytes a chunk");
    CHECK_THROWS_AS(chunked_rows("[\n,{\"token\": \"a\", \"n\": 1}\n]", bytes), Error);
    CHECK_THROWS_AS(chunked_rows("[\n{\"token\": \"a\", \"n\": 1},\n,\n{\"token\": \"b\", \"n\": 2}\n]", bytes), Error);
  }
  CHECK_THROWS_WITH(chunked_rows("[\n,{\"token\": \"a\", \"n\": 1}\n]", 8), Catch::Contains("t.json: a ',' with no row before it"));
  for (const std::size_t bytes : {std::size_t{8}, std::size_t{1} << 20})  // rows after the array's end
    CHECK_THROWS_AS(chunked_rows("[\n]{\"token\": \"a\", \"n\": 1}\n]", bytes), Error);
  CHECK_THROWS_WITH(chunked_rows("[\n]{\"token\": \"a\", \"n\": 1}\n]", 1 << 20),
                    Catch::Contains("t.json: row 0: more after the ']' that closes the rows"));
  CHECK_THROWS_WITH(chunked_rows("[\n{\"token\": \"a\", \"n\": 1},\n{\"token\": \"b\", \"n\": \"two\"}\n]", 1 << 20),
                    Catch::Contains("t.json: row 1: "));
}

TEST_CASE("tokens are their 128 bits: nuScenes' 32 hex digits exactly, Lyft's 64 folded, other text hashed") {
  using nuscenes::token_of;
  const auto t = token_of("0123456789abcdef0123456789ABCDEF");
  CHECK(t.hi == 0x0123456789abcdefULL);
  CHECK(t.lo == 0x0123456789abcdefULL);
  CHECK(token_of("") == nuscenes::Token{});
  const std::string a = "b14dc8ee452c4c2c86de52ab585c19841660b231c3026ec51a392fbd3ee80ee3";
  CHECK(token_of(a) != token_of(a.substr(32) + a.substr(0, 32)));  // halves swapped
  CHECK(token_of("s1") != token_of("s2"));
  CHECK(token_of("0123456789abcdef0123456789abcdeg") != token_of("0123456789abcdef0123456789abcdef"));
}

TEST_CASE("a token filter never turns a wanted token away and lets few others through") {
  Rng rng(7);
  const auto random_token = [&] { return nuscenes::Token{rng.next(), rng.next()}; };
  std::vector<nuscenes::Token> wanted(340000);
  nuscenes::TokenFilter filter(wanted.size());
  for (auto& t : wanted) filter.insert(t = random_token());
  CHECK(std::all_of(wanted.begin(), wanted.end(), [&](nuscenes::Token t) { return filter.may_contain(t); }));
  long through = 0;
  for (int i = 0; i < 1000000; ++i) through += filter.may_contain(random_token()) ? 1 : 0;
  CHECK(through < 50000);  // at most 5 % of tokens not inserted
}

TEST_CASE("a token's digits read eight at a time give what one at a time would, for every byte at every place") {
  const std::string base = "0123456789abcdefFEDCBA9876543210";
  long wrong = 0;
  for (std::size_t i = 0; i < base.size(); ++i)
    for (int c = 0; c < 256; ++c) {
      std::string s = base;
      s[i] = static_cast<char>(c);
      const bool hex = c < 128 && std::isxdigit(c);
      const auto half = [&](std::size_t from) { return std::stoull(s.substr(from, 16), nullptr, 16); };
      const nuscenes::Token expected = hex ? nuscenes::Token{half(0), half(16)}
                                           : nuscenes::Token{hash_string(s), mix(hash_string(s), hash_string("nuscenes token") ^ s.size())};
      if (nuscenes::token_of(s) != expected) ++wrong;
    }
  CHECK(wrong == 0);
}
