// PCD files (the Point Cloud Library's format, v0.7): DATA ascii or binary, any field order;
// x, y, z and, when present, intensity are read. binary_compressed is refused by name.
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <fstream>
#include <sstream>

#include "flowcalib/util/error.hpp"
#include "flowcalib/util/text.hpp"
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

// A header integer, whole and within [low, high]; an Error naming the key otherwise.
long header_integer(const std::string& key, const std::string& word, long low, long high, const std::function<Error(std::string)>& fail) {
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(word.c_str(), &end, 10);
  if (word.empty() || *end != '\0' || errno == ERANGE) throw fail(key + " '" + clipped(word) + "' is not an integer");
  if (v < low || v > high) throw fail(key + " " + word + " is outside " + std::to_string(low) + ".." + std::to_string(high));
  return v;
}

// The sizes PCD allows for each type.
bool valid_size(char type, int size) { return type == 'F' ? size == 4 || size == 8 : size == 1 || size == 2 || size == 4; }

}  // namespace

PointCloud read_pcd(const fs::path& file) {
  (void)point_file_size(file);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot open");
  const std::function<Error(std::string)> fail = [&](const std::string& why) { return Error(file.string() + ": " + why); };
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
        if (key == "TYPE") f.type = v.size() == 1 ? v[0] : '?';
        else if (key == "SIZE") f.size = static_cast<int>(header_integer("SIZE", v, 1, 8, fail));
        else f.count = static_cast<int>(header_integer("COUNT", v, 1, 1 << 16, fail));
      }
    } else if (key == "POINTS") {
      std::string v;
      words >> v;
      points = header_integer("POINTS", v, 0, static_cast<long>(kMaxPointsPerFile), fail);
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
    if (f.type != 'F' && f.type != 'U' && f.type != 'I') throw fail("field " + f.name + ": unknown TYPE (F, U or I)");
    if (!valid_size(f.type, f.size)) throw fail("field " + f.name + ": SIZE " + std::to_string(f.size) + " for TYPE " + f.type);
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
  // The header's count against what the file can hold, before anything is allocated: a
  // binary point is `stride` bytes, an ascii one at least two characters a value.
  const auto body = static_cast<std::uintmax_t>(fs::file_size(file)) - static_cast<std::uintmax_t>(in.tellg());
  const auto least = static_cast<std::uintmax_t>(points) * (data == "binary" ? stride : 2 * columns - 1);
  if (least > body)
    throw fail("truncated: POINTS " + std::to_string(points) + " need at least " + std::to_string(least) + " bytes, the file has " +
               std::to_string(body) + " after its header");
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
    for (std::string w; words >> w;) {
      char* end = nullptr;
      values.push_back(std::strtod(w.c_str(), &end));  // strtod reads nan and inf, dropped later as invalid points
      if (*end != '\0') throw fail("point " + std::to_string(i) + ": '" + clipped(w) + "' is not a number");
    }
    if (values.size() != columns)
      throw fail("point " + std::to_string(i) + " has " + std::to_string(values.size()) + " values, the fields " + std::to_string(columns));
    c.points.col(i) << values[x->column], values[y->column], values[z->column];
    if (intensity) c.intensity[static_cast<std::size_t>(i)] = static_cast<float>(values[intensity->column]);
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
