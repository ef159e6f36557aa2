#include "flowcalib/data/nuscenes_writer.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <map>

#include "flowcalib/data/point_files.hpp"
#include "flowcalib/util/error.hpp"
#include "flowcalib/util/rng.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

std::string token(const std::string& what) {
  char buf[33];
  const auto h = hash_string(what);
  std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(mix(h, 1)),
                static_cast<unsigned long long>(mix(h, 2)));
  return buf;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string json_string(const std::string& s) { return nlohmann::ordered_json(s).dump(); }

std::string vec(std::initializer_list<double> v) {
  std::string out = "[";
  for (const double x : v) out += (out.size() > 1 ? ", " : "") + num(x);
  return out + "]";
}

std::string pose_fields(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  const Eigen::Vector3d t = T.translation();
  return "\"translation\": " + vec({t.x(), t.y(), t.z()}) + ", \"rotation\": " + vec({q.w(), q.x(), q.y(), q.z()});
}

long long micros(double seconds) { return std::llround(seconds * 1e6); }

// One table: rows of "key": value text (a field without a key is inserted as it is),
// written as a JSON array.
class Table {
 public:
  void row(const std::vector<std::pair<std::string, std::string>>& fields) {
    std::string r = "{";
    for (const auto& [k, v] : fields) {
      if (r.size() > 1) r += ", ";
      r += k.empty() ? v : json_string(k) + ": " + v;
    }
    rows_.push_back(r + "}");
  }
  void write(const fs::path& file) const {
    std::ofstream out(file, std::ios::trunc);
    out << "[\n";
    for (std::size_t i = 0; i < rows_.size(); ++i) out << rows_[i] << (i + 1 < rows_.size() ? ",\n" : "\n");
    out << "]\n";
    if (!out) throw Error(file.string() + ": cannot write");
  }

 private:
  std::vector<std::string> rows_;
};

}  // namespace

