// Counts heap allocations made by the calling code between start and stop, to prove that the
// real-time paths (send/receive, codecs) allocate nothing after construction. Linking
// alloc_counter.cpp replaces the global operator new for the whole test executable.
#pragma once

#include <cstddef>

namespace stride::test {

class AllocationCount {
 public:
  AllocationCount();   // starts counting (not nestable)
  ~AllocationCount();  // stops counting
  AllocationCount(const AllocationCount&) = delete;
  AllocationCount& operator=(const AllocationCount&) = delete;
  std::size_t count() const;
};

}  // namespace stride::test
