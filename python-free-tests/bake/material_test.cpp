// Material bakes in process: packed images hold the right output in the right channel,
// inversion and the normal map's green flip, bit-depth rules, and the set of files each
// export profile plans for a sample material.

#include "bake/material.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>

#include "test_util.hpp"

namespace texgraph {
namespace {

const char* kMaterial = R"({"texgraph": 1, "nodes": {
    "base": {"type": "perlin", "frequency": 4, "seed": 3},
    "ao": {"type": "remap", "input": "base", "to_min": 0.5, "to_max": 1},
    "rough": {"type": "remap", "input": "base", "to_min": 0.2, "to_max": 0.9},
    "metal": {"type": "smoothstep", "input": "base", "edge0": 0, "edge1": 0.3},
    "nx": {"type": "remap", "input": "base", "to_min": 0.4, "to_max": 0.6},
    "normal": {"type": "combine", "r": "nx", "g": "rough", "b": 0.9},
    "albedo": {"type": "combine", "r": "ao", "g": "rough", "b": "metal"}},
  "outputs": {"albedo": "albedo", "normal": "normal", "ao": "ao", "roughness": "rough", "metallic": "metal"},
  "pack": {"mask": {"r": "albedo.b", "g": 0.25, "b": "ao", "a": {"output": "roughness", "invert": true}}}})";

std::vector<ImageView> views_of(const Program& p, const std::vector<BakedImage>& baked) {
    std::vector<ImageView> views(p.outputs().size());
    for (const auto& b : baked) views[static_cast<size_t>(b.output - p.outputs().data())] = b.image.view();
    return views;
}

std::vector<BakedImage> bake_all(const Program& p, int size) {
    BakeOptions o;
    o.width = o.height = size;
    return bake_2d(p, o);
}

const Image& baked_output(const std::vector<BakedImage>& baked, const std::string& name) {
    for (const auto& b : baked)
        if (b.output->name == name) return b.image;
    ADD_FAILURE() << "no baked output " << name;
    static Image empty;
    return empty;
}

TEST(MaterialBake, PackedImageHoldsEachChannelsSourceExactly) {
    const auto p = test::compile_ok(kMaterial);
    ASSERT_TRUE(p);
    const auto baked = bake_all(*p, 32);
    const MaterialImage img = pack_image(*p, *p->pack("mask"));
    EXPECT_FALSE(img.srgb);
    EXPECT_EQ(img.preferred_depth, BitDepth::U8);
    EXPECT_EQ(image_sources(img), (std::vector<int>{0, 2, 3}));
    Image packed;
    assemble_image(img, views_of(*p, baked), 32, 32, packed);
    ASSERT_EQ(packed.channels(), 4);
    const Image& albedo = baked_output(baked, "albedo");
    const Image& ao = baked_output(baked, "ao");
    const Image& rough = baked_output(baked, "roughness");
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            const float* px = packed.pixel(x, y);
            ASSERT_EQ(px[0], albedo.pixel(x, y)[2]);
            ASSERT_EQ(px[1], 0.25f);
            ASSERT_EQ(px[2], ao.pixel(x, y)[0]);
            ASSERT_EQ(px[3], 1.0f - rough.pixel(x, y)[0]);
        }
}

TEST(MaterialBake, FlippedNormalTurnsOnlyTheGreenChannelAround) {
    const auto p = test::compile_ok(kMaterial);
    ASSERT_TRUE(p);
    const auto baked = bake_all(*p, 16);
    MaterialImage img = output_image(*p, *p->output("normal"));
    EXPECT_TRUE(img.normal_map);
    img.flip_green = true;
    Image flipped;
    assemble_image(img, views_of(*p, baked), 16, 16, flipped);
    const Image& normal = baked_output(baked, "normal");
    for (size_t i = 0; i < normal.size(); i += 3) {
        ASSERT_EQ(flipped.data()[i], normal.data()[i]);
        ASSERT_EQ(flipped.data()[i + 1], 1.0f - normal.data()[i + 1]);  // g' = 1 - g on 0.5 n + 0.5
        ASSERT_EQ(flipped.data()[i + 2], normal.data()[i + 2]);
    }
}

