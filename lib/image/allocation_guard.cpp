#include "image/allocation_guard.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <new>

namespace texgraph {

namespace {

// Constant-initialised, so reading it needs no thread-local constructor (operator new runs
// before and after every other initialiser).
constinit thread_local size_t t_max_allocation = std::numeric_limits<size_t>::max();

// Blocks of at least kLargeBlock bytes (images, pyramids, raster buffers) are aligned to
// 2 MiB and advised for transparent huge pages: the kernel then backs them with 2 MiB pages
// when first touched, one fault where 4 KiB pages take 512. On the virtual machines
// texgraph was measured on, first-touch faults of 4 KiB pages cost about 3 ms per MiB
// (docs/performance.md). Where the kernel has no huge pages the advice is ignored.
constexpr size_t kHugePage = size_t{2} << 20;
constexpr size_t kLargeBlock = size_t{4} << 20;

void* malloc_block(size_t bytes) {
    if (bytes < kLargeBlock || bytes > std::numeric_limits<size_t>::max() - kHugePage)
        return std::malloc(bytes ? bytes : 1);
    const size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (p) madvise(p, rounded, MADV_HUGEPAGE);
    return p;
}

void* allocate(size_t bytes) {
    if (bytes > t_max_allocation) throw std::bad_alloc();
    for (;;) {
        if (void* p = malloc_block(bytes)) return p;
        const std::new_handler handler = std::get_new_handler();
        if (!handler) throw std::bad_alloc();
        handler();
    }
}

void* allocate_nothrow(size_t bytes) noexcept {
    try {
        return allocate(bytes);
    } catch (const std::bad_alloc&) {
        return nullptr;
    }
}

}  // namespace

AllocationGuard::AllocationGuard(size_t max_bytes) : m_previous(t_max_allocation) {
    t_max_allocation = std::min(max_bytes, m_previous);
}

AllocationGuard::~AllocationGuard() { t_max_allocation = m_previous; }

}  // namespace texgraph

// The replaceable global allocation functions ([new.delete.single], [new.delete.array]).
void* operator new(std::size_t bytes) { return texgraph::allocate(bytes); }
void* operator new[](std::size_t bytes) { return texgraph::allocate(bytes); }
void* operator new(std::size_t bytes, const std::nothrow_t&) noexcept {
    return texgraph::allocate_nothrow(bytes);
}
void* operator new[](std::size_t bytes, const std::nothrow_t&) noexcept {
    return texgraph::allocate_nothrow(bytes);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
