// Material bakes end to end through the `texgraph` binary: packed files read back hold the
// outputs' values in the right channels, every export profile bakes the sample material
// with its file names, channels, bit depths and colour-space tags, the normal's green
// channel follows each engine's convention, and --report matches the files on disk.

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "cli_util.hpp"
#include "image/image_io.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
using test::quote;

const fs::path kSourceDir = test::source_dir();
const fs::path kSample = kSourceDir / "samples" / "painted_metal.json";

/// Runs `texgraph ARGS` (already quoted); stdout and stderr together in *output.
int texgraph(const std::string& args, std::string* output) {
    return test::run_command(quote(test::texgraph_binary()) + " " + args, output);
}

/// A file's pixels as stored (8-bit files as 0..255, others as floats), alpha as data.
struct Raw {
    int width = 0, height = 0, channels = 0;
    std::vector<float> values;
    float at(int x, int y, int c) const {
        return values[(static_cast<size_t>(y) * width + x) * channels + c];
    }
};

Raw read_raw(const fs::path& path, bool as_bytes = true) {
    Raw r;
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);  // packed alpha is data: no premultiplication
    auto in = OIIO::ImageInput::open(path.string(), &config);
    EXPECT_TRUE(in) << path << ": " << OIIO::geterror();
    if (!in) return r;
    const OIIO::ImageSpec& spec = in->spec();
    r.width = spec.width;
    r.height = spec.height;
    r.channels = spec.nchannels;
    r.values.resize(static_cast<size_t>(r.width) * r.height * r.channels);
    if (as_bytes) {
        std::vector<uint8_t> bytes(r.values.size());
        EXPECT_TRUE(in->read_image(0, 0, 0, r.channels, OIIO::TypeDesc::UINT8, bytes.data()))
            << in->geterror();
        std::copy(bytes.begin(), bytes.end(), r.values.begin());
    } else {
        EXPECT_TRUE(in->read_image(0, 0, 0, r.channels, OIIO::TypeDesc::FLOAT, r.values.data()))
            << in->geterror();
    }
    return r;
}

/// The 8-bit code texgraph writes for a linear value.
float quantise(float v) { return std::floor(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); }

std::set<std::string> files_in(const fs::path& dir) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    return names;
}

nlohmann::json read_json(const fs::path& path) {
    std::ifstream in(path);
    EXPECT_TRUE(in.good()) << path;
    nlohmann::json j;
    if (in) in >> j;
    return j;
}

const char* kPacked = R"({"texgraph": 1, "nodes": {
    "base": {"type": "perlin", "frequency": 4, "seed": 3},
    "ao": {"type": "remap", "input": "base", "to_min": 0.5, "to_max": 1},
    "rough": {"type": "remap", "input": "base", "to_min": 0.2, "to_max": 0.9},
    "metal": {"type": "smoothstep", "input": "base", "edge0": 0, "edge1": 0.3},
    "albedo": {"type": "combine", "r": "ao", "g": "rough", "b": "metal"}},
  "outputs": {"albedo": "albedo", "ao": "ao", "roughness": "rough", "metallic": "metal"},
  "pack": {"orm": {"r": "ao", "g": "roughness", "b": "metallic"},
           "mask": {"r": "albedo.b", "g": 0.25, "b": "ao", "a": {"output": "roughness", "invert": true}}}})";

