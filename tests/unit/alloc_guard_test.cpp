#include "tests/support/alloc_guard.hpp"

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace ge::test {
namespace {

// Keep the optimiser from removing allocations whose results are unused.
void* volatile g_sink = nullptr;

TEST(AllocationGuard, CountsOperatorNew) {
  AllocationScope scope;
  auto p = std::make_unique<int>(7);
  g_sink = p.get();
  EXPECT_EQ(scope.counts().allocations, 1u);
  EXPECT_GE(scope.counts().bytes, sizeof(int));
}

TEST(AllocationGuard, CountsDelete) {
  auto* p = new std::string(64, 'x');  // heap buffer inside the string too
  AllocationScope scope;
  delete p;
  EXPECT_GE(scope.counts().deallocations, 1u);
}

TEST(AllocationGuard, CountsVectorGrowth) {
  AllocationScope scope;
  std::vector<int> v;
  for (int i = 0; i < 100; ++i) v.push_back(i);
  g_sink = v.data();
  EXPECT_GE(scope.counts().allocations, 2u);
}

TEST(AllocationGuard, CountsMallocWhenNotUnderASanitizer) {
  if (!malloc_family_counted()) {
    GTEST_SKIP() << "the sanitizer owns malloc in this build; operator new is still counted";
  }
  AllocationScope scope;
  void* p = std::malloc(32);
  g_sink = p;
  std::free(p);
  EXPECT_EQ(scope.counts().allocations, 1u);
  EXPECT_EQ(scope.counts().deallocations, 1u);
}

TEST(AllocationGuard, IgnoresOtherThreads) {
  AllocationScope scope;
  const auto before = scope.counts().allocations;  // std::thread itself allocates its state
  std::thread t([] {
    for (int i = 0; i < 10; ++i) {
      int* p = new int(i);
      g_sink = p;
      delete p;
    }
  });
  t.join();
  const auto after = scope.counts().allocations;
  EXPECT_LE(after - before, 2u);  // only this thread's thread-state allocation, not the 10
}

TEST(AllocationGuard, ExpectNoAllocationsFailsWhenCodeAllocates) {
  EXPECT_NONFATAL_FAILURE(expect_no_allocations(
                              [] {
                                int* p = new int(1);
                                g_sink = p;
                                delete p;
                              },
                              "the allocating lambda"),
                          "the allocating lambda allocated 1 times");
}

TEST(AllocationGuard, ExpectNoAllocationsPassesForAllocationFreeCode) {
  int x = 0;
  expect_no_allocations([&] {
    for (int i = 0; i < 100; ++i) x += i;
  });
  EXPECT_EQ(x, 4950);
}

}  // namespace
}  // namespace ge::test
