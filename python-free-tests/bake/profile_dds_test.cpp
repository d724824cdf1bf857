// Profiles pick the engine's compression for DDS outputs (profile_dds_format in
// lib/bake/material.cpp): each profile's every map, baked through the CLI into DDS files,
// read back from the files' own headers (the DX10 extension's DXGI format, or the legacy
// FourCC / pixel format); and an explicit --dds-format overrides the choice.

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>

#include "cli_util.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
using test::quote;

uint32_t u32(const std::string& b, size_t at) {
    return static_cast<uint8_t>(b[at]) | static_cast<uint8_t>(b[at + 1]) << 8 |
           static_cast<uint8_t>(b[at + 2]) << 16 |
           static_cast<uint32_t>(static_cast<uint8_t>(b[at + 3])) << 24;
}

/// The format a DDS file's header names, in --dds-format's words.
std::string dds_file_format(const fs::path& path) {
    const std::string b = test::read_file(path.string());
    if (b.size() < 128 || b.compare(0, 4, "DDS ") != 0) return "not a DDS file";
    const std::string fourcc = b.substr(84, 4);
    if (fourcc == "DX10") {
        static const std::map<uint32_t, std::string> kDxgi = {
            {29, "rgba8_srgb"}, {72, "bc1_srgb"}, {78, "bc3_srgb"}, {98, "bc7"}, {99, "bc7_srgb"}};
        const auto it = kDxgi.find(u32(b, 128));
        return it == kDxgi.end() ? "DXGI " + std::to_string(u32(b, 128)) : it->second;
    }
    if (fourcc == "DXT1") return "bc1";
    if (fourcc == "DXT5") return "bc3";
    if (fourcc == "ATI1") return "bc4";
    if (fourcc == "ATI2") return "bc5";
    if (u32(b, 84) == 113) return "rgba16f";
    const uint32_t flags = u32(b, 80), bits = u32(b, 88);
    if (flags & 0x20000) return bits == 16 ? "r16" : "luminance";
    if (bits == 32) return "rgba8";
    return "unknown";
}

fs::path full_material() {
    return fs::path(test::source_dir()) / "python-free-tests/clients/full_material.json";
}

TEST(ProfileDds, EachProfilePicksTheEnginesCompressionPerMap) {
    // File stem -> format, per profile (docs/materials.md#block-compressed-dds-per-profile).
    const std::map<std::string, std::map<std::string, std::string>> expected = {
        {"unreal",
         {{"T_rock_BC", "bc7_srgb"},
          {"T_rock_N", "bc5"},
          {"T_rock_ORM", "bc7"},
          {"T_rock_E", "bc7_srgb"},
          {"T_rock_H", "r16"}}},
        {"unity",
         {{"rock_Albedo", "bc7_srgb"},
          {"rock_Normal", "bc5"},
          {"rock_MetallicSmoothness", "bc7"},
          {"rock_Occlusion", "bc4"},
          {"rock_Height", "r16"},
          {"rock_Emission", "bc7_srgb"}}},
        {"unity_hdrp",
         {{"rock_BaseColor", "bc7_srgb"},
          {"rock_Normal", "bc5"},
          {"rock_MaskMap", "bc7"},
          {"rock_Height", "r16"},
          {"rock_Emission", "bc7_srgb"}}},
        {"godot",
         {{"rock_albedo", "bc7_srgb"},
          {"rock_normal", "bc5"},
          {"rock_orm", "bc7"},
          {"rock_height", "r16"},
          {"rock_emission", "bc7_srgb"}}},
        // glTF and Blender do not import DDS as their textures: uncompressed, as without a profile.
        {"gltf",
         {{"rock_baseColor", "rgba8_srgb"},
          {"rock_normal", "rgba8"},
          {"rock_occlusionRoughnessMetallic", "rgba8"},
          {"rock_emissive", "rgba8_srgb"},
          {"rock_height", "r16"}}},
        {"blender",
         {{"rock_base_color", "rgba8_srgb"},
          {"rock_roughness", "r16"},
          {"rock_metallic", "r16"},
          {"rock_normal", "rgba8"},
          {"rock_height", "r16"},
          {"rock_ao", "r16"},
          {"rock_emission", "rgba8_srgb"}}},
    };
    for (const auto& [profile, maps] : expected) {
        SCOPED_TRACE(profile);
        const std::string dir = test::temp_dir();
        std::string log;
        ASSERT_EQ(
            test::run_command(quote(test::texgraph_binary()) + " bake " + quote(full_material().string()) +
                                  " --size 40x24 --mips --name rock --profile " + profile + " -q -o " +
                                  quote(dir + "/{output}.dds"),
                              &log),
            0)
            << log;
        std::map<std::string, std::string> got;
        for (const auto& e : fs::directory_iterator(dir))
            if (e.path().extension() == ".dds") got[e.path().stem().string()] = dds_file_format(e.path());
        EXPECT_EQ(got, maps);
    }
}

TEST(ProfileDds, AnExplicitDdsFormatOverridesTheProfile) {
    const std::string dir = test::temp_dir();
    std::string log;
    ASSERT_EQ(
        test::run_command(quote(test::texgraph_binary()) + " bake " + quote(full_material().string()) +
                              " --size 32 --mips --name rock --profile unreal --dds-format rgba8 -q -o " +
                              quote(dir + "/"),
                          &log),
        0)
        << log;
    for (const char* stem : {"T_rock_BC", "T_rock_N", "T_rock_ORM", "T_rock_E", "T_rock_H"})
        EXPECT_EQ(dds_file_format(fs::path(dir) / (std::string(stem) + ".dds")), "rgba8") << stem;
    // A one-channel format is refused for the colour maps, naming the file.
    EXPECT_EQ(test::run_command(quote(test::texgraph_binary()) + " bake " + quote(full_material().string()) +
                                    " --size 32 --mips --name rock --profile unreal --dds-format bc4 -q -o " +
                                    quote(dir + "/x/"),
                                &log),
              2);
    EXPECT_NE(log.find("T_rock_BC.dds: --dds-format bc4 holds one channel, and 'T_rock_BC' has 3"),
              std::string::npos)
        << log;
}

TEST(ProfileDds, AnEightBitHeightIsBc4) {
    // The height at 8 bits (--bit-depth 8): BC4, which holds 8 bits, rather than R16.
    const std::string dir = test::temp_dir();
    std::string log;
    ASSERT_EQ(test::run_command(quote(test::texgraph_binary()) + " bake " + quote(full_material().string()) +
                                    " --size 32 --mips --name rock --profile godot --bit-depth 8 -q -o " +
                                    quote(dir + "/"),
                                &log),
              0)
        << log;
    EXPECT_EQ(dds_file_format(fs::path(dir) / "rock_height.dds"), "bc4");
    EXPECT_EQ(dds_file_format(fs::path(dir) / "rock_albedo.dds"), "bc7_srgb");
}

}  // namespace
}  // namespace texgraph
