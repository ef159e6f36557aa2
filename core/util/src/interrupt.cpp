#include "flowcalib/util/interrupt.hpp"

#include <atomic>

namespace flowcalib {
namespace {
std::atomic<bool> requested{false};
}  // namespace

void request_interrupt() { requested.store(true, std::memory_order_relaxed); }
void clear_interrupt() { requested.store(false, std::memory_order_relaxed); }
bool interrupt_requested() { return requested.load(std::memory_order_relaxed); }

}  // namespace flowcalib
