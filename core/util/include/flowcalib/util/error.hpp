#pragma once
#include <stdexcept>
#include <string>

namespace flowcalib {

// Every error FlowCalib reports to a user: one line that names the file, key or value.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace flowcalib
