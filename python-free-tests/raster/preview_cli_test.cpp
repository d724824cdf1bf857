// `texgraph preview` through the real binary: output files, exact EXR values, bad input.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <glm/glm.hpp>

#include "image/image_io.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
const fs::path kData = fs::path(test::source_dir()) / "python-free-tests" / "data" / "raster";

int texgraph(const std::string& args, std::string* out) {
    return test::run_command(std::string(test::texgraph_binary()) + " " + args, out);
}

TEST(PreviewCli, UnlitReplaceExrIsExactlyTheTexture) {
    const std::string dir = test::temp_dir();
    Image tex(4, 4, 3);
    for (size_t i = 0; i < tex.size(); i += 3)
        tex.data()[i] = 0.125f, tex.data()[i + 1] = 0.75f, tex.data()[i + 2] = 3.0f;
    std::string error;
    WriteOptions wo;
    wo.depth = BitDepth::Float;
    ASSERT_TRUE(write_image(tex, dir + "/tex.exr", wo, error)) << error;
    std::string out;
    ASSERT_EQ(texgraph("preview --mesh cube --texture " + dir +
                           "/tex.exr --shading unlit --texture-mode replace "
                           "--camera-pos 2,1.5,3 --size 48x32 -q -o " +
                           dir + "/p.exr",
                       &out),
              0)
        << out;
    const auto img = read_image(dir + "/p.exr", error);
    ASSERT_TRUE(img) << error;
    ASSERT_EQ(img->width(), 48);
    ASSERT_EQ(img->height(), 32);
    int covered = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 48; ++x) {
            const float* p = img->pixel(x, y);
            if (p[3] == 0.0f) continue;
            ++covered;
            EXPECT_EQ(p[0], 0.125f);
            EXPECT_EQ(p[1], 0.75f);
            EXPECT_EQ(p[2], 3.0f);
        }
    EXPECT_GT(covered, 200);
    // Every technique at once still makes a PNG.
    ASSERT_EQ(texgraph("preview --mesh torus --texture " + dir + "/tex.exr --normal-map " + dir +
                           "/tex.exr --shadows --shadow-res 128 --env-sphere " + dir +
                           "/tex.exr --reflect 0.3 --size 32x32 -q -o " + dir + "/all.png",
                       &out),
              0)
        << out;
    EXPECT_TRUE(fs::exists(dir + "/all.png"));
    // A turntable: 5 frames and a 3 x 2 contact sheet whose first cell is frame 0.
    ASSERT_EQ(texgraph("preview --mesh cube --texture " + dir + "/tex.exr --turntable 5 --size 20x10 -q -o " +
                           dir + "/turn.exr",
                       &out),
              0)
        << out;
    const auto sheet = read_image(dir + "/turn.exr", error);
    const auto f0 = read_image(dir + "/turn.000.exr", error);
    ASSERT_TRUE(sheet && f0) << error;
    EXPECT_TRUE(fs::exists(dir + "/turn.004.exr"));
    EXPECT_FALSE(fs::exists(dir + "/turn.005.exr"));
    ASSERT_EQ(sheet->width(), 60);
    ASSERT_EQ(sheet->height(), 20);
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 20; ++x)
            for (int c = 0; c < 4; ++c) EXPECT_EQ(sheet->pixel(x, y)[c], f0->pixel(x, y)[c]);
}

