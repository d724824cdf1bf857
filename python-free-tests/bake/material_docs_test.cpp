// Material documents (lib/bake/material_docs): which documents a bake writes and where, and
// what each holds, read back: glTF's JSON and GLB container. The real clients (the Khronos
// glTF-Validator, Blender's importer) open the files in clients/gltf_clients.sh.

#include "bake/material_docs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace texgraph {
namespace {

using Json = nlohmann::json;

DocTexture colour(const std::string& name, const std::string& output, bool srgb) {
    DocTexture t;
    t.name = name;
    t.uri = "textures/" + name + ".png";
    t.srgb = srgb;
    for (int c = 0; c < 3; ++c) t.channels.push_back({output, c, false, 0.0f});
    return t;
}

DocTexture single(const std::string& name, const std::string& output) {
    DocTexture t;
    t.name = name;
    t.uri = "textures/" + name + ".png";
    t.channels.push_back({output, 0, false, 0.0f});
    return t;
}

/// The set --profile gltf writes for a graph with every map.
MaterialDescription gltf_set(bool with_ao = true) {
    MaterialDescription m;
    m.name = "rock";
    m.textures.push_back(colour("rock_baseColor", "albedo", true));
    DocTexture n = colour("rock_normal", "normal", false);
    n.normal_map = true;
    m.textures.push_back(n);
    DocTexture orm;
    orm.name = "rock_occlusionRoughnessMetallic";
    orm.uri = "textures/" + orm.name + ".png";
    orm.channels = {with_ao ? DocChannel{"ao", 0, false, 0} : DocChannel{"", 0, false, 1.0f},
                    {"roughness", 0, false, 0},
                    {"metallic", 0, false, 0}};
    m.textures.push_back(orm);
    m.textures.push_back(colour("rock_emissive", "emissive", true));
    m.textures.push_back(single("rock_height", "height"));
    return m;
}

/// The uri of the image that material slot `slot` (a JSON pointer to its textureInfo) reads.
std::string slot_uri(const Json& j, const std::string& slot) {
    const Json::json_pointer p(slot);
    if (!j.contains(p)) return "";
    const int texture = j[p]["index"];
    const int image = j["textures"][texture]["source"];
    return j["images"][image]["uri"];
}

TEST(MaterialDocs, GltfWiresEveryMapToItsSlot) {
    const Json j = Json::parse(gltf_document(gltf_set(), PreviewMesh::Sphere));
    EXPECT_EQ(j["asset"]["version"], "2.0");
    const std::string m = "/materials/0";
    EXPECT_EQ(j["materials"][0]["name"], "rock");
    EXPECT_EQ(slot_uri(j, m + "/pbrMetallicRoughness/baseColorTexture"), "textures/rock_baseColor.png");
    // One file for both slots: glTF reads roughness from G, metalness from B, occlusion from R.
    EXPECT_EQ(slot_uri(j, m + "/pbrMetallicRoughness/metallicRoughnessTexture"),
              "textures/rock_occlusionRoughnessMetallic.png");
    EXPECT_EQ(slot_uri(j, m + "/occlusionTexture"), "textures/rock_occlusionRoughnessMetallic.png");
    EXPECT_EQ(slot_uri(j, m + "/normalTexture"), "textures/rock_normal.png");
    EXPECT_EQ(j["materials"][0]["normalTexture"]["scale"], 1.0);
    EXPECT_EQ(slot_uri(j, m + "/emissiveTexture"), "textures/rock_emissive.png");
    EXPECT_EQ(j["materials"][0]["emissiveFactor"], Json::array({1.0, 1.0, 1.0}));
    // The factors stay at their default 1 (they multiply the texture); height has no slot.
    EXPECT_FALSE(j["materials"][0]["pbrMetallicRoughness"].contains("metallicFactor"));
    EXPECT_EQ(j["images"].size(), 4u);
    for (const Json& image : j["images"]) EXPECT_NE(image["uri"], "textures/rock_height.png");
    EXPECT_FALSE(j.contains("extensionsUsed"));  // KHR_texture_transform: not needed
}

TEST(MaterialDocs, GltfStatesTexgraphsDefaultsWhereTexturesAreMissing) {
    MaterialDescription m;
    m.name = "plain";
    m.textures.push_back(colour("plain_baseColor", "albedo", true));
    const Json j = Json::parse(gltf_document(m, PreviewMesh::Plane));
    const Json& pbr = j["materials"][0]["pbrMetallicRoughness"];
    EXPECT_EQ(pbr["metallicFactor"], 0.0);  // glTF's default 1 would make it metal
    EXPECT_EQ(pbr["roughnessFactor"], 0.5);
    EXPECT_FALSE(j["materials"][0].contains("normalTexture"));
    EXPECT_FALSE(j["materials"][0].contains("emissiveTexture"));
    // An ORM whose R is the constant 1 (no ao output) is no occlusion texture.
    const Json k = Json::parse(gltf_document(gltf_set(false), PreviewMesh::Sphere));
    EXPECT_FALSE(k["materials"][0].contains("occlusionTexture"));
    EXPECT_TRUE(k["materials"][0]["pbrMetallicRoughness"].contains("metallicRoughnessTexture"));
}

/// Reads `count` values of type T from accessor `a` of the asset whose buffer is `bin`.
template <class T>
std::vector<T> accessor(const Json& j, const std::vector<uint8_t>& bin, int a, int components) {
    const Json& acc = j["accessors"][a];
    const Json& view = j["bufferViews"][acc["bufferView"].get<int>()];
    const size_t count = acc["count"].get<size_t>() * components;
    std::vector<T> v(count);
    std::memcpy(v.data(), bin.data() + view["byteOffset"].get<size_t>(), count * sizeof(T));
    return v;
}

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
    return b[at] | b[at + 1] << 8 | b[at + 2] << 16 | static_cast<uint32_t>(b[at + 3]) << 24;
}

