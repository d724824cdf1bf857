// Material documents (lib/bake/material_docs): which documents a bake writes and where, and
// what each holds, read back: glTF's JSON and GLB container, MaterialX's elements checked
// against the standard library's node definitions, USD's connections followed, Godot's
// properties checked against StandardMaterial3D's. The real glTF clients (the Khronos
// glTF-Validator, Blender's importer) open the files in clients/gltf_clients.sh.

#include "bake/material_docs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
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

// --- MaterialX -----------------------------------------------------------------------

/// An element of a (small, generated) XML document.
struct XmlElement {
    std::string tag;
    std::map<std::string, std::string> attributes;
    std::vector<XmlElement> children;
};

/// Parses the element tree of `text` (no text content, comments or entities but &quot; and
/// &amp;): enough for the documents texgraph writes, and a failure on anything else.
XmlElement parse_xml(const std::string& text) {
    XmlElement root;
    std::vector<XmlElement*> stack = {&root};
    const std::regex tag(R"re(<(/?)([A-Za-z_][\w.-]*)((?:\s+[\w:.-]+="[^"]*")*)\s*(/?)>|<\?[^>]*\?>)re");
    const std::regex attribute(R"re(([\w:.-]+)="([^"]*)")re");
    size_t pos = 0;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), tag); it != std::sregex_iterator(); ++it) {
        const std::smatch& m = *it;
        const std::string between = text.substr(pos, static_cast<size_t>(m.position()) - pos);
        EXPECT_EQ(between.find_first_not_of(" \n"), std::string::npos) << "text outside tags: " << between;
        pos = static_cast<size_t>(m.position() + m.length());
        if (m[2].str().empty()) continue;  // <?xml ...?>
        if (m[1] == "/") {
            EXPECT_EQ(stack.back()->tag, m[2].str());
            stack.pop_back();
            continue;
        }
        XmlElement e;
        e.tag = m[2];
        const std::string attrs = m[3];
        for (auto a = std::sregex_iterator(attrs.begin(), attrs.end(), attribute);
             a != std::sregex_iterator(); ++a) {
            std::string v = (*a)[2];
            for (const auto& [from, to] : {std::pair{"&quot;", "\""}, std::pair{"&amp;", "&"}})
                for (size_t p = v.find(from); p != std::string::npos; p = v.find(from))
                    v.replace(p, strlen(from), to);
            EXPECT_TRUE(e.attributes.emplace((*a)[1], v).second) << "attribute given twice";
        }
        stack.back()->children.push_back(e);
        if (m[4] != "/") stack.push_back(&stack.back()->children.back());
    }
    EXPECT_EQ(stack.size(), 1u) << "unclosed element";
    EXPECT_EQ(text.substr(pos).find_first_not_of(" \n"), std::string::npos);
    EXPECT_EQ(root.children.size(), 1u);
    return root.children.empty() ? XmlElement{} : root.children[0];
}

