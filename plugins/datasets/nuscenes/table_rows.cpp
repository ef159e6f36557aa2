#include "table_rows.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>

#include "flowcalib/util/rng.hpp"

namespace flowcalib::nuscenes {
namespace {

bool is_space(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }

constexpr std::uint64_t bytes_of(std::uint8_t b) { return 0x0101010101010101ULL * b; }

// The bytes of `x` in [lo, hi] as 0x80 (each below 0x80: no byte carries into the next).
constexpr std::uint64_t in_range(std::uint64_t x, std::uint8_t lo, std::uint8_t hi) {
  return (x + bytes_of(0x80 - lo)) & ~(x + bytes_of(0x7F - hi)) & bytes_of(0x80);
}

// 8 hex digits at `p` as a number, all at once (SWAR); `bad` turns negative when one is none.
std::uint64_t hex8(const char* p, int& bad) {
  std::uint64_t x = 0;
  std::memcpy(&x, p, 8);  // p[0] in the lowest byte (x86-64 and AArch64 are little-endian)
  const std::uint64_t ascii = ~x & bytes_of(0x80);
  const std::uint64_t digit = in_range(x & ~bytes_of(0x80), '0', '9');
  const std::uint64_t letter = in_range((x | bytes_of(0x20)) & ~bytes_of(0x80), 'a', 'f');  // A-F as a-f
  if (((digit | letter) & ascii) != bytes_of(0x80)) bad = -1;
  std::uint64_t v = (x & bytes_of(0x0F)) + (letter >> 7) * 9;  // each byte its digit's value
  v = (v & 0x000F000F000F000FULL) << 4 | (v >> 8 & 0x000F000F000F000FULL);  // pairs of digits, first high
  v = (v & 0x000000FF000000FFULL) << 8 | (v >> 16 & 0x000000FF000000FFULL);
  return (v & 0xFFFF) << 16 | (v >> 32 & 0xFFFF);
}

std::uint64_t hex16(const char* p, int& bad) { return hex8(p, bad) << 32 | hex8(p + 8, bad); }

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

RowChunks::RowChunks(const std::filesystem::path& file, std::size_t bytes) : file_(file), bytes_(std::max<std::size_t>(bytes, 1)) {
  if (!std::filesystem::exists(file)) throw Error(file.string() + ": missing table '" + file.stem().string() + "'");
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  struct stat st {};
  if (fd < 0 || ::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    if (fd >= 0) ::close(fd);
    throw Error(file.string() + ": cannot read");
  }
  size_ = static_cast<std::size_t>(st.st_size);
  // The file over the start of a zeroed reservation: simdjson's padding past the last row
  // reads zeros, never past the mapping.
  const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  mapped_ = (size_ + simdjson::SIMDJSON_PADDING + page - 1) / page * page;
  void* area = ::mmap(nullptr, mapped_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (area != MAP_FAILED && size_ > 0 &&
      ::mmap(area, size_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_FIXED, fd, 0) == MAP_FAILED) {
    ::munmap(area, mapped_);
    area = MAP_FAILED;
  }
  ::close(fd);
  if (area == MAP_FAILED) throw Error(file.string() + ": cannot map: " + std::strerror(errno));
  map_ = static_cast<char*>(area);
  const char* p = map_;
  while (p < map_ + size_ && is_space(*p)) ++p;
  if (p == map_ + size_) throw Error(file.string() + ": empty, not a JSON array of rows");
  if (*p != '[') throw Error(file.string() + ": not a JSON array of rows");
  start_ = static_cast<std::size_t>(p - map_) + 1, bracketed_ = true;  // the file's own '['
}

RowChunks::~RowChunks() { ::munmap(map_, mapped_); }

void RowChunks::release_before(std::size_t offset) {
  const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  const std::size_t end = offset / page * page;
  if (end > released_) ::madvise(map_ + released_, end - released_, MADV_DONTNEED);
  released_ = std::max(released_, end);
}

// The chunk of the rows from start_ to `end`, where its ']' is written.
void RowChunks::emit(Chunk& chunk, std::size_t end) {
  map_[end] = ']';
  chunk.end_offset = end + 1;
  if (bracketed_) {
    chunk.data = map_ + start_ - 1, chunk.size = end + 2 - start_, chunk.capacity = mapped_ - (start_ - 1);
    return;
  }
  const std::size_t size = end + 2 - start_;
  if (chunk.buffer_capacity < size + simdjson::SIMDJSON_PADDING) {
    chunk.buffer_capacity = size + simdjson::SIMDJSON_PADDING;
    chunk.buffer = std::make_unique_for_overwrite<char[]>(chunk.buffer_capacity);
  }
  chunk.buffer[0] = '[';
  std::memcpy(chunk.buffer.get() + 1, map_ + start_, size - 1);
  chunk.data = chunk.buffer.get(), chunk.size = size, chunk.capacity = chunk.buffer_capacity;
}

bool RowChunks::next(Chunk& chunk) {
  if (done_) return false;
  const char* begin = map_ + start_;
  const char* file_end = map_ + size_;
  for (std::size_t want = bytes_;; want *= 2) {
    const char* stop = begin + std::min(want, static_cast<std::size_t>(file_end - begin));
    const char* row = stop == file_end ? nullptr : last_row_start(begin, stop);
    if (row == nullptr && stop < file_end) continue;  // no row starts after the first: look further
    if (row == nullptr) {  // the last chunk: up to the file's ']'
      const char* last = file_end;
      while (last > begin && is_space(last[-1])) --last;
      if (last == begin || last[-1] != ']') throw Error(file_.string() + ": truncated: the array of rows does not end in ']'");
      emit(chunk, static_cast<std::size_t>(last - 1 - map_));
      done_ = true;
      return true;
    }
    // The separator before `row`: blanks and one ','; the first of its bytes ends this
    // chunk, the last opens the next when there are two.
    const char* gap = row;
    while (gap > begin && is_space(gap[-1])) --gap;
    if (gap == begin) continue;  // nothing before it but blanks: look further
    if (gap[-1] != ',') throw Error(file_.string() + ": rows not separated by ','");
    --gap;
    while (gap > begin && is_space(gap[-1])) --gap;
    if (gap == begin) throw Error(file_.string() + ": a ',' with no row before it");
    const auto end = static_cast<std::size_t>(gap - map_), next = static_cast<std::size_t>(row - map_);
    std::memset(map_ + end, ' ', next - end);
    emit(chunk, end);
    bracketed_ = next - end >= 2;
    if (bracketed_) map_[next - 1] = '[';
    start_ = next;
    return true;
  }
}

}  // namespace flowcalib::nuscenes