TEST(PreviewCli, BadInputIsAnErrorWithExitCode2AndNoFile) {
    const std::string dir = test::temp_dir();
    const std::string o = " --size 16x16 -o " + dir + "/out.png";
    const struct {
        std::string args, message;
    } cases[] = {
        {"--mesh " + (kData / "bad_index.obj").string() + o, "uses vertex 7, but the file has 3 vertices"},
        {"--mesh " + (kData / "bad_normal.obj").string() + o, "uses normal 4, but the file has 1"},
        {"--mesh " + (kData / "nan_vertex.obj").string() + o,
         "nan_vertex.obj:2: coordinate 'nan' is not a finite number"},
        {"--mesh " + (kData / "empty.obj").string() + o, "no faces"},
        {"--mesh " + dir + "/missing.obj" + o, "missing.obj: cannot read the file"},
        {"--mesh sphere --texture " + dir + "/missing.png" + o, "--texture: "},
        {"--mesh sphere --filter cubic" + o,
         "--filter: expected nearest, bilinear or trilinear, got 'cubic'"},
        {"--mesh sphere --size 0x10 -o " + dir + "/out.png", "--size: expected WxH"},
        {"--mesh sphere --camera-pos 1,nan,2" + o, "--camera-pos: expected three finite numbers"},
        {"--mesh sphere --env-cube sky.png" + o, "must contain {face}"},
        {"--mesh sphere --bump 2" + o, "--bump needs --height-map"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.args);
        std::string out;
        EXPECT_EQ(texgraph("preview " + c.args, &out), 2) << out;
        EXPECT_NE(out.find(c.message), std::string::npos) << out;
        EXPECT_FALSE(fs::exists(dir + "/out.png"));
    }
}

std::string file_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(PreviewCli, RefusesToOverwriteAnInputAndLeavesItIntact) {
    const std::string dir = test::temp_dir();
    Image tex(8, 8, 3);
    std::string error;
    ASSERT_TRUE(write_image(tex, dir + "/tex.png", WriteOptions{}, error)) << error;
    std::ofstream(dir + "/g.json")
        << R"({"texgraph": 1, "nodes": {"im": {"type": "image", "path": "tex.png"}}, "outputs": {"o": "im"}})";
    fs::create_symlink(dir + "/tex.png", dir + "/link.png");
    const std::string before = file_bytes(dir + "/tex.png");
    const struct {
        std::string args, message;
    } cases[] = {
        {"--mesh sphere --texture " + dir + "/tex.png -o " + dir + "/tex.png",
         "tex.png: refusing to overwrite the --texture file"},
        {"--mesh sphere --texture " + dir + "/tex.png -o " + dir + "/link.png",  // a link to it
         "link.png: refusing to overwrite the --texture file"},
        {"--mesh sphere --height-map " + dir + "/tex.png --bump 1 -o " + dir + "/./tex.png",
         "refusing to overwrite the --height-map file"},
        {"--mesh sphere --env-cube " + dir + "/{face}.png -o " + dir + "/nz.png",
         "nz.png: refusing to overwrite the --env-cube file"},
        {"--mesh sphere --graph " + dir + "/g.json -o " + dir + "/tex.png",  // its image node reads it
         "tex.png: refusing to overwrite a file the graph reads (node 'im')"},
        {"--mesh sphere --texture " + dir + "/tex.png --turntable 3 -o " + dir + "/tex.png",
         "refusing to overwrite the --texture file"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.args);
        std::string out;
        EXPECT_EQ(texgraph("preview --size 16x16 " + c.args, &out), 2) << out;
        EXPECT_NE(out.find(c.message), std::string::npos) << out;
    }
    // A turntable frame that is the texture: tex.000.png.
    fs::copy_file(dir + "/tex.png", dir + "/t.000.png");
    std::string out;
    EXPECT_EQ(texgraph("preview --size 16x16 --mesh sphere --texture " + dir +
                           "/t.000.png --turntable 2 -o " + dir + "/t.png",
                       &out),
              2);
    EXPECT_NE(out.find("t.000.png: refusing to overwrite the --texture file"), std::string::npos) << out;
    EXPECT_EQ(file_bytes(dir + "/tex.png"), before);
    EXPECT_EQ(file_bytes(dir + "/t.000.png"), before);
    EXPECT_FALSE(fs::exists(dir + "/t.png"));
    EXPECT_FALSE(fs::exists(dir + "/t.001.png"));
}