TEST(MaterialBake, BitDepthComesFromTheFlagThenTheOutputThenThePreferenceThenTheFormat) {
    const auto p = test::compile_ok(R"({"texgraph": 1, "nodes": {"f": {"type": "perlin"}},
        "outputs": {"height": "f", "roughness": "f", "mask": "f", "ao": {"node": "f", "bit_depth": 16}}})");
    ASSERT_TRUE(p);
    const FormatInfo png = *format_for_path("x.png"), exr = *format_for_path("x.exr"),
                     tga = *format_for_path("x.tga");
    const MaterialImage height = output_image(*p, *p->output("height"));
    const MaterialImage rough = output_image(*p, *p->output("roughness"));
    const MaterialImage mask = output_image(*p, *p->output("mask"));
    const MaterialImage ao = output_image(*p, *p->output("ao"));
    EXPECT_EQ(resolve_depth(height, png, std::nullopt), BitDepth::U16);
    EXPECT_EQ(resolve_depth(height, exr, std::nullopt), BitDepth::Half);  // EXR has no integers
    EXPECT_EQ(resolve_depth(height, tga, std::nullopt), BitDepth::U8);    // Targa holds 8 bits only
    EXPECT_EQ(resolve_depth(rough, png, std::nullopt), BitDepth::U8);     // material outputs: 8-bit
    EXPECT_EQ(resolve_depth(mask, png, std::nullopt), BitDepth::U16);     // other linear floats: as before
    EXPECT_EQ(resolve_depth(ao, png, std::nullopt), BitDepth::U16);       // the graph's bit_depth wins
    EXPECT_EQ(resolve_depth(ao, png, BitDepth::U8), BitDepth::U8);        // and --bit-depth over it
}

/// What a profile's plan says about one file (depth: required, else preferred, else float
/// for "the format's default").
struct Planned {
    int channels;
    bool srgb;
    BitDepth depth;
    std::string channel_map;  // "r=ao g=roughness ...", "-" for a one-output file
};

std::string channel_map(const Program& p, const MaterialImage& img) {
    if (img.output && !img.flip_green) return "-";
    std::string s;
    for (size_t c = 0; c < img.channels.size(); ++c) {
        const PackChannel& ch = img.channels[c];
        std::string v = ch.output < 0 ? format_constant(ch.constant) : p.outputs()[ch.output].name;
        if (ch.output >= 0 && p.outputs()[ch.output].type == ValueType::Color)
            v += std::string(".") + "rgb"[ch.component];
        const bool invert = ch.invert != (img.flip_green && c == 1);
        s += (s.empty() ? "" : " ") + std::string(pack_channel_key(static_cast<int>(c))) + "=" +
             (invert ? "1-" : "") + v;
    }
    return s;
}

std::map<std::string, Planned> plan_of(const Program& p, ExportProfile profile,
                                       std::vector<std::string>* notes = nullptr) {
    const ProfilePlan plan = plan_profile(profile, p, "m");
    EXPECT_TRUE(plan.errors.empty());
    if (notes) *notes = plan.notes;
    std::map<std::string, Planned> files;
    for (const auto& img : plan.images)
        files[img.name] = {static_cast<int>(img.channels.size()), img.srgb,
                           img.depth.value_or(img.preferred_depth.value_or(BitDepth::Float)),
                           channel_map(p, img)};
    return files;
}

::testing::AssertionResult same_plan(const std::map<std::string, Planned>& actual,
                                     const std::map<std::string, Planned>& expected) {
    auto describe = [](const std::map<std::string, Planned>& m) {
        std::ostringstream s;
        for (const auto& [k, v] : m)
            s << "\n  " << k << ": " << v.channels << " ch, " << (v.srgb ? "srgb" : "linear") << ", "
              << bit_depth_name(v.depth) << ", " << v.channel_map;
        return s.str();
    };
    const std::string a = describe(actual), e = describe(expected);
    if (a == e) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "actual:" << a << "\nexpected:" << e;
}

const char* kFullMaterial = R"({"texgraph": 1, "nodes": {
    "f": {"type": "perlin", "frequency": 4}, "c": {"type": "combine", "r": 0.5, "g": "f", "b": 1}},
  "outputs": {"albedo": "c", "normal": "c", "roughness": "f", "metallic": "f", "height": "f", "ao": "f",
              "emissive": "c", "extra": "f"}})";

