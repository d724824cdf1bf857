// Slice atlases and stacks: the layout engines expect, file names, reading back.

#include "volume/atlas.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "image/image_io.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

/// Voxel (i, j, k) = 100 k + 10 j + i: every value says where it came from.
Volume known_volume(int w, int h, int d, int z0 = 0) {
    Volume v(w, h, d, 1);
    for (int k = 0; k < d; ++k)
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i) v.voxel(i, j, k)[0] = static_cast<float>(100 * (z0 + k) + 10 * j + i);
    return v;
}

TEST(AtlasLayout, IsANearSquareGridThatHoldsEverySlice) {
    EXPECT_EQ(AtlasLayout::for_volume(8, 8, 1).columns, 1);
    EXPECT_EQ(AtlasLayout::for_volume(8, 8, 64).columns, 8);
    EXPECT_EQ(AtlasLayout::for_volume(8, 8, 64).rows, 8);
    EXPECT_EQ(AtlasLayout::for_volume(8, 8, 20).columns, 5);
    EXPECT_EQ(AtlasLayout::for_volume(8, 8, 20).rows, 4);
    EXPECT_EQ(AtlasLayout::for_volume(32, 16, 128).columns, 12);
    EXPECT_EQ(AtlasLayout::for_volume(32, 16, 128).rows, 11);
    EXPECT_EQ(AtlasLayout::for_volume(32, 16, 128).width(), 12 * 32);
    EXPECT_EQ(AtlasLayout::for_volume(32, 16, 128).height(), 11 * 16);
    for (int d = 1; d <= 600; ++d) {
        const AtlasLayout l = AtlasLayout::for_volume(4, 4, d);
        ASSERT_EQ(l.columns, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(d))))) << d;
        ASSERT_GE(l.columns * l.rows, d) << d;
        ASSERT_LT((l.rows - 1) * l.columns, d) << d << ": no empty row";
    }
}

TEST(Atlas, SlicesRunLeftToRightThenTopToBottomFromTheTopLeftTile) {
    // 7 slices of 4x3 in 3 x 3 tiles, delivered in two slabs.
    const AtlasLayout l = AtlasLayout::for_volume(4, 3, 7);
    ASSERT_EQ(l.columns, 3);
    ASSERT_EQ(l.rows, 3);
    Image atlas(l.width(), l.height(), 1);
    place_slices(known_volume(4, 3, 3, 0), 0, l, atlas);
    place_slices(known_volume(4, 3, 4, 3), 3, l, atlas);
    for (int k = 0; k < 9; ++k) {
        const int col = k % 3, row = k / 3;  // slice 4: the middle tile
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 4; ++i) {
                const float expect = k < 7 ? static_cast<float>(100 * k + 10 * j + i) : 0.0f;  // unused: 0
                ASSERT_EQ(atlas.pixel(col * 4 + i, row * 3 + j)[0], expect) << k << " " << i << " " << j;
            }
    }
}

TEST(Atlas, StackSlicesAreNamedByTheirIndex) {
    EXPECT_EQ(stack_slice_path("out/cloud.exr", 42, 128), "out/cloud.z0042.exr");
    EXPECT_EQ(stack_slice_path("cloud.png", 0, 1), "cloud.z0000.png");
    EXPECT_EQ(stack_slice_path("a/b.c.tif", 12345, 20000), "a/b.c.z12345.tif");
    EXPECT_EQ(stack_slice_path("v.exr", 7, 200000), "v.z000007.exr");
    EXPECT_EQ(atlas_sidecar_path("out/cloud.png"), "out/cloud.png.json");
}

TEST(Atlas, SidecarRecordsTheLayout) {
    AtlasSidecar s;
    s.layout = AtlasLayout::for_volume(16, 8, 10);
    s.image = "cloud.png";
    s.output = "density";
    s.graph = "cloud.json";
    s.color_space = "srgb";
    s.channels = 3;
    s.bounds = {0, 0, 0, 2, 1, 1};
    const auto j = nlohmann::json::parse(atlas_sidecar_text(s));
    EXPECT_EQ(j["tile_width"], 16);
    EXPECT_EQ(j["tile_height"], 8);
    EXPECT_EQ(j["columns"], 4);
    EXPECT_EQ(j["rows"], 3);
    EXPECT_EQ(j["slices"], 10);
    EXPECT_EQ(j["color_space"], "srgb");
    EXPECT_EQ(j["channels"], 3);
    EXPECT_EQ(j["image"], "cloud.png");
    EXPECT_EQ(j["axes"]["z"], "slice index");
    EXPECT_EQ(j["bounds"][3], 2.0);
}

