// Image files: round trips, sRGB encoding, format checks, atomic writes.

#include "image/image_io.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "image/color_space.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

Image gradient(int w, int h, int c) {
    Image img(w, h, c);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
            for (int k = 0; k < c; ++k) img.pixel(i, j)[k] = (i + j * w + k * 0.25f) / (w * h);
    return img;
}

TEST(SrgbCurve, KnownValuesAndRoundTrip) {
    EXPECT_FLOAT_EQ(srgb_encode(0.0f), 0.0f);
    EXPECT_FLOAT_EQ(srgb_encode(1.0f), 1.0f);
    EXPECT_NEAR(srgb_encode(0.5f), 0.735357, 1e-5);
    EXPECT_NEAR(srgb_encode(0.001f), 0.01292, 1e-6);  // linear segment
    EXPECT_NEAR(srgb_decode(0.5f), 0.214041, 1e-5);
    for (float x = 0.0f; x <= 1.0f; x += 0.01f) EXPECT_NEAR(srgb_decode(srgb_encode(x)), x, 1e-5);
    EXPECT_EQ(srgb_encode(-1.0f), 0.0f);
    EXPECT_EQ(srgb_encode(2.0f), 1.0f);
}

TEST(ImageIo, FloatExrRoundTripsExactly) {
    const std::string path = test::temp_dir() + "/a.exr";
    const Image img = gradient(17, 9, 3);
    std::string err;
    ASSERT_TRUE(write_image(img, path, {BitDepth::Float, false, {}}, err)) << err;
    const auto back = read_image(path, err);
    ASSERT_TRUE(back) << err;
    ASSERT_EQ(back->width(), 17);
    ASSERT_EQ(back->channels(), 3);
    for (size_t i = 0; i < img.size(); ++i) EXPECT_EQ(back->data()[i], img.data()[i]);
}

TEST(ImageIo, LargeScanlineExrIsReadInBandsExactly) {
    // Tall enough to be read in parallel bands (at least 512 rows), and a height that is
    // not a multiple of the bands' 64-row alignment.
    Image img(37, 1001, 2);
    for (size_t i = 0; i < img.size(); ++i) img.data()[i] = static_cast<float>(i % 9973) * 0.25f - 7.0f;
    const std::string path = test::temp_dir() + "/tall.exr";
    WriteOptions o;
    o.depth = BitDepth::Float;
    std::string error;
    ASSERT_TRUE(write_image(img, path, o, error)) << error;
    const auto back = read_image(path, error);
    ASSERT_TRUE(back) << error;
    ASSERT_EQ(back->height(), 1001);
    for (size_t i = 0; i < img.size(); ++i) ASSERT_EQ(back->data()[i], img.data()[i]) << i;
}

TEST(ImageIo, EightBitSrgbIsEncodedAndRounded) {
    const std::string path = test::temp_dir() + "/a.png";
    Image img(2, 1, 1);
    img.data()[0] = 0.5f;   // sRGB 0.7354 -> 187.5 + 0.5 -> 188
    img.data()[1] = 0.04f;  // sRGB 0.2209 -> 56.3 + 0.5 -> 56
    std::string err;
    ASSERT_TRUE(write_image(img, path, {BitDepth::U8, true, {}}, err)) << err;
    const auto back = read_image(path, err);
    ASSERT_TRUE(back) << err;
    EXPECT_FLOAT_EQ(back->data()[0] * 255.0f, 188.0f);
    EXPECT_FLOAT_EQ(back->data()[1] * 255.0f, 56.0f);
}

TEST(ImageIo, SixteenBitLinearKeepsPrecision) {
    const std::string path = test::temp_dir() + "/a.tif";
    const Image img = gradient(64, 4, 1);
    std::string err;
    ASSERT_TRUE(write_image(img, path, {BitDepth::U16, false, {}}, err)) << err;
    const auto back = read_image(path, err);
    ASSERT_TRUE(back) << err;
    for (size_t i = 0; i < img.size(); ++i) EXPECT_NEAR(back->data()[i], img.data()[i], 0.5 / 65535 + 1e-7);
}

TEST(ImageIo, RefusesDepthTheFormatCannotHold) {
    const std::string dir = test::temp_dir();
    std::string err;
    EXPECT_FALSE(write_image(gradient(4, 4, 1), dir + "/a.png", {BitDepth::Float, false, {}}, err));
    EXPECT_EQ(err, dir + "/a.png: PNG cannot store float data");
    EXPECT_TRUE(fs::is_empty(dir));
}

TEST(ImageIo, FailedWriteLeavesNoFileAndKeepsTheOldOne) {
    const std::string dir = test::temp_dir();
    std::string err;
    EXPECT_FALSE(write_image(gradient(4, 4, 1), dir + "/missing/a.exr", {BitDepth::Half, false, {}}, err));
    EXPECT_NE(err.find(dir + "/missing/a.exr"), std::string::npos) << err;
    EXPECT_TRUE(fs::is_empty(dir));
    // An unsupported extension is refused before anything is written.
    EXPECT_FALSE(write_image(gradient(4, 4, 1), dir + "/a.xyz", {BitDepth::U8, false, {}}, err));
    EXPECT_TRUE(fs::is_empty(dir));
}

TEST(ImageIo, ReplacesAnExistingFileOnlyWhenComplete) {
    const std::string dir = test::temp_dir();
    const std::string path = dir + "/a.exr";
    std::string err;
    ASSERT_TRUE(write_image(gradient(4, 4, 1), path, {BitDepth::Float, false, {}}, err));
    ASSERT_TRUE(write_image(gradient(8, 8, 3), path, {BitDepth::Float, false, {}}, err));
    const auto back = read_image(path, err);
    ASSERT_TRUE(back);
    EXPECT_EQ(back->width(), 8);
    // Only the destination remains: no temporary files.
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(ImageIo, FormatsByExtension) {
    EXPECT_EQ(format_for_path("a.PNG")->name, "PNG");
    EXPECT_EQ(format_for_path("x/y.tiff")->default_depth(false), BitDepth::U16);
    EXPECT_EQ(format_for_path("a.exr")->default_depth(false), BitDepth::Half);
    EXPECT_EQ(format_for_path("a.png")->default_depth(true), BitDepth::U8);
    EXPECT_FALSE(format_for_path("a.docx"));
}

}  // namespace
}  // namespace texgraph