TEST(PreviewCli, APreviewOverMaxMemoryIsRefusedBeforeAnyWork) {
    const std::string dir = test::temp_dir();
    Image tex(64, 64, 1);
    std::string error;
    ASSERT_TRUE(write_image(tex, dir + "/h.png", WriteOptions{}, error)) << error;
    std::string out;
    // 2048 x 2048 pixels at 24 bytes are 96 MiB.
    EXPECT_EQ(texgraph("preview --mesh sphere --size 2048x2048 --max-memory 64M -o " + dir + "/a.png", &out),
              2)
        << out;
    EXPECT_NE(out.find("the preview needs about"), std::string::npos) << out;
    EXPECT_NE(out.find("more than --max-memory allows (64 MiB"), std::string::npos) << out;
    EXPECT_FALSE(fs::exists(dir + "/a.png"));
    // --displace subdivides the sphere's 3,968 triangles to about a million (over 120 MiB
    // with their vertices); the same preview without it fits.
    const std::string args = " --height-map " + dir + "/h.png --size 16x16 --max-memory 100M -o " + dir;
    EXPECT_EQ(texgraph("preview --mesh sphere --displace 0.1" + args + "/d.png", &out), 2) << out;
    EXPECT_NE(out.find("the preview needs about"), std::string::npos) << out;
    EXPECT_FALSE(fs::exists(dir + "/d.png"));
    EXPECT_EQ(texgraph("preview --mesh sphere --bump 0.1 -q" + args + "/b.png", &out), 0) << out;
    EXPECT_TRUE(fs::exists(dir + "/b.png"));
    EXPECT_EQ(texgraph("preview --mesh sphere --size 16x16 --max-memory 12X -o " + dir + "/x.png", &out), 2);
    EXPECT_NE(out.find("--max-memory: expected a size such as 512M"), std::string::npos) << out;
}

// A graph of constant material outputs: albedo colour, and roughness / metallic when given.
std::string write_material(const std::string& path, const std::string& albedo, double roughness,
                           double metallic) {
    std::ofstream(path) << R"({"texgraph": 1, "nodes": {"c": {"type": "constant", "value": )" << albedo
                        << R"(}, "r": {"type": "constant", "value": )" << roughness
                        << R"(}, "m": {"type": "constant", "value": )" << metallic
                        << R"(}}, "outputs": {"basecolor": {"node": "c", "color_space": "linear"}, )"
                        << R"("roughness": "r", "metallic": "m"}})";
    return path;
}

// The brightest pixel of a pbr preview of `graph` on a sphere, lit by the light alone.
struct Highlight {
    float peak[3] = {0, 0, 0};
    int bright = 0;  // pixels above half the peak's red
};
Highlight highlight(const std::string& graph, const std::string& dir, const std::string& extra = "") {
    std::string out;
    EXPECT_EQ(
        texgraph("preview --mesh sphere --graph " + graph + " --texture-size 8 --ka 0 --light-dir 0,0,-1 " +
                     "--camera-pos 0,0,3.2 --size 64x64 -q " + extra + " -o " + dir + "/h.exr",
                 &out),
        0)
        << out;
    std::string error;
    const auto img = read_image(dir + "/h.exr", error);
    Highlight h;
    if (!img) {
        ADD_FAILURE() << error;
        return h;
    }
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            if (img->pixel(x, y)[0] > h.peak[0]) std::copy_n(img->pixel(x, y), 3, h.peak);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) h.bright += img->pixel(x, y)[0] > 0.5f * h.peak[0];
    return h;
}

TEST(PreviewCli, PbrRoughnessOutputMakesASharpOrABroadHighlight) {
    const std::string dir = test::temp_dir();
    // A roughness output makes a graph a material: pbr is the default shading.
    const Highlight sharp = highlight(write_material(dir + "/sharp.json", "[0.5, 0.5, 0.5]", 0.1, 1.0), dir);
    const Highlight broad = highlight(write_material(dir + "/broad.json", "[0.5, 0.5, 0.5]", 1.0, 1.0), dir);
    // Cook-Torrance's peak F0 / (4 alpha^2): 1250 for alpha 0.01, 0.125 for alpha 1.
    EXPECT_GT(sharp.peak[0], 100.0f * broad.peak[0]);
    EXPECT_LT(sharp.bright * 20, broad.bright);
    // Phong ignores the roughness output.
    const Highlight phong = highlight(dir + "/sharp.json", dir, "--shading phong");
    const Highlight phong_broad = highlight(dir + "/broad.json", dir, "--shading phong");
    EXPECT_EQ(phong.peak[0], phong_broad.peak[0]);
}

