// Load: every sample baked again and again with varied thread counts, tile sizes and block
// sizes, in one process. Every bake must give the same bits as the first, and the process's
// resident memory must stay flat (no growth from bake to bake).

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "bake/bake.hpp"
#include "mip/mip_pyramid.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

/// Resident set size of this process in bytes, from /proc/self/statm.
size_t resident_bytes() {
    std::ifstream statm("/proc/self/statm");
    size_t pages = 0, resident = 0;
    statm >> pages >> resident;
    return resident * static_cast<size_t>(sysconf(_SC_PAGESIZE));
}

std::string read_text(const fs::path& p) {
    std::ifstream in(p);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Soak, RepeatedBakesAreBitIdenticalAndMemoryStaysFlat) {
    const fs::path samples = fs::path(test::source_dir()) / "samples";
    std::vector<std::unique_ptr<Program>> programs;
    for (const auto& e : fs::directory_iterator(samples))
        if (e.path().extension() == ".json") programs.push_back(test::compile_ok(read_text(e.path())));
    ASSERT_GE(programs.size(), 4u);

    // The first bake of each sample, as the reference.
    std::vector<std::vector<BakedImage>> first;
    BakeOptions base;
    base.width = 128;
    base.height = 112;
    for (const auto& p : programs) first.push_back(bake_2d(*p, base));

    constexpr int kRounds = 24;
    const int threads[] = {1, 2, 3, 4};
    const int tiles[] = {16, 64, 7, 100};
    const size_t blocks[] = {kMaxBlock, 64, 200, 16};
    std::vector<size_t> rss;  // resident memory before every round, and after the last
    for (int round = 0; round < kRounds; ++round) {
        rss.push_back(resident_bytes());
        BakeOptions o = base;
        o.threads = threads[round % 4];
        o.tile_size = tiles[(round / 2) % 4];
        o.block_size = blocks[(round / 3) % 4];
        for (size_t s = 0; s < programs.size(); ++s) {
            const auto images = bake_2d(*programs[s], o);
            ASSERT_EQ(images.size(), first[s].size());
            for (size_t k = 0; k < images.size(); ++k)
                ASSERT_EQ(std::memcmp(images[k].image.data(), first[s][k].image.data(),
                                      images[k].image.size() * sizeof(float)),
                          0)
                    << "sample " << s << " output " << images[k].output->name << ", round " << round
                    << " (threads " << o.threads << ", tile " << o.tile_size << ", block " << o.block_size
                    << ")";
            // Pyramids too: the same levels for any thread count.
            MipOptions mo;
            mo.filter = MipFilter::Lanczos3;
            mo.threads = o.threads;
            const MipPyramid a = build_mip_pyramid(images[0].image, mo);
            mo.threads = 1;
            const MipPyramid b = build_mip_pyramid(first[s][0].image, mo);
            ASSERT_EQ(std::memcmp(a.block(), b.block(), a.size() * sizeof(float)), 0) << "round " << round;
        }
    }
    rss.push_back(resident_bytes());
    // The rounds after the warm-up allocate and free the same buffers again: growth beyond a
    // few MiB (allocator slack, thread-local scratch of new worker threads) would be a leak.
    // Warm-up: the first 4 rounds (every thread count once), in which ThreadSanitizer's
    // runtime grows by about 12 MiB (its allocator, shadow and per-thread state; see
    // docs/reliability.md#sanitizers-and-load). Allocators give free memory back to the system
    // now and then (ThreadSanitizer's swings resident memory by 1 to 2 MiB from round to round
    // that way), so the growth is the lowest value of the last 9 readings over the lowest of
    // rounds 4 to 11: a leak of one image per bake (12 samples a round) is about 24 MiB here.
    // Under AddressSanitizer freed memory sits in its quarantine, so resident memory grows by
    // design there; LeakSanitizer checks for leaks in that build instead.
    std::string series;
    for (size_t r : rss) series += " " + std::to_string(r >> 10);
    const size_t before = *std::min_element(rss.begin() + 4, rss.begin() + 12);
    const size_t after = *std::min_element(rss.end() - 9, rss.end());
#if defined(__SANITIZE_ADDRESS__)
    (void)before;
    (void)after;
#else
    const size_t growth = after > before ? after - before : 0;
    EXPECT_LT(growth, size_t{8} << 20) << "resident memory grew by " << (growth >> 10)
                                       << " KiB after the warm-up; KiB before each round:" << series;
#endif
}

}  // namespace
}  // namespace texgraph
