#include "allocation_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
thread_local bool g_count_allocations = false;
thread_local long g_allocations = 0;
}  // namespace

void* operator new(std::size_t size) {
  if (g_count_allocations) ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// noipa: GCC would otherwise see free() meet memory from operator new at the inlined call sites
// and warn, although both sides of this pair are malloc (clang has no noipa, nor that warning).
#if defined(__clang__)
#define BEAD_NOT_ACROSS_CALLS [[gnu::noinline]]
#else
#define BEAD_NOT_ACROSS_CALLS [[gnu::noipa]]
#endif
BEAD_NOT_ACROSS_CALLS void operator delete(void* p) noexcept {
  std::free(p);
}
BEAD_NOT_ACROSS_CALLS void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace bead::testing {

ScopedAllocationCount::ScopedAllocationCount() {
  g_allocations = 0;
  g_count_allocations = true;
}
ScopedAllocationCount::~ScopedAllocationCount() {
  g_count_allocations = false;
}
long ScopedAllocationCount::count() const {
  return g_allocations;
}

}  // namespace bead::testing
