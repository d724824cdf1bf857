// texgraph's parallel loops (lib/parallel/parallel.hpp), on whichever back end the build
// uses (oneTBB, or std::thread with TEXGRAPH_STD_THREADS): every index once, chunks within
// the grain, the arena's thread limit, per-thread state, exceptions, nested loops.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <unordered_map>
#include <vector>

#include "parallel/parallel.hpp"

namespace texgraph {
namespace {

TEST(Parallel, EveryIndexRunsExactlyOnce) {
    for (int threads : {1, 2, 3, 8}) {
        for (size_t n : {size_t{0}, size_t{1}, size_t{7}, size_t{1000}}) {
            SCOPED_TRACE(std::to_string(threads) + " threads, " + std::to_string(n) + " indices");
            std::vector<std::atomic<int>> seen(n + 3);
            parallel::Arena arena(threads);
            arena.execute([&] { parallel::parallel_for(size_t{3}, n + 3, [&](size_t i) { ++seen[i]; }); });
            for (size_t i = 0; i < n + 3; ++i) EXPECT_EQ(seen[i].load(), i < 3 ? 0 : 1) << i;
        }
    }
}

TEST(Parallel, RangesPartitionTheIndices) {
    for (size_t grain : {size_t{1}, size_t{4}, size_t{64}}) {
        SCOPED_TRACE("grain " + std::to_string(grain));
        constexpr int n = 301;
        std::vector<std::atomic<int>> seen(n);
        std::atomic<bool> empty{false}, outside{false};
        parallel::Arena arena(4);
        arena.execute([&] {
            parallel::parallel_for_ranges(-5, n - 5, grain, [&](int b, int e) {
                if (e <= b) empty = true;
                if (b < -5 || e > n - 5) outside = true;
                for (int i = std::max(b, -5); i < std::min(e, n - 5); ++i) ++seen[static_cast<size_t>(i + 5)];
            });
        });
        EXPECT_FALSE(empty.load());
        EXPECT_FALSE(outside.load());
        for (int i = 0; i < n; ++i) EXPECT_EQ(seen[static_cast<size_t>(i)].load(), 1) << i;
    }
}

TEST(Parallel, AnArenaBoundsTheThreadsThatRunItsLoops) {
    parallel::Arena arena(3);
    std::atomic<int> active{0}, most{0};
    std::mutex mutex;
    std::set<std::thread::id> ids;
    int concurrency = 0;
    arena.execute([&] {
        concurrency = parallel::max_concurrency();
        parallel::parallel_for(0, 64, [&](int) {
            const int now = ++active;
            int m = most.load();
            while (now > m && !most.compare_exchange_weak(m, now)) {}
            {
                std::lock_guard<std::mutex> lock(mutex);
                ids.insert(std::this_thread::get_id());
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
            --active;
        });
    });
    EXPECT_EQ(concurrency, 3);
    EXPECT_LE(most.load(), 3);
    EXPECT_LE(ids.size(), 3u);
    EXPECT_GE(ids.size(), 1u);
}

TEST(Parallel, ThreadLocalGivesEachThreadItsOwnObject) {
    std::atomic<int> made{0};
    parallel::ThreadLocal<std::vector<int>> local([&] {
        ++made;
        return std::vector<int>{};
    });
    std::mutex mutex;
    std::unordered_map<std::thread::id, std::vector<int>*> owner;
    bool shared = false;
    parallel::Arena arena(4);
    arena.execute([&] {
        parallel::parallel_for(0, 400, [&](int i) {
            std::vector<int>& v = local.local();
            v.push_back(i);  // unsynchronised: only this thread touches v
            std::lock_guard<std::mutex> lock(mutex);
            auto [it, inserted] = owner.try_emplace(std::this_thread::get_id(), &v);
            if (!inserted && it->second != &v) shared = true;
        });
    });
    EXPECT_FALSE(shared);
    EXPECT_GE(made.load(), 1);
    EXPECT_LE(made.load(), 400);
    std::set<std::vector<int>*> objects;
    size_t total = 0;
    for (const auto& [id, v] : owner) objects.insert(v);
    for (auto* v : objects) total += v->size();
    EXPECT_EQ(objects.size(), owner.size());  // no two threads shared one
    EXPECT_EQ(total, 400u);                   // every index landed in exactly one
}

TEST(Parallel, AnExceptionFromABodyReachesTheCaller) {
    parallel::Arena arena(3);
    std::atomic<int> ran{0};
    try {
        arena.execute([&] {
            parallel::parallel_for(0, 1000, [&](int i) {
                ++ran;
                if (i == 10) throw std::runtime_error("index 10 failed");
            });
        });
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "index 10 failed");
    }
    EXPECT_GE(ran.load(), 1);
    // The arena is usable afterwards.
    std::atomic<int> after{0};
    arena.execute([&] { parallel::parallel_for(0, 50, [&](int) { ++after; }); });
    EXPECT_EQ(after.load(), 50);
}

TEST(Parallel, NestedLoopsRunEveryInnerIndex) {
    std::vector<std::atomic<int>> seen(16 * 16);
    parallel::Arena arena(4);
    arena.execute([&] {
        parallel::parallel_for(0, 16, [&](int i) {
            parallel::parallel_for(0, 16, [&](int j) { ++seen[static_cast<size_t>(i * 16 + j)]; });
        });
    });
    for (size_t k = 0; k < seen.size(); ++k) EXPECT_EQ(seen[k].load(), 1) << k;
}

}  // namespace
}  // namespace texgraph