TEST(MaterialDocs, GlbHoldsTheSameAssetWithTheBufferInItsBinChunk) {
    const MaterialDescription m = gltf_set();
    const std::vector<uint8_t> glb = glb_document(m, PreviewMesh::Sphere);
    ASSERT_GE(glb.size(), 28u);
    EXPECT_EQ(u32(glb, 0), 0x46546C67u);  // "glTF"
    EXPECT_EQ(u32(glb, 4), 2u);
    EXPECT_EQ(u32(glb, 8), glb.size());
    const uint32_t json_length = u32(glb, 12);
    EXPECT_EQ(u32(glb, 16), 0x4E4F534Au);  // "JSON"
    EXPECT_EQ(json_length % 4, 0u);
    const Json j = Json::parse(std::string(glb.begin() + 20, glb.begin() + 20 + json_length));
    const size_t bin_at = 20 + json_length;
    EXPECT_EQ(u32(glb, bin_at + 4), 0x004E4942u);  // "BIN\0"
    const uint32_t bin_length = u32(glb, bin_at);
    EXPECT_EQ(bin_at + 8 + bin_length, glb.size());
    EXPECT_EQ(j["buffers"][0]["byteLength"], bin_length);
    EXPECT_FALSE(j["buffers"][0].contains("uri"));
    const std::vector<uint8_t> bin(glb.begin() + static_cast<long>(bin_at) + 8, glb.end());

    // The .gltf is the same asset with the buffer as a data URI.
    Json text = Json::parse(gltf_document(m, PreviewMesh::Sphere));
    const std::string uri = text["buffers"][0]["uri"];
    EXPECT_EQ(uri.rfind("data:application/octet-stream;base64,", 0), 0u);
    text["buffers"][0].erase("uri");
    EXPECT_EQ(text, j);

    // The mesh: unit normals, unit tangents with w = +-1, POSITION's bounds exact.
    const Json& attributes = j["meshes"][0]["primitives"][0]["attributes"];
    const auto pos = accessor<float>(j, bin, attributes["POSITION"], 3);
    const auto nrm = accessor<float>(j, bin, attributes["NORMAL"], 3);
    const auto tan = accessor<float>(j, bin, attributes["TANGENT"], 4);
    const auto uv = accessor<float>(j, bin, attributes["TEXCOORD_0"], 2);
    ASSERT_EQ(pos.size() / 3, tan.size() / 4);
    std::vector<float> lo(3, 1e9f), hi(3, -1e9f);
    for (size_t i = 0; i < pos.size() / 3; ++i) {
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], pos[i * 3 + c]);
            hi[c] = std::max(hi[c], pos[i * 3 + c]);
        }
        EXPECT_NEAR(std::hypot(nrm[i * 3], nrm[i * 3 + 1], nrm[i * 3 + 2]), 1.0, 1e-5);
        EXPECT_NEAR(std::hypot(tan[i * 4], tan[i * 4 + 1], tan[i * 4 + 2]), 1.0, 1e-5);
        EXPECT_EQ(std::abs(tan[i * 4 + 3]), 1.0f);
        EXPECT_GE(uv[i * 2], 0.0f);
        EXPECT_LE(uv[i * 2 + 1], 1.0f);
    }
    const Json& acc = j["accessors"][attributes["POSITION"].get<int>()];
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(acc["min"][c].get<float>(), lo[c]);
        EXPECT_EQ(acc["max"][c].get<float>(), hi[c]);
    }
    const int indices = j["meshes"][0]["primitives"][0]["indices"];
    const auto idx = accessor<uint16_t>(j, bin, indices, 1);
    for (uint16_t i : idx) EXPECT_LT(i, pos.size() / 3);
}

