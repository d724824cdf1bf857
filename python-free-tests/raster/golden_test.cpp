// Golden images of the preview renderer: a sphere with each technique on its own and the
// combined scene, 64 x 64 float EXRs in python-free-tests/data/raster/golden/.
//
// Tolerance: a value may differ from the reference by 0.02 (compiler and library versions
// round differently), at most 1% of the values by more, and none by more than 0.5 (an
// edge pixel that flips triangles). On failure the actual image and the absolute
// difference are written beside the test's temporary folder, named in the message.
// TEXGRAPH_UPDATE_GOLDEN=1 rewrites the references instead.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "graph/program.hpp"
#include "image/image_io.hpp"
#include "mesh/mesh.hpp"
#include "raster/render.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
const fs::path kGolden = fs::path(test::source_dir()) / "python-free-tests" / "data" / "raster" / "golden";
constexpr int kSize = 64;

Image pattern(int size, int kind) {
    Image img(size, size, 3);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            float* p = img.pixel(x, y);
            const float u = (x + 0.5f) / size, v = (y + 0.5f) / size;
            if (kind == 0) {  // colour checker
                const bool c = ((x / 8) + (y / 8)) & 1;
                p[0] = c ? 0.9f : 0.15f, p[1] = 0.3f + 0.5f * u, p[2] = c ? 0.2f : 0.8f * v;
            } else if (kind == 1) {  // height: bumps
                p[0] = p[1] = p[2] =
                    0.5f + 0.5f * std::sin(6.2831853f * 4 * u) * std::sin(6.2831853f * 4 * v);
            } else {  // normal map of the same bumps' slopes, OpenGL convention
                const float dx = std::cos(6.2831853f * 4 * u) * std::sin(6.2831853f * 4 * v);
                const float dy = -std::sin(6.2831853f * 4 * u) * std::cos(6.2831853f * 4 * v);
                glm::vec3 n = glm::normalize(glm::vec3(-0.6f * dx, -0.6f * dy, 1.0f));
                p[0] = 0.5f * n.x + 0.5f, p[1] = 0.5f * n.y + 0.5f, p[2] = 0.5f * n.z + 0.5f;
            }
        }
    return img;
}

Image render_case(const std::string& name) {
    static const Texture colour(pattern(64, 0), WrapMode::Repeat);
    static const Texture height(pattern(64, 1), WrapMode::Repeat);
    static const Texture normals(pattern(64, 2), WrapMode::Repeat);
    static const EnvironmentMap env = [] {
        EnvironmentMap e;
        e.kind = EnvironmentMap::Kind::Cube;
        std::string error;
        for (int f = 0; f < 6; ++f) {
            const auto img =
                read_image(std::string(test::source_dir()) + "/python-free-tests/data/env/faces_" +
                               cube_face_name(static_cast<CubeFace>(f)) + ".png",
                           error, true);
            EXPECT_TRUE(img) << error;
            if (img) e.faces[static_cast<size_t>(f)] = Texture(*img, WrapMode::Clamp);
        }
        return e;
    }();
    static std::unique_ptr<Program> marble = [] {
        std::ifstream in(std::string(test::source_dir()) + "/samples/marble.json");
        std::stringstream text;
        text << in.rdbuf();
        return test::compile_ok(text.str());
    }();

    Mesh mesh = make_sphere(48, 24);
    Scene scene;
    RenderOptions o;
    o.width = o.height = kSize;
    Camera cam;
    cam.position = {0.0f, 1.0f, 2.8f};
    const bool all = name == "everything";
    if (name == "texture" || all) scene.texture = &colour;
    if (name == "normal_map" || all) scene.normal_map = &normals;
    if (name == "bump") {
        scene.height_map = &height;
        o.bump = 0.05f;
    }
    if (name == "solid") scene.solid = {marble.get(), &marble->outputs()[0]};
    if (name == "displace" || all) {
        mesh = subdivide_midpoint(subdivide_midpoint(mesh));
        displace(mesh, 0.1f, [&](glm::vec2 uv) { return height.bilinear(0, uv).r; });
    }
    std::unique_ptr<ShadowMap> sm;
    if (name == "shadows" || all) {
        // A floor under the sphere to catch the shadow.
        Mesh floor = make_plane(1);
        const auto base = static_cast<uint32_t>(mesh.positions.size());
        for (size_t i = 0; i < floor.vertex_count(); ++i) {
            mesh.positions.push_back(floor.positions[i] * 2.0f - glm::vec3(0, 1.05f, 0));
            mesh.normals.push_back(floor.normals[i]);
            mesh.uvs.push_back(floor.uvs[i]);
            mesh.tangents.push_back(floor.tangents[i]);
        }
        for (uint32_t i : floor.indices) mesh.indices.push_back(base + i);
        o.light_dir = {-0.6f, -1.0f, 0.5f};  // the shadow falls to the left, towards the eye
        cam.position = {0.0f, 2.5f, 4.5f};
        ShadowOptions so;
        so.resolution = 512;
        sm = std::make_unique<ShadowMap>(mesh, o.light_dir, so);
        scene.shadows = sm.get();
    }
    if (name == "environment" || all) {
        scene.environment = &env;
        o.reflect = 0.5f;
    }
    scene.mesh = &mesh;
    return render(scene, cam, o);
}

class RasterGolden : public ::testing::TestWithParam<std::string> {};

TEST_P(RasterGolden, MatchesReference) {
    const std::string name = GetParam();
    const Image actual = render_case(name);
    const std::string ref_path = (kGolden / (name + ".exr")).string();
    std::string error;
    WriteOptions wo;
    wo.depth = BitDepth::Float;
    if (std::getenv("TEXGRAPH_UPDATE_GOLDEN")) {
        fs::create_directories(kGolden);
        ASSERT_TRUE(write_image(actual, ref_path, wo, error)) << error;
        GTEST_SKIP() << "rewrote " << ref_path;
    }
    const auto ref = read_image(ref_path, error);
    ASSERT_TRUE(ref) << error << " (TEXGRAPH_UPDATE_GOLDEN=1 writes it)";
    ASSERT_EQ(ref->width(), actual.width());
    ASSERT_EQ(ref->height(), actual.height());
    ASSERT_EQ(ref->channels(), actual.channels());
    Image diff(actual.width(), actual.height(), actual.channels());
    size_t over = 0;
    float worst = 0.0f;
    for (size_t i = 0; i < actual.size(); ++i) {
        const float d = std::abs(actual.data()[i] - ref->data()[i]);
        diff.data()[i] = d;
        over += d > 0.02f;
        worst = std::max(worst, d);
    }
    const bool ok = over <= actual.size() / 100 && worst <= 0.5f;
    if (!ok) {
        const std::string dir = test::temp_dir();
        write_image(actual, dir + "/" + name + ".actual.exr", wo, error);
        write_image(diff, dir + "/" + name + ".diff.exr", wo, error);
        ADD_FAILURE() << name << ": " << over << " values over 0.02, worst " << worst
                      << "; actual and difference in " << dir;
    }
}

INSTANTIATE_TEST_SUITE_P(Techniques, RasterGolden,
                         ::testing::Values("plain", "texture", "normal_map", "bump", "solid", "displace",
                                           "shadows", "environment", "everything"));

}  // namespace
}  // namespace texgraph