TEST(MaterialCli, PackedChannelsHoldTheOutputsValues) {
    const fs::path dir = test::temp_dir();
    const fs::path graph = dir / "packed.json";
    std::ofstream(graph) << kPacked;
    std::string out;
    ASSERT_EQ(texgraph("bake " + quote(graph.string()) + " --size 32 -q -o " +
                           quote((dir / "png" / "{output}.png").string()),
                       &out),
              0)
        << out;
    EXPECT_EQ(files_in(dir / "png"), (std::set<std::string>{"albedo.png", "ao.png", "roughness.png",
                                                            "metallic.png", "orm.png", "mask.png"}));
    // ORM against the single-output files of the same bake: the same 8-bit codes.
    const Raw orm = read_raw(dir / "png" / "orm.png");
    const Raw ao = read_raw(dir / "png" / "ao.png"), rough = read_raw(dir / "png" / "roughness.png"),
              metal = read_raw(dir / "png" / "metallic.png");
    ASSERT_EQ(orm.channels, 3);
    ASSERT_EQ(ao.channels, 1);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            ASSERT_EQ(orm.at(x, y, 0), ao.at(x, y, 0)) << x << "," << y;
            ASSERT_EQ(orm.at(x, y, 1), rough.at(x, y, 0)) << x << "," << y;
            ASSERT_EQ(orm.at(x, y, 2), metal.at(x, y, 0)) << x << "," << y;
        }

    // The RGBA mask against the graph baked here, in every format that holds 4 channels.
    const auto program = test::compile_ok(kPacked);
    ASSERT_TRUE(program);
    BakeOptions o;
    o.width = o.height = 32;
    const auto baked = bake_2d(*program, o);
    const Image& albedo = baked[0].image;
    const Image& ao_f = baked[1].image;
    const Image& rough_f = baked[2].image;
    for (const std::string ext : {"png", "tga", "tif", "exr"}) {
        SCOPED_TRACE(ext);
        const fs::path path = dir / ext / ("mask." + ext);
        if (ext != "png") {
            ASSERT_EQ(texgraph("bake " + quote(graph.string()) + " --size 32 -q --output mask -o " +
                                   quote(path.string()),
                               &out),
                      0)
                << out;
        }
        const bool exr = ext == "exr";
        const Raw mask = read_raw(path, !exr);
        ASSERT_EQ(mask.channels, 4);
        const float tolerance = exr ? 1e-3f : 0.0f;  // half floats; integer codes are exact
        auto expect = [&](float v) { return exr ? v : quantise(v); };
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x) {
                ASSERT_NEAR(mask.at(x, y, 0), expect(albedo.pixel(x, y)[2]), tolerance) << x << "," << y;
                ASSERT_NEAR(mask.at(x, y, 1), expect(0.25f), tolerance);
                ASSERT_NEAR(mask.at(x, y, 2), expect(ao_f.pixel(x, y)[0]), tolerance);
                ASSERT_NEAR(mask.at(x, y, 3), expect(1.0f - rough_f.pixel(x, y)[0]), tolerance)
                    << x << "," << y;
            }
        // Packed images are linear. PNG (its gAMA chunk) and EXR (float) say so when read
        // back; Targa and TIFF keep no colour-space tag that OpenImageIO reads.
        if (ext == "png" || exr) {
            std::string error;
            const auto info = read_image_info(path.string(), error);
            ASSERT_TRUE(info) << error;
            EXPECT_FALSE(info->srgb);
        }
    }
}

/// What each profile writes for the sample material (outputs albedo, normal, roughness,
/// metallic, height, ao): file -> channels, bit depth, sRGB.
struct Expected {
    int channels;
    BitDepth depth;
    bool srgb;
};

std::map<std::string, std::map<std::string, Expected>> expected_files() {
    const auto U8 = BitDepth::U8, U16 = BitDepth::U16;
    return {
        {"unreal",
         {{"T_painted_metal_BC.png", {3, U8, true}},
          {"T_painted_metal_N.png", {3, U8, false}},
          {"T_painted_metal_ORM.png", {3, U8, false}},
          {"T_painted_metal_H.png", {1, U16, false}}}},
        {"unity",
         {{"painted_metal_Albedo.png", {3, U8, true}},
          {"painted_metal_Normal.png", {3, U8, false}},
          {"painted_metal_MetallicSmoothness.png", {4, U8, false}},
          {"painted_metal_Occlusion.png", {1, U8, false}},
          {"painted_metal_Height.png", {1, U16, false}}}},
        {"unity_hdrp",
         {{"painted_metal_BaseColor.png", {3, U8, true}},
          {"painted_metal_Normal.png", {3, U8, false}},
          {"painted_metal_MaskMap.png", {4, U8, false}},
          {"painted_metal_Height.png", {1, U16, false}}}},
        {"godot",
         {{"painted_metal_albedo.png", {3, U8, true}},
          {"painted_metal_normal.png", {3, U8, false}},
          {"painted_metal_orm.png", {3, U8, false}},
          {"painted_metal_height.png", {1, U16, false}}}},
        {"gltf",
         {{"painted_metal_baseColor.png", {3, U8, true}},
          {"painted_metal_normal.png", {3, U8, false}},
          {"painted_metal_occlusionRoughnessMetallic.png", {3, U8, false}},
          {"painted_metal_height.png", {1, U16, false}}}},
        {"blender",
         {{"painted_metal_base_color.png", {3, U8, true}},
          {"painted_metal_roughness.png", {1, U8, false}},
          {"painted_metal_metallic.png", {1, U8, false}},
          {"painted_metal_normal.png", {3, U8, false}},
          {"painted_metal_height.png", {1, U16, false}},
          {"painted_metal_ao.png", {1, U8, false}}}},
    };
}

