// Scene files (`texgraph preview --scene`): the parser against inline text, the bad-scene
// corpus through the CLI, and a scene file against the same settings given as flags.

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "image/image_io.hpp"
#include "raster/scene_file.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
const fs::path kBadScenes = fs::path(test::source_dir()) / "python-free-tests" / "data" / "bad_scene";

int texgraph(const std::string& args, std::string* out) {
    return test::run_command(std::string(test::texgraph_binary()) + " " + args, out);
}

std::string errors_of(const std::string& text, const std::string& path = "dir/scene.json") {
    Diagnostics diags(path);
    const auto s = parse_scene(text, path, diags);
    EXPECT_FALSE(s) << "expected errors";
    return diags.format();
}

TEST(SceneFile, ReadsEveryKindOfFieldWithPathsRelativeToTheFile) {
    const std::string text = R"({
  "mesh": "models/head.obj", "texture": "tex/albedo.png", "solid": true,
  "bump": -0.5, "shading": "unlit", "pcf": 5, "fov": 27.5,
  "camera_pos": [0.1, -2, 3e2], "size": [640, 480], "output": "/tmp/out.exr",
  "env_cube": "sky_{face}.png", "subdivide_scheme": "loop", "ground": true
})";
    Diagnostics diags("dir/scene.json");
    const auto s = parse_scene(text, "dir/scene.json", diags);
    ASSERT_TRUE(s) << diags.format();
    EXPECT_EQ(s->mesh, "dir/models/head.obj");
    EXPECT_EQ(s->texture, "dir/tex/albedo.png");
    EXPECT_EQ(s->env_cube, "dir/sky_{face}.png");
    EXPECT_EQ(s->output, "/tmp/out.exr");  // absolute paths stay
    EXPECT_TRUE(s->solid);
    EXPECT_TRUE(s->ground);
    ASSERT_TRUE(s->bump);
    EXPECT_EQ(*s->bump, -0.5);
    EXPECT_FALSE(s->displace);
    EXPECT_EQ(s->shading, "unlit");
    EXPECT_EQ(s->subdivide_scheme, "loop");
    EXPECT_EQ(s->pcf, 5);
    EXPECT_EQ(s->fov, 27.5);
    // Vectors and the size in the flags' spelling, numbers exact.
    EXPECT_EQ(s->camera_pos, "0.1,-2,300");
    EXPECT_EQ(std::stod("0.1"), 0.1);
    EXPECT_EQ(s->size, "640x480");
    // Untouched settings keep the flags' defaults.
    EXPECT_EQ(s->filter, "trilinear");
    EXPECT_EQ(s->shadow_res, 2048);
    // Primitives are names, not paths; a scene in the current folder leaves paths alone.
    Diagnostics d2("scene.json");
    const auto s2 = parse_scene(R"({"mesh": "torus", "texture": "a.png", "size": "8x4"})", "scene.json", d2);
    ASSERT_TRUE(s2) << d2.format();
    EXPECT_EQ(s2->mesh, "torus");
    EXPECT_EQ(s2->texture, "a.png");
    EXPECT_EQ(s2->size, "8x4");
    Diagnostics d3("a/b/scene.json");
    const auto s3 = parse_scene(R"({"mesh": "sphere"})", "a/b/scene.json", d3);
    ASSERT_TRUE(s3);
    EXPECT_EQ(s3->mesh, "sphere");
}

TEST(SceneFile, ReportsUnknownFieldWithLocationAndSuggestion) {
    const std::string text = "{\n  \"mesh\": \"sphere\",\n  \"shadow\": true\n}";
    EXPECT_EQ(errors_of(text),
              "dir/scene.json:" + test::at(text, "\"shadow\"") +
                  ": error: field 'shadow' is not a scene field (did you mean 'shadows'?)\n");
}

