// `texgraph mip` and `texgraph bake --mips` through the real binary, and a comparison with
// OpenImageIO's maketx (a peer) on the same input and filter.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "cli_util.hpp"
#include "image/image_io.hpp"
#include "mip/mip_io.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

const fs::path kSourceDir = test::source_dir();

struct CommandResult {
    int status;
    std::string output;
};

CommandResult texgraph(const std::string& args) {
    CommandResult r;
    r.status = test::run_command(std::string(test::texgraph_binary()) + " " + args, &r.output);
    return r;
}

size_t file_count(const std::string& dir) {
    size_t n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
    return n;
}

TEST(MipCli, FiltersSrgbImagesInLinearLight) {
    // Black and white side by side: their average is linear 0.5, which sRGB encodes as 188,
    // not the 128 that averaging the encoded bytes would give.
    const std::string dir = test::temp_dir();
    Image img(2, 1, 1);
    img.data()[1] = 1.0f;
    WriteOptions w;
    w.srgb = true;
    std::string error;
    ASSERT_TRUE(write_image(img, dir + "/bw.png", w, error)) << error;
    const CommandResult r = texgraph("mip " + dir + "/bw.png -o " + dir + "/bw_mips.png --filter box");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("2 levels"), std::string::npos) << r.output;
    const auto info = read_image_info(dir + "/bw_mips.mip1.png", error);
    ASSERT_TRUE(info) << error;
    EXPECT_TRUE(info->srgb);
    const auto level = read_image_level(dir + "/bw_mips.mip1.png", 0, error);
    ASSERT_TRUE(level) << error;
    ASSERT_EQ(level->width(), 1);
    EXPECT_NEAR(level->data()[0] * 255.0f, 188.0f, 0.01f);
}

