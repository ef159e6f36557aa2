#pragma once
// What the fuzz targets share. The readers read files, so each input is written to a file in
// a folder of this process's own; a reader may fail only with flowcalib::Error (a one-line
// message naming the file): any other exception escapes and libFuzzer reports it, as it
// reports a crash, a sanitizer finding, a leak, a hang or a blown memory limit.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace flowcalib::fuzz {

// TMPDIR/flowcalib-fuzz-PID, made on first use and removed at exit.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("flowcalib-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] { std::error_code ignored; std::filesystem::remove_all(scratch(), ignored); });
    return d;
  }();
  return dir;
}

inline void write_bytes(const std::filesystem::path& file, std::string_view bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The input as the file `name` of the scratch folder.
inline std::filesystem::path input_file(const std::string& name, const std::uint8_t* data, std::size_t size) {
  auto file = scratch() / name;
  write_bytes(file, {reinterpret_cast<const char*>(data), size});
  return file;
}

}  // namespace flowcalib::fuzz
