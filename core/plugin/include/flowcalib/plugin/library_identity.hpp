#pragma once
// What a built library is, independent of where it lies: the cache keys a sample on it, so
// the same build run from the build tree, an install prefix or another machine reuses the
// same cached flows, and a rebuilt plugin does not.
#include <filesystem>
#include <string>

namespace flowcalib {

// "build-id:<hex>" from the ELF file's GNU build-id note (which an install's RPATH edit
// leaves alone), else "content:<hex>", a 64-bit hash of the file's bytes. An unreadable
// file is an Error naming it.
std::string library_identity(const std::filesystem::path& library);

}  // namespace flowcalib