TEST(MaterialCli, EveryProfileBakesTheSampleMaterialWithAMatchingReport) {
    ASSERT_TRUE(fs::exists(kSample)) << kSample;
    const fs::path dir = test::temp_dir();
    for (const auto& [profile, files] : expected_files()) {
        SCOPED_TRACE(profile);
        const fs::path out = dir / profile;
        const fs::path report = dir / (profile + ".json");
        std::string log;
        ASSERT_EQ(texgraph("bake " + quote(kSample.string()) + " --size 32 -q --profile " + profile + " -o " +
                               quote(out.string() + "/") + " --report " + quote(report.string()),
                           &log),
                  0)
            << log;
        std::set<std::string> names;
        for (const auto& [name, e] : files) names.insert(name);
        // The material documents of glTF and Godot beside the textures (material_docs_cli_test.cpp).
        if (profile == "gltf") names.insert("painted_metal.gltf");
        if (profile == "godot") names.insert("painted_metal.tres");
        EXPECT_EQ(files_in(out), names);
        for (const auto& [name, e] : files) {
            SCOPED_TRACE(name);
            std::string error;
            const auto info = read_image_info((out / name).string(), error);
            ASSERT_TRUE(info) << error;
            EXPECT_EQ(info->width, 32);
            EXPECT_EQ(info->channels, e.channels);
            EXPECT_EQ(info->depth, e.depth);
            EXPECT_EQ(info->srgb, e.srgb);
        }
        // The report lists exactly these files, with their sizes on disk and properties.
        const nlohmann::json r = read_json(report);
        ASSERT_EQ(r.value("texgraph_report", 0), 1);
        ASSERT_EQ(r["jobs"].size(), 1u);
        const nlohmann::json& job = r["jobs"][0];
        EXPECT_EQ(job["status"], "ok");
        EXPECT_EQ(job["exit_code"], 0);
        EXPECT_EQ(job["profile"], profile);
        EXPECT_EQ(job["name"], "painted_metal");
        EXPECT_EQ(job["width"], 32);
        // The command that bakes the job again, from the table of bake settings: how the bake
        // ran (-q, --report) is left out.
        EXPECT_EQ(job["command"], "texgraph bake " + kSample.string() + " --size 32 --profile " + profile +
                                      " -o " + out.string() + "/");
        std::set<std::string> listed;
        for (const auto& f : job["files"]) {
            const fs::path path = f["path"].get<std::string>();
            const std::string name = path.filename().string();
            SCOPED_TRACE(name);
            listed.insert(name);
            ASSERT_TRUE(files.count(name));
            const Expected& e = files.at(name);
            EXPECT_EQ(f["bytes"].get<uintmax_t>(), fs::file_size(path));
            EXPECT_EQ(f["format"], "PNG");
            EXPECT_EQ(f["width"], 32);
            EXPECT_EQ(f["height"], 32);
            EXPECT_EQ(f["channels"], e.channels);
            EXPECT_EQ(f["bit_depth"], bit_depth_name(e.depth));
            EXPECT_EQ(f["color_space"], e.srgb ? "srgb" : "linear");
            EXPECT_EQ(f["channel_map"].size(), static_cast<size_t>(e.channels));
        }
        for (const auto& d : job.value("documents", nlohmann::json::array()))
            listed.insert(fs::path(d["path"].get<std::string>()).filename().string());
        EXPECT_EQ(listed, names);
    }

    // Normal maps: Unreal's green channel is the others' turned over (DirectX -Y), red and
    // blue are the same; the OpenGL profiles agree with each other exactly.
    const Raw dx = read_raw(dir / "unreal" / "T_painted_metal_N.png");
    const Raw gl = read_raw(dir / "godot" / "painted_metal_normal.png");
    const Raw gl2 = read_raw(dir / "gltf" / "painted_metal_normal.png");
    ASSERT_EQ(dx.values.size(), gl.values.size());
    EXPECT_EQ(gl.values, gl2.values);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            ASSERT_EQ(dx.at(x, y, 0), gl.at(x, y, 0));
            ASSERT_NEAR(dx.at(x, y, 1), 255 - gl.at(x, y, 1), 1.0f) << x << "," << y;
            ASSERT_EQ(dx.at(x, y, 2), gl.at(x, y, 2));
        }
    // Unity's metallic-smoothness map: smoothness = 1 - roughness in alpha, metallic in red,
    // matching Blender's separate roughness and metallic files within 8-bit rounding.
    const Raw ms = read_raw(dir / "unity" / "painted_metal_MetallicSmoothness.png");
    const Raw rough = read_raw(dir / "blender" / "painted_metal_roughness.png");
    const Raw metal = read_raw(dir / "blender" / "painted_metal_metallic.png");
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            ASSERT_EQ(ms.at(x, y, 0), metal.at(x, y, 0));
            ASSERT_NEAR(ms.at(x, y, 3), 255 - rough.at(x, y, 0), 1.0f);
        }
    // The packed maps hold, channel for channel, what Blender's separate files hold (the
    // same linear 8-bit quantisation): ORM (Unreal, Godot, glTF) is R = ao, G = roughness,
    // B = metallic; HDRP's mask map R = metallic, G = ao, B = 1 (detail mask), A = 1 - roughness.
    const Raw ao = read_raw(dir / "blender" / "painted_metal_ao.png");
    const Raw orm = read_raw(dir / "unreal" / "T_painted_metal_ORM.png");
    EXPECT_EQ(read_raw(dir / "godot" / "painted_metal_orm.png").values, orm.values);
    EXPECT_EQ(read_raw(dir / "gltf" / "painted_metal_occlusionRoughnessMetallic.png").values, orm.values);
    const Raw mask = read_raw(dir / "unity_hdrp" / "painted_metal_MaskMap.png");
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            ASSERT_EQ(orm.at(x, y, 0), ao.at(x, y, 0)) << x << "," << y;
            ASSERT_EQ(orm.at(x, y, 1), rough.at(x, y, 0)) << x << "," << y;
            ASSERT_EQ(orm.at(x, y, 2), metal.at(x, y, 0)) << x << "," << y;
            ASSERT_EQ(mask.at(x, y, 0), metal.at(x, y, 0)) << x << "," << y;
            ASSERT_EQ(mask.at(x, y, 1), ao.at(x, y, 0)) << x << "," << y;
            ASSERT_EQ(mask.at(x, y, 2), 255.0f) << x << "," << y;
            ASSERT_NEAR(mask.at(x, y, 3), 255 - rough.at(x, y, 0), 1.0f) << x << "," << y;
        }
    // The one-output maps are the same file content whatever the profile calls them.
    const Raw albedo = read_raw(dir / "blender" / "painted_metal_base_color.png");
    const Raw height = read_raw(dir / "blender" / "painted_metal_height.png", false);
    for (const char* f : {"unreal/T_painted_metal_BC.png", "unity/painted_metal_Albedo.png",
                          "unity_hdrp/painted_metal_BaseColor.png", "godot/painted_metal_albedo.png",
                          "gltf/painted_metal_baseColor.png"})
        EXPECT_EQ(read_raw(dir / f).values, albedo.values) << f;
    for (const char* f : {"unreal/T_painted_metal_H.png", "unity/painted_metal_Height.png",
                          "unity_hdrp/painted_metal_Height.png", "godot/painted_metal_height.png",
                          "gltf/painted_metal_height.png"})
        EXPECT_EQ(read_raw(dir / f, false).values, height.values) << f;
    EXPECT_EQ(read_raw(dir / "unity" / "painted_metal_Occlusion.png").values, ao.values);
}