TEST(MipCli, BadArgumentsAreRefusedAndWriteNothing) {
    const std::string dir = test::temp_dir();
    Image img(4, 4, 3);
    std::string error;
    ASSERT_TRUE(write_image(img, dir + "/in.png", {}, error)) << error;
    {
        // A PNG cut short after its header.
        std::FILE* f = std::fopen((dir + "/cut.png").c_str(), "wb");
        std::fwrite("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 1, 16, f);
        std::fclose(f);
    }
    struct Case {
        std::string args, message;
    };
    const Case cases[] = {
        {"mip " + dir + "/in.png -o " + dir + "/o.exr --filter gauss",
         "--filter: expected box, triangle, kaiser or lanczos3, got 'gauss'"},
        {"mip " + dir + "/missing.png -o " + dir + "/o.exr", dir + "/missing.png: no such file"},
        {"mip " + dir + "/in.png -o " + dir + "/in.png", "refusing to overwrite the input image"},
        {"mip " + dir + "/cut.png -o " + dir + "/o.exr", dir + "/cut.png: cannot read image"},
        {"mip " + dir + "/in.png -o " + dir + "/o.exr --dds-format rgba8", "is not a .dds or .ktx2 file"},
        {"bake " + (kSourceDir / "samples/clouds.json").string() + " -o " + dir +
             "/c.png --mip-filter kaiser",
         "add --mips"},
        // Memory limits (--max-memory) for image bakes, volume bakes and pyramids.
        {"bake " + (kSourceDir / "samples/marble.json").string() + " --size 2048 --max-memory 8M -o " + dir +
             "/m.png",
         "MiB, more than --max-memory allows (8 MiB;"},
        {"bake " + (kSourceDir / "samples/cloud_volume.json").string() +
             " --size 64x64x64 --max-memory 1M --mips -o " + dir + "/v.dds",
         "more than --max-memory allows (1 MiB;"},
        {"mip " + dir + "/in.png -o " + dir + "/o.exr --max-memory 100",
         "more than --max-memory allows (0 MiB;"},
        {"mip " + dir + "/in.png -o " + dir + "/o.exr --max-memory 12X",
         "--max-memory: expected a size such as 512M, 4G or 1073741824, got '12X'"},
    };
    for (const Case& c : cases) {
        const CommandResult r = texgraph(c.args);
        EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
        EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    }
    EXPECT_EQ(file_count(dir), 2u) << "only the inputs are there";
}

// --cube: six faces as one DDS cube map, read back by OpenImageIO's DDS reader (which shows a
// cube map's faces stacked, +X at the top): each face's level k is the level k texgraph mip
// writes for that face alone, uncompressed and BC1; bad faces are refused, nothing written.
TEST(MipCli, CubeMapsHoldEachFacesChain) {
    const std::string dir = test::temp_dir();
    const char* faces[] = {"px", "nx", "py", "ny", "pz", "nz"};
    std::string error;
    for (int f = 0; f < 6; ++f) {
        Image img(24, 24, 3);
        for (int y = 0; y < 24; ++y)
            for (int x = 0; x < 24; ++x)
                for (int c = 0; c < 3; ++c)
                    img.pixel(x, y)[c] =
                        static_cast<float>(((x * (f + 2) + y * 3 + c * 5 + f * 7) % 17) / 16.0);
        ASSERT_TRUE(write_image(img, dir + "/face_" + faces[f] + ".png", {}, error)) << error;
    }
    for (const char* fmt : {"rgba8", "bc1"}) {
        SCOPED_TRACE(fmt);
        const std::string cube = dir + "/env_" + fmt + ".dds";
        const CommandResult r =
            texgraph("mip --cube " + dir + "/face_{face}.png -o " + cube + " --dds-format " + fmt);
        ASSERT_EQ(r.status, 0) << r.output;
        EXPECT_NE(r.output.find("a cube map of six 24x24 faces, 5 levels, box, clamp"), std::string::npos)
            << r.output;
        for (int f = 0; f < 6; ++f) {
            const std::string alone = dir + "/alone_" + faces[f] + ".dds";
            ASSERT_EQ(texgraph("mip " + dir + "/face_" + faces[f] + ".png -o " + alone + " --wrap clamp -q " +
                               "--dds-format " + fmt)
                          .status,
                      0);
            // Level 0 through OpenImageIO's DDS reader (an independent decoder; it shows the six
            // faces stacked). Its 2.4 reader does not give a cube map's coarser levels consistently
            // (it lists level 0 twice), so those are checked in the bytes below.
            const auto all = read_image_level(cube, 0, error);
            const auto one = read_image_level(alone, 0, error);
            ASSERT_TRUE(all && one) << error;
            ASSERT_EQ(all->width(), 24);
            ASSERT_EQ(all->height(), 6 * 24);
            for (int y = 0; y < 24; ++y)
                for (int x = 0; x < 24; ++x)
                    for (int c = 0; c < 4; ++c)
                        ASSERT_EQ(all->pixel(x, f * 24 + y)[c], one->pixel(x, y)[c])
                            << "face " << faces[f] << ", texel " << x << "," << y;
            // The file: the face's whole chain (the single texture's payload after its 128-byte
            // header) at its place, face after face, as Direct3D lays out a cube map.
            const std::string cube_bytes = test::read_file(cube), alone_bytes = test::read_file(alone);
            const size_t chain = alone_bytes.size() - 128;
            ASSERT_EQ(cube_bytes.size(), 128 + 6 * chain);
            EXPECT_EQ(cube_bytes.compare(128 + f * chain, chain, alone_bytes, 128, chain), 0) << faces[f];
            uint32_t caps2 = 0, mips = 0;
            std::memcpy(&caps2, cube_bytes.data() + 4 + 108, 4);  // dwCaps2
            std::memcpy(&mips, cube_bytes.data() + 4 + 24, 4);    // dwMipMapCount
            EXPECT_EQ(caps2, 0xFE00u) << "DDSCAPS2_CUBEMAP and all six faces";
            EXPECT_EQ(mips, 5u);
            fs::remove(alone);
        }
    }
    Image wide(24, 12, 3);
    ASSERT_TRUE(write_image(wide, dir + "/wide_px.png", {}, error)) << error;
    struct Case {
        std::string args, message;
    };
    const Case cases[] = {
        {"mip --cube " + dir + "/face_px.png -o " + dir + "/c.dds", "--cube: the input must contain {face}"},
        {"mip --cube " + dir + "/face_{face}.png -o " + dir + "/c.ktx2", "is not a .dds file"},
        {"mip --cube " + dir + "/wide_{face}.png -o " + dir + "/c.dds",
         dir + "/wide_px.png: a cube map's faces are square, this one is 24x12"},
        {"mip --cube " + dir + "/missing_{face}.png -o " + dir + "/c.dds",
         dir + "/missing_px.png: no such file"},
    };
    for (const Case& c : cases) {
        const CommandResult r = texgraph(c.args);
        EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
        EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    }
    EXPECT_FALSE(fs::exists(dir + "/c.dds"));
    EXPECT_FALSE(fs::exists(dir + "/c.ktx2"));
}

TEST(MipCli, BakeWritesPyramidsInEveryContainer) {
    const std::string dir = test::temp_dir();
    const std::string clouds = (kSourceDir / "samples/clouds.json").string();
    CommandResult r = texgraph("bake " + clouds + " --size 64 -q --mips -o " + dir + "/{output}.exr");
    ASSERT_EQ(r.status, 0) << r.output;
    std::string error;
    auto info = read_image_info(dir + "/density.exr", error);
    ASSERT_TRUE(info) << error;
    EXPECT_EQ(info->mip_levels, 7);
    EXPECT_EQ(info->wrapmodes, "periodic,periodic") << "a tileable graph repeats";
    // OpenImageIO's own inspector lists every level.
    if (test::run_command("command -v iinfo") == 0) {
        std::string listing;
        ASSERT_EQ(test::run_command("iinfo -v " + dir + "/density.exr", &listing), 0) << listing;
        EXPECT_NE(listing.find("MIP-map levels: 64x64 32x32 16x16 8x8 4x4 2x2 1x1"), std::string::npos)
            << listing;
    }

    r = texgraph("bake " + clouds + " --size 64 -q --mips --mip-mode rebake --output density -o " + dir +
                 "/d.dds");
    ASSERT_EQ(r.status, 0) << r.output;
    info = read_image_info(dir + "/d.dds", error);
    ASSERT_TRUE(info) << error;
    EXPECT_EQ(info->mip_levels, 7);
    EXPECT_EQ(info->channels, 1);

    // A graph that does not tile gets clamped borders; PNG gets one file per level.
    const std::string flat = dir + "/flat.json";
    {
        std::FILE* f = std::fopen(flat.c_str(), "w");
        std::fputs(R"({"texgraph": 1, "tileable": false, "nodes": {"x": {"type": "position", "axis": "x"}},
                      "outputs": {"ramp": "x"}})",
                   f);
        std::fclose(f);
    }
    r = texgraph("bake " + flat + " --size 16x8 -q --mips --mip-filter lanczos3 -o " + dir + "/ramp.tif");
    ASSERT_EQ(r.status, 0) << r.output;
    info = read_image_info(dir + "/ramp.tif", error);
    ASSERT_TRUE(info) << error;
    EXPECT_EQ(info->wrapmodes, "clamp,clamp");
    EXPECT_EQ(info->mip_levels, 5);
    r = texgraph("bake " + flat + " --size 16x8 -q --mips -o " + dir + "/ramp.png");
    ASSERT_EQ(r.status, 0) << r.output;
    for (int k = 0; k < 5; ++k) EXPECT_TRUE(fs::exists(level_file_name(dir + "/ramp.png", k))) << k;
    EXPECT_FALSE(fs::exists(level_file_name(dir + "/ramp.png", 5)));
}

