#pragma once
// A counting replacement of malloc and operator new for the tests that prove a hot path never
// allocates (test_no_heap, test_baselines_no_heap, test_plant). It replaces the global
// allocation functions, so include it in one translation unit per test program only. While
// g_counting is true, every allocation through malloc or operator new increments g_allocations.
#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
}  // namespace

extern "C" void* __libc_malloc(std::size_t);  // glibc's real malloc and free
extern "C" void __libc_free(void*);
extern "C" void* malloc(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed))
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(size);
}

void* operator new(std::size_t size) {
  if (void* p = malloc(size ? size : 1)) return p;  // counted by malloc above
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  __libc_free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  __libc_free(p);
}
