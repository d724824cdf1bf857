// The image node: pixel centres where a bake puts them (a bake at the image's size gives the
// file back), wrap modes, filters, channels, colour spaces, and files it refuses.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <random>

#include "bake/bake.hpp"
#include "image/color_space.hpp"
#include "image/image_io.hpp"
#include "nodes/nodes.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

const fs::path kImages = fs::path(test::source_dir()) / "python-free-tests" / "data" / "images";

std::string image_graph(const std::string& fields, bool tileable = false) {
    return std::string(R"({"texgraph": 1, "tileable": )") + (tileable ? "true" : "false") +
           R"(, "nodes": {"im": {"type": "image", )" + fields + R"(}}, "outputs": {"out": "im"}})";
}

std::unique_ptr<Program> compile_at(const std::string& text, const fs::path& graph_path, Diagnostics& d) {
    return compile_text(text, graph_path.string(), builtin_nodes(), d);
}

fs::path write_float_image(const Image& img, const fs::path& path) {
    WriteOptions o;
    o.depth = BitDepth::Float;
    std::string error;
    EXPECT_TRUE(write_image(img, path.string(), o, error)) << error;
    return path;
}

Image random_image(int w, int h, int nc, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(0.0f, 1.0f);
    Image img(w, h, nc);
    for (size_t i = 0; i < img.size(); ++i) img.data()[i] = d(rng);
    return img;
}

Image bake_at(const Program& p, int w, int h) {
    BakeOptions o;
    o.width = w;
    o.height = h;
    return std::move(bake_2d(p, o).at(0).image);
}

/// Values of the first output at points (u, v).
std::vector<std::vector<float>> at(const Program& p, const std::vector<std::array<float, 2>>& uv) {
    test::Points pts;
    for (const auto& q : uv) pts.add(q[0], q[1]);
    return test::eval_channels(p, pts, true);
}

TEST(ImageNode, BakeAtTheImageSizeGivesThePixelsBackForEveryFilter) {
    const fs::path dir = test::temp_dir();
    const Image src = random_image(7, 5, 3, 1);  // not square, odd sizes
    write_float_image(src, dir / "src.exr");
    for (const char* filter : {"nearest", "bilinear", "bicubic"}) {
        SCOPED_TRACE(filter);
        Diagnostics d;
        auto p =
            compile_at(image_graph(std::string(R"("path": "src.exr", "color_space": "linear", "filter": ")") +
                                   filter + "\""),
                       dir / "g.json", d);
        ASSERT_TRUE(p) << d.format();
        const Image out = bake_at(*p, 7, 5);
        ASSERT_EQ(out.size(), src.size());
        // Pixel centres land on the centres up to float rounding of (i + 0.5) / W * W.
        for (size_t i = 0; i < src.size(); ++i) ASSERT_NEAR(out.data()[i], src.data()[i], 2e-6f) << i;
    }
}

TEST(ImageNode, An8BitSrgbPngBakedAtItsSizeAndWrittenAgainIsTheSameFile) {
    const fs::path dir = test::temp_dir();
    fs::copy_file(kImages / "rgb8.png", dir / "in.png");
    Diagnostics d;
    auto p = compile_at(image_graph(R"("path": "in.png")"), dir / "g.json", d);
    ASSERT_TRUE(p) << d.format();
    const Image baked = bake_at(*p, 8, 6);
    WriteOptions o;
    o.srgb = true;  // as an sRGB colour output is written
    std::string error;
    ASSERT_TRUE(write_image(baked, (dir / "out.png").string(), o, error)) << error;
    const auto a = read_image((dir / "in.png").string(), error);
    const auto b = read_image((dir / "out.png").string(), error);
    ASSERT_TRUE(a && b) << error;
    ASSERT_EQ(a->size(), b->size());
    for (size_t i = 0; i < a->size(); ++i) ASSERT_EQ(a->data()[i], b->data()[i]) << "byte " << i;
}

