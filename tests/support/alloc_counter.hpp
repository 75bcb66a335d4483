#pragma once
// A counting replacement of the global operator new / delete, for the tests that prove a per-step
// function allocates nothing: while `alloc::counting` is true, every call of every replaceable
// operator new (plain, array, nothrow, aligned, aligned nothrow, and their array forms) adds one
// to `alloc::count`. Memory comes from std::malloc / posix_memalign and goes back to std::free
// through every replaceable operator delete (plain, sized, aligned, nothrow, array).
//
// One-TU rule: a replacement operator new / delete is an ordinary (non-inline) definition that
// replaces the library's for the whole executable, so this header must be included by exactly one
// translation unit of a test executable (its test_<name>.cpp; check tests/<area>/test_<name>.cmake
// for extra sources). A second inclusion in the same executable fails to link (multiple
// definition). It includes no Eigen header, so it may come before an EIGEN_RUNTIME_NO_MALLOC setup.

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

#include <stdlib.h>  // posix_memalign

namespace mixedloop {
namespace test {
namespace alloc {

/// Count only while true (so that the test framework's own allocations stay outside).
inline std::atomic<bool> counting{false};
/// Calls of any operator new while counting; a test reads differences or resets it to 0.
inline std::atomic<long> count{0};

/// One attempt; nullptr on failure. Zero-size requests get a unique non-null pointer.
inline void* tryAllocate(std::size_t n, std::size_t align)
{
  if (n == 0) n = 1;
  if (align <= alignof(std::max_align_t)) return std::malloc(n);
  void* p = nullptr;
  return posix_memalign(&p, std::max(sizeof(void*), align), n) == 0 ? p : nullptr;
}

/// The throwing forms: count once, then retry through the new_handler as the standard ones do.
inline void* allocate(std::size_t n, std::size_t align)
{
  if (counting) ++count;
  for (;;) {
    if (void* p = tryAllocate(n, align)) return p;
    std::new_handler h = std::get_new_handler();
    if (!h) throw std::bad_alloc();
    h();
  }
}

/// The nothrow forms: the same (counted once), nullptr instead of std::bad_alloc.
inline void* allocateNothrow(std::size_t n, std::size_t align) noexcept
{
  try {
    return allocate(n, align);
  } catch (...) {
    return nullptr;
  }
}

}  // namespace alloc
}  // namespace test
}  // namespace mixedloop

// clang-format off
void* operator new(std::size_t n) { return mixedloop::test::alloc::allocate(n, 0); }
void* operator new[](std::size_t n) { return mixedloop::test::alloc::allocate(n, 0); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return mixedloop::test::alloc::allocateNothrow(n, 0); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return mixedloop::test::alloc::allocateNothrow(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) { return mixedloop::test::alloc::allocate(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return mixedloop::test::alloc::allocate(n, static_cast<std::size_t>(a)); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept { return mixedloop::test::alloc::allocateNothrow(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept { return mixedloop::test::alloc::allocateNothrow(n, static_cast<std::size_t>(a)); }

void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
// clang-format on
