#pragma once
// nuScenes tables read in chunks of whole rows, the chunks parsed in parallel: neither a
// table (v1.0-trainval's sample_data.json is over a gigabyte) nor simdjson's index of it is
// ever whole in memory. A table is a JSON array of flat objects (the nuScenes schema): a '{'
// outside a string starts a row, and no JSON string holds a raw line break, so a chunk can
// end before the first '{' of a line. Tokens are kept as their 128 bits.
#include <simdjson.h>

#include <algorithm>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <cstring>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "flowcalib/util/error.hpp"
#include "flowcalib/util/thread_pool.hpp"

namespace flowcalib::nuscenes {

namespace od = simdjson::ondemand;

struct Token {
  std::uint64_t hi = 0, lo = 0;
  friend auto operator<=>(const Token&, const Token&) = default;
};
// A token's 128 bits: 32 hex digits exactly, a multiple of 32 (Lyft's 64) folded 32 at a
// time; other text hashed. "" is Token{} (no link).
Token token_of(std::string_view text);

// Token -> V by open addressing: one probe into two flat arrays, where a node-based map
// costs a division and two cache misses (the tables of v1.0-trainval look up millions).
// The first value inserted for a token stays; Token{} is never a key.
template <class V>
class TokenMap {
 public:
  explicit TokenMap(std::size_t expected = 0) { rehash(expected); }
  bool insert(Token t, V v) {
    if (t == Token{}) return false;
    if (2 * (size_ + 1) > keys_.size()) rehash(2 * size_ + 16);
    std::size_t i = slot(t);
    for (; keys_[i] != Token{}; i = (i + 1) & mask_)
      if (keys_[i] == t) return false;
    keys_[i] = t, values_[i] = std::move(v), ++size_;
    return true;
  }
  [[nodiscard]] const V* find(Token t) const {
    if (t == Token{}) return nullptr;
    for (std::size_t i = slot(t); keys_[i] != Token{}; i = (i + 1) & mask_)
      if (keys_[i] == t) return &values_[i];
    return nullptr;
  }
  [[nodiscard]] bool contains(Token t) const { return find(t) != nullptr; }

 private:
  [[nodiscard]] std::size_t slot(Token t) const { return static_cast<std::size_t>(t.hi ^ t.lo) & mask_; }
  void rehash(std::size_t expected) {
    std::size_t capacity = 16;
    while (capacity < 2 * expected) capacity *= 2;
    if (capacity <= keys_.size()) return;
    auto keys = std::exchange(keys_, std::vector<Token>(capacity));
    auto values = std::exchange(values_, std::vector<V>(capacity));
    mask_ = capacity - 1, size_ = 0;
    for (std::size_t i = 0; i < keys.size(); ++i)
      if (keys[i] != Token{}) insert(keys[i], std::move(values[i]));
  }
  std::vector<Token> keys_;
  std::vector<V> values_;
  std::size_t size_ = 0, mask_ = 0;
};

// What is wrong with one row (a field missing, say): read_table names the file and row.
struct RowError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// "[row, ..., row]" with simdjson's padding after `size` bytes.
// Its buffer is kept from one chunk to the next and never zeroed.
struct Chunk {
  std::unique_ptr<char[]> bytes;
  std::size_t capacity = 0, size = 0;
  void reserve(std::size_t n) {
    if (n <= capacity) return;
    auto grown = std::make_unique_for_overwrite<char[]>(n);
    if (size > 0) std::memcpy(grown.get(), bytes.get(), size);
    bytes = std::move(grown), capacity = n;
  }
};

// Cuts a table file into chunks of whole rows, each read straight into its own buffer.
class RowChunks {
 public:
  // Chunks of about `bytes` (more where one row is longer).
  explicit RowChunks(const std::filesystem::path& file, std::size_t bytes = std::size_t{8} << 20);
  ~RowChunks();
  RowChunks(const RowChunks&) = delete;
  RowChunks& operator=(const RowChunks&) = delete;
  bool next(Chunk& chunk);  // false after the last

 private:
  void read_into(Chunk& chunk);
  std::filesystem::path file_;
  std::size_t bytes_;
  int fd_ = -1;
  std::vector<char> carry_;  // the start of the row a chunk cut off
  bool started_ = false, eof_ = false, done_ = false;
};

// Calls `row(object, out)` for every row of `file`, a chunk's rows in order on one thread
// of `pool`; returns the chunks' `out`s in file order. simdjson's errors come out as
// "FILE: row N: ...", as do RowErrors; an Error a row throws passes unchanged (the first in
// file order).
template <class Out>
std::vector<Out> read_table(const std::filesystem::path& file, ThreadPool& pool, const std::function<void(od::object&, Out&)>& row,
                            std::size_t chunk_bytes = std::size_t{8} << 20) {
  RowChunks chunks(file, chunk_bytes);
  std::vector<od::parser> parsers(static_cast<std::size_t>(pool.threads()));  // task i runs on worker i % threads
  std::vector<Out> outs;
  std::size_t rows_before = 0;
  std::vector<Chunk> batch(static_cast<std::size_t>(2 * pool.threads()));
  for (bool more = true; more;) {
    std::size_t n = 0;
    while (n < batch.size() && (more = chunks.next(batch[n]))) ++n;
    std::vector<Out> part(n);
    std::vector<std::size_t> rows(n, 0);
    std::vector<std::exception_ptr> failed(n);
    std::vector<std::string> parse_error(n);
    pool.run(static_cast<int>(n), [&](int i) {
      auto& parser = parsers[static_cast<std::size_t>(i % pool.threads())];
      try {
        od::document doc = parser.iterate(batch[i].bytes.get(), batch[i].size, batch[i].capacity);
        for (auto item : doc.get_array()) {
          od::object object = item.get_object();
          row(object, part[i]);
          ++rows[i];
        }
      } catch (const simdjson::simdjson_error& e) {
        parse_error[i] = e.what();
      } catch (const RowError& e) {
        parse_error[i] = e.what();
      } catch (...) {
        failed[i] = std::current_exception();
      }
    });
    for (std::size_t i = 0; i < n; ++i) {
      if (!parse_error[i].empty()) throw Error(file.string() + ": row " + std::to_string(rows_before + rows[i]) + ": " + parse_error[i]);
      if (failed[i]) std::rethrow_exception(failed[i]);
      rows_before += rows[i];
      outs.push_back(std::move(part[i]));
    }
  }
  return outs;
}

}  // namespace flowcalib::nuscenes
