// Streamed mip pyramids: a level reduced band by band (MipRowReducer) is bit for bit the level
// fill_mip_levels() makes from the whole image, for every filter, wrap mode and band height,
// odd sizes and normal maps included; write_streamed_mip_pyramid() writes the levels that
// write_mip_pyramid() writes for the whole pyramid, linear float and 8-bit sRGB, into EXR and
// TIFF, and leaves no temporary file.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "image/color_space.hpp"
#include "image/image_io.hpp"
#include "mip/mip_io.hpp"
#include "mip/mip_pyramid.hpp"
#include "mip/mip_test_util.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

using mip_test::kFilters;
using mip_test::kWraps;
using mip_test::random_image;

/// Level 1 of `img` reduced by MipRowReducer from bands of `band` rows.
std::vector<float> reduce_by_rows(const Image& img, int band, const MipOptions& o) {
    MipRowReducer r(img.width(), img.height(), img.channels(), o);
    const size_t row = static_cast<size_t>(r.width()) * static_cast<size_t>(img.channels());
    std::vector<float> out(row * static_cast<size_t>(r.height()), -1.0f);
    std::vector<int> made(static_cast<size_t>(r.height()), 0);
    const MipRowReducer::Sink sink = [&](int j0, int j1, const float* rows) {
        std::copy_n(rows, static_cast<size_t>(j1 - j0) * row, out.data() + static_cast<size_t>(j0) * row);
        for (int j = j0; j < j1; ++j) ++made[static_cast<size_t>(j)];
        return true;
    };
    const size_t src_row = static_cast<size_t>(img.width()) * static_cast<size_t>(img.channels());
    for (int y = 0; y < img.height(); y += band)
        EXPECT_TRUE(
            r.push(y, std::min(img.height(), y + band), img.data() + static_cast<size_t>(y) * src_row, sink));
    EXPECT_TRUE(r.finish(sink));
    for (int j = 0; j < r.height(); ++j) EXPECT_EQ(made[static_cast<size_t>(j)], 1) << "row " << j;
    return out;
}

TEST(MipRowReducer, MakesTheLevelOfTheWholeImageForEveryFilterWrapAndBand) {
    // Odd and even sizes (the filter stretched a little over 2 and exactly 2), one channel and
    // three; bands of one row, a few rows, the usual 64 and the whole image.
    struct Case {
        int w, h, nc;
    };
    for (const Case c : {Case{301, 203, 3}, Case{256, 130, 1}}) {
        const Image img = random_image(c.w, c.h, c.nc, 11u + static_cast<unsigned>(c.w));
        for (MipFilter f : kFilters)
            for (WrapMode wrap : kWraps) {
                MipOptions o;
                o.filter = f;
                o.wrap = wrap;
                const MipPyramid whole = build_mip_pyramid(img, o);
                const size_t floats = whole.level(1).size;
                for (int band : {1, 7, 64, c.h}) {
                    SCOPED_TRACE(std::to_string(c.w) + "x" + std::to_string(c.h) + " " + mip_filter_name(f) +
                                 " " + wrap_mode_name(wrap) + " band " + std::to_string(band));
                    const std::vector<float> rows = reduce_by_rows(img, band, o);
                    ASSERT_EQ(rows.size(), floats);
                    EXPECT_EQ(0, std::memcmp(rows.data(), whole.data(1), floats * sizeof(float)));
                }
            }
    }
}

TEST(MipRowReducer, RenormalisesNormalMapsAsTheWholePyramidDoes) {
    Image img = random_image(200, 150, 3, 5u);
    MipOptions o;
    o.filter = MipFilter::Lanczos3;
    o.normal_map = true;
    const MipPyramid whole = build_mip_pyramid(img, o);
    const std::vector<float> rows = reduce_by_rows(img, 32, o);
    ASSERT_EQ(rows.size(), whole.level(1).size);
    EXPECT_EQ(0, std::memcmp(rows.data(), whole.data(1), rows.size() * sizeof(float)));
}

TEST(MipRowReducer, RefusesLevelsTooShortAndStraightAlpha) {
    EXPECT_FALSE(MipRowReducer::can_stream(1000, 20, MipFilter::Lanczos3));
    EXPECT_TRUE(MipRowReducer::can_stream(1000, 20, MipFilter::Box));
    EXPECT_THROW(MipRowReducer(1000, 20, 3, MipOptions{MipFilter::Lanczos3}), std::invalid_argument);
    MipOptions alpha;
    alpha.alpha_channel = 3;
    EXPECT_THROW(MipRowReducer(256, 256, 4, alpha), std::invalid_argument);
}