TEST(PreviewCli, PbrMetallicOutputTintsTheHighlightWithTheBaseColour) {
    const std::string dir = test::temp_dir();
    const Highlight metal = highlight(write_material(dir + "/metal.json", "[0.9, 0.3, 0.1]", 0.3, 1.0), dir);
    const Highlight plastic =
        highlight(write_material(dir + "/plastic.json", "[0.9, 0.3, 0.1]", 0.3, 0.0), dir);
    // A metal's highlight is F0 = base colour: red over blue as 0.9 / 0.1. A dielectric's is
    // the white F0 = 0.04 over its diffuse colour.
    EXPECT_GT(metal.peak[0], 6.0f * metal.peak[2]);
    EXPECT_LT(plastic.peak[0], 2.5f * plastic.peak[2]);
    EXPECT_GT(plastic.peak[2], 0.5f * (0.04f / (4 * 0.09f * 0.09f)));
}

TEST(PreviewCli, OutputPicksTheGraphOutputForTheUnlitView) {
    const std::string dir = test::temp_dir();
    std::ofstream(dir + "/two.json") << R"({"texgraph": 1, "nodes": {
        "a": {"type": "constant", "value": [0.25, 0, 0]}, "b": {"type": "constant", "value": [0, 0.5, 0]}},
        "outputs": {"a": {"node": "a", "color_space": "linear"}, "b": {"node": "b", "color_space": "linear"}}})";
    for (const auto& [name, expected] :
         {std::pair<std::string, glm::vec3>{"a", {0.25f, 0, 0}}, {"b", {0, 0.5f, 0}}}) {
        std::string out;
        ASSERT_EQ(texgraph("preview --mesh sphere --graph " + dir + "/two.json --output " + name +
                               " --texture-size 8 --size 24x24 -q -o " + dir + "/o.exr",
                           &out),
                  0)
            << out;
        std::string error;
        const auto img = read_image(dir + "/o.exr", error);
        ASSERT_TRUE(img) << error;
        int covered = 0;
        for (int y = 0; y < 24; ++y)
            for (int x = 0; x < 24; ++x) {
                const float* p = img->pixel(x, y);
                if (p[3] == 0.0f) continue;
                ++covered;
                ASSERT_EQ(glm::vec3(p[0], p[1], p[2]), expected) << name << " at " << x << "," << y;
            }
        EXPECT_GT(covered, 100);
    }
}

TEST(PreviewCli, BadPbrFlagsAreErrorsWithExitCode2) {
    const std::string dir = test::temp_dir();
    const std::string g = write_material(dir + "/m.json", "[0.5, 0.5, 0.5]", 0.5, 0.0);
    const std::string o = " --size 16x16 -o " + dir + "/out.png";
    const struct {
        std::string args, message;
    } cases[] = {
        {"--mesh sphere --shading glossy" + o, "--shading"},
        {"--mesh sphere --roughness 1.5" + o, "--roughness"},
        {"--mesh sphere --metallic=-0.1" + o, "--metallic"},
        {"--mesh sphere --light-intensity=-1" + o, "--light-intensity"},
        {"--mesh sphere --output albedo" + o, "--output needs --graph"},
        {"--mesh sphere --graph " + g + " --output rough" + o, "has no output 'rough'"},
        {"--mesh sphere --graph " + g + " --output roughness --shading pbr" + o,
         "--shading pbr shows the whole"},
        {"--mesh sphere --graph " + g + " --bump 1" + o, "--bump needs --height-map IMG or a height output"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.args);
        std::string out;
        EXPECT_EQ(texgraph("preview " + c.args, &out), 2) << out;
        EXPECT_NE(out.find(c.message), std::string::npos) << out;
        EXPECT_FALSE(fs::exists(dir + "/out.png"));
    }
}

}  // namespace
}  // namespace texgraph