TEST(MaterialDocs, PlansDocumentsInThePatternsFolderAndRefusesWhatCannotBeMade) {
    BakeSettings s;
    std::string error;
    std::vector<std::string> notes;
    auto docs = plan_documents(s, ExportProfile::Gltf, "out/tex/{output}.png", "rock", {"out/tex/rock_a.png"},
                               notes, error);
    ASSERT_TRUE(docs) << error;
    ASSERT_EQ(docs->size(), 1u);
    EXPECT_EQ((*docs)[0].path, "out/tex/rock.gltf");
    s.glb = s.materialx = s.usd = true;
    docs = plan_documents(s, ExportProfile::Gltf, "out/{output}.png", "rock", {}, notes, error);
    ASSERT_TRUE(docs) << error;
    std::vector<std::string> paths;
    for (const auto& d : *docs) paths.push_back(d.path);
    EXPECT_EQ(paths,
              (std::vector<std::string>{"out/rock.gltf", "out/rock.glb", "out/rock.mtlx", "out/rock.usda"}));
    docs = plan_documents(BakeSettings{}, ExportProfile::Godot, "{output}.png", "rock", {}, notes, error);
    ASSERT_TRUE(docs) << error;
    ASSERT_EQ(docs->size(), 1u);
    EXPECT_EQ((*docs)[0].path, "rock.tres");
    EXPECT_TRUE(plan_documents(BakeSettings{}, std::nullopt, "a.png", "a", {"a.png"}, notes, error)->empty());
    EXPECT_TRUE(notes.empty());
    // Textures glTF cannot hold: no .gltf, with a note; asked for a .glb, an error.
    docs = plan_documents(BakeSettings{}, ExportProfile::Gltf, "out/{output}.dds", "rock", {"out/rock_n.dds"},
                          notes, error);
    ASSERT_TRUE(docs) << error;
    EXPECT_TRUE(docs->empty());
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_EQ(notes[0],
              "out/rock_n.dds: glTF 2.0 images are PNG or JPEG: no glTF material written (-o out/ or -o "
              "out/{output}.png writes one)");

    struct Case {
        BakeSettings s;
        std::optional<ExportProfile> profile;
        std::vector<std::string> images;
        std::string error;
    };
    BakeSettings glb, mesh, bad_mesh, mtlx, usd;
    glb.glb = true;
    mesh.preview_mesh = "plane";
    bad_mesh.preview_mesh = "cube";
    mtlx.materialx = true;
    usd.usd = true;
    const std::vector<Case> cases = {
        {glb, ExportProfile::Unreal, {}, "--glb: only --profile gltf writes a glTF material"},
        {mesh, std::nullopt, {}, "--preview-mesh: only --profile gltf writes a glTF material"},
        {bad_mesh, ExportProfile::Gltf, {}, "--preview-mesh: expected sphere or plane, got 'cube'"},
        {mtlx, std::nullopt, {}, "--materialx: a material document needs the textures of an export profile"},
        {usd, std::nullopt, {}, "--usd: a material document needs the textures of an export profile"},
        {glb,
         ExportProfile::Gltf,
         {"out/rock_baseColor.exr"},
         "--glb: out/rock_baseColor.exr: glTF 2.0 images are PNG or JPEG (-o out/ or -o out/{output}.png)"},
    };
    for (const Case& c : cases) {
        error.clear();
        EXPECT_FALSE(plan_documents(c.s, c.profile, "out/{output}.png", "rock", c.images, notes, error));
        EXPECT_EQ(error.rfind(c.error, 0), 0u) << error;
    }
}

TEST(MaterialDocs, FindsRolesByChannelAndPrefersTheUninvertedOne) {
    MaterialDescription m;
    DocTexture smooth;  // Unity's metallic-smoothness: metallic in R, 1 - roughness in A
    smooth.name = "ms";
    smooth.channels = {{"metallic", 0, false, 0},
                       {"metallic", 0, false, 0},
                       {"metallic", 0, false, 0},
                       {"roughness", 0, true, 0}};
    m.textures.push_back(smooth);
    auto r = find_doc_map(m, "roughness");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->channel, 3);
    EXPECT_TRUE(r->invert);
    m.textures.push_back(single("rough", "roughness"));
    r = find_doc_map(m, "roughness");
    ASSERT_TRUE(r);
    EXPECT_EQ(r->texture, &m.textures[1]);
    EXPECT_FALSE(r->invert);
    EXPECT_FALSE(find_doc_map(m, "albedo"));  // three metallic channels are no colour
    m.textures.push_back(colour("c", "basecolor", true));
    ASSERT_TRUE(find_doc_map(m, "albedo"));
    EXPECT_EQ(find_doc_map(m, "albedo")->texture, &m.textures[2]);
}

}  // namespace
}  // namespace texgraph