/// Every level of two mipmapped files holds the same bits.
void expect_same_levels(const std::string& a, const std::string& b, int levels) {
    std::string error;
    for (int k = 0; k < levels; ++k) {
        SCOPED_TRACE("level " + std::to_string(k));
        const auto la = read_image_level(a, k, error);
        ASSERT_TRUE(la) << error;
        const auto lb = read_image_level(b, k, error);
        ASSERT_TRUE(lb) << error;
        ASSERT_EQ(la->width(), lb->width());
        ASSERT_EQ(la->height(), lb->height());
        ASSERT_EQ(la->size(), lb->size());
        EXPECT_EQ(0, std::memcmp(la->data(), lb->data(), la->size() * sizeof(float)));
    }
    EXPECT_FALSE(read_image_level(a, levels, error)) << "more levels than " << levels;
}

TEST(StreamedMipPyramid, WritesTheLevelsOfTheWholePyramidToExrAndTiff) {
    const fs::path dir = test::temp_dir();
    // 300 x 260: level 1 (150 x 130) is larger than a band of level 0 and waits in a temporary
    // file; level 2 and below are made in memory.
    const Image img = random_image(300, 260, 3, 9u);
    for (const std::string ext : {"exr", "tif"}) {
        for (const bool srgb : {false, true}) {
            SCOPED_TRACE(ext + (srgb ? " 8-bit sRGB" : " float"));
            if (srgb && ext == "exr") continue;  // EXR holds no 8-bit data
            StreamedMipOptions so;
            so.mip.filter = MipFilter::Lanczos3;
            so.mip.wrap = WrapMode::Mirror;
            so.srgb = srgb;
            so.band = 64;
            ASSERT_GT(streamed_mip_disk_bytes(300, 260, 3, so), 0u);
            MipWriteOptions wo;
            wo.wrap = WrapMode::Mirror;
            wo.file.depth = srgb ? BitDepth::U8 : BitDepth::Float;
            wo.file.tile = 32;
            // What an 8-bit file stores: the encoded values, as read back as stored.
            Image stored = img;
            if (srgb)
                for (size_t i = 0; i < stored.size(); ++i)
                    stored.data()[i] = std::round(srgb_encode(stored.data()[i]) * 255.0f) / 255.0f;
            const size_t row = 300 * 3;
            const RowSource rows = [&](int y0, int y1, float* dst, std::string&) {
                std::copy_n(stored.data() + static_cast<size_t>(y0) * row, static_cast<size_t>(y1 - y0) * row,
                            dst);
                return true;
            };
            const std::string streamed = (fs::path(dir) / ("streamed." + ext)).string();
            WriteTransaction files;
            std::string error;
            if (srgb) wo.file.metadata["oiio:ColorSpace"] = "sRGB";
            ASSERT_TRUE(write_streamed_mip_pyramid(files, streamed, 300, 260, 3, wo, so, rows, error))
                << error;
            ASSERT_TRUE(files.commit(error)) << error;

            // The whole pyramid in memory, as texgraph mip makes it: decoded, filtered, encoded.
            Image linear = stored;
            if (srgb)
                for (size_t i = 0; i < linear.size(); ++i) linear.data()[i] = srgb_decode(linear.data()[i]);
            const MipPyramid whole = build_mip_pyramid(linear, so.mip);
            MipWriteOptions ww = wo;
            ww.file.srgb = srgb;
            const std::string reference = (fs::path(dir) / ("whole." + ext)).string();
            WriteTransaction wf;
            std::vector<std::string> written;
            ASSERT_TRUE(write_mip_pyramid(wf, whole, reference, ww, written, error) && wf.commit(error))
                << error;
            expect_same_levels(streamed, reference, whole.levels());
            const auto info = read_image_info(streamed, error);
            ASSERT_TRUE(info) << error;
            EXPECT_EQ(info->mip_levels, whole.levels());
            EXPECT_EQ(info->wrapmodes, "mirror,mirror");
            EXPECT_EQ(info->textureformat, "Plain Texture");
            EXPECT_EQ(info->tile_width, 32);
        }
    }
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}

}  // namespace
}  // namespace texgraph
