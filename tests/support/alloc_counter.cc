#include "support/alloc_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<int> g_counting{0};
inline void count_allocation() {
  if (g_counting.load(std::memory_order_relaxed) > 0) g_allocations.fetch_add(1);
}
}  // namespace

#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* malloc(std::size_t size) {
  count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count_allocation();
  return __libc_realloc(p, size);
}
}
#endif

void* operator new(std::size_t size) {
  count_allocation();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  count_allocation();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace quadstep::testing {

AllocationCounter::AllocationCounter() : start_(g_allocations.load()) { g_counting.fetch_add(1); }
AllocationCounter::~AllocationCounter() { g_counting.fetch_sub(1); }
long AllocationCounter::count() const { return g_allocations.load() - start_; }

bool counts_malloc() {
  void* (*volatile alloc)(std::size_t) = &std::malloc;
  AllocationCounter c;
  void* p = alloc(64);
  const long n = c.count();
  std::free(p);
  return n > 0;
}

}  // namespace quadstep::testing