TEST(MaterialProfiles, EachProfilePlansItsEnginesFiles) {
    const auto p = test::compile_ok(kFullMaterial);
    ASSERT_TRUE(p);
    const auto U8 = BitDepth::U8, U16 = BitDepth::U16;
    EXPECT_TRUE(same_plan(plan_of(*p, ExportProfile::Unreal),
                          {{"T_m_BC", {3, true, U8, "-"}},
                           {"T_m_N", {3, false, U8, "r=normal.r g=1-normal.g b=normal.b"}},
                           {"T_m_ORM", {3, false, U8, "r=ao g=roughness b=metallic"}},
                           {"T_m_E", {3, true, U8, "-"}},
                           {"T_m_H", {1, false, U16, "-"}},
                           {"m_extra", {1, false, BitDepth::Float, "-"}}}));
    EXPECT_TRUE(
        same_plan(plan_of(*p, ExportProfile::Unity),
                  {{"m_Albedo", {3, true, U8, "-"}},
                   {"m_Normal", {3, false, U8, "-"}},
                   {"m_MetallicSmoothness", {4, false, U8, "r=metallic g=metallic b=metallic a=1-roughness"}},
                   {"m_Occlusion", {1, false, U8, "-"}},
                   {"m_Height", {1, false, U16, "-"}},
                   {"m_Emission", {3, true, U8, "-"}},
                   {"m_extra", {1, false, BitDepth::Float, "-"}}}));
    EXPECT_TRUE(same_plan(plan_of(*p, ExportProfile::UnityHdrp),
                          {{"m_BaseColor", {3, true, U8, "-"}},
                           {"m_Normal", {3, false, U8, "-"}},
                           {"m_MaskMap", {4, false, U8, "r=metallic g=ao b=1 a=1-roughness"}},
                           {"m_Height", {1, false, U16, "-"}},
                           {"m_Emission", {3, true, U8, "-"}},
                           {"m_extra", {1, false, BitDepth::Float, "-"}}}));
    EXPECT_TRUE(same_plan(plan_of(*p, ExportProfile::Godot),
                          {{"m_albedo", {3, true, U8, "-"}},
                           {"m_normal", {3, false, U8, "-"}},
                           {"m_orm", {3, false, U8, "r=ao g=roughness b=metallic"}},
                           {"m_height", {1, false, U16, "-"}},
                           {"m_emission", {3, true, U8, "-"}},
                           {"m_extra", {1, false, BitDepth::Float, "-"}}}));
    EXPECT_TRUE(same_plan(plan_of(*p, ExportProfile::Gltf),
                          {{"m_baseColor", {3, true, U8, "-"}},
                           {"m_normal", {3, false, U8, "-"}},
                           {"m_occlusionRoughnessMetallic", {3, false, U8, "r=ao g=roughness b=metallic"}},
                           {"m_emissive", {3, true, U8, "-"}},
                           {"m_height", {1, false, U16, "-"}},  // no glTF slot: its own defaults
                           {"m_extra", {1, false, BitDepth::Float, "-"}}}));
    EXPECT_TRUE(
        same_plan(plan_of(*p, ExportProfile::Blender), {{"m_base_color", {3, true, U8, "-"}},
                                                        {"m_roughness", {1, false, U8, "-"}},
                                                        {"m_metallic", {1, false, U8, "-"}},
                                                        {"m_normal", {3, false, U8, "-"}},
                                                        {"m_height", {1, false, U16, "-"}},
                                                        {"m_ao", {1, false, U8, "-"}},
                                                        {"m_emission", {3, true, U8, "-"}},
                                                        {"m_extra", {1, false, BitDepth::Float, "-"}}}));
}

TEST(MaterialProfiles, MissingPackedChannelsTakeTheirDefaultsWithANote) {
    const auto p = test::compile_ok(R"({"texgraph": 1, "nodes": {"f": {"type": "perlin"}},
        "outputs": {"roughness": "f"}})");
    ASSERT_TRUE(p);
    std::vector<std::string> notes;
    EXPECT_TRUE(same_plan(plan_of(*p, ExportProfile::Unreal, &notes),
                          {{"T_m_ORM", {3, false, BitDepth::U8, "r=1 g=roughness b=0"}}}));
    EXPECT_EQ(notes, (std::vector<std::string>{"T_m_ORM: r = 1 (no 'ao' output)",
                                               "T_m_ORM: b = 0 (no 'metallic' output)"}));
    EXPECT_TRUE(same_plan(plan_of(*p, ExportProfile::Unity, &notes),
                          {{"m_MetallicSmoothness", {4, false, BitDepth::U8, "r=0 g=0 b=0 a=1-roughness"}}}));
    // Blender has no packed map: only the roughness file.
    EXPECT_TRUE(same_plan(plan_of(*p, ExportProfile::Blender, &notes),
                          {{"m_roughness", {1, false, BitDepth::U8, "-"}}}));
    EXPECT_TRUE(notes.empty());
}

