#include "nuscenes_dataset.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "flowcalib/config/config.hpp"
#include "flowcalib/data/point_files.hpp"
#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/rng.hpp"
#include "flowcalib/util/text.hpp"
#include "table_rows.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

using nuscenes::prefetched;
using nuscenes::read_table;
using nuscenes::RowError;
using nuscenes::Token;
using nuscenes::token_of;
using nuscenes::TokenFilter;
using nuscenes::TokenMap;
namespace od = simdjson::ondemand;

constexpr double kMicro = 1e-6;
constexpr std::uint32_t kNone = ~0U;

std::string_view text_of(od::value v) { return v.get_string(); }
std::string_view text_of(od::object& o, const char* key) { return o[key].get_string(); }
Token token(od::value v) { return token_of(text_of(v)); }
Token token(od::object& o, const char* key) { return token(o[key]); }

template <std::size_t N>
std::array<double, N> numbers(od::value v, const char* key) {
  std::array<double, N> out{};
  std::size_t i = 0;
  for (auto x : v.get_array()) {
    if (i >= N) throw RowError(std::string(key) + ": more than " + std::to_string(N) + " values");
    out[i++] = x.get_double();
  }
  if (i != N) throw RowError(std::string(key) + ": expected " + std::to_string(N) + " values, got " + std::to_string(i));
  return out;
}

// A pose's translation and rotation (w, x, y, z), read as the row's fields come; a field
// given twice counts once.
struct PoseFields {
  std::array<double, 3> t{};
  std::array<double, 4> q{};
  unsigned seen = 0;  // bit 0 translation, bit 1 rotation
  void translation(od::value v) { t = numbers<3>(v, "translation"), seen |= 1U; }
  void rotation(od::value v) { q = numbers<4>(v, "rotation"), seen |= 2U; }
  bool take(od::raw_json_string key, od::value v) {
    if (key == "translation") return translation(v), true;
    if (key == "rotation") return rotation(v), true;
    return false;
  }
  // `what()` names the row in an error; it is only called when there is one.
  template <class What>
  [[nodiscard]] Eigen::Isometry3d pose(const What& what) const {
    if (seen != 3U) throw RowError((seen & 1U) != 0 ? "no field 'rotation'" : "no field 'translation'");
    for (const double v : t)
      if (!std::isfinite(v)) throw Error(what() + ": translation is not finite");
    for (const double v : q)
      if (!std::isfinite(v)) throw Error(what() + ": rotation is not finite");
    return make_isometry({t[0], t[1], t[2]}, quaternion_from_wxyz({q[0], q[1], q[2], q[3]}));
  }
};

// Calls take(i, value) for each field of the row whose key is keys[i], in the row's order
// (keys compared as they stand in the file: the schema's keys need no unescaping); a key
// given twice counts once. take returning false ends the row: then false is returned.
// Else throws naming the first of keys[0, required) the row lacks.
template <std::size_t N, class Take>
bool fields(od::object& row, const std::array<std::string_view, N>& keys, std::size_t required, Take&& take) {
  static_assert(N <= 32);
  std::uint32_t seen = 0;
  for (auto field : row) {
    const od::raw_json_string key = field.key();
    const auto i = static_cast<std::size_t>(std::find_if(keys.begin(), keys.end(), [&](std::string_view k) { return key == k; }) - keys.begin());
    if (i == N) continue;
    if (!take(i, field.value())) return false;
    seen |= std::uint32_t{1} << i;
  }
  for (std::size_t i = 0; i < required; ++i)
    if ((seen >> i & 1U) == 0) throw RowError("no field '" + std::string(keys[i]) + "'");
  return true;
}

template <class Map, class What>
const auto& lookup(const Map& map, Token token, std::string_view text, const What& what) {
  const auto* found = map.find(token);
  if (found == nullptr) throw Error(what() + " '" + clipped(text) + "' points nowhere");
  return *found;
}

struct SampleRow {
  Token scene;
  double time = 0;
};

struct SweepRow {  // a sample_data row of the channel
  Token token, sample, ego_pose, scene;
  double timestamp = 0, sample_time = 0;
  bool keyframe = false;
  const Eigen::Isometry3d* extrinsic = nullptr;
  Token calibration;  // its calibrated_sensor row
  std::string filename;
};

