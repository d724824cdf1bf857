// The volume node: trilinear sampling of stored volumes, wrap modes, paths relative to the
// graph file, and located errors for files it cannot use.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "bake/bake.hpp"
#include "image/image_io.hpp"
#include "nodes/nodes.hpp"
#include "test_util.hpp"
#include "volume/atlas.hpp"
#include "volume/vdb.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

/// A 4 x 4 x 4 float atlas over the unit box, voxel (i, j, k) = i + 10 j + 100 k: a linear
/// function of the continuous index, which trilinear filtering reproduces exactly.
fs::path write_linear_atlas(const fs::path& dir) {
    const AtlasLayout l = AtlasLayout::for_volume(4, 4, 4);
    Volume v(4, 4, 4, 1);
    for (int k = 0; k < 4; ++k)
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 4; ++i) v.voxel(i, j, k)[0] = static_cast<float>(i + 10 * j + 100 * k);
    Image atlas(l.width(), l.height(), 1);
    place_slices(v, 0, l, atlas);
    AtlasSidecar s;
    s.layout = l;
    s.image = "linear.exr";
    s.color_space = "linear";
    const fs::path path = dir / "linear.exr";
    WriteOptions o;
    o.depth = BitDepth::Float;
    WriteTransaction t;
    std::string error;
    EXPECT_TRUE(t.write(atlas, path.string(), o, error) &&
                t.write_text(atlas_sidecar_text(s), atlas_sidecar_path(path.string()), error) &&
                t.commit(error))
        << error;
    return path;
}

std::string volume_graph(const std::string& fields) {
    return R"({"texgraph": 1, "tileable": false, "nodes": {"v": {"type": "volume", )" + fields +
           R"(}}, "outputs": {"out": "v"}})";
}

std::unique_ptr<Program> compile_at(const std::string& text, const fs::path& graph_path, Diagnostics& d) {
    return compile_text(text, graph_path.string(), builtin_nodes(), d);
}

/// The program's first output at n points.
std::vector<float> sample(const Program& p, const std::vector<std::array<float, 3>>& points,
                          int channel = 0) {
    EvalContext ctx(p);
    std::vector<float> out;
    alignas(64) float x[16], y[16], z[16];
    for (const auto& pt : points) {
        std::fill_n(x, 16, pt[0]);
        std::fill_n(y, 16, pt[1]);
        std::fill_n(z, 16, pt[2]);
        out.push_back(ctx.input(p.outputs()[0].source, ctx.block(x, y, z, 16)).plane(channel)[0]);
    }
    return out;
}

TEST(VolumeNode, TrilinearFilteringReproducesALinearVolume) {
    const fs::path dir = test::temp_dir();
    write_linear_atlas(dir);
    Diagnostics d;
    // A relative path: found beside the graph file.
    auto p = compile_at(volume_graph(R"("path": "linear.exr", "wrap": "clamp")"), dir / "g.json", d);
    ASSERT_TRUE(p) << d.format();
    std::vector<std::array<float, 3>> pts;
    for (int n = 0; n < 50; ++n)  // inside the voxel centres' box [0.125, 0.875]^3
        pts.push_back({0.125f + 0.75f * std::fmod(n * 0.37f, 1.0f),
                       0.125f + 0.75f * std::fmod(n * 0.61f, 1.0f),
                       0.125f + 0.75f * std::fmod(n * 0.13f, 1.0f)});
    const auto v = sample(*p, pts);
    for (size_t n = 0; n < pts.size(); ++n) {
        const float fx = pts[n][0] * 4 - 0.5f, fy = pts[n][1] * 4 - 0.5f, fz = pts[n][2] * 4 - 0.5f;
        EXPECT_NEAR(v[n], fx + 10 * fy + 100 * fz, 1e-3) << n;
    }
    // At a voxel centre: the voxel.
    EXPECT_NEAR(sample(*p, {{0.375f, 0.625f, 0.875f}})[0], 1 + 20 + 300, 1e-4);
}

TEST(VolumeNode, RepeatTilesTheVolumeAndClampHoldsItsEdges) {
    const fs::path dir = test::temp_dir();
    const std::string path = write_linear_atlas(dir).string();
    Diagnostics d;
    auto repeat = compile_at(volume_graph("\"path\": \"" + path + "\""), dir / "g.json", d);
    auto clamp =
        compile_at(volume_graph("\"path\": \"" + path + "\", \"wrap\": \"clamp\""), dir / "g.json", d);
    ASSERT_TRUE(repeat && clamp) << d.format();
    // Half-way between the last voxel (i = 3) and the first (i = 0, wrapped): their average.
    EXPECT_NEAR(sample(*repeat, {{1.0f, 0.125f, 0.125f}})[0], 1.5f, 1e-4);
    EXPECT_NEAR(sample(*repeat, {{0.0f, 0.125f, 0.125f}})[0], 1.5f, 1e-4);
    const auto a = sample(*repeat, {{0.3f, 0.6f, 0.2f}, {1.3f, -0.4f, 2.2f}});
    EXPECT_NEAR(a[0], a[1], 1e-3);
    // Clamp: beyond the first voxel centre, the edge value.
    EXPECT_NEAR(sample(*clamp, {{0.01f, 0.125f, 0.125f}})[0], 0.0f, 1e-4);
    EXPECT_NEAR(sample(*clamp, {{-5.0f, 7.0f, 0.125f}})[0], 30.0f, 1e-4);
    // NaN and far-away points stay defined.
    for (float f : sample(*repeat, {{NAN, 1e30f, -1e30f}})) EXPECT_TRUE(std::isfinite(f));
}

