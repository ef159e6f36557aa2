#pragma once
// A request from another thread that the work in progress stop: Ctrl-C in Python, where
// the work runs on a thread of its own (python/src/module.cpp). Long loops call
// throw_if_interrupted() between their steps (a sample, an iteration, an epoch).
#include <stdexcept>

namespace flowcalib {

// Not an Error: no catch that turns a sample's Error into a counted skip takes it.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

void request_interrupt();
void clear_interrupt();
[[nodiscard]] bool interrupt_requested();
inline void throw_if_interrupted() {
  if (interrupt_requested()) throw Interrupted();
}

}  // namespace flowcalib