struct Annotation {
  Token token, sample, next;
  Eigen::Vector3d center, size;  // size l, w, h
  Eigen::Quaterniond rotation;
  std::uint32_t category = 0, instance = 0, next_index = kNone;
  bool moving = false;
};

template <class T>
std::vector<T> concat(std::vector<std::vector<T>>&& parts) {
  std::size_t n = 0;
  for (const auto& p : parts) n += p.size();
  std::vector<T> out;
  out.reserve(n);
  for (auto& p : parts) std::move(p.begin(), p.end(), std::back_inserter(out));
  return out;
}

// The text of `field` in the row of `table` whose token is `token`: for error messages, as
// the index keeps tokens as numbers.
std::string field_text(const fs::path& table, ThreadPool& pool, Token wanted, const char* field) {
  const auto found = concat(read_table<std::vector<std::string>>(table, pool, [&](od::object& r, std::vector<std::string>& out) {
    if (token(r, "token") == wanted) out.emplace_back(text_of(r, field));
  }));
  return found.empty() ? "?" : found.front();
}

// The small tables a row of the big ones is checked against as it is read.
struct SmallTables {
  TokenMap<Eigen::Isometry3d> extrinsic;  // calibrated sensors of the channel
  TokenMap<SampleRow> samples;
  TokenMap<char> moving_attribute;  // nuScenes' *.moving attributes and cycle.with_rider
  TokenMap<std::uint32_t> category_of_instance, instance_index;
  std::vector<std::string> categories, instances;  // interned names and tokens
  std::vector<std::pair<Token, std::string>> scenes;  // token, name
};

SmallTables read_small_tables(const fs::path& dir, const std::string& channel, ThreadPool& pool) {
  SmallTables t;
  TokenMap<std::string> channel_of_sensor;
  for (auto& part : read_table<std::vector<std::pair<Token, std::string>>>(dir / "sensor.json", pool, [](od::object& r, auto& out) {
         out.emplace_back(token(r, "token"), std::string(text_of(r, "channel")));
       }))
    for (auto& [k, v] : part) channel_of_sensor.insert(k, std::move(v));
  for (auto& part : read_table<std::vector<std::pair<Token, Eigen::Isometry3d>>>(dir / "calibrated_sensor.json", pool, [&](od::object& r, auto& out) {
         const auto text = std::string(text_of(r, "token"));
         const auto sensor = text_of(r, "sensor_token");
         const auto what = [&] { return "calibrated_sensor " + text; };
         if (lookup(channel_of_sensor, token_of(sensor), sensor, [&] { return what() + ": sensor_token"; }) != channel) return;
         PoseFields p;
         p.translation(r["translation"]), p.rotation(r["rotation"]);
         out.emplace_back(token_of(text), p.pose(what));
       }))
    for (auto& [k, v] : part) t.extrinsic.insert(k, v);
  TokenMap<std::uint32_t> category_index;
  for (auto& part : read_table<std::vector<std::pair<Token, std::string>>>(dir / "category.json", pool, [](od::object& r, auto& out) {
         out.emplace_back(token(r, "token"), std::string(text_of(r, "name")));
       }))
    for (auto& [k, v] : part) category_index.insert(k, static_cast<std::uint32_t>(t.categories.size())), t.categories.push_back(std::move(v));
  for (auto& part : read_table<std::vector<std::pair<Token, bool>>>(dir / "attribute.json", pool, [](od::object& r, auto& out) {
         const auto k = token(r, "token");
         const auto name = text_of(r, "name");
         out.emplace_back(k, name.find("moving") != std::string_view::npos || name == "cycle.with_rider");
       }))
    for (auto& [k, v] : part) t.moving_attribute.insert(k, v);
  for (auto& part : read_table<std::vector<std::tuple<Token, std::string, std::uint32_t>>>(dir / "instance.json", pool, [&](od::object& r, auto& out) {
         auto text = std::string(text_of(r, "token"));
         const auto category = text_of(r, "category_token");
         const auto c = lookup(category_index, token_of(category), category, [&] { return "instance " + text + ": category_token"; });
         out.emplace_back(token_of(text), std::move(text), c);
       }))
    for (auto& [k, text, c] : part) {
      t.category_of_instance.insert(k, c);
      t.instance_index.insert(k, static_cast<std::uint32_t>(t.instances.size()));
      t.instances.push_back(std::move(text));
    }
  for (auto& part : read_table<std::vector<std::pair<Token, SampleRow>>>(dir / "sample.json", pool, [](od::object& r, auto& out) {
         SampleRow s;
         Token k;
         static constexpr std::array<std::string_view, 3> kKeys = {"token", "scene_token", "timestamp"};
         fields(r, kKeys, kKeys.size(), [&](std::size_t i, od::value v) {
           if (i == 0) k = token(v);
           if (i == 1) s.scene = token(v);
           if (i == 2) s.time = v.get_double() * kMicro;
           return true;
         });
         out.emplace_back(k, s);
       }))
    for (auto& [k, v] : part) t.samples.insert(k, v);
  // Scenes gather their sweeps through sample_data -> sample -> scene; the first and last
  // sample tokens are not needed (and point outside cut-down databases).
  t.scenes = concat(read_table<std::vector<std::pair<Token, std::string>>>(dir / "scene.json", pool, [](od::object& r, auto& out) {
    out.emplace_back(token(r, "token"), std::string(text_of(r, "name")));
  }));
  return t;
}