TEST(MipCli, VolumeBakesBecomeDdsVolumeTexturesWithMips) {
    const std::string dir = test::temp_dir();
    const std::string cloud = (kSourceDir / "samples/cloud_volume.json").string();
    CommandResult r =
        texgraph("bake " + cloud + " --size 16x16x8 -q --mips --output density -o " + dir + "/v.dds");
    ASSERT_EQ(r.status, 0) << r.output;
    std::FILE* f = std::fopen((dir + "/v.dds").c_str(), "rb");
    ASSERT_NE(f, nullptr);
    std::vector<uint8_t> b(1 << 16);
    b.resize(std::fread(b.data(), 1, b.size(), f));
    std::fclose(f);
    auto u32 = [&](size_t at) {
        return b[at] | b[at + 1] << 8 | b[at + 2] << 16 | static_cast<uint32_t>(b[at + 3]) << 24;
    };
    ASSERT_GE(b.size(), 128u);
    EXPECT_EQ(u32(24), 8u);          // depth
    EXPECT_EQ(u32(28), 5u);          // 16x16x8, 8x8x4, 4x4x2, 2x2x1, 1x1x1
    EXPECT_EQ(u32(112), 0x200000u);  // DDSCAPS2_VOLUME
    EXPECT_EQ(u32(80), 0x20000u);    // r16 (luminance) for a float output
    EXPECT_EQ(b.size(), 128u + 2u * (16 * 16 * 8 + 8 * 8 * 4 + 4 * 4 * 2 + 2 * 2 + 1));
    // Level 0 holds the bake, voxel for voxel (x fastest, then y, then z).
    std::ifstream in(cloud);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto program = test::compile_ok(text);
    ASSERT_TRUE(program);
    VolumeBakeOptions o;
    o.width = o.height = 16;
    o.depth = 8;
    o.outputs = {"density"};
    std::vector<BakedVolume> baked;
    bake_3d(*program, o, baked);
    for (int z = 0; z < 8; ++z)
        for (int y = 0; y < 16; y += 5)
            for (int x = 0; x < 16; x += 3) {
                const size_t at = 128 + 2 * (static_cast<size_t>(z) * 256 + y * 16 + x);
                const float v = std::clamp(*baked[0].volume.voxel(x, y, z), 0.0f, 1.0f);
                ASSERT_EQ(b[at] | b[at + 1] << 8, static_cast<int>(v * 65535.0f + 0.5f))
                    << x << "," << y << "," << z;
            }
    // Without --mips, one level; --mips with other volume formats is refused.
    r = texgraph("bake " + cloud + " --size 8x8x8 -q --output density -o " + dir + "/one.dds");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(fs::file_size(dir + "/one.dds"), 128u + 2u * 512);
    r = texgraph("bake " + cloud + " --size 8x8x8 --mips -o " + dir + "/v.vdb");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("only as a DDS volume texture"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir + "/v.vdb"));
}

