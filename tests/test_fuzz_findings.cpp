// What the fuzzers (tests/fuzz) found, each kept as a regression test. Several were undefined
// behaviour that a release build runs through silently: the sanitizer suite is where these
// tests fail if the defect comes back.
#include <catch2/catch.hpp>

#include <cstring>
#include <limits>

#include "flowcalib/data/point_files.hpp"
#include "flowcalib/nn/nn.hpp"
#include "flowcalib/pipeline/preprocess.hpp"
#include "flowcalib/pipeline/record_cache.hpp"
#include "flowcalib/util/rng.hpp"
#include "test_helpers.hpp"

using namespace flowcalib;
namespace fs = std::filesystem;

// nuscenes_bin: a float ring past 255 (or NaN) was cast to uint8, undefined behaviour. Such a
// point is made invalid, and dropped and counted with the others.
TEST_CASE("a nuScenes point whose ring is no laser's number is dropped as invalid") {
  const auto file = test::temp_dir("ring") / "a.pcd.bin";
  const std::vector<float> raw = {1, 2, 3, 9, 31, 4, 5, 6, 9, 300, 7, 8, 9, 9, std::numeric_limits<float>::quiet_NaN(), 1, 1, 1, 9, -1};
  test::write(file, std::string(reinterpret_cast<const char*>(raw.data()), raw.size() * sizeof(float)));
  auto c = read_point_file(file);
  REQUIRE(c.size() == 4);
  CHECK(c.ring[0] == 31);
  CHECK(c.points.col(0).isApprox(Eigen::Vector3d(1, 2, 3)));
  CHECK(drop_invalid(c) == 3);
  CHECK(c.size() == 1);
}

// cache_record: a matrix of 2^53 x 2^41 values multiplied its bounds in int64 before
// checking them, a signed overflow; now each bound is checked first.
TEST_CASE("a cache record whose matrix claims more values than an int64 holds is refused, not overflowed") {
  const auto file = test::temp_dir("record") / "1.rec";
  save_record(file, SampleRecord{});
  auto bytes = test::read(file);
  // A default record: the 24-byte header, three empty strings, seconds, an empty scene,
  // time, knock time and fingerprint, then the first matrix's rows and cols.
  constexpr std::size_t kRows = 24 + 3 * 8 + 8 + 8 + 3 * 8;
  const std::int64_t rows = std::int64_t{1} << 53, cols = std::int64_t{1} << 41;
  REQUIRE(bytes.size() > kRows + 16);
  std::memcpy(bytes.data() + kRows, &rows, 8);
  std::memcpy(bytes.data() + kRows + 8, &cols, 8);
  const std::uint64_t hash = hash_string(std::string_view(bytes).substr(24));
  std::memcpy(bytes.data() + 16, &hash, 8);
  test::write(file, bytes);
  const auto back = load_record(file);
  CHECK_FALSE(back.record);
  CHECK_THAT(back.problem, Catch::Contains("1.rec: bad matrix"));
}

// model_file: a tensor of 0 x 2^31 holds no value, but its finiteness check walked every
// column: one such input ran past the fuzzer's 10-second limit. An empty tensor is not scanned.
TEST_CASE("a model file of empty tensors with two billion columns loads at once") {
  const auto file = test::temp_dir("model") / "model.fcm";
  std::string bytes = "FLOWCALIB-MODEL\nkind k\nversion 1\nheader 0\ntensors 64\n";
  const std::int64_t shape[2] = {0, std::int64_t{1} << 31};
  for (int i = 0; i < 64; ++i) bytes.append(reinterpret_cast<const char*>(shape), sizeof shape);
  test::write(file, bytes);
  const auto model = nn::load_model(file, "k", 1);
  REQUIRE(model.tensors.size() == 64);
  CHECK(model.tensors[63].cols() == shape[1]);
  CHECK(model.tensors[63].size() == 0);
}
