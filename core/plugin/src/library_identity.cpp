#include "flowcalib/plugin/library_identity.hpp"

#include <elf.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>

#include "flowcalib/util/error.hpp"
#include "flowcalib/util/rng.hpp"

namespace flowcalib {
namespace {

// `size` bytes of the file from `offset`, fewer at its end.
std::string read_span(std::ifstream& in, std::uint64_t offset, std::size_t size) {
  std::string bytes(size, '\0');
  in.clear();
  in.seekg(static_cast<std::streamoff>(offset));
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  bytes.resize(in ? size : static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  return bytes;
}

template <class T>
std::optional<T> read_at(const std::string& bytes, std::size_t offset) {
  if (offset > bytes.size() || bytes.size() - offset < sizeof(T)) return std::nullopt;
  T v;
  std::memcpy(&v, bytes.data() + offset, sizeof v);
  return v;
}

std::string to_hex(const char* data, std::size_t size) {
  std::string out;
  char byte[3];
  for (std::size_t i = 0; i < size; ++i) std::snprintf(byte, sizeof byte, "%02x", static_cast<unsigned char>(data[i])), out += byte;
  return out;
}

// The NT_GNU_BUILD_ID note among `notes` (one PT_NOTE segment's bytes).
std::optional<std::string> build_id_note(const std::string& notes) {
  for (std::size_t at = 0; at + sizeof(Elf64_Nhdr) <= notes.size();) {
    const auto note = read_at<Elf64_Nhdr>(notes, at);
    const std::size_t name = at + sizeof(Elf64_Nhdr), desc = name + ((note->n_namesz + 3) & ~3u);
    if (desc + note->n_descsz > notes.size()) break;
    if (note->n_type == NT_GNU_BUILD_ID && note->n_namesz == 4 && std::memcmp(notes.data() + name, "GNU", 4) == 0)
      return to_hex(notes.data() + desc, note->n_descsz);
    at = desc + ((note->n_descsz + 3) & ~3u);
  }
  return std::nullopt;
}

// The GNU build-id of a 64-bit ELF file, from its PT_NOTE program headers: a few kilobytes
// read, not the library (a sanitizer build's core is over 100 MB).
std::optional<std::string> gnu_build_id(std::ifstream& in) {
  const auto header = read_at<Elf64_Ehdr>(read_span(in, 0, sizeof(Elf64_Ehdr)), 0);
  if (!header || std::memcmp(header->e_ident, ELFMAG, SELFMAG) != 0 || header->e_ident[EI_CLASS] != ELFCLASS64) return std::nullopt;
  const std::string table = read_span(in, header->e_phoff, static_cast<std::size_t>(header->e_phnum) * header->e_phentsize);
  for (int p = 0; p < header->e_phnum; ++p) {
    const auto ph = read_at<Elf64_Phdr>(table, static_cast<std::size_t>(p) * header->e_phentsize);
    if (!ph || ph->p_type != PT_NOTE) continue;
    constexpr std::uint64_t kMaxNotes = 1 << 20;
    if (auto id = build_id_note(read_span(in, ph->p_offset, static_cast<std::size_t>(std::min(ph->p_filesz, kMaxNotes))))) return id;
  }
  return std::nullopt;
}

}  // namespace

std::string library_identity(const std::filesystem::path& library) {
  std::ifstream in(library, std::ios::binary);
  if (!in) throw Error(library.string() + ": cannot read the library to key the cache on");
  if (const auto id = gnu_build_id(in)) return "build-id:" + *id;
  std::ostringstream bytes;
  in.clear();
  in.seekg(0);
  bytes << in.rdbuf();
  return "content:" + hash_hex(hash_string(bytes.str()));
}

}  // namespace flowcalib
