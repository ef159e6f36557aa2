// PCD files (the Point Cloud Library's format, v0.7): DATA ascii or binary, any field order;
// x, y, z and, when present, intensity are read. binary_compressed is refused by name.
#include <cstring>
#include <fstream>
#include <sstream>

#include "flowcalib/error.hpp"
#include "pcd_file.hpp"

namespace flowcalib {
namespace fs = std::filesystem;
namespace {

struct Field {
  std::string name;
  int size = 4, count = 1;
  char type = 'F';
  std::size_t offset = 0;  // bytes into a binary point
  std::size_t column = 0;  // values into an ascii line
};

double decode(const char* p, const Field& f) {
  const auto get = [p]<typename T>(T) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  if (f.type == 'F') return f.size == 8 ? get(double{}) : get(float{});
  if (f.type == 'U') return f.size == 1 ? get(std::uint8_t{}) : f.size == 2 ? get(std::uint16_t{}) : get(std::uint32_t{});
  return f.size == 1 ? get(std::int8_t{}) : f.size == 2 ? get(std::int16_t{}) : get(std::int32_t{});
}

}  // namespace

PointCloud read_pcd(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": no such point file");
  const auto fail = [&](const std::string& why) { return Error(file.string() + ": " + why); };
  std::vector<Field> fields;
  long points = -1;
  std::string data, line;
  while (data.empty() && std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "FIELDS") {
      for (std::string name; words >> name;) fields.push_back({name});
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      for (auto& f : fields) {
        std::string v;
        if (!(words >> v)) throw fail(key + " has fewer entries than FIELDS");
        if (key == "TYPE") f.type = v[0];
        else (key == "SIZE" ? f.size : f.count) = std::stoi(v);
      }
    } else if (key == "POINTS") {
      words >> points;
    } else if (key == "DATA") {
      words >> data;
    }
  }
  if (data.empty()) throw fail("no DATA line: not a PCD file");
  if (data != "ascii" && data != "binary") throw fail("DATA " + data + " is not supported (ascii or binary)");
  if (points < 0) throw fail("no POINTS line");
  std::size_t stride = 0;
  const Field *x = nullptr, *y = nullptr, *z = nullptr, *intensity = nullptr;
  std::size_t columns = 0;
  for (auto& f : fields) {
    if (f.type != 'F' && f.type != 'U' && f.type != 'I') throw fail(std::string("unknown TYPE ") + f.type);
    f.offset = stride, f.column = columns;
    stride += static_cast<std::size_t>(f.size * f.count);
    columns += static_cast<std::size_t>(f.count);
  }
  for (const auto& f : fields) {
    if (f.name == "x") x = &f;
    if (f.name == "y") y = &f;
    if (f.name == "z") z = &f;
    if (f.name == "intensity") intensity = &f;
  }
  if (!x || !y || !z) throw fail("FIELDS lack x, y or z");
  PointCloud c;
  c.points.resize(3, points);
  if (intensity) c.intensity.resize(static_cast<std::size_t>(points));
  std::vector<char> raw(stride);
  std::vector<double> values;
  for (long i = 0; i < points; ++i) {
    if (data == "binary") {
      if (!in.read(raw.data(), static_cast<std::streamsize>(stride)))
        throw fail("truncated: " + std::to_string(i) + " of " + std::to_string(points) + " points");
      c.points.col(i) << decode(raw.data() + x->offset, *x), decode(raw.data() + y->offset, *y), decode(raw.data() + z->offset, *z);
      if (intensity) c.intensity[static_cast<std::size_t>(i)] = static_cast<float>(decode(raw.data() + intensity->offset, *intensity));
      continue;
    }
    if (!std::getline(in, line)) throw fail("truncated: " + std::to_string(i) + " of " + std::to_string(points) + " points");
    std::istringstream words(line);
    values.clear();
    for (std::string w; words >> w;) values.push_back(std::strtod(w.c_str(), nullptr));  // strtod reads nan
    const auto at = [&](std::size_t k) {
      if (k >= values.size()) throw fail("line of point " + std::to_string(i) + " has too few values");
      return values[k];
    };
    c.points.col(i) << at(x->column), at(y->column), at(z->column);
    if (intensity) c.intensity[static_cast<std::size_t>(i)] = static_cast<float>(at(intensity->column));
  }
  return c;
}

void write_pcd(const fs::path& file, const PointCloud& c) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\n"
      << "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH " << c.size() << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
      << c.size() << "\nDATA binary\n";
  for (Eigen::Index i = 0; i < c.size(); ++i) {
    const float p[4] = {static_cast<float>(c.points(0, i)), static_cast<float>(c.points(1, i)),
                        static_cast<float>(c.points(2, i)), c.intensity.empty() ? 0.0F : c.intensity[static_cast<std::size_t>(i)]};
    out.write(reinterpret_cast<const char*>(p), sizeof p);
  }
  if (!out) throw Error(file.string() + ": cannot write");
}

}  // namespace flowcalib