/// The node definitions of MaterialX 1.38's standard library (stdlib_defs.mtlx,
/// pbrlib_defs.mtlx, bxdf/standard_surface.mtlx, bxdf/gltf_pbr.mtlx) that texgraph's
/// documents may use, written from the specification: each node category's output types
/// and its inputs' names and types. An input that takes several types lists them all.
struct NodeDef {
    std::set<std::string> outputs;
    std::map<std::string, std::set<std::string>> inputs;
};
const std::map<std::string, NodeDef>& mtlx_nodedefs() {
    static const std::map<std::string, NodeDef> defs = [] {
        std::map<std::string, NodeDef> d;
        const std::set<std::string> image_types = {"float",   "color3",  "color4",
                                                   "vector2", "vector3", "vector4"};
        NodeDef image{image_types,
                      {{"file", {"filename"}},
                       {"layer", {"string"}},
                       {"default", image_types},
                       {"texcoord", {"vector2"}},
                       {"uaddressmode", {"string"}},
                       {"vaddressmode", {"string"}},
                       {"filtertype", {"string"}},
                       {"framerange", {"string"}},
                       {"frameoffset", {"integer"}},
                       {"frameendaction", {"string"}}}};
        d["image"] = image;
        d["extract"] = {
            {"float"},
            {{"in", {"color3", "color4", "vector2", "vector3", "vector4"}}, {"index", {"integer"}}}};
        d["normalmap"] = {{"vector3"},
                          {{"in", {"vector3"}},
                           {"scale", {"float", "vector2"}},
                           {"normal", {"vector3"}},
                           {"tangent", {"vector3"}},
                           {"space", {"string"}}}};
        for (const char* op : {"add", "subtract", "multiply"})
            d[op] = {{"float", "vector3"}, {{"in1", {"float", "vector3"}}, {"in2", {"float", "vector3"}}}};
        d["standard_surface"] = {{"surfaceshader"},
                                 {{"base", {"float"}},
                                  {"base_color", {"color3"}},
                                  {"diffuse_roughness", {"float"}},
                                  {"metalness", {"float"}},
                                  {"specular", {"float"}},
                                  {"specular_color", {"color3"}},
                                  {"specular_roughness", {"float"}},
                                  {"specular_IOR", {"float"}},
                                  {"specular_anisotropy", {"float"}},
                                  {"specular_rotation", {"float"}},
                                  {"transmission", {"float"}},
                                  {"subsurface", {"float"}},
                                  {"sheen", {"float"}},
                                  {"coat", {"float"}},
                                  {"coat_roughness", {"float"}},
                                  {"coat_normal", {"vector3"}},
                                  {"thin_film_thickness", {"float"}},
                                  {"emission", {"float"}},
                                  {"emission_color", {"color3"}},
                                  {"opacity", {"color3"}},
                                  {"thin_walled", {"boolean"}},
                                  {"normal", {"vector3"}},
                                  {"tangent", {"vector3"}}}};
        d["gltf_pbr"] = {{"surfaceshader"},
                         {{"base_color", {"color3"}},
                          {"alpha", {"float"}},
                          {"metallic", {"float"}},
                          {"roughness", {"float"}},
                          {"normal", {"vector3"}},
                          {"tangent", {"vector3"}},
                          {"occlusion", {"float"}},
                          {"transmission", {"float"}},
                          {"specular", {"float"}},
                          {"specular_color", {"color3"}},
                          {"ior", {"float"}},
                          {"alpha_mode", {"integer"}},
                          {"alpha_cutoff", {"float"}},
                          {"sheen_color", {"color3"}},
                          {"sheen_roughness", {"float"}},
                          {"clearcoat", {"float"}},
                          {"clearcoat_roughness", {"float"}},
                          {"clearcoat_normal", {"vector3"}},
                          {"emissive", {"color3"}},
                          {"emissive_strength", {"float"}},
                          {"thickness", {"float"}},
                          {"attenuation_distance", {"float"}},
                          {"attenuation_color", {"color3"}}}};
        d["displacement"] = {{"displacementshader"},
                             {{"displacement", {"float", "vector3"}}, {"scale", {"float"}}}};
        d["surfacematerial"] = {{"material"},
                                {{"surfaceshader", {"surfaceshader"}},
                                 {"backsurfaceshader", {"surfaceshader"}},
                                 {"displacementshader", {"displacementshader"}}}};
        return d;
    }();
    return defs;
}

/// A checked MaterialX document: every node's category, type, inputs and connections valid;
/// `upstream(element, input)` follows a connection to the node it reads.
class Mtlx {
public:
    explicit Mtlx(const std::string& text) : m_root(parse_xml(text)) {
        EXPECT_EQ(m_root.tag, "materialx");
        EXPECT_EQ(m_root.attributes["version"], "1.38");
        for (const XmlElement& e : m_root.children) {
            if (e.tag == "nodegraph") {
                for (const XmlElement& n : e.children) add(e.attributes.at("name"), n);
            } else {
                add("", e);
            }
        }
        for (const auto& [key, e] : m_nodes) check_node(key.first, *e);
    }