std::vector<SweepRow> read_sweeps(const fs::path& dir, const SmallTables& t, ThreadPool& pool) {
  return concat(read_table<std::vector<SweepRow>>(dir / "sample_data.json", pool, [&](od::object& r, std::vector<SweepRow>& out) {
    SweepRow row;
    std::string_view token_text, sample_text, ego_pose_text, filename;
    static constexpr std::array<std::string_view, 7> kKeys = {"calibrated_sensor_token", "token", "sample_token", "ego_pose_token",
                                                              "filename", "timestamp", "is_key_frame"};
    const bool of_channel = fields(r, kKeys, kKeys.size(), [&](std::size_t i, od::value v) {
      switch (i) {
        case 0: return (row.extrinsic = t.extrinsic.find(row.calibration = token(v))) != nullptr;  // else another channel (or a dangling token: then no channel has it)
        case 1: return token_text = text_of(v), true;
        case 2: return sample_text = text_of(v), true;
        case 3: return ego_pose_text = text_of(v), true;
        case 4: return filename = text_of(v), true;
        case 5: return row.timestamp = v.get_double() * kMicro, true;
        default: return row.keyframe = v.get_bool(), true;
      }
    });
    if (!of_channel) return;  // the tokens of other channels' rows are never converted
    row.token = token_of(token_text), row.sample = token_of(sample_text), row.ego_pose = token_of(ego_pose_text);
    row.filename = filename;
    const auto& sample = lookup(t.samples, row.sample, sample_text, [&] { return "sample_data " + std::string(token_text) + ": sample_token"; });
    row.scene = sample.scene, row.sample_time = sample.time;
    out.push_back(std::move(row));
  }));
}

// The poses sweeps of the channel name, of all the table holds.
TokenMap<Eigen::Isometry3d> read_ego_poses(const fs::path& dir, const std::vector<SweepRow>& sweeps, ThreadPool& pool) {
  TokenMap<char> wanted(sweeps.size());
  TokenFilter maybe_wanted(sweeps.size());
  for (const auto& s : sweeps) wanted.insert(s.ego_pose, 0), maybe_wanted.insert(s.ego_pose);
  TokenMap<Eigen::Isometry3d> poses(sweeps.size());
  for (auto& part : read_table<std::vector<std::pair<Token, Eigen::Isometry3d>>>(dir / "ego_pose.json", pool, [&](od::object& r, auto& out) {
         std::string_view text;
         Token k;
         PoseFields p;
         for (auto field : r) {
           const od::raw_json_string key = field.key();
           if (!(key == "token")) {
             p.take(key, field.value());
             continue;
           }
           text = text_of(field.value()), k = token_of(text);
           if (!maybe_wanted.may_contain(k) || !wanted.contains(k)) return;  // the rest of the row is skipped unread
         }
         if (text.empty()) throw RowError("no token");
         out.emplace_back(k, p.pose([&] { return "ego_pose " + std::string(text); }));
       }))
    prefetched(poses, part.size(), [&](std::size_t i) { return part[i].first; }, [&](std::size_t i) { poses.insert(part[i].first, part[i].second); });
  return poses;
}

