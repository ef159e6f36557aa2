#include "table_rows.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cstring>

#include "flowcalib/util/rng.hpp"

namespace flowcalib::nuscenes {
namespace {

bool is_space(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }

constexpr auto kHexDigit = [] {
  std::array<std::int8_t, 256> t{};
  t.fill(-1);
  for (int c = 0; c < 10; ++c) t['0' + c] = static_cast<std::int8_t>(c);
  for (int c = 0; c < 6; ++c) t['a' + c] = t['A' + c] = static_cast<std::int8_t>(10 + c);
  return t;
}();

// 16 hex digits as a number; `bad` turns negative at a character that is none.
std::uint64_t hex16(const char* p, int& bad) {
  std::uint64_t v = 0;
  for (int i = 0; i < 16; ++i) {
    const int d = kHexDigit[static_cast<unsigned char>(p[i])];
    bad |= d;
    v = v << 4 | static_cast<std::uint64_t>(d & 15);
  }
  return v;
}

// The first '{' outside a string in [line, end): a row's start, as rows hold no objects.
const char* row_start_in_line(const char* line, const char* end) {
  bool in_string = false;
  for (const char* p = line; p < end && *p != '\n'; ++p) {
    if (in_string) {
      if (*p == '\\') ++p;
      else if (*p == '"') in_string = false;
    } else if (*p == '"') {
      in_string = true;
    } else if (*p == '{') {
      return p;
    }
  }
  return nullptr;
}

// The last row start in [begin, end) that begins a line after `begin`, or nullptr.
const char* last_row_start(const char* begin, const char* end) {
  for (const char* stop = end; stop > begin;) {
    const auto* nl = static_cast<const char*>(memrchr(begin, '\n', static_cast<std::size_t>(stop - begin)));
    if (nl == nullptr) return nullptr;
    if (const char* row = row_start_in_line(nl + 1, end)) return row;
    stop = nl;
  }
  return nullptr;
}

}  // namespace

Token token_of(std::string_view text) {
  Token t;
  if (text.empty()) return t;
  int bad = text.size() % 32 == 0 ? 0 : -1;
  for (std::size_t block = 0; bad >= 0 && block < text.size(); block += 32) {
    const auto hi = hex16(text.data() + block, bad), lo = hex16(text.data() + block + 16, bad);
    const auto r = static_cast<int>(block / 32 % 64);  // later blocks rotated, so that swapped halves differ
    t.hi ^= r ? hi << r | hi >> (64 - r) : hi;
    t.lo ^= r ? lo << r | lo >> (64 - r) : lo;
  }
  if (bad >= 0) return t;
  return {hash_string(text), mix(hash_string(text), hash_string("nuscenes token") ^ text.size())};
}

RowChunks::RowChunks(const std::filesystem::path& file, std::size_t bytes) : file_(file), bytes_(bytes) {
  if (!std::filesystem::exists(file)) throw Error(file.string() + ": missing table '" + file.stem().string() + "'");
  fd_ = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw Error(file.string() + ": cannot read");
}

RowChunks::~RowChunks() { ::close(fd_); }

void RowChunks::read_into(Chunk& chunk) {
  chunk.reserve(chunk.size + bytes_ + simdjson::SIMDJSON_PADDING);
  std::size_t wanted = bytes_;
  while (wanted > 0) {
    const auto n = ::read(fd_, chunk.bytes.get() + chunk.size, wanted);
    if (n < 0) throw Error(file_.string() + ": cannot read: " + std::strerror(errno));
    if (n == 0) {
      eof_ = true;
      break;
    }
    chunk.size += static_cast<std::size_t>(n), wanted -= static_cast<std::size_t>(n);
  }
  if (!started_) {  // the file's own '[' opens the first chunk
    char* data = chunk.bytes.get();
    const char* p = data;
    const char* end = p + chunk.size;
    while (p < end && is_space(*p)) ++p;
    if (p == end ? !eof_ : *p != '[') throw Error(file_.string() + ": not a JSON array of rows");
    if (p < end) {
      const auto leading = static_cast<std::size_t>(p - data);
      std::memmove(data, p, chunk.size - leading);
      chunk.size -= leading;
      started_ = true;
    }
  }
}

bool RowChunks::next(Chunk& chunk) {
  if (done_) return false;
  chunk.size = 0;
  if (started_) {
    chunk.reserve(1 + carry_.size() + bytes_ + simdjson::SIMDJSON_PADDING);
    chunk.bytes[0] = '[';
    std::memcpy(chunk.bytes.get() + 1, carry_.data(), carry_.size());
    chunk.size = 1 + carry_.size();
  }
  while (true) {
    read_into(chunk);
    if (!started_) throw Error(file_.string() + ": empty, not a JSON array of rows");
    char* begin = chunk.bytes.get();
    if (eof_) {
      std::size_t end = chunk.size;
      while (end > 1 && is_space(begin[end - 1])) --end;
      if (end < 2 || begin[end - 1] != ']') throw Error(file_.string() + ": truncated: the array of rows does not end in ']'");
      chunk.size = end;
      done_ = true;
      return true;
    }
    const char* row = last_row_start(begin + 1, begin + chunk.size);
    if (row == nullptr) continue;  // no row starts after the first: read on
    std::size_t end = static_cast<std::size_t>(row - begin);
    while (end > 1 && is_space(begin[end - 1])) --end;
    if (end == 1) continue;  // nothing before it but '['
    if (begin[end - 1] != ',') throw Error(file_.string() + ": rows not separated by ','");
    carry_.assign(row, static_cast<const char*>(begin + chunk.size));
    begin[end - 1] = ']';
    chunk.size = end;
    return true;
  }
}

}  // namespace flowcalib::nuscenes