    /// The node (scope, element) that input `input` of `node` reads, through a nodegraph's output.
    const XmlElement* upstream(const XmlElement& node, const std::string& input) const {
        for (const XmlElement& i : node.children) {
            if (i.attributes.at("name") != input) continue;
            const auto& a = i.attributes;
            if (a.count("nodegraph")) {
                const XmlElement* out = find({a.at("nodegraph"), a.at("output")});
                return out ? find({a.at("nodegraph"), out->attributes.at("nodename")}) : nullptr;
            }
            if (a.count("nodename")) return find({scope_of(node), a.at("nodename")});
        }
        return nullptr;
    }
    const XmlElement* find(const std::pair<std::string, std::string>& key) const {
        const auto it = m_nodes.find(key);
        return it == m_nodes.end() ? nullptr : it->second;
    }
    std::vector<const XmlElement*> all(const std::string& tag) const {
        std::vector<const XmlElement*> v;
        for (const auto& [k, e] : m_nodes)
            if (e->tag == tag) v.push_back(e);
        return v;
    }
    static std::string input_value(const XmlElement& node, const std::string& input,
                                   const std::string& attr = "value") {
        for (const XmlElement& i : node.children)
            if (i.attributes.at("name") == input && i.attributes.count(attr)) return i.attributes.at(attr);
        return "";
    }

private:
    void add(const std::string& scope, const XmlElement& e) {
        EXPECT_TRUE(m_nodes.emplace(std::pair{scope, e.attributes.at("name")}, &e).second)
            << "name given twice: " << e.attributes.at("name");
        m_scope[&e] = scope;
    }
    std::string scope_of(const XmlElement& e) const { return m_scope.at(&e); }

    void check_node(const std::string& scope, const XmlElement& e) {
        SCOPED_TRACE(e.tag + " " + e.attributes.at("name"));
        if (e.tag == "output") {
            EXPECT_FALSE(scope.empty());
            const XmlElement* n = find({scope, e.attributes.at("nodename")});
            ASSERT_TRUE(n) << "output of a missing node";
            EXPECT_EQ(n->attributes.at("type"), e.attributes.at("type"));
            return;
        }
        const auto def = mtlx_nodedefs().find(e.tag);
        ASSERT_NE(def, mtlx_nodedefs().end()) << "no node definition for " << e.tag;
        EXPECT_TRUE(def->second.outputs.count(e.attributes.at("type"))) << e.attributes.at("type");
        for (const XmlElement& i : e.children) {
            EXPECT_EQ(i.tag, "input");
            const std::string name = i.attributes.at("name"), type = i.attributes.at("type");
            const auto in = def->second.inputs.find(name);
            ASSERT_NE(in, def->second.inputs.end()) << "input " << name;
            EXPECT_TRUE(in->second.count(type)) << name << " of type " << type;
            const int sources = static_cast<int>(i.attributes.count("value")) +
                                static_cast<int>(i.attributes.count("nodename")) +
                                static_cast<int>(i.attributes.count("nodegraph"));
            EXPECT_EQ(sources, 1) << name;
            if (i.attributes.count("nodegraph")) {
                const XmlElement* out = find({i.attributes.at("nodegraph"), i.attributes.at("output")});
                ASSERT_TRUE(out) << name << " reads a missing nodegraph output";
                EXPECT_EQ(out->tag, "output");
                EXPECT_EQ(out->attributes.at("type"), type) << name;
            } else if (i.attributes.count("nodename")) {
                const XmlElement* n = find({scope, i.attributes.at("nodename")});
                ASSERT_TRUE(n) << name << " reads a missing node";
                EXPECT_EQ(n->attributes.at("type"), type) << name;
            }
        }
    }

    XmlElement m_root;
    std::map<std::pair<std::string, std::string>, const XmlElement*> m_nodes;
    std::map<const XmlElement*, std::string> m_scope;
};

