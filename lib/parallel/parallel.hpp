#pragma once
// texgraph's parallel loops: one small interface over oneTBB, with a std::thread back end
// for ThreadSanitizer builds.
//
// Common principles:
// - By default (TEXGRAPH_STD_THREADS undefined) every function here is an inline forward to
//   the oneTBB call it names (task_arena, parallel_for, enumerable_thread_specific), so the
//   normal build compiles to exactly what calling oneTBB directly would.
// - With TEXGRAPH_STD_THREADS (CMake `-DTEXGRAPH_STD_THREADS=ON`, implied by
//   `TEXGRAPH_TSAN`) the same loops run on std::jthread workers that take indices from an
//   atomic counter, with std::mutex for the per-thread state: every happens-before edge is
//   one ThreadSanitizer intercepts, which Debian's uninstrumented libtbb's are not
//   (docs/reliability.md#threadsanitizer). A loop nested in another loop's body runs on the
//   thread that calls it. That back end is for checking, not for speed: it starts its
//   threads for every loop.
// - Results never depend on which back end runs them: bodies get disjoint indices and
//   texgraph's loops write disjoint outputs.
// - An exception thrown by a body stops the loop (indices not yet started are skipped) and
//   is rethrown to the caller once every thread has stopped.

#include <cstddef>

#ifdef TEXGRAPH_STD_THREADS
#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <utility>
#include <vector>
#else
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#endif

namespace texgraph::parallel {

#ifdef TEXGRAPH_STD_THREADS

namespace detail {
/// The concurrency of the arena this thread runs in (0: none entered, the machine's cores),
/// and whether it is a loop's worker or runs a loop body (nested loops run serially).
inline thread_local int t_concurrency = 0;
inline thread_local bool t_in_loop = false;
}  // namespace detail

/// The number of threads a loop started here may use.
inline int max_concurrency() {
    if (detail::t_concurrency > 0) return detail::t_concurrency;
    return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

/// Runs f with loops limited to `threads` threads (threads <= 0: the machine's cores).
class Arena {
public:
    explicit Arena(int threads = 0) : m_threads(threads > 0 ? threads : 0) {}
    template <class F>
    void execute(F&& f) const {
        const int saved = detail::t_concurrency;
        detail::t_concurrency =
            m_threads > 0 ? m_threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
        try {
            f();
        } catch (...) {
            detail::t_concurrency = saved;
            throw;
        }
        detail::t_concurrency = saved;
    }

private:
    int m_threads;
};

/// body(b, e) for chunks [b, e) that together cover [begin, end) once. `grain` is the size
/// below which a chunk is not split (oneTBB's grainsize: its chunks may be larger; the
/// std::thread back end's are exactly `grain`, the last one shorter).
template <class Index, class F>
void parallel_for_ranges(Index begin, Index end, size_t grain, F&& body) {
    if (!(begin < end)) return;
    grain = std::max<size_t>(grain, 1);
    const size_t n = static_cast<size_t>(end - begin);
    const size_t chunks = (n + grain - 1) / grain;
    auto chunk = [&](size_t c) {
        const Index b = static_cast<Index>(begin + static_cast<Index>(c * grain));
        const Index e = static_cast<Index>(begin + static_cast<Index>(std::min(n, (c + 1) * grain)));
        body(b, e);
    };
    const size_t threads = std::min(chunks, static_cast<size_t>(max_concurrency()));
    if (detail::t_in_loop || threads <= 1) {
        const bool saved = detail::t_in_loop;
        detail::t_in_loop = true;
        try {
            for (size_t c = 0; c < chunks; ++c) chunk(c);
        } catch (...) {
            detail::t_in_loop = saved;
            throw;
        }
        detail::t_in_loop = saved;
        return;
    }
    std::atomic<size_t> next{0};
    std::atomic<bool> failed{false};
    std::exception_ptr error;
    std::mutex error_mutex;
    const int concurrency = detail::t_concurrency;
    auto work = [&] {
        detail::t_in_loop = true;
        detail::t_concurrency = concurrency;
        while (!failed.load()) {
            const size_t c = next.fetch_add(1);
            if (c >= chunks) break;
            try {
                chunk(c);
            } catch (...) {
                std::lock_guard<std::mutex> lock(error_mutex);
                if (!error) error = std::current_exception();
                failed = true;
            }
        }
    };
    {
        std::vector<std::jthread> workers;
        workers.reserve(threads - 1);
        for (size_t t = 1; t < threads; ++t) workers.emplace_back(work);
        const bool saved = detail::t_in_loop;
        work();
        detail::t_in_loop = saved;
    }  // joins
    if (error) std::rethrow_exception(error);
}

/// body(i) for every i in [begin, end).
template <class Index, class F>
void parallel_for(Index begin, Index end, F&& body) {
    parallel_for_ranges(begin, end, 1, [&](Index b, Index e) {
        for (Index i = b; i != e; ++i) body(i);
    });
}

/// One T per thread that asks for it, made on first use by the factory (default: T()).
template <class T>
class ThreadLocal {
public:
    ThreadLocal() : m_factory([] { return T(); }) {}
    template <class Factory>
    explicit ThreadLocal(Factory factory) : m_factory(std::move(factory)) {}
    T& local() {
        std::lock_guard<std::mutex> lock(m_mutex);
        auto& slot = m_slots[std::this_thread::get_id()];
        if (!slot) slot = std::make_unique<T>(m_factory());
        return *slot;
    }

private:
    std::function<T()> m_factory;
    std::mutex m_mutex;
    std::unordered_map<std::thread::id, std::unique_ptr<T>> m_slots;
};

#else

inline int max_concurrency() { return tbb::this_task_arena::max_concurrency(); }

class Arena {
public:
    explicit Arena(int threads = 0) : m_arena(threads > 0 ? threads : tbb::task_arena::automatic) {}
    template <class F>
    void execute(F&& f) {
        m_arena.execute(std::forward<F>(f));
    }

private:
    tbb::task_arena m_arena;
};

template <class Index, class F>
void parallel_for_ranges(Index begin, Index end, size_t grain, F&& body) {
    tbb::parallel_for(tbb::blocked_range<Index>(begin, end, grain),
                      [&](const tbb::blocked_range<Index>& r) { body(r.begin(), r.end()); });
}

template <class Index, class F>
void parallel_for(Index begin, Index end, F&& body) {
    tbb::parallel_for(begin, end, body);
}

template <class T>
class ThreadLocal {
public:
    ThreadLocal() = default;
    template <class Factory>
    explicit ThreadLocal(Factory factory) : m_tls(std::move(factory)) {}
    T& local() { return m_tls.local(); }

private:
    tbb::enumerable_thread_specific<T> m_tls;
};

#endif

/// body(first, last) for the chunks [0, grain), [grain, 2 grain), ... that cover [0, n)
/// (grain 0 counts as 1; the last chunk is shorter), in parallel with `threads` threads
/// (threads <= 0: the calling arena's). The chunks depend only on n and grain.
template <class F>
void parallel_chunks(size_t n, size_t grain, int threads, F&& body) {
    if (n == 0) return;
    grain = grain > 0 ? grain : 1;
    const size_t chunks = (n + grain - 1) / grain;
    auto run = [&] {
        parallel_for(size_t{0}, chunks,
                     [&](size_t c) { body(c * grain, n < (c + 1) * grain ? n : (c + 1) * grain); });
    };
    if (threads > 0) {
        Arena arena(threads);
        arena.execute(run);
    } else {
        run();
    }
}

}  // namespace texgraph::parallel
