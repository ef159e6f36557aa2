#include "flowcalib/pipeline/record_cache.hpp"

#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

#include "flowcalib/util/rng.hpp"

namespace flowcalib {
namespace {

constexpr std::uint32_t kMagic = 0x46435231;  // "FCR1"
constexpr std::uint32_t kVersion = 5;  // 5: the data's fingerprint
// A file: magic, version, the payload's size and hash (u64 each), the payload.
constexpr std::size_t kHeaderSize = 2 * sizeof(std::uint32_t) + 2 * sizeof(std::uint64_t);

struct Writer {
  std::ostringstream out;
  template <class T>
  void pod(const T& v) { out.write(reinterpret_cast<const char*>(&v), sizeof v); }
  void str(const std::string& s) {
    pod(static_cast<std::uint64_t>(s.size()));
    out.write(s.data(), static_cast<std::streamsize>(s.size()));
  }
  template <class M>
  void matrix(const M& m) {
    pod(static_cast<std::int64_t>(m.rows()));
    pod(static_cast<std::int64_t>(m.cols()));
    out.write(reinterpret_cast<const char*>(m.data()), static_cast<std::streamsize>(sizeof(typename M::Scalar) * m.size()));
  }
};

// Reads a payload from its front; a count is checked against the bytes left before anything
// is allocated for it.
struct Reader {
  std::string_view in;
  void take(void* out, std::size_t n) {
    if (n > in.size()) throw std::runtime_error("truncated");
    if (n) std::memcpy(out, in.data(), n);
    in.remove_prefix(n);
  }
  template <class T>
  T pod() {
    T v{};
    take(&v, sizeof v);
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    if (n > (1u << 20)) throw std::runtime_error("bad string");
    if (n > in.size()) throw std::runtime_error("truncated");
    std::string s(n, '\0');
    take(s.data(), n);
    return s;
  }
  template <class M>
  M matrix() {
    const auto rows = pod<std::int64_t>(), cols = pod<std::int64_t>();
    constexpr std::int64_t kMaxValues = std::int64_t{1} << 30;  // each bound first: the product must not overflow
    if (rows < 0 || cols < 0 || rows > kMaxValues || cols > kMaxValues || rows * cols > kMaxValues) throw std::runtime_error("bad matrix");
    if ((M::RowsAtCompileTime != Eigen::Dynamic && rows != M::RowsAtCompileTime) ||
        (M::ColsAtCompileTime != Eigen::Dynamic && cols != M::ColsAtCompileTime))
      throw std::runtime_error("bad matrix shape");
    const auto bytes = sizeof(typename M::Scalar) * static_cast<std::size_t>(rows * cols);
    if (bytes > in.size()) throw std::runtime_error("truncated");
    Eigen::Matrix<typename M::Scalar, Eigen::Dynamic, Eigen::Dynamic> m(rows, cols);
    take(m.data(), bytes);
    return M(m);
  }
};

}  // namespace

void save_record(const std::filesystem::path& file, const SampleRecord& r) {
  Writer w;
  w.str(r.id), w.str(r.split), w.str(r.skip_reason), w.pod(r.seconds);
  w.str(r.scene), w.pod(r.time), w.pod(r.knock_time), w.pod(r.data_fingerprint);
  w.matrix(r.truth.angles_deg);
  for (const bool p : r.truth.perturbed) w.pod(static_cast<std::uint8_t>(p));
  w.pod(static_cast<std::uint8_t>(r.truth.frame));
  w.pod(r.stats);
  const auto& in = r.input;
  w.matrix(in.axes);
  w.matrix(in.flow.anchor);
  w.pod(static_cast<std::uint64_t>(in.flow.steps.size()));
  for (std::size_t k = 0; k < in.flow.steps.size(); ++k) w.matrix(in.flow.steps[k]), w.pod(in.flow.dt[k]);
  w.pod(static_cast<std::uint64_t>(in.features.size()));
  for (const auto& [name, block] : in.features) w.str(name), w.matrix(block);
  w.pod(static_cast<std::uint64_t>(in.ground.size()));
  for (const auto& g : in.ground) w.matrix(g.normal), w.pod(g.offset), w.pod(g.inliers);
  const std::string payload = w.out.str();
  Writer header;
  header.pod(kMagic), header.pod(kVersion), header.pod(static_cast<std::uint64_t>(payload.size())), header.pod(hash_string(payload));
  write_file_atomic(file, header.out.str() + payload);
}

CachedRecord load_record(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return {};
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto bad = [&](const std::string& why) { return CachedRecord{std::nullopt, file.string() + ": " + why}; };
  std::uint32_t magic = 0, version = 0;
  std::uint64_t size = 0, hash = 0;
  if (bytes.size() < kHeaderSize) return bad("truncated (" + std::to_string(bytes.size()) + " bytes)");
  std::memcpy(&magic, bytes.data(), 4), std::memcpy(&version, bytes.data() + 4, 4);
  std::memcpy(&size, bytes.data() + 8, 8), std::memcpy(&hash, bytes.data() + 16, 8);
  if (magic != kMagic) return bad("not a record file");
  if (version != kVersion) return bad("record format " + std::to_string(version) + ", this build reads " + std::to_string(kVersion));
  const std::string_view payload(bytes.data() + kHeaderSize, bytes.size() - kHeaderSize);
  if (payload.size() != size) return bad("truncated: " + std::to_string(payload.size()) + " of " + std::to_string(size) + " bytes");
  if (hash_string(payload) != hash) return bad("checksum mismatch");
  try {
    Reader r{payload};
    SampleRecord s;
    s.id = r.str(), s.split = r.str(), s.skip_reason = r.str(), s.seconds = r.pod<double>();
    s.scene = r.str(), s.time = r.pod<double>(), s.knock_time = r.pod<double>(), s.data_fingerprint = r.pod<std::uint64_t>();
    s.truth.angles_deg = r.matrix<Eigen::Vector3d>();
    for (auto& p : s.truth.perturbed) p = r.pod<std::uint8_t>() != 0;
    const auto frame = r.pod<std::uint8_t>();
    if (frame > static_cast<std::uint8_t>(AxisFrame::Lidar)) throw std::runtime_error("bad axis frame");
    s.truth.frame = static_cast<AxisFrame>(frame);
    s.stats = r.pod<PreprocessStats>();
    s.input.id = s.id;
    s.input.axes = r.matrix<Eigen::Matrix3d>();
    s.input.flow.anchor = r.matrix<Matrix3X>();
    const auto steps = r.pod<std::uint64_t>();
    if (steps > 1000) throw std::runtime_error("bad step count");
    for (std::uint64_t k = 0; k < steps; ++k)
      s.input.flow.steps.push_back(r.matrix<Matrix3X>()), s.input.flow.dt.push_back(r.pod<double>());
    const auto blocks = r.pod<std::uint64_t>();
    if (blocks > 1000) throw std::runtime_error("bad block count");
    for (std::uint64_t k = 0; k < blocks; ++k) {
      auto name = r.str();
      s.input.features[name] = r.matrix<Eigen::MatrixXf>();
    }
    const auto planes = r.pod<std::uint64_t>();
    if (planes > 1000) throw std::runtime_error("bad plane count");
    for (std::uint64_t k = 0; k < planes; ++k) {
      Plane g;
      g.normal = r.matrix<Eigen::Vector3d>();
      g.offset = r.pod<double>();
      g.inliers = r.pod<Eigen::Index>();
      s.input.ground.push_back(g);
    }
    if (!r.in.empty()) throw std::runtime_error("trailing bytes");
    return {std::move(s), {}};
  } catch (const std::exception& ex) {
    return bad(ex.what());
  }
}

}  // namespace flowcalib