/// The file an image node reads, and its colour space ("" for data).
std::string image_file(const XmlElement* image) {
    EXPECT_TRUE(image);
    if (!image) return "";
    EXPECT_EQ(image->tag, "image");
    return Mtlx::input_value(*image, "file");
}

/// Unreal's set: a DirectX normal map, and the rest of gltf_set's roles.
MaterialDescription unreal_set() {
    MaterialDescription m = gltf_set();
    m.textures[1].normal_convention = NormalConvention::DirectX;
    m.textures[1].channels[1].invert = true;
    return m;
}

TEST(MaterialDocs, MaterialxUsesOnlyStandardNodesAndWiresEachMap) {
    for (const bool directx : {false, true}) {
        SCOPED_TRACE(directx ? "DirectX normal" : "OpenGL normal");
        const MaterialDescription m = directx ? unreal_set() : gltf_set();
        const std::string text = materialx_document(m);
        const Mtlx doc(text);
        const XmlElement* surface = doc.find({"", "SR_rock"});
        const XmlElement* gltf = doc.find({"", "SR_rock_gltf"});
        ASSERT_TRUE(surface && gltf);
        EXPECT_EQ(surface->tag, "standard_surface");
        EXPECT_EQ(gltf->tag, "gltf_pbr");
        EXPECT_EQ(Mtlx::input_value(*surface, "base"), "1");  // its default 0.8 would darken the albedo
        const XmlElement* base = doc.upstream(*surface, "base_color");
        EXPECT_EQ(image_file(base), "textures/rock_baseColor.png");
        for (const XmlElement& i : base->children) {
            if (i.attributes.at("name") == "file") {
                EXPECT_EQ(i.attributes.at("colorspace"), "srgb_texture");
            }
        }
        // Roughness and metalness: channels 1 and 2 of the ORM image; occlusion channel 0.
        for (const auto& [shader, input, index] :
             {std::tuple{surface, "specular_roughness", "1"}, std::tuple{surface, "metalness", "2"},
              std::tuple{gltf, "roughness", "1"}, std::tuple{gltf, "metallic", "2"},
              std::tuple{gltf, "occlusion", "0"}}) {
            SCOPED_TRACE(input);
            const XmlElement* extract = doc.upstream(*shader, input);
            ASSERT_TRUE(extract);
            EXPECT_EQ(extract->tag, "extract");
            EXPECT_EQ(Mtlx::input_value(*extract, "index"), index);
            EXPECT_EQ(image_file(doc.upstream(*extract, "in")),
                      "textures/rock_occlusionRoughnessMetallic.png");
        }
        const XmlElement* normal = doc.upstream(*surface, "normal");
        ASSERT_TRUE(normal);
        EXPECT_EQ(normal->tag, "normalmap");
        EXPECT_EQ(Mtlx::input_value(*normal, "space"), "tangent");
        const XmlElement* n = doc.upstream(*normal, "in");
        if (directx) {
            // g' = 1 - g: (1, -1, 1) * n + (0, 1, 0).
            ASSERT_TRUE(n);
            EXPECT_EQ(n->tag, "add");
            EXPECT_EQ(Mtlx::input_value(*n, "in2"), "0, 1, 0");
            n = doc.upstream(*n, "in1");
            ASSERT_TRUE(n);
            EXPECT_EQ(n->tag, "multiply");
            EXPECT_EQ(Mtlx::input_value(*n, "in2"), "1, -1, 1");
            n = doc.upstream(*n, "in1");
        }
        EXPECT_EQ(image_file(n), "textures/rock_normal.png");
        EXPECT_EQ(n->attributes.at("type"), "vector3");  // data: not colour-managed
        EXPECT_EQ(Mtlx::input_value(*surface, "emission"), "1");
        EXPECT_EQ(image_file(doc.upstream(*surface, "emission_color")), "textures/rock_emissive.png");
        EXPECT_EQ(image_file(doc.upstream(*gltf, "emissive")), "textures/rock_emissive.png");
        // Displacement from the height, on both materials.
        const auto materials = doc.all("surfacematerial");
        ASSERT_EQ(materials.size(), 2u);
        for (const XmlElement* mat : materials) {
            const XmlElement* d = doc.upstream(*mat, "displacementshader");
            ASSERT_TRUE(d);
            EXPECT_EQ(d->tag, "displacement");
            EXPECT_EQ(image_file(doc.upstream(*d, "displacement")), "textures/rock_height.png");
        }
    }
}

