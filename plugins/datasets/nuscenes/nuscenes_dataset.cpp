#include "nuscenes_dataset.hpp"

#include <fcntl.h>
#include <simdjson.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <thread>
#include <unordered_set>

#include "flowcalib/config.hpp"
#include "flowcalib/error.hpp"
#include "flowcalib/geometry.hpp"
#include "flowcalib/point_files.hpp"
#include "flowcalib/rng.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace od = simdjson::ondemand;
namespace {

constexpr double kMicro = 1e-6;

// A table file mapped into memory (no copy, no fresh pages: the tables of v1.0-trainval are
// 2.3 GB). simdjson reads SIMDJSON_PADDING bytes past the end: the rest of the last page
// serves when it is long enough, else the file is read into a padded buffer.
class TableFile {
 public:
  explicit TableFile(const fs::path& file) {
    const int fd = ::open(file.c_str(), O_RDONLY);
    if (fd < 0) throw Error(file.string() + ": cannot read");
    struct stat st {};
    ::fstat(fd, &st);
    size_ = static_cast<std::size_t>(st.st_size);
    const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
    if (size_ > 0 && size_ % page != 0 && page - size_ % page >= simdjson::SIMDJSON_PADDING) {
      void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (m != MAP_FAILED) map_ = static_cast<const char*>(m);
    }
    ::close(fd);
    if (!map_ && simdjson::padded_string::load(file.string()).get(copy_)) throw Error(file.string() + ": cannot read");
  }
  ~TableFile() {
    if (map_) ::munmap(const_cast<char*>(map_), size_);
  }
  TableFile(const TableFile&) = delete;
  TableFile& operator=(const TableFile&) = delete;
  [[nodiscard]] simdjson::padded_string_view view() const {
    return map_ ? simdjson::padded_string_view(map_, size_, size_ + simdjson::SIMDJSON_PADDING)
                : simdjson::padded_string_view(copy_);
  }

 private:
  const char* map_ = nullptr;
  std::size_t size_ = 0;
  simdjson::padded_string copy_;
};

// Calls `row(object)` for each object of `<dir>/<table>.json`; errors name the file and row.
template <class Row>
void for_each_row(const fs::path& dir, const std::string& table, Row&& row) {
  const fs::path file = dir / (table + ".json");
  if (!fs::exists(file)) throw Error(file.string() + ": missing table '" + table + "'");
  const TableFile json(file);
  od::parser parser;
  std::size_t index = 0;
  try {
    od::document doc = parser.iterate(json.view());
    for (auto item : doc.get_array()) {
      od::object object = item.get_object();
      row(object);
      ++index;
    }
  } catch (const simdjson::simdjson_error& e) {
    throw Error(file.string() + ": row " + std::to_string(index) + ": " + e.what());
  }
}

std::string_view view(od::object& o, const char* key) { return o[key].get_string(); }
std::string text(od::object& o, const char* key) { return std::string(view(o, key)); }

// Hash maps and sets keyed by token that look up string_views without a copy.
struct TokenHash {
  using is_transparent = void;
  std::size_t operator()(std::string_view s) const { return std::hash<std::string_view>()(s); }
};
template <class V>
using TokenMap = std::unordered_map<std::string, V, TokenHash, std::equal_to<>>;
using TokenSet = std::unordered_set<std::string, TokenHash, std::equal_to<>>;

template <std::size_t N>
std::array<double, N> numbers(od::object& o, const char* key) {
  std::array<double, N> out{};
  std::size_t i = 0;
  for (auto v : o[key].get_array()) {
    if (i >= N) throw Error(std::string(key) + ": more than " + std::to_string(N) + " values");
    out[i++] = v.get_double();
  }
  if (i != N) throw Error(std::string(key) + ": expected " + std::to_string(N) + " values, got " + std::to_string(i));
  return out;
}

// `what()` names the row in an error; it is only called when there is one.
template <class What>
Eigen::Isometry3d pose_of(od::object& o, const What& what) {
  const auto t = numbers<3>(o, "translation");
  const auto q = numbers<4>(o, "rotation");
  for (const double v : t)
    if (!std::isfinite(v)) throw Error(what() + ": translation is not finite");
  for (const double v : q)
    if (!std::isfinite(v)) throw Error(what() + ": rotation is not finite");
  return make_isometry({t[0], t[1], t[2]}, quaternion_from_wxyz({q[0], q[1], q[2], q[3]}));
}

struct SweepRow {
  std::string token, sample, ego_pose, filename;
  double timestamp = 0;
  bool keyframe = false;
  Eigen::Isometry3d extrinsic;
};

struct Annotation {
  std::string token, instance, next;
  Box box;
};

template <class Map, class Key, class What>
const auto& lookup(const Map& map, const Key& token, const What& what) {
  const auto it = map.find(token);
  if (it == map.end()) throw Error(what() + " '" + std::string(token) + "' points nowhere");
  return it->second;
}

}  // namespace

