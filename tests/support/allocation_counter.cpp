#include "allocation_counter.hpp"

#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define JETSIM_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define JETSIM_ASAN 1
#endif

namespace {
std::atomic<long> g_allocations{0};
}

#ifdef JETSIM_ASAN
// Under AddressSanitizer malloc is the sanitizer's own: an interposer here would replace it (and run before the
// sanitizer has mapped its shadow memory, crashing at start-up). Its allocator calls a hook on every malloc,
// calloc, realloc and operator new instead (<sanitizer/allocator_interface.h>; GCC does not ship the header).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));
namespace {
void countAllocation(const volatile void*, std::size_t) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
}
void ignoreFree(const volatile void*) {}
// the sanitizer refuses (returns 0) unless both hooks are given
const int g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(countAllocation, ignoreFree);
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
}

extern "C" {
void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
}
#endif

namespace jetsim::test {
long heapAllocations() {
#ifdef JETSIM_ASAN
  if (g_hooks_installed == 0) {  // a count of zero would pass every no-allocation test
    std::fputs("allocation_counter: __sanitizer_install_malloc_and_free_hooks failed\n", stderr);
    std::abort();
  }
#endif
  return g_allocations.load(std::memory_order_relaxed);
}
}  // namespace jetsim::test