TEST(ImageNode, ColorSpaceAutoDecodesIntegerFilesAndKeepsFloatFilesLinear) {
    std::string error;
    const auto raw = read_image((kImages / "rgb8.png").string(), error);
    ASSERT_TRUE(raw) << error;
    const float u = 2.5f / 8, v = 3.5f / 6;  // pixel (2, 3)
    const float* px = raw->pixel(2, 3);
    for (const char* cs : {"auto", "srgb", "linear"}) {
        SCOPED_TRACE(cs);
        Diagnostics d;
        auto p = compile_at(image_graph(std::string(R"("path": "rgb8.png", "color_space": ")") + cs + "\""),
                            kImages / "g.json", d);
        ASSERT_TRUE(p) << d.format();
        const auto c = at(*p, {{u, v}});
        for (int k = 0; k < 3; ++k) {
            const float want = std::string(cs) == "linear" ? px[k] : srgb_decode(px[k]);
            EXPECT_NEAR(c[static_cast<size_t>(k)][0], want, 1e-6f);
        }
    }
    // A float file under auto: as stored.
    const fs::path dir = test::temp_dir();
    Image f(1, 1, 3);
    f.data()[0] = 0.25f;
    f.data()[1] = 2.5f;  // HDR values survive
    f.data()[2] = 0.0625f;
    write_float_image(f, dir / "f.exr");
    Diagnostics d;
    auto p = compile_at(image_graph(R"("path": "f.exr")"), dir / "g.json", d);
    ASSERT_TRUE(p) << d.format();
    const auto c = at(*p, {{0.5f, 0.5f}});
    EXPECT_EQ(c[0][0], 0.25f);
    EXPECT_EQ(c[1][0], 2.5f);
    EXPECT_EQ(c[2][0], 0.0625f);
}

TEST(ImageNode, WrapModesRepeatClampAndMirrorOutsideTheImage) {
    const fs::path dir = test::temp_dir();
    Image row(4, 1, 1);
    for (int i = 0; i < 4; ++i) row.data()[i] = static_cast<float>(i);
    write_float_image(row, dir / "row.exr");
    // Centres of pixels -2 .. 5 of a 4-pixel row.
    std::vector<std::array<float, 2>> uv;
    for (int i = -2; i <= 5; ++i) uv.push_back({(static_cast<float>(i) + 0.5f) / 4.0f, 0.5f});
    const std::map<std::string, std::vector<float>> want = {
        {"repeat", {2, 3, 0, 1, 2, 3, 0, 1}},
        {"clamp", {0, 0, 0, 1, 2, 3, 3, 3}},
        {"mirror", {1, 0, 0, 1, 2, 3, 3, 2}},
    };
    for (const auto& [wrap, values] : want) {
        SCOPED_TRACE(wrap);
        Diagnostics d;
        auto p = compile_at(
            image_graph(R"("path": "row.exr", "channel": "r", "filter": "nearest", "wrap": ")" + wrap + "\""),
            dir / "g.json", d);
        ASSERT_TRUE(p) << d.format();
        const auto got = at(*p, uv)[0];
        for (size_t k = 0; k < values.size(); ++k) EXPECT_EQ(got[k], values[k]) << "pixel " << k - 2.0;
    }
}