struct NuScenesDataset::Index {
  fs::path root, tables;  // dataroot, and dataroot/version
  std::vector<SceneInfo> scenes;
  std::vector<std::vector<fs::path>> files;                       // per scene, per sweep
  std::vector<std::vector<std::string>> prev_sample, next_sample;  // keyframe samples around each sweep
  std::vector<std::vector<double>> prev_time, next_time;
  std::unordered_map<std::string, std::vector<Annotation>> annotations;  // by sample token
  std::unordered_map<std::string, const Annotation*> by_token;
};

NuScenesDataset::~NuScenesDataset() = default;

NuScenesDataset::NuScenesDataset(const NuScenesOptions& o) : index_(std::make_unique<Index>()) {
  auto& ix = *index_;
  ix.root = o.dataroot;
  const fs::path dir = ix.root / o.version;
  ix.tables = dir;
  if (!fs::is_directory(dir)) throw Error("dataset.dataroot: no folder '" + dir.string() + "' (dataroot/version)");

  // Boxes are read on a second thread while this one reads the sweep chain and the poses;
  // the samples of scenes not kept are dropped after.
  std::unordered_map<std::string, std::vector<Annotation>> all_boxes;
  std::exception_ptr boxes_failed;
  const auto read_boxes = [&] {
    std::unordered_map<std::string, std::string> category_name;
    TokenMap<std::string> category_of_instance;
    for_each_row(dir, "category", [&](od::object& r) { category_name[text(r, "token")] = text(r, "name"); });
    TokenMap<bool> moving_attribute;  // nuScenes' *.moving attributes and cycle.with_rider
    for_each_row(dir, "attribute", [&](od::object& r) {
      const auto token = text(r, "token");
      const auto name = text(r, "name");
      moving_attribute[token] = name.find("moving") != std::string::npos || name == "cycle.with_rider";
    });
    for_each_row(dir, "instance", [&](od::object& r) {
      const auto token = text(r, "token");
      category_of_instance[token] = lookup(category_name, text(r, "category_token"), [&] { return std::string("instance ") + token + ": category_token"; });
    });
    std::string last_sample;
    std::vector<Annotation>* last_list = nullptr;
    for_each_row(dir, "sample_annotation", [&](od::object& r) {
      const auto sample_view = view(r, "sample_token");
      Annotation a;
      a.token = text(r, "token");
      a.instance = text(r, "instance_token");
      a.next = text(r, "next");
      const auto size = numbers<3>(r, "size");  // w, l, h
      const Eigen::Isometry3d pose = pose_of(r, [&] { return std::string("sample_annotation ") + a.token; });
      a.box.center = pose.translation();
      a.box.rotation = Eigen::Quaterniond(pose.linear());
      a.box.size = {size[1], size[0], size[2]};
      a.box.category = lookup(category_of_instance, a.instance, [&] { return std::string("sample_annotation ") + a.token + ": instance_token"; });
      a.box.instance = a.instance;
      for (auto t : r["attribute_tokens"].get_array()) {
        const std::string_view token = t.get_string();
        a.box.moving = lookup(moving_attribute, token, [&] { return "sample_annotation " + a.token + ": attribute token"; }) || a.box.moving;
      }
      if (last_sample != sample_view) {  // annotations come grouped by sample
        last_sample = sample_view;
        last_list = &all_boxes[std::string(sample_view)];
      }
      last_list->push_back(std::move(a));
    });
  };
  std::thread box_reader([&] {
    try {
      read_boxes();
    } catch (...) {
      boxes_failed = std::current_exception();
    }
  });
  struct Joiner {
    std::thread& t;
    void join() {
      if (t.joinable()) t.join();
    }
    ~Joiner() { join(); }
  } joiner{box_reader};

  std::unordered_map<std::string, std::string> channel_of_sensor;
  for_each_row(dir, "sensor", [&](od::object& r) { channel_of_sensor[text(r, "token")] = text(r, "channel"); });
  TokenMap<Eigen::Isometry3d> extrinsic;  // calibrated sensors of the channel
  for_each_row(dir, "calibrated_sensor", [&](od::object& r) {
    const auto token = text(r, "token");
    const auto sensor = text(r, "sensor_token");
    if (lookup(channel_of_sensor, sensor, [&] { return std::string("calibrated_sensor ") + token + ": sensor_token"; }) == o.channel)
      extrinsic[token] = pose_of(r, [&] { return std::string("calibrated_sensor ") + token; });
  });
  std::vector<SweepRow> rows;
  for_each_row(dir, "sample_data", [&](od::object& r) {
    const auto it = extrinsic.find(view(r, "calibrated_sensor_token"));
    if (it == extrinsic.end()) return;  // another channel (or a dangling token, checked below)
    SweepRow row;
    row.token = text(r, "token");
    row.sample = text(r, "sample_token");
    row.ego_pose = text(r, "ego_pose_token");
    row.filename = text(r, "filename");
    row.timestamp = r["timestamp"].get_double() * kMicro;
    row.keyframe = r["is_key_frame"].get_bool();
    row.extrinsic = it->second;
    rows.push_back(std::move(row));
  });
  TokenSet wanted_poses;
  for (const auto& r : rows) wanted_poses.insert(r.ego_pose);
  std::unordered_map<std::string, Eigen::Isometry3d> poses;
  for_each_row(dir, "ego_pose", [&](od::object& r) {
    const auto token = view(r, "token");
    if (wanted_poses.find(token) != wanted_poses.end()) poses[std::string(token)] = pose_of(r, [&] { return std::string("ego_pose ") + std::string(token); });
  });
  std::unordered_map<std::string, std::string> scene_of_sample;
  std::unordered_map<std::string, double> sample_time;
  for_each_row(dir, "sample", [&](od::object& r) {
    const auto token = text(r, "token");
    scene_of_sample[token] = text(r, "scene_token");
    sample_time[token] = r["timestamp"].get_double() * kMicro;
  });
  struct SceneRow {
    std::string token, name;
  };
  std::vector<SceneRow> scene_rows;
  // Scenes gather their sweeps through sample_data -> sample -> scene; the first and last
  // sample tokens are not needed (and point outside cut-down databases).
  for_each_row(dir, "scene", [&](od::object& r) { scene_rows.push_back({text(r, "token"), text(r, "name")}); });

  std::unordered_map<std::string, std::vector<const SweepRow*>> sweeps_of_scene;
  for (const auto& r : rows) {
    sweeps_of_scene[lookup(scene_of_sample, r.sample, [&] { return std::string("sample_data ") + r.token + ": sample_token"; })].push_back(&r);
    lookup(poses, r.ego_pose, [&] { return std::string("sample_data ") + r.token + ": ego_pose_token"; });
  }
  std::vector<std::string> scene_names;
  for (const auto& s : scene_rows) scene_names.push_back(s.name);
  for (const auto& [key, names] : {std::pair{"scenes", &o.scenes}, {"val_scene_names", &o.val_scene_names},
                                    {"test_scene_names", &o.test_scene_names}})
    for (const auto& name : *names)
      if (std::find(scene_names.begin(), scene_names.end(), name) == scene_names.end())
        throw Error(std::string("dataset.") + key + ": no scene '" + name + "' in " + dir.string() +
                    (scene_names.empty() ? "" : "; did you mean '" + closest_match(name, scene_names) + "'?"));

  TokenSet kept_samples;
  for (const auto& s : scene_rows) {
    if (!o.scenes.empty() && std::find(o.scenes.begin(), o.scenes.end(), s.name) == o.scenes.end()) continue;
    auto it = sweeps_of_scene.find(s.token);
    if (it == sweeps_of_scene.end()) {
      if (!o.scenes.empty()) throw Error("dataset.scenes: scene '" + s.name + "' has no " + o.channel + " data");
      continue;  // e.g. a scene recorded without this LiDAR
    }
    auto& list = it->second;
    std::sort(list.begin(), list.end(), [](const SweepRow* a, const SweepRow* b) { return a->timestamp < b->timestamp; });
    SceneInfo info;
    info.name = s.name;
    const auto in = [&](const std::vector<std::string>& names) {
      return std::find(names.begin(), names.end(), s.name) != names.end();
    };
    const double u = Rng(mix(static_cast<std::uint64_t>(o.seed), hash_string(s.name))).uniform();
    const auto official = o.official_splits ? nuscenes_official_split(o.version, s.name) : std::nullopt;
    if (!o.val_scene_names.empty() || !o.test_scene_names.empty())
      info.split = in(o.test_scene_names) ? "test" : in(o.val_scene_names) ? "val" : "train";
    else if (official)
      info.split = *official != "train" ? "test" : u < o.val_fraction ? "val" : "train";
    else
      info.split = u < o.test_fraction ? "test" : u < o.test_fraction + o.val_fraction ? "val" : "train";
    const auto keyframe = std::find_if(list.begin(), list.end(), [](const SweepRow* r) { return r->keyframe; });
    info.extrinsic = (keyframe != list.end() ? *keyframe : list.front())->extrinsic;
    std::vector<fs::path> files;
    std::vector<std::string> prev, next;
    std::vector<double> prev_t, next_t;
    std::string last_key;
    double last_key_t = 0;
    for (const auto* r : list) {
      info.sweeps.push_back({r->timestamp, poses.at(r->ego_pose), r->keyframe});
      files.push_back(fs::path(r->filename).is_absolute() ? fs::path(r->filename) : ix.root / r->filename);
      if (r->keyframe) last_key = r->sample, last_key_t = r->timestamp;
      prev.push_back(r->keyframe ? r->sample : last_key);
      prev_t.push_back(r->keyframe ? r->timestamp : last_key_t);
      next.push_back(r->sample);  // a sweep's sample is the next keyframe's
      next_t.push_back(sample_time.at(r->sample));
      kept_samples.insert(r->sample);
    }
    ix.scenes.push_back(std::move(info));
    ix.files.push_back(std::move(files));
    ix.prev_sample.push_back(std::move(prev));
    ix.next_sample.push_back(std::move(next));
    ix.prev_time.push_back(std::move(prev_t));
    ix.next_time.push_back(std::move(next_t));
  }
  if (ix.scenes.empty()) throw Error(dir.string() + ": no scene has " + o.channel + " data");

  joiner.join();
  if (boxes_failed) std::rethrow_exception(boxes_failed);
  for (auto& [sample, list] : all_boxes)
    if (kept_samples.find(sample) != kept_samples.end()) ix.annotations.emplace(sample, std::move(list));
  for (const auto& [sample, list] : ix.annotations)
    for (const auto& a : list) ix.by_token.emplace(a.token, &a);
}

