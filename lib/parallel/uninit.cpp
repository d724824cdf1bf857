#include "parallel/uninit.hpp"

#include <sys/mman.h>

#include <cstdlib>
#include <new>

namespace texgraph::detail {

namespace {
constexpr size_t kLarge = size_t{4} << 20;
constexpr size_t kHugePage = size_t{2} << 20;
}  // namespace

void* allocate_large(size_t bytes) {
    if (bytes < kLarge) return ::operator new(bytes);
    const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (!p) throw std::bad_alloc();
    (void)madvise(p, rounded, MADV_HUGEPAGE);  // advice only: refused, the pages stay small
    return p;
}

void deallocate_large(void* p, size_t bytes) noexcept {
    if (!p) return;
    if (bytes < kLarge)
        ::operator delete(p);
    else
        std::free(p);
}

}  // namespace texgraph::detail
