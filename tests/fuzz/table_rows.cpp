// The chunked table reader against itself: the input, after its first byte, as a nuScenes
// table read in chunks of 1-64 bytes (the first byte says how many) and in one chunk. Both
// must give the same rows, field by field, or both fail with an Error: where a chunk is cut
// and bracketed never changes what is read. Rows are flat objects, as the reader asks: one
// holding an object is an Error here, however the table is cut.
#include <optional>
#include <vector>

#include "flowcalib/util/error.hpp"
#include "flowcalib/util/thread_pool.hpp"
#include "fuzz_input.hpp"
#include "table_rows.hpp"

namespace {

namespace od = flowcalib::nuscenes::od;
using Rows = std::vector<std::string>;  // a row: its keys and values in order, as text

void append(od::value value, std::string& out) {
  switch (value.type()) {
    case od::json_type::array:
      out += '[';
      for (auto item : value.get_array()) append(item.value(), out), out += ',';
      out += ']';
      break;
    case od::json_type::object: throw flowcalib::Error("a row holds an object");  // rows are flat (table_rows.hpp)
    case od::json_type::string: out += '"', out += std::string_view(value.get_string()), out += '"'; break;
    default: out += value.raw_json_token();  // a number, true, false or null as written
  }
}

std::optional<Rows> rows_of(const std::filesystem::path& file, std::size_t chunk_bytes) {
  static flowcalib::ThreadPool pool(2);
  try {
    Rows all;
    for (auto& part : flowcalib::nuscenes::read_table<Rows>(file, pool, [](od::object& row, Rows& out) {
           std::string text;
           for (auto field : row) text += std::string_view(field.unescaped_key()), text += ':', append(field.value(), text), text += ',';
           out.push_back(std::move(text));
         }, chunk_bytes))
      all.insert(all.end(), part.begin(), part.end());
    return all;
  } catch (const flowcalib::Error&) {
    return std::nullopt;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const auto file = flowcalib::fuzz::scratch() / "table.json";
  flowcalib::fuzz::write_bytes(file, {reinterpret_cast<const char*>(data + 1), size - 1});
  const auto chunked = rows_of(file, 1 + data[0] % 64), whole = rows_of(file, std::size_t{1} << 20);
  if (chunked.has_value() != whole.has_value() || (chunked && *chunked != *whole)) std::abort();
  return 0;
}
