// texgraph assemble streams: an 8192^2 texture from 64 region tiles within a memory limit far
// below the image's size, pixel for pixel the one-piece bake, with the peak resident memory
// of the process measured; uneven tiles into tiled TIFF and PNG in several bands; a limit
// below one band refused. With --mips: every level bit for bit that of the one-piece
// `bake --mips` (float tiles, every filter, EXR and TIFF) and of `texgraph mip` of the joined
// image (half tiles, 8-bit sRGB tiles), within a memory limit; its refusals.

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

/// Every level of two mipmapped files holds the same bits (each level read whole: for sizes
/// that fit).
void expect_same_levels(const fs::path& a, const fs::path& b) {
    std::string error;
    const auto ia = read_image_info(a.string(), error), ib = read_image_info(b.string(), error);
    ASSERT_TRUE(ia && ib) << error;
    ASSERT_GT(ia->mip_levels, 1) << a;
    ASSERT_EQ(ia->mip_levels, ib->mip_levels);
    for (int k = 0; k < ia->mip_levels; ++k) {
        const auto la = read_image_level(a.string(), k, error);
        ASSERT_TRUE(la) << error;
        const auto lb = read_image_level(b.string(), k, error);
        ASSERT_TRUE(lb) << error;
        EXPECT_TRUE(test::identical(*la, *lb)) << a << " and " << b << " differ at level " << k;
    }
}

/// No file of a write under way is left in `dir`.
void expect_no_temporaries(const fs::path& dir) {
    for (const auto& e : fs::recursive_directory_iterator(dir))
        EXPECT_FALSE(contains(e.path().filename().string(), ".tmp-")) << e.path();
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

    // The same with its pyramid: each level is made from the one above while that one is
    // written, within a limit far below the pyramid (512 MiB as half, 1 GiB as float).
    r = texgraph(dir, "assemble" + tiles + " -q --mips --max-memory 96M -o mipmapped.exr");
    ASSERT_EQ(r.status, 0) << r.err;
    const long mips_extra_mib = (r.peak_kib - base.peak_kib) >> 10;
    RecordProperty("mips_peak_rss_kib", std::to_string(r.peak_kib));
#if !defined(__SANITIZE_ADDRESS__) && !defined(__SANITIZE_THREAD__)
    EXPECT_LT(mips_extra_mib, 96) << "peak " << r.peak_kib << " KiB, a 64^2 assemble's " << base.peak_kib
                                  << " KiB";
#else
    (void)mips_extra_mib;
#endif
    const auto mipmapped = read_image_info((dir / "mipmapped.exr").string(), error);
    ASSERT_TRUE(mipmapped) << error;
    EXPECT_EQ(mipmapped->mip_levels, 14);
    expect_same_pixels(dir / "mipmapped.exr", dir / "whole.exr");
    expect_no_temporaries(dir);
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

TEST(AssembleStream, MipsAreTheLevelsOfTheOneBakeMipsForEveryFilterInExrAndTiff) {
    const fs::path dir = test::temp_dir();
    write_graph(dir);
    // 4 x 4 tiles of 512^2, RGB float: the levels are filtered from the floats that the
    // one-piece bake filters, so they are its bits (half or 8-bit tiles hold rounded values:
    // their levels are texgraph mip's of the joined image, below).
    // Level 1 (48 MiB with the levels below it) and level 2 are larger than a band of level 0
    // and wait in temporary files; level 3 and below are made in memory.
    write_file(dir / "m.json", R"({"texgraph_batch": 1, "jobs": [{"graph": "g.json", "size": 2048,
      "tiles": 4, "bit_depth": "float", "output": "t/{tile}.exr"}]})");
    CliRun r = texgraph(dir, "batch m.json -q");
    ASSERT_EQ(r.status, 0) << r.err;
    std::string error;
    auto tile = read_image_info((dir / "t/0.exr").string(), error);
    ASSERT_TRUE(tile) << error;
    // The graph tiles: bake --mips filters it with repeat, and says so to assemble.
    EXPECT_EQ(tile->texgraph["texgraph:wrap"], "repeat");
    std::string tiles;
    for (int k = 15; k >= 0; --k) tiles += " t/" + std::to_string(k) + ".exr";  // any order
    struct Case {
        const char* filter;
        const char* ext;
        const char* wrap;  // "" for the default
    };
    for (const Case c :
         {Case{"box", "exr", ""}, Case{"triangle", "exr", ""}, Case{"kaiser", "exr", ""},
          Case{"lanczos3", "exr", ""}, Case{"lanczos3", "tif", "mirror"}, Case{"box", "tif", "clamp"}}) {
        const std::string name = std::string(c.filter) + "_" + c.wrap + "." + c.ext;
        SCOPED_TRACE(name);
        const std::string flags = std::string(" --mips --mip-filter ") + c.filter +
                                  (*c.wrap ? std::string(" --wrap ") + c.wrap : std::string());
        r = texgraph(dir, "bake g.json --size 2048 --bit-depth float -q" + flags + " -o whole_" + name);
        ASSERT_EQ(r.status, 0) << r.err;
        r = texgraph(dir, "assemble" + tiles + " -q --max-memory 48M" + flags + " -o joined_" + name);
        ASSERT_EQ(r.status, 0) << r.err;
        expect_same_levels(dir / ("joined_" + name), dir / ("whole_" + name));
        auto info = read_image_info((dir / ("joined_" + name)).string(), error);
        ASSERT_TRUE(info) << error;
        EXPECT_EQ(info->mip_levels, 12);
        EXPECT_EQ(info->textureformat, "Plain Texture");
        const std::string wrap = *c.wrap ? std::string(c.wrap) : std::string("periodic");
        EXPECT_EQ(info->wrapmodes, wrap + "," + wrap);
        if (std::string(c.ext) == "exr") {  // TIFF files keep no texgraph:... metadata
            EXPECT_EQ(info->texgraph["texgraph:mip_filter"], c.filter);
            EXPECT_EQ(info->texgraph["texgraph:mip_mode"], "filter");
            EXPECT_EQ(info->texgraph.count("texgraph:wrap"), 0u);
        }
    }
    expect_no_temporaries(dir);
}