/// PSNR of b against a (peak 1).
double psnr(const Image& a, const Image& b) {
    double se = 0.0;
    for (size_t i = 0; i < a.size(); ++i) {
        const double d = static_cast<double>(a.data()[i]) - b.data()[i];
        se += d * d;
    }
    const double mse = se / static_cast<double>(a.size());
    return mse == 0.0 ? 200.0 : 10.0 * std::log10(1.0 / mse);
}

TEST(MipCli, MatchesMaketxOnTheSameInputAndFilter) {
    if (test::run_command("command -v maketx") != 0)
        GTEST_SKIP() << "maketx (openimageio-tools) is not installed";
    const std::string dir = test::temp_dir();
    const std::string marble = (kSourceDir / "samples/marble.json").string();
    // maketx filters with clamped borders (ImageBufAlgo::resize); compare with --wrap clamp.
    // The minimum PSNR per level is what docs/mipmaps.md reports, less a margin: triangle and
    // lanczos3 agree to float rounding at every size. Box agrees for even sizes; for odd ones
    // texgraph integrates texel areas (keeping the mean) where maketx point-samples the box,
    // so they differ by design there.
    const struct {
        const char* size;
        const char* filter;
        double min_psnr;
    } cases[] = {{"256x128", "box", 120.0}, {"256x128", "triangle", 120.0}, {"256x128", "lanczos3", 120.0},
                 {"250x90", "box", 20.0},   {"250x90", "triangle", 120.0},  {"250x90", "lanczos3", 120.0}};
    for (const auto& c : cases) {
        const std::string input = dir + "/in" + c.size + ".exr";
        if (!fs::exists(input)) {
            const CommandResult r =
                texgraph("bake " + marble + " --size " + c.size + " -q --bit-depth float -o " + input);
            ASSERT_EQ(r.status, 0) << r.output;
        }
        const std::string tag = std::string(c.size) + "_" + c.filter;
        const std::string mine = dir + "/tg_" + tag + ".exr", theirs = dir + "/mk_" + tag + ".exr";
        const CommandResult r =
            texgraph("mip " + input + " -o " + mine + " -q --wrap clamp --filter " + c.filter);
        ASSERT_EQ(r.status, 0) << r.output;
        std::string out;
        ASSERT_EQ(test::run_command("maketx " + input + " -o " + theirs + " --filter " + c.filter, &out), 0)
            << out;
        std::string error;
        const auto a = read_image_info(mine, error), b = read_image_info(theirs, error);
        ASSERT_TRUE(a && b) << error;
        ASSERT_EQ(a->mip_levels, b->mip_levels) << tag;
        double worst = 1e9;
        for (int k = 1; k < a->mip_levels; ++k) {
            const auto la = read_image_level(mine, k, error), lb = read_image_level(theirs, k, error);
            ASSERT_TRUE(la && lb) << error;
            ASSERT_EQ(la->width(), lb->width()) << tag << " level " << k;
            ASSERT_EQ(la->height(), lb->height()) << tag << " level " << k;
            const double p = psnr(*lb, *la);
            worst = std::min(worst, p);
            EXPECT_GE(p, c.min_psnr) << tag << " level " << k;
        }
        std::printf("maketx vs texgraph %s %s: lowest PSNR over levels 1-%d: %.1f dB\n", c.size, c.filter,
                    a->mip_levels - 1, worst);
    }
}

}  // namespace
}  // namespace texgraph