TEST(MaterialProfiles, ADirectXNormalIsNotFlippedForUnrealButIsForTheOthers) {
    const auto p =
        test::compile_ok(R"({"texgraph": 1, "nodes": {"c": {"type": "constant", "value": [0.5, 0.7, 1]}},
        "outputs": {"normal": {"node": "c", "normal_convention": "directx"}}})");
    ASSERT_TRUE(p);
    for (ExportProfile profile : all_profiles()) {
        SCOPED_TRACE(profile_name(profile));
        const ProfilePlan plan = plan_profile(profile, *p, "m");
        ASSERT_EQ(plan.images.size(), 1u);
        EXPECT_EQ(plan.images[0].normal_convention, profile_normal_convention(profile));
        EXPECT_EQ(plan.images[0].flip_green, profile != ExportProfile::Unreal);
    }
}

TEST(MaterialProfiles, AColourWhereAProfilePacksOneChannelIsAnError) {
    const auto p =
        test::compile_ok(R"({"texgraph": 1, "nodes": {"c": {"type": "constant", "value": [0.5, 0.7, 1]}},
        "outputs": {"roughness": "c"}})");
    ASSERT_TRUE(p);
    const ProfilePlan plan = plan_profile(ExportProfile::Godot, *p, "m");
    ASSERT_EQ(plan.errors.size(), 1u);
    EXPECT_EQ(plan.errors[0],
              "--profile godot: output 'roughness' is a colour, and m_orm packs it into channel g: make it a "
              "float (a "
              "'luminance' node)");
}

TEST(MaterialProfiles, TheGraphsOwnPacksAreNotWrittenUnderAProfile) {
    const auto p = test::compile_ok(kMaterial);
    ASSERT_TRUE(p);
    const ProfilePlan plan = plan_profile(ExportProfile::Gltf, *p, "m");
    for (const auto& img : plan.images) EXPECT_EQ(img.name.find("mask"), std::string::npos) << img.name;
    EXPECT_NE(std::find(plan.notes.begin(), plan.notes.end(),
                        "the graph's packed image 'mask' is not written: --profile gltf packs its own maps"),
              plan.notes.end());
}

TEST(MaterialProfiles, BlenderNotesANameThatNodeWranglerWouldReadAsAMapType) {
    const auto p = test::compile_ok(kMaterial);
    ASSERT_TRUE(p);
    auto note = [&](ExportProfile profile, const std::string& name) {
        const ProfilePlan plan = plan_profile(profile, *p, name);
        for (const auto& n : plan.notes)
            if (n.rfind("the name '", 0) == 0) return n;
        return std::string();
    };
    EXPECT_EQ(
        note(ExportProfile::Blender, "painted_metal"),
        "the name 'painted_metal' holds 'metal', a Node Wrangler tag for Metallic maps: its Principled "
        "texture setup would take one of these files for Metallic whatever it holds (--name without such "
        "words avoids it)");
    // Node Wrangler's word split: case changes, '.', '-', digits dropped.
    EXPECT_NE(note(ExportProfile::Blender, "RockHeight")
                  .find("holds 'height', a Node Wrangler tag for "
                        "Displacement"),
              std::string::npos);
    EXPECT_NE(note(ExportProfile::Blender, "wall.ao2").find("holds 'ao'"), std::string::npos);
    EXPECT_NE(note(ExportProfile::Blender, "x-spec").find("for Specular maps"), std::string::npos);
    // Whole words only, and only for Blender.
    EXPECT_EQ(note(ExportProfile::Blender, "metalwork"), "");
    EXPECT_EQ(note(ExportProfile::Blender, "rock_01"), "");
    EXPECT_EQ(note(ExportProfile::Godot, "painted_metal"), "");
}

TEST(MaterialProfiles, NamesParseBothWays) {
    for (ExportProfile p : all_profiles()) EXPECT_EQ(parse_profile(profile_name(p)), p);
    EXPECT_FALSE(parse_profile("unreal5"));
    EXPECT_EQ(profile_normal_convention(ExportProfile::Unreal), NormalConvention::DirectX);
    EXPECT_EQ(profile_normal_convention(ExportProfile::Gltf), NormalConvention::OpenGl);
}

}  // namespace
}  // namespace texgraph
