#pragma once
// Allocation guard for hot-path tests: counts global operator new/delete and the malloc
// family made by the current thread while an AllocationScope is alive.
//
// Linking ge_alloc_guard replaces the global allocation functions of the test program.
// Under AddressSanitizer or ThreadSanitizer the sanitizer owns malloc, so only
// operator new/delete are counted there (malloc_family_counted() says which); the plain
// build counts both.

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <string_view>

namespace ge::test {

struct AllocationCounts {
  std::uint64_t allocations = 0;    // operator new (all forms) and malloc/calloc/realloc/...
  std::uint64_t deallocations = 0;  // operator delete and free of non-null pointers
  std::uint64_t bytes = 0;          // bytes requested by the allocations above
};

// Counts this thread's allocations from construction to destruction. Scopes nest.
class AllocationScope {
 public:
  AllocationScope() noexcept;
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;
  [[nodiscard]] AllocationCounts counts() const noexcept;

 private:
  AllocationCounts start_;
};

// How many steady-state frames a hot-path allocation test runs: the stated count in the
// plain builds (the dev tier proves "zero allocations over 1000 frames"), a tenth of it
// under a sanitizer, whose tiers look for memory errors and races, not for a count, and
// run these loops 5-20x slower.
[[nodiscard]] constexpr int steady_state_frames(int frames) noexcept {
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  return frames / 10 > 0 ? frames / 10 : 1;
#else
  return frames;
#endif
}

// True when malloc/calloc/realloc/free are counted too (not under a sanitizer).
[[nodiscard]] bool malloc_family_counted() noexcept;

// Runs f and fails the current test if it allocated or freed anything on this thread.
template <typename F>
void expect_no_allocations(F&& f, std::string_view what = "the code under test") {
  AllocationCounts c;
  {
    AllocationScope scope;
    f();
    c = scope.counts();
  }
  EXPECT_TRUE(c.allocations == 0 && c.deallocations == 0)
      << what << " allocated " << c.allocations << " times (" << c.bytes << " bytes) and freed "
      << c.deallocations << " times";
}

}  // namespace ge::test
