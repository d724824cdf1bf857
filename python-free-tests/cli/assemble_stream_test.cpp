// texgraph assemble streams: an 8192^2 texture from 64 region tiles within a memory limit far
// below the image's size, pixel for pixel the one-piece bake, with the peak resident memory
// of the process measured; uneven tiles into tiled TIFF and PNG in several bands; a limit
// below one band refused.

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "image/image_io.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
using test::contains;
using test::quote;
using test::write_file;

struct CliRun {
    int status = -1;
    long peak_kib = 0;  // the largest resident set of the command's processes
    std::string err;
};

/// Runs `texgraph ARGS` through /bin/sh in `dir` and measures its peak resident memory
/// (wait4's ru_maxrss of the child); stderr is kept.
CliRun texgraph(const fs::path& dir, const std::string& args) {
    const fs::path err = dir / ".stderr";
    const std::string cmd = "cd " + quote(dir.string()) + " && exec " + quote(test::texgraph_binary()) + " " +
                            args + " 2> " + quote(err.string());
    CliRun r;
    const pid_t pid = fork();
    if (pid == 0) {
        execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    int status = 0;
    rusage usage{};
    if (pid > 0 && wait4(pid, &status, 0, &usage) == pid) {
        r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        r.peak_kib = usage.ru_maxrss;
    }
    r.err = test::read_file(err);
    return r;
}

/// A cheap colour graph (one perlin octave through a ramp): the test is about assembling.
void write_graph(const fs::path& dir) {
    write_file(dir / "g.json", R"({"texgraph": 1, "name": "g", "nodes": {
  "n": {"type": "perlin", "frequency": 16, "seed": 3},
  "c": {"type": "ramp", "input": "n", "stops": [[0.0, [0.9, 0.2, 0.1]], [1.0, [0.1, 0.3, 0.9]]]}},
 "outputs": {"albedo": "c"}})");
}

/// The pixels of two files are the same bits, compared band by band (neither is read whole).
void expect_same_pixels(const fs::path& a, const fs::path& b) {
    std::string error;
    const auto ia = read_image_info(a.string(), error), ib = read_image_info(b.string(), error);
    ASSERT_TRUE(ia && ib) << error;
    ASSERT_EQ(ia->width, ib->width);
    ASSERT_EQ(ia->height, ib->height);
    ASSERT_EQ(ia->channels, ib->channels);
    const size_t row = static_cast<size_t>(ia->width) * static_cast<size_t>(ia->channels);
    std::vector<float> pa, pb;
    for (int y = 0; y < ia->height; y += 512) {
        const int y1 = std::min(ia->height, y + 512);
        pa.resize(row * static_cast<size_t>(y1 - y));
        pb.resize(pa.size());
        ASSERT_TRUE(read_image_rows(a.string(), y, y1, pa.data(), pa.size(), error)) << error;
        ASSERT_TRUE(read_image_rows(b.string(), y, y1, pb.data(), pb.size(), error)) << error;
        ASSERT_EQ(0, std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(float)))
            << a << " and " << b << " differ in rows " << y << " to " << y1;
    }
}