const std::vector<SceneInfo>& NuScenesDataset::scenes() const { return index_->scenes; }

std::vector<fs::path> NuScenesDataset::index_files() const {
  std::vector<fs::path> tables;
  for (const auto& entry : fs::directory_iterator(index_->tables))
    if (entry.path().extension() == ".json") tables.push_back(entry.path());
  std::sort(tables.begin(), tables.end());
  return tables;
}

fs::path NuScenesDataset::sweep_file(std::size_t scene, std::size_t sweep) const {
  return index_->files.at(scene).at(sweep);
}

PointCloud NuScenesDataset::load_sweep(std::size_t scene, std::size_t sweep) const {
  return read_point_file(sweep_file(scene, sweep), PointFormat::NuScenes);
}

std::vector<Box> NuScenesDataset::boxes(std::size_t scene, std::size_t sweep) const {
  const auto& ix = *index_;
  const auto& info = ix.scenes.at(scene).sweeps.at(sweep);
  const auto& prev = ix.prev_sample[scene][sweep];
  std::vector<Box> out;
  const auto found = ix.annotations.find(prev.empty() ? ix.next_sample[scene][sweep] : prev);
  if (found == ix.annotations.end()) return out;
  const double t0 = ix.prev_time[scene][sweep], t1 = ix.next_time[scene][sweep];
  for (const auto& a : found->second) {
    Box b = a.box;
    const auto next = ix.by_token.find(a.next);
    if (!info.keyframe && !prev.empty() && next != ix.by_token.end() && t1 > t0) {
      const double f = std::clamp((info.timestamp - t0) / (t1 - t0), 0.0, 1.0);
      b.center = (1 - f) * a.box.center + f * next->second->box.center;
      b.rotation = a.box.rotation.slerp(f, next->second->box.rotation);
    }
    out.push_back(b);
  }
  return out;
}

}  // namespace flowcalib