NuScenesWriteStats write_nuscenes(const Dataset& data, const fs::path& out, const std::string& version,
                                  const std::string& channel, const Eigen::Isometry3d& extrinsic_error) {
  NuScenesWriteStats stats;
  const fs::path tables = out / version;
  for (const auto& d : {tables, out / "samples" / channel, out / "sweeps" / channel, out / "ground_truth" / "flow"})
    fs::create_directories(d);
  std::map<std::string, Table> t;
  const std::string sensor = token("sensor/" + channel);
  t["sensor"].row({{"token", json_string(sensor)}, {"channel", json_string(channel)}, {"modality", json_string("lidar")}});
  std::map<std::string, std::string> category_tokens;
  const std::string moving = token("attribute/vehicle.moving"), parked = token("attribute/vehicle.parked");
  t["attribute"].row({{"token", json_string(moving)}, {"name", json_string("vehicle.moving")}, {"description", json_string("")}});
  t["attribute"].row({{"token", json_string(parked)}, {"name", json_string("vehicle.parked")}, {"description", json_string("")}});
  for (int v = 1; v <= 4; ++v)
    t["visibility"].row({{"token", json_string(std::to_string(v))}, {"level", json_string("v" + std::to_string(v))},
                         {"description", json_string("")}});
  std::string poses_json = "{", extrinsic_json = "{";

  for (std::size_t s = 0; s < data.scenes().size(); ++s) {
    const auto& scene = data.scenes()[s];
    const std::string name = scene.name, scene_token = token("scene/" + name), log = token("log/" + name);
    const std::string calib = token("calibrated_sensor/" + name);
    std::vector<std::size_t> keys;
    for (std::size_t i = 0; i < scene.sweeps.size(); ++i)
      if (scene.sweeps[i].keyframe) keys.push_back(i);
    if (keys.empty()) continue;
    const std::size_t last = keys.back();
    const auto sample_token = [&](std::size_t k) { return token("sample/" + name + "/" + std::to_string(k)); };
    const auto data_token = [&](std::size_t i) { return token("sample_data/" + name + "/" + std::to_string(i)); };
    t["log"].row({{"token", json_string(log)}, {"logfile", json_string(name)}, {"vehicle", json_string("synthetic")},
                  {"date_captured", json_string("2026-01-01")}, {"location", json_string("synthetic")}});
    t["map"].row({{"token", json_string(token("map/" + name))}, {"log_tokens", "[" + json_string(log) + "]"},
                  {"category", json_string("semantic_prior")}, {"filename", json_string("")}});
    t["calibrated_sensor"].row({{"token", json_string(calib)}, {"sensor_token", json_string(sensor)},
                                {"", pose_fields(extrinsic_error * scene.extrinsic)}, {"camera_intrinsic", "[]"}});
    t["scene"].row({{"token", json_string(scene_token)}, {"name", json_string(name)}, {"description", json_string("")},
                    {"log_token", json_string(log)}, {"nbr_samples", std::to_string(keys.size())},
                    {"first_sample_token", json_string(sample_token(0))}, {"last_sample_token", json_string(sample_token(keys.size() - 1))}});
    // The keyframe (by its index among keyframes) each sweep belongs to: its own, or the next.
    std::vector<std::size_t> sample_of(last + 1);
    for (std::size_t i = last + 1, k = keys.size(); i-- > 0;) {
      if (scene.sweeps[i].keyframe) --k;
      sample_of[i] = k;
    }
    std::map<std::string, std::vector<std::pair<std::size_t, Box>>> annotations;  // by instance
    poses_json += (s ? ",\n" : "\n") + json_string(name) + ": [";
    fs::create_directories(out / "ground_truth" / "flow" / name);
    for (std::size_t i = 0; i <= last; ++i) {
      const auto& sw = scene.sweeps[i];
      const std::size_t k = sample_of[i];
      if (sw.keyframe) {
        t["sample"].row({{"token", json_string(sample_token(k))}, {"timestamp", std::to_string(micros(sw.timestamp))},
                         {"scene_token", json_string(scene_token)}, {"prev", json_string(k ? sample_token(k - 1) : "")},
                         {"next", json_string(k + 1 < keys.size() ? sample_token(k + 1) : "")}});
        for (const auto& b : data.boxes(s, i)) annotations[b.instance].emplace_back(k, b);
        ++stats.keyframes;
      }
      const std::string ego = token("ego_pose/" + name + "/" + std::to_string(i));
      t["ego_pose"].row({{"token", json_string(ego)}, {"timestamp", std::to_string(micros(sw.timestamp))}, {"", pose_fields(sw.ego_pose)}});
      const std::string file = std::string(sw.keyframe ? "samples/" : "sweeps/") + channel + "/" + name + "__" + channel +
                               "__" + std::to_string(micros(sw.timestamp)) + ".pcd.bin";
      const PointCloud cloud = data.load_sweep(s, i);
      write_point_file(out / file, cloud, PointFormat::NuScenes);
      stats.points += cloud.size();
      t["sample_data"].row({{"token", json_string(data_token(i))}, {"sample_token", json_string(sample_token(k))},
                            {"ego_pose_token", json_string(ego)}, {"calibrated_sensor_token", json_string(calib)},
                            {"filename", json_string(file)}, {"fileformat", json_string("pcd")}, {"width", "0"}, {"height", "0"},
                            {"timestamp", std::to_string(micros(sw.timestamp))},
                            {"is_key_frame", sw.keyframe ? "true" : "false"}, {"prev", json_string(i ? data_token(i - 1) : "")},
                            {"next", json_string(i < last ? data_token(i + 1) : "")}});
      ++stats.sweeps;
      poses_json += std::string(i ? ", " : "") + "{\"timestamp\": " + num(sw.timestamp) + ", " + pose_fields(sw.ego_pose) + "}";
      if (i < last) {  // flow of the static points of sweep i to sweep i + 1, in the sensor frame of sweep i
        const Eigen::Isometry3d motion = (scene.sweeps[i + 1].ego_pose * scene.extrinsic).inverse() * sw.ego_pose * scene.extrinsic;
        std::vector<Box> movers;
        for (const auto& b : data.boxes(s, i))
          if (b.moving) movers.push_back(b.transformed((sw.ego_pose * scene.extrinsic).inverse()));
        PointCloud flow;
        flow.points = ((motion.linear() * cloud.points).colwise() + motion.translation()) - cloud.points;
        for (Eigen::Index p = 0; p < cloud.size(); ++p)
          for (const auto& b : movers)
            if (b.contains(cloud.points.col(p))) flow.points.col(p).setConstant(NAN);
        write_point_file(out / "ground_truth" / "flow" / name / (std::to_string(i) + ".bin"), flow, PointFormat::Kitti);
      }
    }
    poses_json += "]";
    extrinsic_json += (s ? ",\n" : "\n") + json_string(name) + ": {" + pose_fields(scene.extrinsic) + "}";
    for (const auto& entry : annotations) {
      const std::string& instance = entry.first;
      const auto& list = entry.second;
      const std::string inst = token("instance/" + name + "/" + instance);
      const auto& category = list.front().second.category;
      if (!category_tokens.count(category)) {
        category_tokens[category] = token("category/" + category);
        t["category"].row({{"token", json_string(category_tokens[category])}, {"name", json_string(category)}, {"description", json_string("")}});
      }
      const auto ann = [&](std::size_t k) { return token("annotation/" + name + "/" + instance + "/" + std::to_string(list[k].first)); };
      t["instance"].row({{"token", json_string(inst)}, {"category_token", json_string(category_tokens[category])},
                         {"nbr_annotations", std::to_string(list.size())}, {"first_annotation_token", json_string(ann(0))},
                         {"last_annotation_token", json_string(ann(list.size() - 1))}});
      for (std::size_t k = 0; k < list.size(); ++k) {
        const Box& b = list[k].second;
        const Eigen::Isometry3d pose = Eigen::Translation3d(b.center) * b.rotation;
        t["sample_annotation"].row({{"token", json_string(ann(k))}, {"sample_token", json_string(sample_token(list[k].first))},
                                    {"instance_token", json_string(inst)}, {"", pose_fields(pose)},
                                    {"size", vec({b.size.y(), b.size.x(), b.size.z()})},
                                    {"attribute_tokens", "[" + json_string(b.moving ? moving : parked) + "]"},
                                    {"visibility_token", json_string("4")}, {"num_lidar_pts", "0"}, {"num_radar_pts", "0"},
                                    {"prev", json_string(k ? ann(k - 1) : "")}, {"next", json_string(k + 1 < list.size() ? ann(k + 1) : "")}});
        ++stats.annotations;
      }
    }
    ++stats.scenes;
  }
  for (const auto& [name, table] : t) table.write(tables / (name + ".json"));
  std::ofstream(out / "ground_truth" / "poses.json") << poses_json << "\n}\n";
  std::ofstream(out / "ground_truth" / "extrinsic.json") << extrinsic_json << "\n}\n";
  return stats;
}

}  // namespace flowcalib
