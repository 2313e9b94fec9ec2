#include "tests/support/alloc_guard.hpp"

#include <cerrno>
#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define GE_ALLOC_GUARD_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define GE_ALLOC_GUARD_SANITIZED 1
#endif
#endif

#ifndef GE_ALLOC_GUARD_SANITIZED
// glibc's own entry points, so our malloc family can forward without recursion.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}
#endif

namespace {

// Plain thread_local PODs with constant initialisation: reading them cannot allocate.
constinit thread_local std::uint64_t t_allocations = 0;
constinit thread_local std::uint64_t t_deallocations = 0;
constinit thread_local std::uint64_t t_bytes = 0;

inline void count_alloc(std::size_t n) noexcept {
  ++t_allocations;
  t_bytes += n;
}
inline void count_free(void* p) noexcept {
  if (p != nullptr) ++t_deallocations;
}

#ifndef GE_ALLOC_GUARD_SANITIZED
inline void* raw_malloc(std::size_t n) noexcept {
  return __libc_malloc(n);
}
inline void* raw_memalign(std::size_t a, std::size_t n) noexcept {
  return __libc_memalign(a, n);
}
inline void raw_free(void* p) noexcept {
  __libc_free(p);
}
#else
inline void* raw_malloc(std::size_t n) noexcept {
  return std::malloc(n);
}
inline void* raw_memalign(std::size_t a, std::size_t n) noexcept {
  return std::aligned_alloc(a, (n + a - 1) / a * a);
}
inline void raw_free(void* p) noexcept {
  std::free(p);
}
#endif

void* new_impl(std::size_t n) {
  count_alloc(n);
  void* p = raw_malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void* new_aligned_impl(std::size_t n, std::align_val_t al) {
  count_alloc(n);
  void* p = raw_memalign(static_cast<std::size_t>(al), n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
void delete_impl(void* p) noexcept {
  count_free(p);
  raw_free(p);
}

}  // namespace

namespace ge::test {

AllocationScope::AllocationScope() noexcept : start_{t_allocations, t_deallocations, t_bytes} {}

AllocationScope::~AllocationScope() = default;

AllocationCounts AllocationScope::counts() const noexcept {
  return {t_allocations - start_.allocations, t_deallocations - start_.deallocations,
          t_bytes - start_.bytes};
}

bool malloc_family_counted() noexcept {
#ifdef GE_ALLOC_GUARD_SANITIZED
  return false;
#else
  return true;
#endif
}

}  // namespace ge::test

// Global replacements ([new.delete]); every form routes through the counters.
void* operator new(std::size_t n) {
  return new_impl(n);
}
void* operator new[](std::size_t n) {
  return new_impl(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return new_impl(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return new_impl(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t n, std::align_val_t al) {
  return new_aligned_impl(n, al);
}
void* operator new[](std::size_t n, std::align_val_t al) {
  return new_aligned_impl(n, al);
}
void operator delete(void* p) noexcept {
  delete_impl(p);
}
void operator delete[](void* p) noexcept {
  delete_impl(p);
}
void operator delete(void* p, std::size_t) noexcept {
  delete_impl(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  delete_impl(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  delete_impl(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  delete_impl(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  delete_impl(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  delete_impl(p);
}

#ifndef GE_ALLOC_GUARD_SANITIZED
// The malloc family, for C code and C++ code that calls malloc directly.
extern "C" {
void* malloc(std::size_t n) {
  count_alloc(n);
  return __libc_malloc(n);
}
void* calloc(std::size_t count, std::size_t size) {
  count_alloc(count * size);
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t n) {
  count_alloc(n);
  if (p != nullptr) ++t_deallocations;
  return __libc_realloc(p, n);
}
void free(void* p) {
  count_free(p);
  __libc_free(p);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  count_alloc(n);
  return __libc_memalign(alignment, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  count_alloc(n);
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  count_alloc(n);
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}
#endif
