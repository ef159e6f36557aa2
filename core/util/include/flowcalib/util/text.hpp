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

}  // namespace flowcalib