namespace flowcalib {
namespace {

const ParamTable<NuScenesOptions>& nuscenes_table() {
  static const auto instance = [] {
    ParamTable<NuScenesOptions> t;
    t.add("dataroot", [](auto& o) -> auto& { return o.dataroot; }, "the nuScenes folder (holding samples/, sweeps/, VERSION/)")
        .add("version", [](auto& o) -> auto& { return o.version; }, "the table folder, e.g. v1.0-mini, v1.0-trainval")
        .add("channel", [](auto& o) -> auto& { return o.channel; }, "the LiDAR channel")
        .add("scenes", [](auto& o) -> auto& { return o.scenes; }, "scene names to use (empty: all with LiDAR data)")
        .add("val_scene_names", [](auto& o) -> auto& { return o.val_scene_names; }, "scenes of the validation split")
        .add("test_scene_names", [](auto& o) -> auto& { return o.test_scene_names; },
             "scenes of the test split (with both lists empty, splits are drawn per scene)")
        .add("official_splits", [](auto& o) -> auto& { return o.official_splits; },
             "use the devkit's scene splits for v1.0-trainval/mini/test (official val is our test)")
        .add("val_fraction", [](auto& o) -> auto& { return o.val_fraction; }, "share of scenes drawn for validation")
        .add("test_fraction", [](auto& o) -> auto& { return o.test_fraction; }, "share of scenes drawn for test")
        .add("seed", [](auto& o) -> auto& { return o.seed; }, "seed of the drawn splits");
    return t;
  }();
  return instance;
}

}  // namespace

std::vector<ParamSpec> nuscenes_param_specs() { return nuscenes_table().specs(); }

void NuScenesOptions::validate() const {
  if (dataroot.empty()) throw Error("dataroot: required for source nuscenes");
  if (val_fraction < 0 || test_fraction < 0 || val_fraction + test_fraction > 1)
    throw Error("val_fraction, test_fraction: each must be >= 0 and both sum to at most 1 (" + param_text(val_fraction) + ", " +
                param_text(test_fraction) + ")");
}

std::unique_ptr<Dataset> make_nuscenes_dataset(const Params& p) { return std::make_unique<NuScenesDataset>(nuscenes_table().read(p)); }

}  // namespace flowcalib