std::vector<Annotation> read_annotations(const fs::path& dir, const SmallTables& t, ThreadPool& pool) {
  auto all = concat(read_table<std::vector<Annotation>>(dir / "sample_annotation.json", pool, [&](od::object& r, std::vector<Annotation>& out) {
    Annotation a;
    std::string_view text, instance;
    std::array<double, 3> size{};  // w, l, h
    PoseFields p;
    static constexpr std::array<std::string_view, 8> kKeys = {"token", "sample_token", "instance_token", "next", "size",
                                                              "translation", "rotation", "attribute_tokens"};  // the last optional
    fields(r, kKeys, kKeys.size() - 1, [&](std::size_t i, od::value v) {
      switch (i) {
        case 0: text = text_of(v), a.token = token_of(text); break;
        case 1: a.sample = token(v); break;
        case 2: instance = text_of(v); break;
        case 3: a.next = token(v); break;
        case 4: size = numbers<3>(v, "size"); break;
        case 5: p.translation(v); break;
        case 6: p.rotation(v); break;
        default:
          for (auto item : v.get_array()) {
            const auto attribute = text_of(item.value());
            a.moving = lookup(t.moving_attribute, token_of(attribute), attribute,
                              [&] { return "sample_annotation " + std::string(text) + ": attribute token"; }) || a.moving;
          }
      }
      return true;
    });
    const auto what = [&] { return "sample_annotation " + std::string(text); };
    const auto pose = p.pose(what);
    a.center = pose.translation(), a.rotation = Eigen::Quaterniond(pose.linear());
    a.size = {size[1], size[0], size[2]};
    const auto k = token_of(instance);
    a.category = lookup(t.category_of_instance, k, instance, [&] { return what() + ": instance_token"; });
    a.instance = *t.instance_index.find(k);
    out.push_back(a);
  }));
  // Grouped by sample (nuScenes' tables come so; else a stable sort keeps each sample's
  // order), and each linked to the annotation that follows it, to interpolate boxes.
  TokenMap<char> seen(all.size() / 16);
  bool grouped = true;
  for (std::size_t i = 0; grouped && i < all.size(); ++i)
    if (i == 0 || all[i].sample != all[i - 1].sample) grouped = seen.insert(all[i].sample, 0);
  if (!grouped) std::stable_sort(all.begin(), all.end(), [](const Annotation& a, const Annotation& b) { return a.sample < b.sample; });
  TokenMap<std::uint32_t> index_of(all.size());
  const auto token = [&](std::size_t i) { return all[i].token; };
  prefetched(index_of, all.size(), token, [&](std::size_t i) { index_of.insert(all[i].token, static_cast<std::uint32_t>(i)); });
  const auto next = [&](std::size_t i) { return all[i].next; };
  prefetched(index_of, all.size(), next, [&](std::size_t i) {
    if (const auto* n = index_of.find(all[i].next)) all[i].next_index = *n;
  });
  return all;
}

// The scene's split: the lists of the options, else the devkit's (official val is our test,
// our validation drawn among official train), else drawn from (seed, name).
std::string split_of(const NuScenesOptions& o, const std::string& name) {
  const auto in = [&](const std::vector<std::string>& names) { return std::find(names.begin(), names.end(), name) != names.end(); };
  const double u = Rng(mix(static_cast<std::uint64_t>(o.seed), hash_string(name))).uniform();
  if (!o.val_scene_names.empty() || !o.test_scene_names.empty()) return in(o.test_scene_names) ? "test" : in(o.val_scene_names) ? "val" : "train";
  if (const auto official = o.official_splits ? nuscenes_official_split(o.version, name) : std::nullopt)
    return *official != "train" ? "test" : u < o.val_fraction ? "val" : "train";
  return u < o.test_fraction ? "test" : u < o.test_fraction + o.val_fraction ? "val" : "train";
}

}  // namespace

struct NuScenesDataset::Index {
  fs::path root, tables;  // dataroot, and dataroot/version
  std::vector<SceneInfo> scenes;
  std::vector<Token> calibration;                            // per scene: the calibrated_sensor row of its extrinsic
  std::vector<std::vector<std::string>> files;               // per scene, per sweep: as the table names it
  std::vector<std::vector<Token>> prev_sample, next_sample;  // keyframe samples around each sweep
  std::vector<std::vector<double>> prev_time, next_time;
  std::vector<Annotation> annotations;  // grouped by sample
  TokenMap<std::pair<std::uint32_t, std::uint32_t>> annotations_of_sample;  // [first, end)
  std::vector<std::string> categories, instances;

