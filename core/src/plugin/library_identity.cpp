#include "flowcalib/library_identity.hpp"

#include <elf.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>

#include "flowcalib/error.hpp"
#include "flowcalib/rng.hpp"

namespace flowcalib {
namespace {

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

// The NT_GNU_BUILD_ID note of a 64-bit ELF file, from its PT_NOTE program headers.
std::optional<std::string> gnu_build_id(const std::string& elf) {
  const auto header = read_at<Elf64_Ehdr>(elf, 0);
  if (!header || std::memcmp(header->e_ident, ELFMAG, SELFMAG) != 0 || header->e_ident[EI_CLASS] != ELFCLASS64) return std::nullopt;
  for (int p = 0; p < header->e_phnum; ++p) {
    const auto ph = read_at<Elf64_Phdr>(elf, header->e_phoff + static_cast<std::size_t>(p) * header->e_phentsize);
    if (!ph || ph->p_type != PT_NOTE) continue;
    for (std::size_t at = ph->p_offset; at + sizeof(Elf64_Nhdr) <= ph->p_offset + ph->p_filesz;) {
      const auto note = read_at<Elf64_Nhdr>(elf, at);
      if (!note) break;
      const std::size_t name = at + sizeof(Elf64_Nhdr), desc = name + ((note->n_namesz + 3) & ~3u);
      if (desc + note->n_descsz > elf.size()) break;
      if (note->n_type == NT_GNU_BUILD_ID && note->n_namesz == 4 && std::memcmp(elf.data() + name, "GNU", 4) == 0)
        return to_hex(elf.data() + desc, note->n_descsz);
      at = desc + ((note->n_descsz + 3) & ~3u);
    }
  }
  return std::nullopt;
}

}  // namespace

std::string library_identity(const std::filesystem::path& library) {
  std::ifstream in(library, std::ios::binary);
  if (!in) throw Error(library.string() + ": cannot read the library to key the cache on");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (const auto id = gnu_build_id(bytes)) return "build-id:" + *id;
  return "content:" + hash_hex(hash_string(bytes));
}

}  // namespace flowcalib
