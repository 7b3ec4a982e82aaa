// Test-only interposer: these definitions replace glibc's malloc family for the test executable
// (the dynamic linker binds every malloc call, libstdc++'s operator new included, to the first
// definition: this one) and forward to glibc's own implementation, exported as __libc_malloc &c.
// Not linked in sanitizer builds, whose runtimes own malloc.
#include "malloc_counter.hpp"

#include <errno.h>

#include <cstddef>
#include <cstdint>

// glibc's own names for its allocator: reserved identifiers by design.
// NOLINTBEGIN(bugprone-reserved-identifier)
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);
}
// NOLINTEND(bugprone-reserved-identifier)

namespace {

// Plain thread-locals of trivial type: initialised without any allocation, so they are safe to
// touch from inside malloc itself.
thread_local bool t_counting = false;
thread_local std::size_t t_allocations = 0;
thread_local std::size_t t_frees = 0;

inline void note_allocation() {
  if (t_counting) ++t_allocations;
}

}  // namespace

extern "C" {

void* malloc(std::size_t size) {
  note_allocation();
  return __libc_malloc(size);
}

void* calloc(std::size_t n, std::size_t size) {
  note_allocation();
  return __libc_calloc(n, size);
}

void* realloc(void* p, std::size_t size) {
  note_allocation();
  return __libc_realloc(p, size);
}

void free(void* p) {
  if (t_counting && p != nullptr) ++t_frees;
  __libc_free(p);
}

void* memalign(std::size_t alignment, std::size_t size) {
  note_allocation();
  return __libc_memalign(alignment, size);
}

void* aligned_alloc(std::size_t alignment, std::size_t size) {
  note_allocation();
  return __libc_memalign(alignment, size);
}

int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  note_allocation();
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}

}  // extern "C"

namespace stride::test {

MallocCount::MallocCount() {
  t_allocations = 0;
  t_frees = 0;
  t_counting = true;
}
MallocCount::~MallocCount() { t_counting = false; }
std::size_t MallocCount::allocations() const { return t_allocations; }
std::size_t MallocCount::frees() const { return t_frees; }
bool malloc_counter_active() { return true; }

}  // namespace stride::test