namespace texgraph {
namespace {

/// A w x h RGBA image of random straight colour and alpha in [0, 1] (some texels fully
/// transparent), stored associated as OpenEXR's convention is: colour multiplied by alpha.
Image random_associated_rgba(int w, int h, uint32_t seed) {
    Image img(w, h, 4);
    uint32_t s = seed;
    auto next = [&s] {
        s = s * 1664525u + 1013904223u;
        return static_cast<float>(s >> 8) / 16777216.0f;
    };
    for (size_t i = 0; i < static_cast<size_t>(w) * h; ++i) {
        float* p = img.data() + i * 4;
        const float a = next() < 0.1f ? 0.0f : next();
        for (int c = 0; c < 3; ++c) p[c] = next() * a;
        p[3] = a;
    }
    return img;
}

TEST(MipCli, MatchesMaketxOnAnRgbaExrWithVaryingAlpha) {
    if (test::run_command("command -v maketx") != 0)
        GTEST_SKIP() << "maketx (openimageio-tools) is not installed";
    // OpenEXR's colour is associated; maketx filters it as it is, and so must texgraph (not
    // premultiply it again). The figures are docs/mipmaps.md's (#alpha).
    const std::string dir = test::temp_dir();
    for (const char* size : {"256x256", "128x64"}) {
        const int w = std::stoi(size), h = std::stoi(std::string(size).substr(4));
        const std::string input = dir + "/rgba" + size + ".exr";
        WriteOptions wo;
        wo.depth = BitDepth::Float;
        std::string error;
        ASSERT_TRUE(write_image(random_associated_rgba(w, h, 7), input, wo, error)) << error;
        for (const char* filter : {"box", "triangle", "lanczos3"}) {
            const std::string tag = std::string(size) + "_" + filter;
            const std::string mine = dir + "/tg_" + tag + ".exr", theirs = dir + "/mk_" + tag + ".exr";
            const CommandResult r =
                texgraph("mip " + input + " -o " + mine + " -q --wrap clamp --filter " + filter);
            ASSERT_EQ(r.status, 0) << r.output;
            std::string out;
            ASSERT_EQ(test::run_command("maketx " + input + " -o " + theirs + " --filter " + filter, &out), 0)
                << out;
            const auto a = read_image_info(mine, error), b = read_image_info(theirs, error);
            ASSERT_TRUE(a && b) << error;
            EXPECT_TRUE(a->associated_alpha);
            ASSERT_EQ(a->mip_levels, b->mip_levels) << tag;
            double worst = 1e9;
            for (int k = 0; k < a->mip_levels; ++k) {
                const auto la = read_image_level(mine, k, error), lb = read_image_level(theirs, k, error);
                ASSERT_TRUE(la && lb) << error;
                ASSERT_EQ(la->channels(), 4);
                const double p = psnr(*lb, *la);
                worst = std::min(worst, p);
                EXPECT_GE(p, 60.0) << tag << " level " << k;
            }
            std::printf(
                "maketx vs texgraph, RGBA EXR with varying alpha, %s %s: lowest PSNR over levels: %.1f dB\n",
                size, filter, worst);
        }
    }
}

TEST(MipCli, FollowsEachFilesAlphaConvention) {
    const std::string dir = test::temp_dir();
    std::string error;
    // A PNG stores straight colour: a transparent red texel beside a half-covered green one
    // of 0.4. Filtered premultiplied, red does not bleed and the green keeps its 0.4.
    Image png(2, 1, 4);
    const float texels[] = {1, 0, 0, 0, 0, 0.4f, 0, 0.5f};
    std::copy(std::begin(texels), std::end(texels), png.data());
    WriteOptions straight;
    straight.depth = BitDepth::U16;
    straight.unassociated_alpha = true;
    ASSERT_TRUE(write_image(png, dir + "/in.png", straight, error)) << error;
    auto info = read_image_info(dir + "/in.png", error);
    ASSERT_TRUE(info) << error;
    EXPECT_FALSE(info->associated_alpha);
    CommandResult r = texgraph("mip " + dir + "/in.png -o " + dir + "/out.png -q --colorspace linear");
    ASSERT_EQ(r.status, 0) << r.output;
    ImageFileInfo got;
    auto level = read_image_bounded(dir + "/out.mip1.png", 1 << 20, got, error);  // as stored
    ASSERT_TRUE(level) << error;
    EXPECT_NEAR(level->data()[0], 0.0f, 1e-4f);
    EXPECT_NEAR(level->data()[1], 0.4f, 1e-4f);
    EXPECT_NEAR(level->data()[3], 0.25f, 1e-4f);
    // The same into an EXR: written associated (0.4 * 0.5 at level 0's green texel).
    r = texgraph("mip " + dir + "/in.png -o " + dir + "/out.exr -q --colorspace linear --bit-depth float");
    ASSERT_EQ(r.status, 0) << r.output;
    info = read_image_info(dir + "/out.exr", error);
    ASSERT_TRUE(info) << error;
    EXPECT_TRUE(info->associated_alpha);
    level = read_image_level(dir + "/out.exr", 0, error);
    ASSERT_TRUE(level) << error;
    EXPECT_NEAR(level->data()[5], 0.2f, 1e-4f);
    EXPECT_NEAR(level->data()[7], 0.5f, 1e-4f);
    level = read_image_level(dir + "/out.exr", 1, error);
    ASSERT_TRUE(level) << error;
    EXPECT_NEAR(level->data()[1], 0.1f, 1e-4f);  // (0 + 0.2) / 2, as stored
    // And an associated EXR into a PNG: straight colour, c / a.
    r = texgraph("mip " + dir + "/out.exr -o " + dir + "/back.png -q --bit-depth 16");
    ASSERT_EQ(r.status, 0) << r.output;
    level = read_image_bounded(dir + "/back.mip0.png", 1 << 20, got, error);
    ASSERT_TRUE(level) << error;
    EXPECT_NEAR(level->data()[5], 0.4f, 1e-4f);
    level = read_image_bounded(dir + "/back.mip1.png", 1 << 20, got, error);
    ASSERT_TRUE(level) << error;
    EXPECT_NEAR(level->data()[1], 0.4f, 1e-4f);
}

}  // namespace
}  // namespace texgraph