TEST(AssembleStream, MipsOfRoundedTilesAreTexgraphMipsOfTheJoinedImage) {
    const fs::path dir = test::temp_dir();
    write_graph(dir);
    // Uneven tiles of a 1000 x 700 image: 8-bit sRGB PNG (decoded to filter, encoded again)
    // and half EXR, each against `texgraph mip` of the joined flat image.
    std::string png, exr;
    int k = 0;
    for (const char* region : {"0,0,333,350", "333,0,667,350", "667,0,1000,350", "0,350,333,700",
                               "333,350,667,700", "667,350,1000,700"}) {
        const std::string out = "t" + std::to_string(k++);
        CliRun r = texgraph(
            dir, "bake g.json --size 1000x700 -q --region " + std::string(region) + " -o " + out + ".png");
        ASSERT_EQ(r.status, 0) << r.err;
        r = texgraph(dir, "bake g.json --size 1000x700 --bit-depth half -q --region " + std::string(region) +
                              " -o " + out + ".exr");
        ASSERT_EQ(r.status, 0) << r.err;
        png += " " + out + ".png";
        exr += " " + out + ".exr";
    }
    struct Case {
        std::string tiles, flat, out;
    };
    for (const Case& c : {Case{png, "flat.png", "joined_png.tif"}, Case{exr, "flat.exr", "joined_exr.exr"}}) {
        SCOPED_TRACE(c.out);
        CliRun r = texgraph(dir, "assemble" + c.tiles + " -q -o " + c.flat);
        ASSERT_EQ(r.status, 0) << r.err;
        const std::string ext = fs::path(c.out).extension().string();
        r = texgraph(dir, "mip " + c.flat + " -q --filter kaiser --tile-size 32 -o mip_" + c.out);
        ASSERT_EQ(r.status, 0) << r.err;
        r = texgraph(dir, "assemble" + c.tiles + " -q --mips --mip-filter kaiser --tile-size 32 -o " + c.out);
        ASSERT_EQ(r.status, 0) << r.err;
        expect_same_levels(dir / c.out, dir / ("mip_" + c.out));
    }
    std::string error;
    const auto info = read_image_info((dir / "joined_png.tif").string(), error);
    ASSERT_TRUE(info) << error;
    EXPECT_EQ(info->depth, BitDepth::U8);
    EXPECT_TRUE(info->srgb);
    expect_no_temporaries(dir);
}

TEST(AssembleStream, MipsRefuseMissingAndMismatchedTilesAndATooSmallLimitWritingNothing) {
    const fs::path dir = test::temp_dir();
    write_graph(dir);
    write_file(dir / "m.json", R"({"texgraph_batch": 1, "jobs": [
      {"graph": "g.json", "size": 1024, "tiles": 2, "bit_depth": "half", "output": "t/{tile}.exr"},
      {"graph": "g.json", "size": 512, "tiles": 2, "bit_depth": "half", "output": "u/{tile}.exr"}]})");
    CliRun r = texgraph(dir, "batch m.json -q");
    ASSERT_EQ(r.status, 0) << r.err;
    struct Case {
        std::string args, message;
    };
    for (const Case& c : {
             Case{"t/0.exr t/1.exr t/2.exr --mips",
                  "error: the tiles cover 786432 of the 1048576 pixels of the 1024x1024 image: some are "
                  "missing"},
             Case{"t/0.exr t/1.exr t/2.exr u/3.exr --mips",
                  "error: u/3.exr: whole size 512x512 differs from t/0.exr's 1024x1024: the tiles are not "
                  "parts "
                  "of one image"},
             Case{"t/0.exr t/1.exr t/2.exr t/3.exr --mips --max-memory 29M",
                  "error: assembling a 1024x1024 mipmapped image in bands of 64 rows needs about "},
             Case{"t/0.exr t/1.exr t/2.exr t/3.exr --mips --mip-filter gauss",
                  "--mip-filter: expected box, triangle, kaiser or lanczos3, got 'gauss'"},
             Case{"t/0.exr t/1.exr t/2.exr t/3.exr --wrap clamp",
                  "error: --mip-filter and --wrap apply to mip pyramids: add --mips"},
         }) {
        SCOPED_TRACE(c.args);
        r = texgraph(dir, "assemble " + c.args + " -q -o joined.exr");
        EXPECT_EQ(r.status, 2);
        EXPECT_TRUE(contains(r.err, c.message)) << r.err;
        EXPECT_FALSE(fs::exists(dir / "joined.exr"));
    }
    r = texgraph(dir, "assemble t/0.exr t/1.exr t/2.exr t/3.exr --mips -q -o joined.png");
    EXPECT_EQ(r.status, 2);
    EXPECT_TRUE(
        contains(r.err, "error: joined.png: --mips writes one tiled, mipmapped file: use .exr or .tif"))
        << r.err;
    // The limit says how much more the pyramid takes than the flat image.
    r = texgraph(dir, "assemble t/0.exr t/1.exr t/2.exr t/3.exr -q --max-memory 29M -o joined.exr");
    EXPECT_EQ(r.status, 0) << r.err;
    expect_no_temporaries(dir);
}

}  // namespace
}  // namespace texgraph
