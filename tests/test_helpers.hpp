#pragma once
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <sys/file.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <vector>

#include "flowcalib/util/rng.hpp"

namespace flowcalib::test {

// A fresh temporary folder per call; all are removed when the test program ends.
inline std::filesystem::path temp_dir(const std::string& name) {
  struct Cleanup {
    std::vector<std::filesystem::path> dirs;
    ~Cleanup() {
      std::error_code ignored;
      for (const auto& d : dirs) std::filesystem::remove_all(d, ignored);
    }
  };
  static Cleanup cleanup;
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path() /
                   ("flowcalib-test-" + name + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  cleanup.dirs.push_back(dir);
  return dir;
}

// An exclusive lock on `file` (made if missing) while the object lives: flock(2), which
// the system drops if the process dies.
class FileLock {
 public:
  explicit FileLock(const std::filesystem::path& file) : fd_(::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644)) {
    if (fd_ < 0 || ::flock(fd_, LOCK_EX) != 0) throw std::runtime_error(file.string() + ": cannot lock");
  }
  ~FileLock() { ::close(fd_); }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_;
};

inline void write(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file) << text;
}

inline std::string read(const std::filesystem::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), {}};
}

// A run of 12 samples in about a second: 2 training scenes, 1 test scene of 2.5 s, seen by a
// coarse LiDAR (360 columns a turn): the tests that run it check files, counts and errors.
inline const std::string kTinyExperiment = R"(name: tiny
run: {threads: 2}
dataset: {source: synthetic, train_scenes: 2, test_scenes: 1, seconds: 2.5, azimuth_steps: 360}
sample: {frames: 3}
flow: {plugin: icp}
features: [{plugin: geometric}, {plugin: motion_cues}]
detector: {plugin: motion_geometry}
)";

// `text` written as exp.yaml in a fresh folder; its path.
inline std::filesystem::path experiment_file(const std::string& text) {
  const auto dir = temp_dir("exp");
  write(dir / "exp.yaml", text);
  return dir / "exp.yaml";
}

struct Command {
  int status = 0;
  std::string output;  // stdout and stderr
};

inline Command run_flowcalib(const std::string& args, const std::string& environment = "") {
  const auto out = temp_dir("cmd") / "out.txt";
  const std::string cmd = environment + " " + std::string(FLOWCALIB_BIN) + " " + args + " > " + out.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(out);
  Command c;
  c.output.assign(std::istreambuf_iterator<char>(in), {});
  c.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return c;
}

}  // namespace flowcalib::test