TEST(MaterialCli, ProfileWithMipsAndAnotherFormat) {
    const fs::path dir = test::temp_dir();
    std::string log;
    ASSERT_EQ(
        texgraph("bake " + quote(kSample.string()) +
                     " --size 32 -q --profile godot --mips --mip-mode rebake -o " +
                     quote((dir / "{output}.tif").string()) + " --report " + quote((dir / "r.json").string()),
                 &log),
        0)
        << log;
    std::string error;
    const auto info = read_image_info((dir / "painted_metal_orm.tif").string(), error);
    ASSERT_TRUE(info) << error;
    EXPECT_EQ(info->mip_levels, 6);
    EXPECT_EQ(info->channels, 3);
    const nlohmann::json r = read_json(dir / "r.json");
    bool found = false;
    for (const auto& f : r["jobs"][0]["files"])
        if (fs::path(f["path"].get<std::string>()).filename() == "painted_metal_orm.tif") {
            found = true;
            EXPECT_EQ(f["format"], "TIFF");
            EXPECT_EQ(f["mip_levels"], 6);
        }
    EXPECT_TRUE(found);

    // Targa holds 8 bits: the profile's 16-bit height is a preference, not an error.
    ASSERT_EQ(texgraph("bake " + quote(kSample.string()) + " --size 16 -q --profile unreal -o " +
                           quote((dir / "tga" / "{output}.tga").string()),
                       &log),
              0)
        << log;
    const auto height = read_image_info((dir / "tga" / "T_painted_metal_H.tga").string(), error);
    ASSERT_TRUE(height) << error;
    EXPECT_EQ(height->depth, BitDepth::U8);
    EXPECT_EQ(files_in(dir / "tga").size(), 4u);
}