TEST(MaterialDocs, MaterialxReadsAnInvertedChannelAndLeavesMissingMapsOut) {
    MaterialDescription m;
    m.name = "7 up";  // not a valid MaterialX name as it is
    DocTexture ms;    // Unity's metallic-smoothness
    ms.name = "ms";
    ms.uri = "ms.png";
    ms.channels = {{"metallic", 0, false, 0},
                   {"metallic", 0, false, 0},
                   {"metallic", 0, false, 0},
                   {"roughness", 0, true, 0}};
    m.textures.push_back(ms);
    const Mtlx doc(materialx_document(m));
    const XmlElement* surface = doc.find({"", "SR_M_7_up"});
    ASSERT_TRUE(surface);
    const XmlElement* rough = doc.upstream(*surface, "specular_roughness");
    ASSERT_TRUE(rough);
    EXPECT_EQ(rough->tag, "subtract");
    EXPECT_EQ(Mtlx::input_value(*rough, "in1"), "1");
    const XmlElement* a = doc.upstream(*rough, "in2");
    ASSERT_TRUE(a);
    EXPECT_EQ(Mtlx::input_value(*a, "index"), "3");
    EXPECT_EQ(doc.upstream(*a, "in")->attributes.at("type"), "vector4");
    EXPECT_FALSE(doc.upstream(*surface, "base_color"));
    EXPECT_FALSE(doc.upstream(*surface, "normal"));
    EXPECT_TRUE(doc.all("displacement").empty());
}

// --- USD -------------------------------------------------------------------------------

/// A USD ASCII layer's prims as texgraph writes them: `def TYPE "NAME" { ... }`, nested, with
/// attributes `TYPE NAME = VALUE`, `TYPE NAME.connect = <PATH>` and `TYPE NAME` (declared).
struct UsdPrim {
    std::string type;
    std::map<std::string, std::string> values, connections, types;
};
std::map<std::string, UsdPrim> parse_usda(const std::string& text) {
    EXPECT_EQ(text.rfind("#usda 1.0\n", 0), 0u);
    std::map<std::string, UsdPrim> prims;
    std::vector<std::string> path;
    std::istringstream in(text);
    const std::regex def(R"re(^\s*def (\w+) "(\w+)"$)re");
    const std::regex attr(R"(^\s*(?:uniform )?(\w+) ([\w:]+)(?:(\.connect)? = (.*))?$)");
    std::string pending;
    int depth = 0;
    bool in_metadata = false;
    for (std::string line; std::getline(in, line);) {
        std::smatch m;
        if (line == "(") in_metadata = true;
        if (in_metadata) {
            if (line == ")") in_metadata = false;
            continue;
        }
        if (line.find_first_not_of(' ') == std::string::npos || line[0] == '#') continue;
        const std::string trimmed = line.substr(line.find_first_not_of(' '));
        if (std::regex_match(line, m, def)) {
            path.push_back(m[2]);
            std::string p;
            for (const auto& s : path) p += "/" + s;
            prims[p].type = m[1];
            pending = p;
        } else if (trimmed == "{") {
            ++depth;
        } else if (trimmed == "}") {
            --depth;
            path.pop_back();
        } else if (std::regex_match(line, m, attr)) {
            std::string p;
            for (const auto& s : path) p += "/" + s;
            UsdPrim& prim = prims[p];
            prim.types[m[2]] = m[1];
            if (m[3].matched)
                prim.connections[m[2]] = m[4];
            else if (m[4].matched)
                prim.values[m[2]] = m[4];
        } else {
            ADD_FAILURE() << "unparsed line: " << line;
        }
    }
    EXPECT_EQ(depth, 0);
    EXPECT_TRUE(path.empty());
    return prims;
}

