#pragma once

// Large scratch and result buffers that a parallel pass fills: allocated without the serial
// zeroing of std::vector(n), so that their pages are first touched (faulted in and written)
// by the threads that fill them. On two threads a 4096^2 flood fill spent a third of its time
// zeroing 150 MB on one thread before any parallel work began.
//
// - UninitVector<T>: a std::vector whose resize() and size constructor leave trivially
//   constructible elements uninitialised (default-initialised). Every element must be
//   written before it is read.
// - Blocks of 4 MiB and more get transparent huge pages where the kernel allows them.
// - parallel_fill(): writes a value over a range on the current arena's threads.

#include <algorithm>
#include <cstddef>
#include <limits>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "parallel/parallel.hpp"

namespace texgraph {

namespace detail {
/// Blocks of 4 MiB and more are aligned to 2 MiB and marked for transparent huge pages
/// (madvise; a no-op where the kernel has them off): a 64 MB buffer is then 32 page faults,
/// not 16384, and its random reads miss the TLB far less. Smaller blocks: operator new.
void* allocate_large(size_t bytes);
void deallocate_large(void* p, size_t bytes) noexcept;
}  // namespace detail

/// An allocator whose value-less construct() default-initialises (no zeroing for scalars).
template <class T>
class DefaultInitAllocator : public std::allocator<T> {
public:
    template <class U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };
    DefaultInitAllocator() = default;
    template <class U>
    DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}

    static_assert(alignof(T) <= alignof(std::max_align_t));
    T* allocate(size_t n) {
        if (n > std::numeric_limits<size_t>::max() / sizeof(T)) throw std::bad_array_new_length();
        return static_cast<T*>(detail::allocate_large(n * sizeof(T)));
    }
    void deallocate(T* p, size_t n) noexcept { detail::deallocate_large(p, n * sizeof(T)); }

    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

template <class T>
using UninitVector = std::vector<T, DefaultInitAllocator<T>>;

/// p[0, n) = v, in parallel chunks of 64 Ki elements (serially below that).
template <class T>
void parallel_fill(T* p, size_t n, const T& v) {
    constexpr size_t kChunk = size_t{1} << 16;
    if (n <= kChunk) {
        std::fill_n(p, n, v);
        return;
    }
    parallel::parallel_for_ranges(size_t{0}, n, kChunk,
                                  [&](size_t b, size_t e) { std::fill(p + b, p + e, v); });
}

}  // namespace texgraph