TEST(AssembleStream, JoinsSixtyFourTilesOfAn8192TextureWithinAMemoryLimitBitForBit) {
    const fs::path dir = test::temp_dir();
    write_graph(dir);
    // 8 x 8 tiles of 1024^2, RGB half: the whole image is 384 MiB as half, 768 MiB as float.
    write_file(dir / "m.json", R"({"texgraph_batch": 1, "jobs": [{"graph": "g.json", "size": 8192,
      "tiles": 8, "bit_depth": "half", "output": "t/{tile_y}_{tile_x}.exr"}]})");
    CliRun r = texgraph(dir, "batch m.json -q");
    ASSERT_EQ(r.status, 0) << r.err;
    r = texgraph(dir, "bake g.json --size 8192 --bit-depth half -q -o whole.exr");
    ASSERT_EQ(r.status, 0) << r.err;

    // The process without the image: a 2 x 2 assemble of 64^2 (the libraries, the tables).
    write_file(dir / "small.json", R"({"texgraph_batch": 1, "jobs": [{"graph": "g.json", "size": 64,
      "tiles": 2, "bit_depth": "half", "output": "s/{tile}.exr"}]})");
    ASSERT_EQ(texgraph(dir, "batch small.json -q").status, 0);
    const CliRun base = texgraph(dir, "assemble s/0.exr s/1.exr s/2.exr s/3.exr -q -o small.exr");
    ASSERT_EQ(base.status, 0) << base.err;

    std::string tiles;
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) tiles += " t/" + std::to_string(y) + "_" + std::to_string(x) + ".exr";
    // Below what one band of 64 rows needs: refused before anything is read or written.
    r = texgraph(dir, "assemble" + tiles + " -q --max-memory 32M -o joined.exr");
    EXPECT_EQ(r.status, 2);
    EXPECT_TRUE(contains(r.err,
                         "error: assembling a 8192x8192 image in bands of 64 rows needs about 48 MiB, more "
                         "than --max-memory allows (32 MiB"))
        << r.err;
    EXPECT_FALSE(fs::exists(dir / "joined.exr"));

    r = texgraph(dir, "assemble" + tiles + " -q --max-memory 64M -o joined.exr");
    ASSERT_EQ(r.status, 0) << r.err;
    const long extra_mib = (r.peak_kib - base.peak_kib) >> 10;
    RecordProperty("peak_rss_kib", std::to_string(r.peak_kib));
    RecordProperty("baseline_rss_kib", std::to_string(base.peak_kib));
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
    EXPECT_LT(extra_mib, 64) << "peak " << r.peak_kib << " KiB, a 64^2 assemble's " << base.peak_kib
                             << " KiB";
#else
    // A sanitized binary's allocator keeps freed memory in quarantine (256 MiB by default), so its
    // peak says nothing of what the assemble holds; the release build's run checks the bound.
    (void)extra_mib;
#endif
    std::string error;
    const auto info = read_image_info((dir / "joined.exr").string(), error);
    ASSERT_TRUE(info) << error;
    EXPECT_EQ(info->tile_width, 64);
    EXPECT_EQ(info->depth, BitDepth::Half);
    EXPECT_EQ(info->texgraph.count("texgraph:region"), 0u);
    expect_same_pixels(dir / "joined.exr", dir / "whole.exr");
}

TEST(AssembleStream, UnevenTilesStreamIntoTiledTiffAndPngInSeveralBands) {
    const fs::path dir = test::temp_dir();
    write_graph(dir);
    // 1000 x 700: neither side a multiple of the band or the tile; 3 x 2 uneven tiles, PNG
    // (TIFF files do not keep the texgraph:region metadata that tiles carry).
    CliRun r = texgraph(dir, "bake g.json --size 1000x700 --bit-depth 16 -q -o whole.png");
    ASSERT_EQ(r.status, 0) << r.err;
    std::string tiles;
    int k = 0;
    for (const char* region : {"0,0,333,350", "333,0,667,350", "667,0,1000,350", "0,350,333,700",
                               "333,350,667,700", "667,350,1000,700"}) {
        const std::string out = "t" + std::to_string(k++) + ".png";
        r = texgraph(dir, "bake g.json --size 1000x700 --bit-depth 16 -q --region " + std::string(region) +
                              " -o " + out);
        ASSERT_EQ(r.status, 0) << r.err;
        tiles += " " + out;
    }
    for (const std::string ext : {"tif", "png"}) {
        SCOPED_TRACE(ext);
        r = texgraph(dir, "assemble" + tiles + " -q --tile-size 32 -o joined." + ext);
        ASSERT_EQ(r.status, 0) << r.err;
        expect_same_pixels(dir / ("joined." + ext), dir / "whole.png");
        std::string error;
        const auto info = read_image_info((dir / ("joined." + ext)).string(), error);
        ASSERT_TRUE(info) << error;
        EXPECT_EQ(info->tile_width, ext == "tif" ? 32 : 0);
        EXPECT_EQ(info->depth, BitDepth::U16);
    }
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_FALSE(contains(e.path().filename().string(), ".tmp-")) << e.path();
}

}  // namespace
}  // namespace texgraph
