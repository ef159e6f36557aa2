// The small files of a log and of a KITTI sequence: the input's first byte picks which, the
// rest is its content. TUM and KITTI poses, times.txt and extrinsic.txt as a log folder's
// reader reads them (log_folder.hpp, pose_files.hpp); calib.txt and times.txt of a KITTI
// odometry sequence of one scan, as its dataset reads them.
#include <array>
#include <functional>

#include "flowcalib/data/log_folder.hpp"
#include "flowcalib/data/point_files.hpp"
#include "flowcalib/data/pose_files.hpp"
#include "flowcalib/util/error.hpp"
#include "fuzz_input.hpp"
#include "kitti_dataset.hpp"

namespace {

namespace fs = std::filesystem;

// A KITTI root of one sequence, one scan and its pose; `file` (calib.txt or times.txt) is the input.
void read_kitti(const std::string& file, std::string_view content) {
  static const fs::path root = [] {
    const auto r = flowcalib::fuzz::scratch() / "kitti";
    fs::create_directories(r / "sequences/00/velodyne");
    fs::create_directories(r / "poses");
    flowcalib::PointCloud one;
    one.points = flowcalib::Matrix3X::Ones(3, 1);
    flowcalib::write_point_file(r / "sequences/00/velodyne/000000.bin", one);
    flowcalib::fuzz::write_bytes(r / "poses/00.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
    return r;
  }();
  fs::remove(root / "sequences/00/calib.txt"), fs::remove(root / "sequences/00/times.txt");
  if (file != "calib.txt") flowcalib::fuzz::write_bytes(root / "sequences/00/calib.txt", "Tr: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  flowcalib::fuzz::write_bytes(root / "sequences/00" / file, content);
  flowcalib::KittiOptions o;
  o.root = root.string();
  o.sequences = {"00"};
  (void)flowcalib::KittiOdometryDataset(o);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view content(reinterpret_cast<const char*>(data + 1), size - 1);
  const std::array<std::function<void()>, 6> readers = {
      [&] { (void)flowcalib::read_tum_poses(flowcalib::fuzz::input_file("poses.tum", data + 1, size - 1)); },
      [&] { (void)flowcalib::read_kitti_poses(flowcalib::fuzz::input_file("poses.txt", data + 1, size - 1)); },
      [&] { (void)flowcalib::read_times(flowcalib::fuzz::input_file("times.txt", data + 1, size - 1)); },
      [&] {
        const auto file = flowcalib::fuzz::input_file("extrinsic.txt", data + 1, size - 1);
        (void)flowcalib::extrinsic_from_values(flowcalib::read_extrinsic_file(file), file.string());
      },
      [&] { read_kitti("calib.txt", content); },
      [&] { read_kitti("times.txt", content); }};
  try {
    readers[data[0] % readers.size()]();
  } catch (const flowcalib::Error&) {
  }
  return 0;
}
