// Counts calls into the C heap (malloc, calloc, realloc, aligned variants, free) made while a
// MallocCount is alive on the calling thread. malloc_counter.cpp defines those functions for the
// whole executable and forwards to glibc's __libc_* entry points; operator new ends up in malloc,
// so C++ allocations are counted too.
#pragma once

#include <cstddef>

namespace stride::test {

class MallocCount {
 public:
  MallocCount();   // starts counting on this thread (not nestable)
  ~MallocCount();  // stops
  MallocCount(const MallocCount&) = delete;
  MallocCount& operator=(const MallocCount&) = delete;
  std::size_t allocations() const;  // malloc/calloc/realloc/memalign calls
  std::size_t frees() const;        // free calls with a non-null pointer
};

// False when the interposer is not linked (sanitizer builds): tests should skip.
bool malloc_counter_active();

}  // namespace stride::test