/// The inputs and outputs of the USD Preview Surface specification's shaders (2.5), with
/// their types.
const std::map<std::string, std::map<std::string, std::string>>& usd_shader_defs() {
    static const std::map<std::string, std::map<std::string, std::string>> defs = {
        {"UsdPreviewSurface",
         {{"inputs:diffuseColor", "color3f"},
          {"inputs:emissiveColor", "color3f"},
          {"inputs:useSpecularWorkflow", "int"},
          {"inputs:specularColor", "color3f"},
          {"inputs:metallic", "float"},
          {"inputs:roughness", "float"},
          {"inputs:clearcoat", "float"},
          {"inputs:clearcoatRoughness", "float"},
          {"inputs:opacity", "float"},
          {"inputs:opacityThreshold", "float"},
          {"inputs:ior", "float"},
          {"inputs:normal", "normal3f"},
          {"inputs:displacement", "float"},
          {"inputs:occlusion", "float"},
          {"outputs:surface", "token"},
          {"outputs:displacement", "token"}}},
        {"UsdUVTexture",
         {{"inputs:file", "asset"},
          {"inputs:st", "float2"},
          {"inputs:wrapS", "token"},
          {"inputs:wrapT", "token"},
          {"inputs:fallback", "float4"},
          {"inputs:scale", "float4"},
          {"inputs:bias", "float4"},
          {"inputs:sourceColorSpace", "token"},
          {"outputs:r", "float"},
          {"outputs:g", "float"},
          {"outputs:b", "float"},
          {"outputs:a", "float"},
          {"outputs:rgb", "float3"}}},
        {"UsdPrimvarReader_float2",
         {{"inputs:varname", "token"}, {"inputs:fallback", "float2"}, {"outputs:result", "float2"}}},
    };
    return defs;
}

/// The texture reader prim that `input` of `prim` connects to, and the output it reads.
std::pair<const UsdPrim*, std::string> usd_source(const std::map<std::string, UsdPrim>& prims,
                                                  const UsdPrim& prim, const std::string& input) {
    const auto c = prim.connections.find(input);
    if (c == prim.connections.end()) return {nullptr, ""};
    const std::string target = c->second.substr(1, c->second.size() - 2);  // <...>
    const size_t dot = target.find('.');
    const auto it = prims.find(target.substr(0, dot));
    return {it == prims.end() ? nullptr : &it->second, target.substr(dot + 1)};
}