TEST(ImageNode, BilinearAndBicubicInterpolateBetweenCentres) {
    const fs::path dir = test::temp_dir();
    Image ramp(8, 8, 1);  // a linear function of the pixel index: both filters reproduce it
    for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) ramp.pixel(i, j)[0] = 0.1f * i + 0.01f * j;
    write_float_image(ramp, dir / "ramp.exr");
    for (const char* filter : {"bilinear", "bicubic"}) {
        SCOPED_TRACE(filter);
        Diagnostics d;
        auto p = compile_at(
            image_graph(std::string(R"("path": "ramp.exr", "channel": "r", "wrap": "clamp", "filter": ")") +
                        filter + "\""),
            dir / "g.json", d);
        ASSERT_TRUE(p) << d.format();
        // Inside the centres' box (bicubic needs a pixel more on each side).
        std::vector<std::array<float, 2>> uv;
        for (int k = 0; k < 20; ++k) uv.push_back({0.33f + 0.017f * k, 0.61f - 0.013f * k});
        const auto got = at(*p, uv)[0];
        for (size_t k = 0; k < uv.size(); ++k) {
            const float fi = uv[k][0] * 8 - 0.5f, fj = uv[k][1] * 8 - 0.5f;
            EXPECT_NEAR(got[k], 0.1f * fi + 0.01f * fj, 1e-5f) << k;
        }
    }
    // Nearest: the pixel the point falls in.
    Diagnostics d;
    auto p = compile_at(image_graph(R"("path": "ramp.exr", "channel": "r", "filter": "nearest")"),
                        dir / "g.json", d);
    ASSERT_TRUE(p) << d.format();
    EXPECT_NEAR(at(*p, {{0.26f, 0.01f}})[0][0], 0.2f, 1e-6f);  // pixel (2, 0)
}

TEST(ImageNode, ChannelsAlphaAndGreyscale) {
    std::string error;
    ImageFileInfo info;
    const auto raw = read_image_bounded((kImages / "rgba8.png").string(), size_t{1} << 20, info, error);
    ASSERT_TRUE(raw) << error;
    ASSERT_EQ(raw->channels(), 4);
    // read_image associates alpha (colour times alpha), as OpenImageIO does by default: the
    // node's reader does not.
    const auto associated = read_image((kImages / "rgba8.png").string(), error);
    ASSERT_TRUE(associated) << error;
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(associated->pixel(5, 1)[k], raw->pixel(5, 1)[k] * raw->pixel(5, 1)[3], 1.0f / 255);
    ASSERT_LT(raw->pixel(5, 1)[3], 0.9f);
    const float u = 5.5f / 8, v = 1.5f / 6;
    const float* px = raw->pixel(5, 1);
    auto value = [&](const std::string& channel) {
        Diagnostics d;
        auto p = compile_at(image_graph(R"("path": "rgba8.png", "channel": ")" + channel + "\""),
                            kImages / "g.json", d);
        EXPECT_TRUE(p) << d.format();
        return p ? at(*p, {{u, v}}) : std::vector<std::vector<float>>{};
    };
    // Colour is decoded and never multiplied by alpha; alpha is as stored.
    const auto rgb = value("rgb");
    ASSERT_EQ(rgb.size(), 3u);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(rgb[static_cast<size_t>(k)][0], srgb_decode(px[k]), 1e-6f);
    EXPECT_NEAR(value("a")[0][0], px[3], 1e-7f);
    EXPECT_NEAR(value("g")[0][0], srgb_decode(px[1]), 1e-6f);
    EXPECT_NEAR(value("luminance")[0][0],
                0.2126f * srgb_decode(px[0]) + 0.7152f * srgb_decode(px[1]) + 0.0722f * srgb_decode(px[2]),
                1e-6f);

    // A greyscale file: its grey in all three colour channels, and as r, g or b.
    const fs::path dir = test::temp_dir();
    Image grey(2, 2, 1);
    grey.data()[3] = 0.75f;
    write_float_image(grey, dir / "grey.exr");
    Diagnostics d;
    auto p = compile_at(image_graph(R"("path": "grey.exr", "filter": "nearest")"), dir / "g.json", d);
    ASSERT_TRUE(p) << d.format();
    const auto c = at(*p, {{0.75f, 0.75f}});
    for (int k = 0; k < 3; ++k) EXPECT_EQ(c[static_cast<size_t>(k)][0], 0.75f);
    auto pb = compile_at(image_graph(R"("path": "grey.exr", "channel": "b")"), dir / "g.json", d);
    ASSERT_TRUE(pb) << d.format();
    EXPECT_EQ(pb->outputs()[0].type, ValueType::Float);
}