TEST(SceneFile, ReportsWrongTypesAndValuesWithTheirField) {
    struct Case {
        std::string text, message;
    } cases[] = {
        {R"({"fov": "wide"})", "field 'fov' must be a number in [0.01, 179], got \"wide\""},
        {R"({"fov": 0})", "field 'fov' must be a number in [0.01, 179], got 0"},
        {R"({"pcf": 3.5})", "field 'pcf' must be an integer in [1, 15], got 3.5"},
        {R"({"shadow_res": 9000})", "field 'shadow_res' must be an integer in [16, 8192], got 9000"},
        {R"({"shadows": 1})", "field 'shadows' must be true or false, got 1"},
        {R"({"wrap": "mirrored"})",
         "field 'wrap' must be one of \"repeat\", \"clamp\", \"mirror\", got \"mirrored\" (did you mean "
         "'mirror'?)"},
        {R"({"shading": 2})",
         "field 'shading' must be one of \"auto\", \"unlit\", \"phong\", \"pbr\", got 2"},
        {R"({"light_dir": [0, 0, 0]})", "field 'light_dir' must not be the zero vector"},
        {R"({"camera_target": [1, "2", 3]})", "field 'camera_target' must be an array of three numbers"},
        {R"({"camera_target": {"x": 1}})", "field 'camera_target' must be an array of three numbers"},
        {R"({"size": "640 x 480"})", "field 'size' must be \"WxH\" or [W, H]"},
        {R"({"size": [640.5, 480]})", "field 'size' must be \"WxH\" or [W, H]"},
        {R"({"size": [10000, 10000]})", "field 'size' is more than the 64 M pixels a frame may have"},
        {R"({"mesh": 7})",
         "field 'mesh' must be a non-empty string (sphere, cube, plane, torus or an OBJ path)"},
        {R"({"env_cube": "sky.png"})", "field 'env_cube' must contain {face}"},
        {R"({"bump": 0.1, "displace": 0.2})",
         "field 'displace' cannot be given with 'bump': they are exclusive"},
        {R"({"turntable": -1})", "field 'turntable' must be an integer in [0, 360], got -1"},
        {"[1, 2]", "error: a scene file must be a JSON object of preview settings, got an array"},
        {R"({"mesh": "sphere",})", "error: expected a string key, got '}'"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.text);
        const std::string e = errors_of(c.text);
        EXPECT_NE(e.find(c.message), std::string::npos) << e;
        EXPECT_EQ(e.rfind("dir/scene.json:1:", 0), 0u) << e;
    }
    // Every problem is reported, not just the first.
    const std::string several = "{\"fov\": \"wide\",\n\"pcf\": 0,\n\"bogus\": 1}";
    const std::string e = errors_of(several);
    EXPECT_NE(e.find("scene.json:1:9: error: field 'fov'"), std::string::npos) << e;
    EXPECT_NE(e.find("scene.json:2:8: error: field 'pcf'"), std::string::npos) << e;
    EXPECT_NE(e.find("scene.json:3:1: error: field 'bogus' is not a scene field"), std::string::npos) << e;
}

TEST(SceneFile, EveryFieldIsItsFlagWithoutDashes) {
    std::set<std::string> keys;
    for (const auto& f : scene_fields()) {
        SCOPED_TRACE(f.key);
        EXPECT_TRUE(keys.insert(f.key).second) << "duplicate field";
        std::string flag = f.flag;
        if (flag.rfind("-o,", 0) == 0) {
            EXPECT_EQ(std::string(f.key), "output");
            continue;
        }
        if (flag == "--output") {  // "output" is -o's, the output path
            EXPECT_EQ(std::string(f.key), "graph_output");
            continue;
        }
        ASSERT_EQ(flag.rfind("--", 0), 0u);
        std::string key = flag.substr(2);
        for (char& ch : key)
            if (ch == '-') ch = '_';
        EXPECT_EQ(key, f.key);
    }
    EXPECT_GE(keys.size(), 38u);
}

// --- Through the CLI ----------------------------------------------------------------------