/// Writes known_volume(w, h, d) as a float EXR atlas with its sidecar; returns the path.
std::string write_atlas(const fs::path& dir, int w, int h, int d, std::array<double, 6> bounds) {
    const AtlasLayout l = AtlasLayout::for_volume(w, h, d);
    Image atlas(l.width(), l.height(), 1);
    place_slices(known_volume(w, h, d), 0, l, atlas);
    AtlasSidecar s;
    s.layout = l;
    s.image = "known.exr";
    s.color_space = "linear";
    s.bounds = bounds;
    const std::string path = (dir / "known.exr").string();
    WriteTransaction t;
    std::string error;
    WriteOptions o;
    o.depth = BitDepth::Float;
    EXPECT_TRUE(t.write(atlas, path, o, error) &&
                t.write_text(atlas_sidecar_text(s), atlas_sidecar_path(path), error) && t.commit(error))
        << error;
    return path;
}

TEST(Atlas, ReadsBackTheVolumeItWasMadeFrom) {
    const fs::path dir = test::temp_dir();
    const std::string path = write_atlas(dir, 6, 5, 11, {-1, 0, 0, 1, 1, 2});
    std::string error;
    const auto v = read_atlas(path, kMaxSampledVolumeBytes, error);
    ASSERT_TRUE(v) << error;
    const Volume expect = known_volume(6, 5, 11);
    ASSERT_EQ(v->voxels.width(), 6);
    ASSERT_EQ(v->voxels.height(), 5);
    ASSERT_EQ(v->voxels.depth(), 11);
    for (size_t i = 0; i < expect.size(); ++i) ASSERT_EQ(v->voxels.data()[i], expect.data()[i]) << i;
    EXPECT_NEAR(v->step[0], 2.0 / 6, 1e-12);
    EXPECT_NEAR(v->origin[0], -1 + 1.0 / 6, 1e-12);
    EXPECT_NEAR(v->origin[2], 1.0 / 11, 1e-12);
    // The same through read_volume_file, which picks the reader by extension.
    EXPECT_TRUE(read_volume_file(path, "", kMaxSampledVolumeBytes, error)) << error;
    EXPECT_FALSE(read_volume_file(path, "density", kMaxSampledVolumeBytes, error));
    EXPECT_NE(error.find("only .vdb files have named grids"), std::string::npos) << error;
}

TEST(Atlas, ReportsMissingSidecarsMismatchesAndHugeAtlases) {
    const fs::path dir = test::temp_dir();
    const std::string path = write_atlas(dir, 4, 4, 4, {0, 0, 0, 1, 1, 1});
    const std::string sidecar = atlas_sidecar_path(path);
    auto with_sidecar = [&](const std::string& text) {
        std::ofstream(sidecar, std::ios::binary) << text;
        std::string error;
        EXPECT_FALSE(read_atlas(path, kMaxSampledVolumeBytes, error));
        return error;
    };
    EXPECT_NE(with_sidecar("{").find("not a valid atlas sidecar"), std::string::npos);
    EXPECT_NE(with_sidecar(R"({"tile_width": 4})").find("not a valid atlas sidecar"), std::string::npos);
    EXPECT_NE(with_sidecar(R"({"tile_width": 4, "tile_height": 4, "columns": 2, "rows": 2, "slices": 5})")
                  .find("5 slices do not fit in 2x2 tiles"),
              std::string::npos);
    EXPECT_NE(with_sidecar(R"({"tile_width": 5, "tile_height": 4, "columns": 2, "rows": 2, "slices": 4})")
                  .find("the image is 8x8 but its sidecar describes 10x8"),
              std::string::npos);
    EXPECT_NE(with_sidecar(
                  R"({"tile_width": 4096, "tile_height": 4096, "columns": 64, "rows": 64, "slices": 4096})")
                  .find("a volume node may load"),
              std::string::npos)
        << "refused from the sidecar, before the image is read";
    fs::remove(sidecar);
    std::string error;
    EXPECT_FALSE(read_atlas(path, kMaxSampledVolumeBytes, error));
    EXPECT_NE(error.find("needs its sidecar known.exr.json"), std::string::npos) << error;
}

}  // namespace
}  // namespace texgraph