TEST(MaterialDocs, UsdPreviewSurfaceConnectionsResolveToTheTextures) {
    for (const bool directx : {false, true}) {
        SCOPED_TRACE(directx ? "DirectX normal" : "OpenGL normal");
        const auto prims = parse_usda(usd_document(directx ? unreal_set() : gltf_set()));
        // Every shader is one the specification defines, every attribute one of its own with
        // its type, and every connection reaches a declared output of the right type.
        for (const auto& [path, prim] : prims) {
            SCOPED_TRACE(path);
            if (prim.type == "Material") continue;
            ASSERT_EQ(prim.type, "Shader");
            const auto def = usd_shader_defs().find(
                prim.values.at("info:id").substr(1, prim.values.at("info:id").size() - 2));
            ASSERT_NE(def, usd_shader_defs().end());
            for (const auto& [name, type] : prim.types) {
                if (name == "info:id") continue;
                ASSERT_TRUE(def->second.count(name)) << name;
                EXPECT_EQ(def->second.at(name), type) << name;
            }
            for (const auto& [input, target] : prim.connections) {
                const auto [source, output] = usd_source(prims, prim, input);
                ASSERT_TRUE(source) << input << " -> " << target;
                ASSERT_TRUE(source->types.count(output)) << input << " -> " << target;
            }
        }
        const UsdPrim& material = prims.at("/rock");
        EXPECT_EQ(material.type, "Material");
        EXPECT_EQ(material.connections.at("outputs:surface"), "</rock/PreviewSurface.outputs:surface>");
        const UsdPrim& surface = prims.at("/rock/PreviewSurface");
        struct Wire {
            const char* input;
            const char* file;
            const char* output;
            const char* colour_space;
        };
        const std::string orm = "@./textures/rock_occlusionRoughnessMetallic.png@";
        for (const Wire& w :
             {Wire{"inputs:diffuseColor", "@./textures/rock_baseColor.png@", "outputs:rgb", "\"sRGB\""},
              Wire{"inputs:roughness", orm.c_str(), "outputs:g", "\"raw\""},
              Wire{"inputs:metallic", orm.c_str(), "outputs:b", "\"raw\""},
              Wire{"inputs:occlusion", orm.c_str(), "outputs:r", "\"raw\""},
              Wire{"inputs:normal", "@./textures/rock_normal.png@", "outputs:rgb", "\"raw\""},
              Wire{"inputs:emissiveColor", "@./textures/rock_emissive.png@", "outputs:rgb", "\"sRGB\""},
              Wire{"inputs:displacement", "@./textures/rock_height.png@", "outputs:r", "\"raw\""}}) {
            SCOPED_TRACE(w.input);
            const auto [reader, output] = usd_source(prims, surface, w.input);
            ASSERT_TRUE(reader);
            EXPECT_EQ(reader->values.at("info:id"), "\"UsdUVTexture\"");
            EXPECT_EQ(reader->values.at("inputs:file"), w.file);
            EXPECT_EQ(output, w.output);
            EXPECT_EQ(reader->values.at("inputs:sourceColorSpace"), w.colour_space);
            const auto [st, result] = usd_source(prims, *reader, "inputs:st");
            ASSERT_TRUE(st);
            EXPECT_EQ(st->values.at("inputs:varname"), "\"st\"");
            if (std::string(w.input) == "inputs:normal") {
                // [0, 1] to [-1, 1], the green turned around for DirectX.
                EXPECT_EQ(reader->values.at("inputs:scale"), directx ? "(2, -2, 2, 1)" : "(2, 2, 2, 1)");
                EXPECT_EQ(reader->values.at("inputs:bias"), directx ? "(-1, 1, -1, 0)" : "(-1, -1, -1, 0)");
            } else {
                EXPECT_FALSE(reader->values.count("inputs:scale"));
            }
        }
    }
}

// --- Godot -----------------------------------------------------------------------------

/// StandardMaterial3D's properties (Godot 4's BaseMaterial3D class reference) that a texture
/// material sets, and their value kinds.
const std::map<std::string, std::string>& godot_properties() {
    static const std::map<std::string, std::string> p = {{"resource_name", "string"},
                                                         {"albedo_texture", "texture"},
                                                         {"albedo_color", "color"},
                                                         {"metallic", "float"},
                                                         {"metallic_texture", "texture"},
                                                         {"metallic_texture_channel", "channel"},
                                                         {"roughness", "float"},
                                                         {"roughness_texture", "texture"},
                                                         {"roughness_texture_channel", "channel"},
                                                         {"normal_enabled", "bool"},
                                                         {"normal_texture", "texture"},
                                                         {"normal_scale", "float"},
                                                         {"ao_enabled", "bool"},
                                                         {"ao_texture", "texture"},
                                                         {"ao_texture_channel", "channel"},
                                                         {"emission_enabled", "bool"},
                                                         {"emission_texture", "texture"},
                                                         {"emission", "color"},
                                                         {"heightmap_enabled", "bool"},
                                                         {"heightmap_texture", "texture"},
                                                         {"heightmap_scale", "float"},
                                                         {"heightmap_flip_texture", "bool"}};
    return p;
}

