#pragma once
// Words for messages: lists and the nearest valid name of a misspelt one.
#include <string>
#include <string_view>
#include <vector>

namespace flowcalib {

// "a, b, c".
std::string join(const std::vector<std::string>& items, const std::string& separator = ", ");
// The entry of `candidates` closest to `word` by edit distance ("" when there are none).
std::string closest_match(std::string_view word, const std::vector<std::string>& candidates);
// A name from a file, fit to quote in a one-line error: control characters as '?', cut to
// `most` characters and "...".
std::string clipped(std::string_view text, std::size_t most = 64);

}  // namespace flowcalib
