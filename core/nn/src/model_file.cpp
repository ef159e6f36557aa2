// Model file layout, all little-endian:
//   "FLOWCALIB-MODEL\n", then text lines "kind <kind>", "version <n>", "header <bytes>",
//   the header's YAML, "tensors <count>", and per tensor int64 rows, int64 cols and
//   rows * cols float32 in column order; nothing after.
#include <cstdint>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "flowcalib/nn/nn.hpp"
#include "flowcalib/util/atomic_file.hpp"
#include "flowcalib/util/error.hpp"

namespace flowcalib::nn {
namespace {

constexpr const char* kMagic = "FLOWCALIB-MODEL";

template <class T>
void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

class Reader {
 public:
  Reader(std::string bytes, std::filesystem::path path) : bytes_(std::move(bytes)), path_(std::move(path)) {}
  std::string line(const std::string& what) {
    const auto end = bytes_.find('\n', at_);
    if (end == std::string::npos) fail("no " + what + " line");
    std::string s = bytes_.substr(at_, end - at_);
    at_ = end + 1;
    return s;
  }
  // "<key> <value>" with the key checked.
  std::string field(const std::string& key) {
    const std::string s = line(key);
    if (s.rfind(key + " ", 0) != 0) fail("expected '" + key + "', read '" + s.substr(0, 40) + "'");
    return s.substr(key.size() + 1);
  }
  long number(const std::string& key) {
    const std::string s = field(key);
    char* end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || *end != '\0' || v < 0) fail(key + " '" + s + "' is not a count");
    return v;
  }
  std::string bytes(std::size_t n, const std::string& what) {
    if (bytes_.size() - at_ < n) fail("truncated in " + what);
    std::string s = bytes_.substr(at_, n);
    at_ += n;
    return s;
  }
  template <class T>
  T get(const std::string& what) {
    T v;
    std::memcpy(&v, bytes(sizeof v, what).data(), sizeof v);
    return v;
  }
  [[nodiscard]] bool done() const { return at_ == bytes_.size(); }
  [[noreturn]] void fail(const std::string& why) const { throw Error(path_.string() + ": not a readable model file: " + why); }

 private:
  std::string bytes_;
  std::filesystem::path path_;
  std::size_t at_ = 0;
};

}  // namespace

void save_model(const std::filesystem::path& path, const ModelFile& model) {
  std::string out = std::string(kMagic) + "\nkind " + model.kind + "\nversion " + std::to_string(model.version) +
                    "\nheader " + std::to_string(model.header.size()) + "\n" + model.header + "tensors " +
                    std::to_string(model.tensors.size()) + "\n";
  for (const auto& t : model.tensors) {
    put<std::int64_t>(out, t.rows());
    put<std::int64_t>(out, t.cols());
    out.append(reinterpret_cast<const char*>(t.data()), static_cast<std::size_t>(t.size()) * sizeof(float));
  }
  write_file_atomic(path, out);
}

void check_model_param(const std::string& path, const std::string& key) {
  if (!path.empty() && !std::filesystem::is_regular_file(path)) throw Error(key + ": '" + path + "' is not a file");
}

double header_number(const std::filesystem::path& file, const std::string& key, const std::string& text, bool integer) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(v) || (integer && v != std::floor(v)))
    throw Error(file.string() + ": the model's header: " + key + " '" + text + "' is not " + (integer ? "an integer" : "a number"));
  return v;
}

ModelFile load_model(const std::filesystem::path& path, const std::string& kind, int version) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string() + ": cannot open the model file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  Reader r(buffer.str(), path);
  if (r.line("magic") != kMagic) r.fail("it does not start with " + std::string(kMagic));
  ModelFile m;
  m.kind = r.field("kind");
  if (m.kind != kind) throw Error(path.string() + ": a model of kind '" + m.kind + "', not '" + kind + "'");
  m.version = static_cast<int>(r.number("version"));
  if (m.version != version)
    throw Error(path.string() + ": model file version " + std::to_string(m.version) + ", this build reads version " +
                std::to_string(version) + "; train the model again");
  m.header = r.bytes(static_cast<std::size_t>(r.number("header")), "the header");
  const long count = r.number("tensors");
  for (long i = 0; i < count; ++i) {
    const std::string what = "tensor " + std::to_string(i);
    const auto rows = r.get<std::int64_t>(what), cols = r.get<std::int64_t>(what);
    if (rows < 0 || cols < 0 || rows > (1LL << 31) || cols > (1LL << 31) || rows * cols > (1LL << 31))
      r.fail(what + " has a shape of " + std::to_string(rows) + " x " + std::to_string(cols));
    const std::string data = r.bytes(static_cast<std::size_t>(rows * cols) * sizeof(float), what);  // the file holds it: now allocate
    Tensor t(rows, cols);
    if (!data.empty()) std::memcpy(t.data(), data.data(), data.size());
    // An empty tensor is not scanned: Eigen would walk all of a 0 x 2^31 shape's columns.
    if (t.size() > 0 && !t.allFinite()) r.fail(what + " holds non-finite values");
    m.tensors.push_back(std::move(t));
  }
  if (!r.done()) r.fail("bytes after the last tensor");
  return m;
}

}  // namespace flowcalib::nn
