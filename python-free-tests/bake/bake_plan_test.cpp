// A 2D bake's preflight without the command: what a plan holds, and each refusal with the
// message texgraph bake prints for it.

#include "bake/bake_plan.hpp"

#include <gtest/gtest.h>

#include <array>
#include <string>

namespace texgraph {
namespace {

BakeSettings settings(std::string size, std::string output = "out/{name}_{output}.png") {
    BakeSettings s;
    s.graph = "graphs/marble.json";
    s.size = std::move(size);
    s.output_path = std::move(output);
    return s;
}

std::string refusal(const BakeSettings& s) {
    std::string error;
    const auto plan = plan_flat_bake(s, error);
    EXPECT_FALSE(plan);
    return error;
}

TEST(BakePlan, HoldsTheSizesTheRegionTheNameAndThePattern) {
    BakeSettings s = settings("100x50");
    s.region = "10,5,30,45";
    std::string error;
    const auto plan = plan_flat_bake(s, error);
    ASSERT_TRUE(plan) << error;
    EXPECT_EQ(plan->full_width, 100);
    EXPECT_EQ(plan->full_height, 50);
    ASSERT_TRUE(plan->region);
    EXPECT_EQ(*plan->region, (std::array<int, 4>{10, 5, 30, 45}));
    EXPECT_EQ(plan->width, 20);
    EXPECT_EQ(plan->height, 40);
    EXPECT_EQ(plan->name, "marble");  // the graph file's stem
    EXPECT_EQ(plan->pattern, "out/marble_{output}.png");
    EXPECT_FALSE(plan->profile);
}

TEST(BakePlan, AProfileWritesIntoAFolderWithItsExtension) {
    BakeSettings s = settings("64", "out/");
    s.profile = "unreal";
    s.name = "rock";
    s.mips = true;
    std::string error;
    const auto plan = plan_flat_bake(s, error);
    ASSERT_TRUE(plan) << error;
    EXPECT_EQ(plan->profile, ExportProfile::Unreal);
    EXPECT_EQ(plan->width, 64);
    EXPECT_EQ(plan->pattern, "out/{output}" + profile_folder_extension(ExportProfile::Unreal, true, false));
}

TEST(BakePlan, RefusesABadSize) {
    EXPECT_EQ(
        refusal(settings("0x5")),
        "--size: expected W, WxH or WxHxD with sides in [1, 65536] (e.g. 1024, 2048x1024 or 128x128x128), "
        "got '0x5'");
}

TEST(BakePlan, RefusesA3DSettingOnA2DBake) {
    BakeSettings s = settings("64");
    s.vdb_compression = "zip";
    EXPECT_EQ(refusal(s), "--vdb-compression: only 3D bakes take it (give --size WxHxD, e.g. 128x128x128)");
}

TEST(BakePlan, RefusesARegionOutsideTheImageOrWithMipsOrAsDds) {
    BakeSettings s = settings("64x32");
    s.region = "0,0,65,10";
    EXPECT_EQ(refusal(s),
              "--region: expected x0,y0,x1,y1 with 0 <= x0 < x1 <= 64 and 0 <= y0 < y1 <= 32 (pixels of the "
              "--size image), got '0,0,65,10'");
    s.region = "0,0,16,16";
    s.mips = true;
    EXPECT_EQ(refusal(s),
              "--region: a region has no mip pyramid of its own; assemble the regions (texgraph assemble), "
              "then make the pyramid (texgraph mip)");
    s.mips = false;
    s.output_path = "r.dds";
    EXPECT_EQ(refusal(s),
              "--region: write regions as .exr, .tif or .png (they carry their place for texgraph assemble), "
              "not .dds or .ktx2");
}

TEST(BakePlan, RefusesAVdbPathABadProfileAndABadName) {
    EXPECT_EQ(refusal(settings("64", "v.vdb")),
              "v.vdb: a .vdb volume needs a 3D --size WxHxD (e.g. --size 128x128x128)");
    BakeSettings s = settings("64");
    s.profile = "unreel";
    EXPECT_EQ(refusal(s).rfind("--profile: expected one of unreal, ", 0), 0u) << refusal(s);
    s.profile = "unreal";
    s.outputs = {"albedo"};
    EXPECT_EQ(refusal(s), "--output and --profile do not combine: a profile decides the files it writes");
    s = settings("64");
    s.name = "my rock";
    EXPECT_EQ(refusal(s), "--name: use letters, digits, '_', '-' and '.' (at most 128), got 'my rock'");
    EXPECT_TRUE(is_material_name("rock_01.v2"));
    EXPECT_FALSE(is_material_name(std::string(129, 'a')));
}

TEST(BakePlan, RefusesAProfileWithoutAFolderAndLevelFilesNoEngineImports) {
    BakeSettings s = settings("64", "out/albedo.png");
    s.profile = "godot";
    EXPECT_EQ(refusal(s).rfind("-o: --profile writes several files: give a folder (-o out/)", 0), 0u);
    s = settings("64", "out/{output}.png");
    s.profile = "gltf";
    s.mips = true;
    EXPECT_EQ(refusal(s).rfind("--profile gltf --mips: .png files hold one mip level each", 0), 0u)
        << refusal(s);
}

}  // namespace
}  // namespace texgraph