  void resize(std::size_t n) {
    scenes.resize(n), calibration.resize(n), files.resize(n), prev_sample.resize(n), next_sample.resize(n), prev_time.resize(n), next_time.resize(n);
  }
  // Scene k from its sweeps (`list`, in time order; their filenames are moved out).
  void add_scene(std::size_t k, const std::string& name, std::string split, const std::vector<std::uint32_t>& list,
                 std::vector<SweepRow>& sweeps, const TokenMap<Eigen::Isometry3d>& poses) {
    auto& info = scenes[k];
    info.name = name, info.split = std::move(split);
    const auto keyframe = std::find_if(list.begin(), list.end(), [&](std::uint32_t i) { return sweeps[i].keyframe; });
    const auto& calibrated = sweeps[keyframe != list.end() ? *keyframe : list.front()];
    info.extrinsic = *calibrated.extrinsic, calibration[k] = calibrated.calibration;
    Token last_key;
    double last_key_t = 0;
    for (const auto i : list) {
      auto& r = sweeps[i];
      info.sweeps.push_back({r.timestamp, *poses.find(r.ego_pose), r.keyframe});
      files[k].push_back(std::move(r.filename));
      if (r.keyframe) last_key = r.sample, last_key_t = r.timestamp;
      prev_sample[k].push_back(r.keyframe ? r.sample : last_key);
      prev_time[k].push_back(r.keyframe ? r.timestamp : last_key_t);
      next_sample[k].push_back(r.sample);  // a sweep's sample is the next keyframe's
      next_time[k].push_back(r.sample_time);
    }
  }
};

NuScenesDataset::~NuScenesDataset() = default;

NuScenesDataset::NuScenesDataset(const NuScenesOptions& o) : index_(std::make_unique<Index>()) {
  auto& ix = *index_;
  ix.root = o.dataroot;
  const fs::path dir = ix.root / o.version;
  ix.tables = dir;
  if (!fs::is_directory(dir)) throw Error("dataset.dataroot: no folder '" + dir.string() + "' (dataroot/version)");
  ThreadPool pool(0);
  auto small = read_small_tables(dir, o.channel, pool);
  auto sweeps = read_sweeps(dir, small, pool);
  const auto poses = read_ego_poses(dir, sweeps, pool);
  for (const auto& r : sweeps)
    if (!poses.contains(r.ego_pose)) {
      const auto table = dir / "sample_data.json";
      throw Error("sample_data " + field_text(table, pool, r.token, "token") + ": ego_pose_token '" +
                  field_text(table, pool, r.token, "ego_pose_token") + "' points nowhere");
    }
  TokenMap<std::uint32_t> scene_of;  // the scene table's order
  for (std::size_t i = 0; i < small.scenes.size(); ++i) scene_of.insert(small.scenes[i].first, static_cast<std::uint32_t>(i));
  std::vector<std::vector<std::uint32_t>> sweeps_of_scene(small.scenes.size());
  for (std::size_t i = 0; i < sweeps.size(); ++i)
    if (const auto* scene = scene_of.find(sweeps[i].scene)) sweeps_of_scene[*scene].push_back(static_cast<std::uint32_t>(i));

  std::vector<std::string> scene_names;
  for (const auto& s : small.scenes) scene_names.push_back(s.second);
  for (const auto& [key, names] : {std::pair{"scenes", &o.scenes}, {"val_scene_names", &o.val_scene_names},
                                    {"test_scene_names", &o.test_scene_names}})
    for (const auto& name : *names)
      if (std::find(scene_names.begin(), scene_names.end(), name) == scene_names.end())
        throw Error(std::string("dataset.") + key + ": no scene '" + name + "' in " + dir.string() +
                    (scene_names.empty() ? "" : "; did you mean '" + closest_match(name, scene_names) + "'?"));
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < small.scenes.size(); ++i) {
    const auto& name = small.scenes[i].second;
    if (!o.scenes.empty() && std::find(o.scenes.begin(), o.scenes.end(), name) == o.scenes.end()) continue;
    if (sweeps_of_scene[i].empty()) {
      if (!o.scenes.empty()) throw Error("dataset.scenes: scene '" + name + "' has no " + o.channel + " data");
      continue;  // e.g. a scene recorded without this LiDAR
    }
    kept.push_back(i);
  }
  ix.resize(kept.size());
  pool.run(static_cast<int>(kept.size()), [&](int task) {  // scenes touch disjoint sweeps
    const auto k = static_cast<std::size_t>(task);
    auto& list = sweeps_of_scene[kept[k]];
    std::stable_sort(list.begin(), list.end(), [&](std::uint32_t a, std::uint32_t b) { return sweeps[a].timestamp < sweeps[b].timestamp; });
    const auto& name = small.scenes[kept[k]].second;
    ix.add_scene(k, name, split_of(o, name), list, sweeps, poses);
  });
  if (ix.scenes.empty()) throw Error(dir.string() + ": no scene has " + o.channel + " data");

  ix.annotations = read_annotations(dir, small, pool);
  for (std::size_t i = 0, j = 0; i < ix.annotations.size(); i = j) {
    while (j < ix.annotations.size() && ix.annotations[j].sample == ix.annotations[i].sample) ++j;
    ix.annotations_of_sample.insert(ix.annotations[i].sample, {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)});
  }
  ix.categories = std::move(small.categories);
  ix.instances = std::move(small.instances);
}

