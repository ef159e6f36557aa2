#include "flowcalib/record_cache.hpp"

#include <fstream>
#include <sstream>

namespace flowcalib {
namespace {

constexpr std::uint32_t kMagic = 0x46435231;  // "FCR1"
constexpr std::uint32_t kVersion = 2;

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

struct Reader {
  std::istream& in;
  template <class T>
  T pod() {
    T v{};
    if (!in.read(reinterpret_cast<char*>(&v), sizeof v)) throw std::runtime_error("truncated");
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    if (n > (1u << 20)) throw std::runtime_error("bad string");
    std::string s(n, '\0');
    if (!in.read(s.data(), static_cast<std::streamsize>(n))) throw std::runtime_error("truncated");
    return s;
  }
  template <class M>
  M matrix() {
    const auto rows = pod<std::int64_t>(), cols = pod<std::int64_t>();
    if (rows < 0 || cols < 0 || rows * cols > (1LL << 30)) throw std::runtime_error("bad matrix");
    if ((M::RowsAtCompileTime != Eigen::Dynamic && rows != M::RowsAtCompileTime) ||
        (M::ColsAtCompileTime != Eigen::Dynamic && cols != M::ColsAtCompileTime))
      throw std::runtime_error("bad matrix shape");
    Eigen::Matrix<typename M::Scalar, Eigen::Dynamic, Eigen::Dynamic> m(rows, cols);
    if (!in.read(reinterpret_cast<char*>(m.data()), static_cast<std::streamsize>(sizeof(typename M::Scalar) * m.size())))
      throw std::runtime_error("truncated");
    return M(m);
  }
};

}  // namespace

void save_record(const std::filesystem::path& file, const SampleRecord& r) {
  Writer w;
  w.pod(kMagic), w.pod(kVersion);
  w.str(r.id), w.str(r.split), w.str(r.skip_reason), w.pod(r.seconds);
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
  w.pod(kMagic);
  write_file_atomic(file, w.out.str());
}

std::optional<SampleRecord> load_record(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  try {
    Reader r{in};
    if (r.pod<std::uint32_t>() != kMagic || r.pod<std::uint32_t>() != kVersion) return std::nullopt;
    SampleRecord s;
    s.id = r.str(), s.split = r.str(), s.skip_reason = r.str(), s.seconds = r.pod<double>();
    s.truth.angles_deg = r.matrix<Eigen::Vector3d>();
    for (auto& p : s.truth.perturbed) p = r.pod<std::uint8_t>() != 0;
    const auto frame = r.pod<std::uint8_t>();
    if (frame > static_cast<std::uint8_t>(AxisFrame::Lidar)) return std::nullopt;
    s.truth.frame = static_cast<AxisFrame>(frame);
    s.stats = r.pod<PreprocessStats>();
    s.input.id = s.id;
    s.input.axes = r.matrix<Eigen::Matrix3d>();
    s.input.flow.anchor = r.matrix<Matrix3X>();
    const auto steps = r.pod<std::uint64_t>();
    if (steps > 1000) return std::nullopt;
    for (std::uint64_t k = 0; k < steps; ++k)
      s.input.flow.steps.push_back(r.matrix<Matrix3X>()), s.input.flow.dt.push_back(r.pod<double>());
    const auto blocks = r.pod<std::uint64_t>();
    if (blocks > 1000) return std::nullopt;
    for (std::uint64_t k = 0; k < blocks; ++k) {
      auto name = r.str();
      s.input.features[name] = r.matrix<Eigen::MatrixXf>();
    }
    const auto planes = r.pod<std::uint64_t>();
    if (planes > 1000) return std::nullopt;
    for (std::uint64_t k = 0; k < planes; ++k) {
      Plane g;
      g.normal = r.matrix<Eigen::Vector3d>();
      g.offset = r.pod<double>();
      g.inliers = r.pod<Eigen::Index>();
      s.input.ground.push_back(g);
    }
    if (r.pod<std::uint32_t>() != kMagic) return std::nullopt;
    return s;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

}  // namespace flowcalib
