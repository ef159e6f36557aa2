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
  // Asks for `t`'s first slot ahead of an insert or find: misses in a map larger than the
  // cache overlap instead of queueing.
  void prefetch(Token t) const { __builtin_prefetch(&keys_[slot(t)]); }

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

// Calls `each(i)` for i in [0, n), `token(i)`'s slot of `map` asked for 16 steps ahead.
template <class Map, class TokenOf, class Each>
void prefetched(const Map& map, std::size_t n, const TokenOf& token, const Each& each) {
  constexpr std::size_t kAhead = 16;
  for (std::size_t i = 0; i < n; ++i) {
    if (i + kAhead < n) map.prefetch(token(i + kAhead));
    each(i);
  }
}

// Tokens in a bit array a few hundred kilobytes long, two bits of one word each: a table's
// rows whose tokens are not wanted are told apart in cache, where a TokenMap of millions
// of slots would miss on every row. It may say yes for a token not inserted, never no for
// one that was (2-5 % false yeses at its size).
class TokenFilter {
 public:
  explicit TokenFilter(std::size_t expected) {
    std::size_t words = 64;
    while (words * 8 < expected) words *= 2;  // 4-8 tokens a word: 8-16 bits each
    words_.assign(words, 0);
  }
  void insert(Token t) { words_[t.hi & (words_.size() - 1)] |= bits(t); }
  [[nodiscard]] bool may_contain(Token t) const { return (words_[t.hi & (words_.size() - 1)] & bits(t)) == bits(t); }

 private:
  static std::uint64_t bits(Token t) { return std::uint64_t{1} << (t.lo & 63) | std::uint64_t{1} << (t.lo >> 6 & 63); }
  std::vector<std::uint64_t> words_;
};

// What is wrong with one row (a field missing, say): read_table names the file and row.
struct RowError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// "[row, ..., row]" with simdjson's padding readable after its `size` bytes: a view into
// the table's mapping, or, where it could not be bracketed in place, a copy in `buffer`.
struct Chunk {
  const char* data = nullptr;
  std::size_t size = 0, capacity = 0;
  std::size_t end_offset = 0;  // where its rows end in the file
  std::unique_ptr<char[]> buffer;  // kept from one chunk to the next, never zeroed
  std::size_t buffer_capacity = 0;
};

// Cuts a table file, mapped privately into memory (the file itself is never written), into
// chunks of whole rows. A chunk's brackets are written over the separator between two rows
// (",\n" or "\n,"); rows separated by a lone ',' have no room for them, and that chunk is
// copied with its '['.
class RowChunks {
 public:
  // Chunks of about `bytes` (more where one row is longer).
  explicit RowChunks(const std::filesystem::path& file, std::size_t bytes = std::size_t{1} << 20);
  ~RowChunks();
  RowChunks(const RowChunks&) = delete;
  RowChunks& operator=(const RowChunks&) = delete;
  bool next(Chunk& chunk);  // false after the last
  // The mapping's pages before `offset`, whose rows are all parsed, leave the process's
  // memory (the page cache keeps them): a table is never whole in memory.
  void release_before(std::size_t offset);

 private:
  void emit(Chunk& chunk, std::size_t end);
  std::filesystem::path file_;
  std::size_t bytes_;
  char* map_ = nullptr;
  std::size_t size_ = 0, mapped_ = 0, released_ = 0;
  std::size_t start_ = 0;     // the next chunk's first row
  bool bracketed_ = false;    // its '[' is written at start_ - 1
  bool done_ = false;
};

// Calls `row(object, out)` for every row of `file`, a chunk's rows in order on one thread
// of `pool`; returns the chunks' `out`s in file order. simdjson's errors come out as
// "FILE: row N: ...", as do RowErrors; an Error a row throws passes unchanged (the first in
// file order).
template <class Out>
std::vector<Out> read_table(const std::filesystem::path& file, ThreadPool& pool, const std::function<void(od::object&, Out&)>& row,
                            std::size_t chunk_bytes = std::size_t{1} << 20) {
  RowChunks chunks(file, chunk_bytes);
  std::vector<od::parser> parsers(static_cast<std::size_t>(pool.threads()));  // task i runs on worker i % threads
  std::vector<Out> outs;
  std::size_t rows_before = 0;
  // 16 chunks a worker at a time (bench nuscenes: 1 MiB chunks as fast as 8 MiB ones, with
  // 100 MiB less at the peak; 256 KiB ones slower).
  std::vector<Chunk> batch(static_cast<std::size_t>(16 * pool.threads()));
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
        od::document doc = parser.iterate(batch[i].data, batch[i].size, batch[i].capacity);
        for (auto item : doc.get_array()) {
          od::object object = item.get_object();
          row(object, part[i]);
          ++rows[i];
        }
        if (doc.current_location().error() != simdjson::OUT_OF_BOUNDS) throw RowError("more after the ']' that closes the rows");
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
    if (n > 0) chunks.release_before(batch[n - 1].end_offset);
  }
  return outs;
}

}  // namespace flowcalib::nuscenes