TEST(MaterialDocs, GodotMaterialUsesTheOrmChannelsAndDeclaresEveryTexture) {
    MaterialDescription m = gltf_set();
    for (DocTexture& t : m.textures) t.uri = "rock/" + t.name + ".png";
    const std::string text = godot_document(m);
    std::istringstream in(text);
    std::string line;
    ASSERT_TRUE(std::getline(in, line));
    std::smatch h;
    ASSERT_TRUE(std::regex_match(
        line, h, std::regex(R"(\[gd_resource type="StandardMaterial3D" load_steps=(\d+) format=3\])")))
        << line;
    const size_t load_steps = std::stoul(h[1]);    // now: h points into `line`, which is read again below
    std::map<std::string, std::string> resources;  // id -> path
    std::map<std::string, std::string> props;
    bool in_resource = false;
    const std::regex ext(R"re(\[ext_resource type="Texture2D" path="([^"]+)" id="([^"]+)"\])re");
    const std::regex prop(R"((\w+) = (.+))");
    while (std::getline(in, line)) {
        std::smatch m2;
        if (line.empty()) continue;
        if (std::regex_match(line, m2, ext)) {
            EXPECT_FALSE(in_resource);
            EXPECT_TRUE(resources.emplace(m2[2], m2[1]).second);
        } else if (line == "[resource]") {
            in_resource = true;
        } else if (std::regex_match(line, m2, prop)) {
            EXPECT_TRUE(in_resource);
            EXPECT_TRUE(props.emplace(m2[1], m2[2]).second) << m2[1];
        } else {
            ADD_FAILURE() << "unparsed line: " << line;
        }
    }
    EXPECT_EQ(load_steps, resources.size() + 1);
    auto texture = [&](const std::string& property) {
        const std::string v = props[property];
        std::smatch r;
        if (!std::regex_match(v, r, std::regex(R"rx(ExtResource\("([^"]+)"\))rx"))) return std::string("?");
        EXPECT_TRUE(resources.count(r[1])) << v;
        return resources[r[1]];
    };
    for (const auto& [name, value] : props) {
        SCOPED_TRACE(name);
        ASSERT_TRUE(godot_properties().count(name));
        const std::string& kind = godot_properties().at(name);
        if (kind == "texture") {
            EXPECT_NE(texture(name), "?");
        } else if (kind == "bool") {
            EXPECT_TRUE(value == "true" || value == "false");
        } else if (kind == "channel") {
            EXPECT_TRUE(value.size() == 1 && value[0] >= '0' && value[0] <= '4');
        }
    }
    EXPECT_EQ(texture("albedo_texture"), "rock/rock_baseColor.png");
    const std::string orm = "rock/rock_occlusionRoughnessMetallic.png";
    EXPECT_EQ(texture("metallic_texture"), orm);
    EXPECT_EQ(props["metallic_texture_channel"], "2");  // TEXTURE_CHANNEL_BLUE
    EXPECT_EQ(props["metallic"], "1.0");                // it multiplies the texture; default 0
    EXPECT_EQ(texture("roughness_texture"), orm);
    EXPECT_EQ(props["roughness_texture_channel"], "1");
    EXPECT_EQ(texture("ao_texture"), orm);
    EXPECT_EQ(props["ao_texture_channel"], "0");
    EXPECT_EQ(props["ao_enabled"], "true");
    EXPECT_EQ(texture("normal_texture"), "rock/rock_normal.png");
    EXPECT_EQ(props["normal_enabled"], "true");
    EXPECT_EQ(texture("emission_texture"), "rock/rock_emissive.png");
    EXPECT_EQ(props["emission_enabled"], "true");
    EXPECT_EQ(texture("heightmap_texture"), "rock/rock_height.png");
    EXPECT_EQ(resources.size(), 5u);  // the ORM once
}

}  // namespace
}  // namespace texgraph