TEST(VolumeNode, SamplesAColourVdbAndRoundTripsABake) {
    // Bake a colour volume to VDB, then sample it at its voxel centres: the baked values.
    const fs::path dir = test::temp_dir();
    auto src = test::compile_ok(R"({"texgraph": 1, "tileable": false, "nodes": {
        "n": {"type": "perlin", "frequency": 2, "seed": 3},
        "c": {"type": "ramp", "input": "n", "stops": [[0, [1, 0, 0]], [1, [0, 0.5, 1]]]}},
        "outputs": {"c": {"node": "c", "color_space": "linear"}}})");
    ASSERT_TRUE(src);
    VolumeBakeOptions o;
    o.width = 8;
    o.height = 6;
    o.depth = 5;
    std::vector<BakedVolume> baked;
    bake_3d(*src, o, baked);
    VdbWriteOptions w;
    w.width = 8;
    w.height = 6;
    w.depth = 5;
    VdbWriter writer({{"Cd", 3}}, w);
    writer.add_slab(0, baked[0].volume, 0);
    std::string error;
    ASSERT_TRUE(writer.write((dir / "c.vdb").string(), "c.vdb", error)) << error;

    Diagnostics d;
    auto p = compile_at(volume_graph(R"("path": "c.vdb", "channels": "color")"), dir / "g.json", d);
    ASSERT_TRUE(p) << d.format();
    for (int k = 0; k < 5; ++k)
        for (int j = 0; j < 6; ++j)
            for (int i = 0; i < 8; ++i)
                for (int c = 0; c < 3; ++c) {
                    const float got = sample(*p, {{(i + 0.5f) / 8, (j + 0.5f) / 6, (k + 0.5f) / 5}}, c)[0];
                    ASSERT_NEAR(got, baked[0].volume.voxel(i, j, k)[c], 1e-5) << i << j << k << c;
                }
}

/// Compiles a graph at dir/g.json that should fail; returns its formatted diagnostics.
std::string errors_for(const fs::path& dir, const std::string& fields) {
    Diagnostics d((dir / "g.json").string());
    EXPECT_FALSE(compile_at(volume_graph(fields), dir / "g.json", d));
    EXPECT_TRUE(d.has_errors());
    return d.format();
}

TEST(VolumeNode, UnusableFilesAreLocatedErrors) {
    const fs::path dir = test::temp_dir();
    write_linear_atlas(dir);
    const std::string g = (dir / "g.json").string();
    // Line 1, column 54: where the "path" value starts in volume_graph's text.
    const std::string at = g + ":1:";
    std::string e = errors_for(dir, R"("path": "missing.vdb")");
    EXPECT_NE(e.find(at), std::string::npos) << e;
    EXPECT_NE(e.find("error: node 'v' (volume): field 'path' cannot load " + (dir / "missing.vdb").string() +
                     ": no such file"),
              std::string::npos)
        << e;

    std::ofstream(dir / "corrupt.vdb", std::ios::binary) << "this is not an OpenVDB file";
    e = errors_for(dir, R"("path": "corrupt.vdb")");
    EXPECT_NE(e.find("field 'path' cannot load " + (dir / "corrupt.vdb").string() +
                     ": not a readable OpenVDB file"),
              std::string::npos)
        << e;

    std::ofstream(dir / "picture.png", std::ios::binary) << "not a png";
    std::ofstream(dir / "picture.png.json", std::ios::binary)
        << R"({"tile_width": 2, "tile_height": 2, "columns": 1, "rows": 1, "slices": 1})";
    e = errors_for(dir, R"("path": "picture.png")");
    EXPECT_NE(e.find("field 'path' cannot load " + (dir / "picture.png").string()), std::string::npos) << e;

    e = errors_for(dir, R"("path": "linear.exr", "channels": "color")");
    EXPECT_NE(e.find("field 'channels' is 'color' but atlas"), std::string::npos) << e;

    std::ofstream(dir / "huge.exr.json", std::ios::binary)
        << R"({"tile_width": 1024, "tile_height": 1024, "columns": 32, "rows": 32, "slices": 1024})";
    fs::copy_file(dir / "linear.exr", dir / "huge.exr");
    e = errors_for(dir, R"("path": "huge.exr")");
    EXPECT_NE(e.find("more than the 256 MiB a volume node may load"), std::string::npos) << e;

    e = errors_for(dir, R"("path": "")");
    EXPECT_NE(e.find("field 'path' must not be empty"), std::string::npos) << e;
    e = errors_for(dir, R"("path": 3)");
    EXPECT_NE(e.find("field 'path' must be a string, got"), std::string::npos) << e;
    e = errors_for(dir, R"("wrap": "repeat")");
    EXPECT_NE(e.find("field 'path' is required"), std::string::npos) << e;
}

TEST(VolumeNode, ClampWarnsInATileableGraph) {
    const fs::path dir = test::temp_dir();
    const std::string path = write_linear_atlas(dir).string();
    Diagnostics d;
    auto p = compile_text(R"({"texgraph": 1, "nodes": {"v": {"type": "volume", "path": ")" + path +
                              R"(", "wrap": "clamp"}}, "outputs": {"out": "v"}})",
                          "g.json", builtin_nodes(), d);
    ASSERT_TRUE(p) << d.format();
    EXPECT_NE(d.format().find("field 'wrap' 'clamp' makes the texture stop tiling"), std::string::npos)
        << d.format();
}

}  // namespace
}  // namespace texgraph