TEST(MaterialCli, AFailedBakeStillWritesItsReportAndNothingElse) {
    const fs::path dir = test::temp_dir();
    const fs::path out = dir / "out";
    fs::create_directories(out);
    std::string log;
    // -o names one file, but a profile writes several.
    EXPECT_EQ(
        texgraph("bake " + quote(kSample.string()) + " --size 16 --profile unreal -o " +
                     quote((out / "one.png").string()) + " --report " + quote((dir / "r.json").string()),
                 &log),
        2);
    EXPECT_TRUE(files_in(out).empty());
    const nlohmann::json r = read_json(dir / "r.json");
    const nlohmann::json& job = r["jobs"][0];
    EXPECT_EQ(job["status"], "failed");
    EXPECT_EQ(job["exit_code"], 2);
    EXPECT_TRUE(job["files"].empty());
    ASSERT_EQ(job["errors"].size(), 1u);
    EXPECT_NE(job["errors"][0].get<std::string>().find("--profile writes several files"), std::string::npos)
        << job.dump(2);
    EXPECT_EQ(files_in(dir), (std::set<std::string>{"out", "r.json"}));
}

TEST(MaterialCli, RejectsBadProfileUsage) {
    std::string log;
    EXPECT_EQ(
        texgraph("bake " + quote(kSample.string()) + " --size 16 --profile unreal5 -o /nonexistent/", &log),
        2);
    EXPECT_NE(
        log.find("--profile: expected one of unreal, unity, unity_hdrp, godot, gltf, blender, got 'unreal5'"),
        std::string::npos)
        << log;
    EXPECT_EQ(texgraph("bake " + quote(kSample.string()) +
                           " --size 16 --profile unity --output albedo -o /nonexistent/",
                       &log),
              2);
    EXPECT_NE(log.find("--output and --profile do not combine"), std::string::npos) << log;
    EXPECT_EQ(
        texgraph("bake " + quote(kSample.string()) + " --size 16x16x16 --profile unity -o /nonexistent/",
                 &log),
        2);
    EXPECT_NE(log.find("--profile applies to 2D bakes"), std::string::npos) << log;
}

/// The DDS header's mip count and DXGI format (0 for a legacy header), from the file's bytes.
struct DdsHeader {
    uint32_t width = 0, height = 0, mips = 0, dxgi = 0, fourcc = 0;
};
DdsHeader read_dds_header(const fs::path& path) {
    const std::string b = test::read_file(path);
    DdsHeader h;
    EXPECT_GE(b.size(), 128u) << path;
    if (b.size() < 128 || b.compare(0, 4, "DDS ") != 0) return h;
    auto u32 = [&](size_t at) {
        return static_cast<uint32_t>(static_cast<uint8_t>(b[at])) | static_cast<uint8_t>(b[at + 1]) << 8 |
               static_cast<uint8_t>(b[at + 2]) << 16 |
               static_cast<uint32_t>(static_cast<uint8_t>(b[at + 3])) << 24;
    };
    h.height = u32(12);
    h.width = u32(16);
    h.mips = u32(28);
    h.fourcc = u32(84);
    if (h.fourcc == 0x30315844u && b.size() >= 148) h.dxgi = u32(128);  // "DX10"
    return h;
}

