#include "image/allocation_guard.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <new>

namespace texgraph {

namespace {

// Constant-initialised, so reading it needs no thread-local constructor (operator new runs
// before and after every other initialiser).
constinit thread_local size_t t_max_allocation = std::numeric_limits<size_t>::max();

void* allocate(size_t bytes) {
    if (bytes > t_max_allocation) throw std::bad_alloc();
    for (;;) {
        if (void* p = std::malloc(bytes ? bytes : 1)) return p;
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
