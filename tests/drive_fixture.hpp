#pragma once
// What the tests of drives and of detect share: a CSV read as cells, the fitted drive model
// of tests/data/drive_tiny.yaml, and the extrinsic as detect's flag.
#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "flowcalib/geometry/geometry.hpp"
#include "flowcalib/pipeline/injection.hpp"
#include "test_helpers.hpp"

namespace flowcalib::test {

// predictions.csv's rows as cells.
inline std::vector<std::vector<std::string>> csv_rows(const std::filesystem::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read(file));
  for (std::string line; std::getline(in, line);) {
    rows.emplace_back();
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) rows.back().push_back(cell);
  }
  return rows;
}

// The variant folder of tests/data/drive_tiny.yaml run in `mode`: a copy, the test's own, of
// one run a build tree keeps in test-runs/ for all its test processes (ctest starts one a test
// case). Under the lock the first computes the samples, the others rerun it from its sample
// cache in a second or two (the cache's keys name the libraries' build-ids: a rebuilt plugin
// recomputes).
inline std::filesystem::path tiny_drive_run(const std::string& mode) {
  static std::map<std::string, std::filesystem::path> runs;
  if (runs.count(mode)) return runs[mode];
  const auto shared = std::filesystem::path(FLOWCALIB_BUILD_DIR) / "test-runs" / ("drive_tiny-" + mode);
  std::filesystem::create_directories(shared.parent_path());
  const FileLock lock(shared.string() + ".lock");
  const auto c = run_flowcalib("run " + (std::filesystem::path(FLOWCALIB_SOURCE_DIR) / "tests/data/drive_tiny.yaml").string() +
                               " --out " + shared.string() + " --set run.threads=2 --set evaluation.mode=" + mode);
  INFO(c.output);
  REQUIRE(c.status == 0);
  const auto copy = temp_dir("drive-" + mode) / "run";
  std::filesystem::create_directories(copy);
  for (const auto& entry : std::filesystem::directory_iterator(shared))
    if (entry.path().filename() != "cache")
      std::filesystem::copy(entry.path(), copy / entry.path().filename(), std::filesystem::copy_options::recursive);
  return runs[mode] = copy / "default";
}

// detect's --extrinsic flag for E: x,y,z,roll,pitch,yaw.
inline std::string extrinsic_flag(const Eigen::Isometry3d& E) {
  const Eigen::Vector3d rpy = rpy_from_rotation(E.linear()) * kRadToDeg, t = E.translation();
  char text[256];
  std::snprintf(text, sizeof text, " --extrinsic %.9f,%.9f,%.9f,%.9f,%.9f,%.9f", t.x(), t.y(), t.z(), rpy.x(), rpy.y(), rpy.z());
  return text;
}

// A rotation about the vehicle's axes by these degrees, as an injected error is.
inline Eigen::Isometry3d vehicle_rotation(double roll, double pitch, double yaw) {
  SampleTruth t;
  t.angles_deg = Eigen::Vector3d(roll, pitch, yaw);
  return injection_transform(t, {});
}

}  // namespace flowcalib::test
