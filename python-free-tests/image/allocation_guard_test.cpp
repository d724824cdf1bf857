// The allocation bound that third-party readers run under.

#include "image/allocation_guard.hpp"

#include <gtest/gtest.h>

#include <new>
#include <string>
#include <thread>

namespace texgraph {
namespace {

/// Allocates `bytes` with operator new[] and frees it; true if it succeeded. (Calls to the
/// allocation functions themselves: the compiler may elide a new-expression's.)
bool can_allocate(size_t bytes) {
    try {
        void* p = ::operator new[](bytes);
        static_cast<volatile char*>(p)[bytes - 1] = 1;
        ::operator delete[](p);
        return true;
    } catch (const std::bad_alloc&) {
        return false;
    }
}

TEST(AllocationGuard, RefusesSingleAllocationsAboveItsLimitOnItsThread) {
    EXPECT_TRUE(can_allocate(size_t{4} << 20));
    {
        AllocationGuard guard(size_t{1} << 20);
        EXPECT_TRUE(can_allocate(size_t{1} << 20));
        EXPECT_FALSE(can_allocate((size_t{1} << 20) + 1));
        // What a reader does with a length from a file.
        std::string text;
        EXPECT_THROW(text.resize(size_t{3} << 20), std::bad_alloc);
        EXPECT_EQ(::operator new[](size_t{2} << 20, std::nothrow), nullptr);
        // Another thread is not limited.
        bool other = false;
        std::thread([&] { other = can_allocate(size_t{4} << 20); }).join();
        EXPECT_TRUE(other);
    }
    EXPECT_TRUE(can_allocate(size_t{4} << 20));  // lifted with the guard
}

TEST(AllocationGuard, NestedGuardsKeepTheSmallerLimit) {
    AllocationGuard outer(size_t{1} << 20);
    {
        AllocationGuard inner(size_t{8} << 20);  // cannot raise the outer limit
        EXPECT_FALSE(can_allocate(size_t{2} << 20));
    }
    {
        AllocationGuard inner(size_t{1} << 10);
        EXPECT_FALSE(can_allocate(size_t{2} << 10));
    }
    EXPECT_TRUE(can_allocate(size_t{512} << 10));
    EXPECT_FALSE(can_allocate(size_t{2} << 20));
}

}  // namespace
}  // namespace texgraph