void write_text(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

::testing::AssertionResult same_pixels(const std::string& a_path, const std::string& b_path) {
    std::string error;
    const auto a = read_image(a_path, error);
    const auto b = read_image(b_path, error);
    if (!a || !b) return ::testing::AssertionFailure() << error;
    if (a->width() != b->width() || a->height() != b->height() || a->channels() != b->channels())
        return ::testing::AssertionFailure() << "sizes differ";
    if (std::memcmp(a->data(), b->data(), a->size() * sizeof(float)) != 0)
        return ::testing::AssertionFailure() << "pixels differ";
    return ::testing::AssertionSuccess();
}

TEST(PreviewScene, SceneFileAndTheSameFlagsGiveTheIdenticalImage) {
    const std::string dir = test::temp_dir();
    fs::create_directories(dir + "/scene/maps");
    Image tex(8, 8, 3);
    for (size_t i = 0; i < tex.size(); ++i) tex.data()[i] = static_cast<float>(i % 7) / 7.0f;
    std::string error;
    WriteOptions wo;
    wo.depth = BitDepth::Float;
    ASSERT_TRUE(write_image(tex, dir + "/scene/maps/tex.exr", wo, error)) << error;
    // Paths relative to the scene file's folder, a bit of every kind of field.
    write_text(dir + "/scene/s.json", R"({
  "mesh": "torus", "texture": "maps/tex.exr", "filter": "bilinear", "wrap": "mirror",
  "camera_pos": [0.5, 2.25, 3], "camera_target": [0, -0.125, 0], "fov": 35,
  "light_dir": [-0.3, -1, 0.2], "shadows": true, "shadow_res": 256, "pcf": 5, "shadow_bias": 2,
  "ground": true, "subdivide": 1, "subdivide_scheme": "loop", "ka": 0.2, "shininess": 12,
  "anisotropy": 4, "size": [40, 24], "output": "out/from_scene.exr"
})");
    std::string out;
    ASSERT_EQ(texgraph("preview -q --scene " + dir + "/scene/s.json", &out), 0) << out;
    ASSERT_EQ(
        texgraph("preview -q --mesh torus --texture " + dir +
                     "/scene/maps/tex.exr --filter bilinear --wrap mirror --camera-pos 0.5,2.25,3 "
                     "--camera-target 0,-0.125,0 --fov 35 --light-dir=-0.3,-1,0.2 --shadows --shadow-res 256 "
                     "--pcf 5 --shadow-bias 2 --ground --subdivide 1 --subdivide-scheme loop --ka 0.2 "
                     "--shininess 12 --anisotropy 4 --size 40x24 -o " +
                     dir + "/from_flags.exr",
                 &out),
        0)
        << out;
    EXPECT_TRUE(same_pixels(dir + "/scene/out/from_scene.exr", dir + "/from_flags.exr"));
    // Flags override the file: another size and output, and a setting the file does not have.
    ASSERT_EQ(texgraph("preview -q --scene " + dir + "/scene/s.json --size 20x10 --shading unlit -o " + dir +
                           "/override.exr",
                       &out),
              0)
        << out;
    const auto img = read_image(dir + "/override.exr", error);
    ASSERT_TRUE(img) << error;
    EXPECT_EQ(img->width(), 20);
    EXPECT_EQ(img->height(), 10);
    ASSERT_EQ(
        texgraph("preview -q --mesh torus --texture " + dir +
                     "/scene/maps/tex.exr --filter bilinear --wrap mirror --camera-pos 0.5,2.25,3 "
                     "--camera-target 0,-0.125,0 --fov 35 --light-dir=-0.3,-1,0.2 --shadows --shadow-res 256 "
                     "--pcf 5 --shadow-bias 2 --ground --subdivide 1 --subdivide-scheme loop --ka 0.2 "
                     "--shininess 12 --anisotropy 4 --size 20x10 --shading unlit -o " +
                     dir + "/override_flags.exr",
                 &out),
        0)
        << out;
    EXPECT_TRUE(same_pixels(dir + "/override.exr", dir + "/override_flags.exr"));
    // The sample scene renders.
    ASSERT_EQ(texgraph("preview -q --scene " + std::string(test::source_dir()) +
                           "/samples/scenes/marble_sphere.json --size 32x32 --texture-size 64 -o " + dir +
                           "/sample.png",
                       &out),
              0)
        << out;
    EXPECT_TRUE(fs::exists(dir + "/sample.png"));
}

struct BadScene {
    std::string file;  // in python-free-tests/data/bad_scene/
    int exit_code;
    std::string message;  // a substring of stderr
};