TEST(ImageNode, RepeatTilesAndOtherWrapsWarnInATileableGraph) {
    Diagnostics d;
    auto p = compile_at(image_graph(R"("path": "rgb8.png")", true), kImages / "g.json", d);
    ASSERT_TRUE(p) << d.format();
    EXPECT_EQ(d.format(), "");
    // The value at (u, v) is the value at (u + 1, v - 1).
    const auto a = at(*p, {{0.013f, 0.977f}, {0.5f, 0.02f}});
    const auto b = at(*p, {{1.013f, -0.023f}, {1.5f, -0.98f}});
    for (size_t c = 0; c < 3; ++c)
        for (size_t k = 0; k < 2; ++k) EXPECT_NEAR(a[c][k], b[c][k], 1e-5f);
    for (const char* wrap : {"clamp", "mirror"}) {
        Diagnostics w;
        auto q = compile_at(image_graph(std::string(R"("path": "rgb8.png", "wrap": ")") + wrap + "\"", true),
                            kImages / "g.json", w);
        ASSERT_TRUE(q);
        EXPECT_NE(w.format().find("field 'wrap' '" + std::string(wrap) + "' makes the texture stop tiling"),
                  std::string::npos)
            << w.format();
    }
}

TEST(ImageNode, TheFileIsAnInputOfTheProgram) {
    Diagnostics d;
    auto p = compile_at(image_graph(R"("path": "rgb8.png")"), kImages / "g.json", d);
    ASSERT_TRUE(p) << d.format();
    ASSERT_EQ(p->input_files().size(), 1u);
    EXPECT_EQ(fs::path(p->input_files()[0].path), kImages / "rgb8.png");
    EXPECT_EQ(p->input_files()[0].node, "im");
}

TEST(ImageNode, FilesItCannotUseAreLocatedErrorsOnPath) {
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"missing.png", "missing.png: no such file"},
        {"corrupt.png", "corrupt.png: not a readable image file"},
        {"truncated.png", "truncated.png: cannot read image"},
        {".", "is a folder, not an image file"},
        {"oversize.png", "oversize.png: the image is 30000x30000 with 4 channels, more than the 256 MiB"},
    };
    for (const auto& [file, message] : cases) {
        SCOPED_TRACE(file);
        Diagnostics d("g.json");
        auto p = compile_at(image_graph(R"("path": ")" + file + "\""), kImages / "g.json", d);
        EXPECT_FALSE(p);
        const std::string text = d.format();
        EXPECT_NE(text.find("g.json:1:"), std::string::npos) << text;
        EXPECT_NE(text.find("error: node 'im' (image): field 'path' cannot load "), std::string::npos)
            << text;
        EXPECT_NE(text.find(message), std::string::npos) << text;
    }
    Diagnostics d("g.json");
    EXPECT_FALSE(compile_at(image_graph(R"("path": "rgb8.png", "channel": "a")"), kImages / "g.json", d));
    EXPECT_NE(d.format().find("field 'channel' is 'a' but rgb8.png has no alpha channel (it has 3 channels)"),
              std::string::npos)
        << d.format();
}

TEST(ImageNode, RefusesOversizeFilesFromTheHeaderAlone) {
    ImageFileInfo info;
    std::string error;
    EXPECT_FALSE(read_image_bounded((kImages / "oversize.png").string(), size_t{256} << 20, info, error));
    EXPECT_EQ(info.width, 30000);
    EXPECT_EQ(info.height, 30000);
    EXPECT_NE(error.find("more than the 256 MiB"), std::string::npos) << error;
    // A limit below a small file's size refuses it too; the size itself is enough.
    EXPECT_FALSE(read_image_bounded((kImages / "rgb8.png").string(), 8 * 6 * 3 * 4 - 1, info, error));
    EXPECT_TRUE(read_image_bounded((kImages / "rgb8.png").string(), 8 * 6 * 3 * 4, info, error)) << error;
}

}  // namespace
}  // namespace texgraph
