#pragma once
// A bound on single allocations while a third-party reader parses an untrusted file.
//
// Readers such as OpenVDB's take lengths from the file and allocate them before reading
// (a corrupt string length asks for up to 4 GiB). While an AllocationGuard lives on a
// thread, any single operator new on that thread larger than its limit throws
// std::bad_alloc instead of allocating, which the reader's caller turns into a "not a
// readable file" error. Other threads and other times are unaffected.
//
// texgraph replaces the global (non-aligned) operator new and delete to do this: they
// allocate with malloc and free with free, as libstdc++'s own do, and cost one
// thread-local comparison per allocation. Blocks of 4 MiB and more are 2 MiB aligned and
// advised for transparent huge pages (allocation_guard.cpp). Aligned new and delete are
// left as they are.

#include <cstddef>

namespace texgraph {

class AllocationGuard {
public:
    /// Limits single allocations on this thread to `max_bytes` (or to an enclosing guard's
    /// smaller limit) until destroyed.
    explicit AllocationGuard(size_t max_bytes);
    ~AllocationGuard();
    AllocationGuard(const AllocationGuard&) = delete;
    AllocationGuard& operator=(const AllocationGuard&) = delete;

private:
    size_t m_previous;
};

}  // namespace texgraph
