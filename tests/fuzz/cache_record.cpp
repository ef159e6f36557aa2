// A run's cache record. A record carries its payload's size and checksum, which random
// bytes never match; so that the fuzzer reaches the payload's reader, the input's size and
// checksum fields (bytes 8-23, after magic and version) are set to the payload's before it
// is read. load_record never throws: a bad record is a problem string, and a record read
// back has none.
#include <cstring>

#include "flowcalib/pipeline/record_cache.hpp"
#include "flowcalib/util/rng.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kHeader = 24;
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (bytes.size() >= kHeader) {
    const std::string_view payload(bytes.data() + kHeader, bytes.size() - kHeader);
    const std::uint64_t length = payload.size(), hash = flowcalib::hash_string(payload);
    std::memcpy(bytes.data() + 8, &length, 8);
    std::memcpy(bytes.data() + 16, &hash, 8);
  }
  const auto file = flowcalib::fuzz::scratch() / "sample.rec";
  flowcalib::fuzz::write_bytes(file, bytes);
  const auto cached = flowcalib::load_record(file);
  if (cached.record.has_value() == !cached.problem.empty()) __builtin_trap();
  return 0;
}