TEST(MaterialCli, ProfileMipsIntoAFolderWriteDdsWithTheWholeChain) {
    const fs::path dir = test::temp_dir();
    std::string log;
    for (const char* profile : {"unreal", "unity", "unity_hdrp", "godot"}) {
        SCOPED_TRACE(profile);
        const fs::path out = dir / profile;
        ASSERT_EQ(texgraph("bake " + quote(kSample.string()) + " --size 32 -q --profile " + profile +
                               " --mips -o " + quote(out.string() + "/"),
                           &log),
                  0)
            << log;
        const auto names = files_in(out);
        ASSERT_FALSE(names.empty());
        for (const auto& n : names) {
            if (n == "painted_metal.tres") continue;            // Godot's material, on the DDS files
            EXPECT_EQ(fs::path(n).extension(), ".dds") << n;    // no PNG, no level files
            EXPECT_EQ(read_dds_header(out / n).mips, 6u) << n;  // 32, 16, 8, 4, 2, 1
        }
    }
    EXPECT_EQ(files_in(dir / "unreal"),
              (std::set<std::string>{"T_painted_metal_BC.dds", "T_painted_metal_N.dds",
                                     "T_painted_metal_ORM.dds", "T_painted_metal_H.dds"}));
    // Albedo BC7 sRGB, the height one 16-bit channel (mipmaps.md#block-compression-per-profile).
    EXPECT_EQ(read_dds_header(dir / "unreal" / "T_painted_metal_BC.dds").dxgi, 99u);  // BC7_UNORM_SRGB
    const std::string height = test::read_file(dir / "unreal" / "T_painted_metal_H.dds");
    EXPECT_EQ(height.size(), 128u + 2u * (32 * 32 + 16 * 16 + 8 * 8 + 4 * 4 + 2 * 2 + 1));
}

TEST(MaterialCli, ProfileMipsAsOneFilePerLevelAreRefusedWithWhatToWriteInstead) {
    const fs::path dir = test::temp_dir();
    std::string log;
    struct Case {
        std::string flags, message;
    };
    const std::vector<Case> cases = {
        {"--profile unreal --mips -o " + quote((dir / "a" / "{output}.png").string()),
         "texgraph: error: --profile unreal --mips: .png files hold one mip level each (NAME.mip0, "
         "NAME.mip1, ...), which "
         "Unreal "
         "does not import: write DDS files with the whole chain (-o DIR/, or -o DIR/{output}.dds), or drop "
         "--mips"},
        {"--profile godot --mips -o " + quote((dir / "b" / "{output}.tga").string()),
         "which Godot does not import"},
        {"--profile gltf --mips -o " + quote((dir / "c").string() + "/"),
         "texgraph: error: --profile gltf --mips: .png files hold one mip level each (NAME.mip0, NAME.mip1, "
         "...), which glTF "
         "does not "
         "import: glTF images are PNG or JPEG without levels and viewers make their own; drop --mips"},
        {"--profile blender --mips -o " + quote((dir / "d").string() + "/"),
         "which Blender does not import: Blender makes the levels from the image itself; drop --mips"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.flags);
        EXPECT_EQ(texgraph("bake " + quote(kSample.string()) + " --size 16 " + c.flags, &log), 2) << log;
        EXPECT_EQ(log.rfind("texgraph: error: --profile ", 0), 0u) << log;
        EXPECT_NE(log.find(c.message), std::string::npos) << log;
    }
    for (const char* sub : {"a", "b", "c", "d"}) EXPECT_FALSE(fs::exists(dir / sub)) << sub;
    // Asked for by name, mipmapped containers and level files are written under any profile.
    ASSERT_EQ(texgraph("bake " + quote(kSample.string()) + " --size 16 -q --profile gltf --mips -o " +
                           quote((dir / "e" / "{output}.dds").string()),
                       &log),
              0)
        << log;
    EXPECT_EQ(read_dds_header(dir / "e" / "painted_metal_baseColor.dds").mips, 5u);
    ASSERT_EQ(texgraph("bake " + quote(kSample.string()) +
                           " --size 4 -q --profile unreal --mips --level-files -o " +
                           quote((dir / "f").string() + "/"),
                       &log),
              0)
        << log;
    EXPECT_TRUE(fs::exists(dir / "f" / "T_painted_metal_BC.mip2.png"));
    // Without --mips a folder still gets PNG.
    ASSERT_EQ(texgraph("bake " + quote(kSample.string()) + " --size 4 -q --profile unreal -o " +
                           quote((dir / "g").string() + "/"),
                       &log),
              0)
        << log;
    EXPECT_TRUE(fs::exists(dir / "g" / "T_painted_metal_BC.png"));
}

}  // namespace
}  // namespace texgraph