const std::vector<BadScene>& bad_scenes() {
    static const std::vector<BadScene> table = {
        {"empty.json", 2, "empty.json:1:1: error: expected a value, got the end of the file"},
        {"truncated.json", 2,
         "truncated.json:4:1: error: expected ',' or '}' after an object member, got the end of the file"},
        {"not_an_object.json", 2,
         "not_an_object.json:1:1: error: a scene file must be a JSON object of preview settings, got an "
         "array"},
        {"unknown_field.json", 2,
         "unknown_field.json:3:3: error: field 'shadow' is not a scene field (did you mean 'shadows'?)"},
        {"flag_not_bool.json", 2,
         "flag_not_bool.json:3:14: error: field 'shadows' must be true or false, got \"yes\""},
        {"string_for_number.json", 2,
         "string_for_number.json:3:10: error: field 'fov' must be a number in [0.01, 179], got \"wide\""},
        {"out_of_range.json", 2,
         "out_of_range.json:3:10: error: field 'fov' must be a number in [0.01, 179], got 200"},
        {"non_integer.json", 2,
         "non_integer.json:3:10: error: field 'pcf' must be an integer in [1, 15], got 2.5"},
        {"unknown_choice.json", 2,
         "unknown_choice.json:3:13: error: field 'filter' must be one of \"nearest\", \"bilinear\", "
         "\"trilinear\", got "
         "\"trilinaer\" (did you mean 'trilinear'?)"},
        {"short_vector.json", 2,
         "short_vector.json:3:17: error: field 'camera_pos' must be an array of three numbers [x, y, z] "
         "(each at "
         "most 1e18 in magnitude), got an array of 2 values"},
        {"zero_light.json", 2, "zero_light.json:3:16: error: field 'light_dir' must not be the zero vector"},
        {"bad_size.json", 2,
         "bad_size.json:3:11: error: field 'size' must be \"WxH\" or [W, H] with each side an integer in [1, "
         "16384], "
         "got \"0x10\""},
        {"huge_size.json", 2,
         "huge_size.json:3:11: error: field 'size' is more than the 64 M pixels a frame may have, got an "
         "array"},
        {"cube_without_face.json", 2,
         "cube_without_face.json:3:15: error: field 'env_cube' must contain {face} (replaced by px nx py ny "
         "pz nz), "
         "got \"sky.png\""},
        {"exclusive_fields.json", 2,
         "exclusive_fields.json:4:3: error: field 'graph' cannot be given with 'texture': they are "
         "exclusive"},
        {"empty_path.json", 2,
         "empty_path.json:3:14: error: field 'texture' must be a non-empty string (a path relative to the "
         "scene "
         "file), got \"\""},
        {"duplicate_field.json", 2, "duplicate_field.json:3:3: error: duplicate key \"mesh\""},
        {"huge_number.json", 2, "huge_number.json:4:16: error: number out of range: 1e999"},
        // Errors found after the file is read name the flag the field stands for.
        {"missing_texture.json", 2, "--texture: "},
        {"no_mesh.json", 2, "--mesh is required (on the command line or in the --scene file)"},
        {"several_errors.json", 2,
         "several_errors.json:5:14: error: field 'shadows' must be true or false, got 1"},
    };
    return table;
}

TEST(PreviewScene, EveryBadSceneGetsItsMessageAndExitCodeAndWritesNothing) {
    const std::string dir = test::temp_dir();
    for (const auto& b : bad_scenes()) {
        SCOPED_TRACE(b.file);
        std::string out;
        EXPECT_EQ(
            texgraph("preview --scene " + (kBadScenes / b.file).string() + " -o " + dir + "/out.png", &out),
            b.exit_code)
            << out;
        EXPECT_NE(out.find(b.message), std::string::npos) << out;
        EXPECT_FALSE(fs::exists(dir + "/out.png"));
    }
    EXPECT_TRUE(fs::is_empty(dir));
    std::string out;
    EXPECT_EQ(texgraph("preview --scene " + dir + "/none.json", &out), 2);
    EXPECT_NE(out.find("none.json: error: cannot open the scene file: no such file"), std::string::npos)
        << out;
}

TEST(PreviewScene, CorpusHasAnEntryForEveryFile) {
    std::set<std::string> listed;
    for (const auto& b : bad_scenes()) listed.insert(b.file);
    std::set<std::string> files;
    for (const auto& e : fs::directory_iterator(kBadScenes)) files.insert(e.path().filename().string());
    EXPECT_EQ(listed, files);
}

}  // namespace
}  // namespace texgraph