const std::vector<SceneInfo>& NuScenesDataset::scenes() const { return index_->scenes; }

std::vector<fs::path> NuScenesDataset::index_files() const {
  std::vector<fs::path> tables;
  for (const auto& entry : fs::directory_iterator(index_->tables))
    if (entry.path().extension() == ".json") tables.push_back(entry.path());
  std::sort(tables.begin(), tables.end());
  return tables;
}

std::optional<Dataset::CalibrationFile> NuScenesDataset::calibration_file(std::size_t scene, const Eigen::Isometry3d& extrinsic) const {
  ThreadPool pool(1);
  const auto table = index_->tables / "calibrated_sensor.json";
  const auto wanted = index_->calibration.at(scene);
  const Eigen::Vector3d t = extrinsic.translation();
  const Eigen::Quaterniond q(extrinsic.linear());
  nlohmann::ordered_json row = {{"token", field_text(table, pool, wanted, "token")},
                                {"sensor_token", field_text(table, pool, wanted, "sensor_token")},
                                {"translation", {t.x(), t.y(), t.z()}},
                                {"rotation", {q.w(), q.x(), q.y(), q.z()}},
                                {"camera_intrinsic", nlohmann::ordered_json::array()}};
  return CalibrationFile{"calibrated_sensor.corrected.json", row.dump(4) + "\n"};  // the row of calibrated_sensor.json to replace
}

fs::path NuScenesDataset::sweep_file(std::size_t scene, std::size_t sweep) const {
  const fs::path file = index_->files.at(scene).at(sweep);
  return file.is_absolute() ? file : index_->root / file;
}

PointCloud NuScenesDataset::load_sweep(std::size_t scene, std::size_t sweep) const {
  return read_point_file(sweep_file(scene, sweep), PointFormat::NuScenes);
}

std::vector<Box> NuScenesDataset::boxes(std::size_t scene, std::size_t sweep) const {
  const auto& ix = *index_;
  const auto& info = ix.scenes.at(scene).sweeps.at(sweep);
  const Token prev = ix.prev_sample[scene][sweep];
  std::vector<Box> out;
  const auto* range = ix.annotations_of_sample.find(prev == Token{} ? ix.next_sample[scene][sweep] : prev);
  if (range == nullptr) return out;
  const double t0 = ix.prev_time[scene][sweep], t1 = ix.next_time[scene][sweep];
  for (auto i = range->first; i < range->second; ++i) {
    const auto& a = ix.annotations[i];
    Box b;
    b.center = a.center, b.size = a.size, b.rotation = a.rotation, b.moving = a.moving;
    b.category = ix.categories[a.category], b.instance = ix.instances[a.instance];
    if (!info.keyframe && prev != Token{} && a.next_index != kNone && t1 > t0) {
      const auto& next = ix.annotations[a.next_index];
      const double f = std::clamp((info.timestamp - t0) / (t1 - t0), 0.0, 1.0);
      b.center = (1 - f) * a.center + f * next.center;
      b.rotation = a.rotation.slerp(f, next.rotation);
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
