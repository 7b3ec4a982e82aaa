// Counts heap allocations made by the calling thread only, so that a test can prove the
// real-time side of the hand-off allocates nothing while other threads (the publisher, Fast DDS's
// own) allocate as they please. Linking thread_alloc_counter.cpp replaces the global operator new
// of the test executable.
#pragma once

#include <cstddef>

namespace stride::test {

// Starts counting this thread's allocations; count() reads them; the destructor stops.
class ThreadAllocations {
 public:
  ThreadAllocations();
  ~ThreadAllocations();
  ThreadAllocations(const ThreadAllocations&) = delete;
  ThreadAllocations& operator=(const ThreadAllocations&) = delete;
  std::size_t count() const;
};

}  // namespace stride::test
