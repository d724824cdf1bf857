#include "bake/material_docs.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "bake/bake_plan.hpp"
#include "mesh/mesh.hpp"

namespace texgraph {

namespace {

namespace fs = std::filesystem;
using OJson = nlohmann::ordered_json;

bool is_colour_role(const std::string& role) {
    return role == "albedo" || role == "normal" || role == "emissive";
}

std::string lower_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

bool is_gltf_image(const std::string& path) {
    const std::string ext = lower_extension(path);
    return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

/// A relative URI: every byte outside RFC 3986's unreserved set and '/' percent-encoded.
std::string uri_encode(const std::string& path) {
    static const char* kHex = "0123456789ABCDEF";
    std::string s;
    for (unsigned char c : path) {
        if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~' || c == '/') {
            s += static_cast<char>(c);
        } else {
            s += '%';
            s += kHex[c >> 4];
            s += kHex[c & 15];
        }
    }
    return s;
}

std::string base64(const std::vector<uint8_t>& bytes) {
    static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string s;
    s.reserve((bytes.size() + 2) / 3 * 4);
    for (size_t i = 0; i < bytes.size(); i += 3) {
        const uint32_t b0 = bytes[i], b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0,
                       b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
        const uint32_t v = b0 << 16 | b1 << 8 | b2;
        s += kAlphabet[v >> 18 & 63];
        s += kAlphabet[v >> 12 & 63];
        s += i + 1 < bytes.size() ? kAlphabet[v >> 6 & 63] : '=';
        s += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
    }
    return s;
}

// --- glTF -------------------------------------------------------------------------------

/// The binary buffer and the JSON of a glTF asset (the buffer's "uri" left to the caller).
struct GltfAsset {
    OJson json;
    std::vector<uint8_t> buffer;
};

template <class T>
size_t append(std::vector<uint8_t>& buffer, const std::vector<T>& values) {
    while (buffer.size() % 4) buffer.push_back(0);
    const size_t offset = buffer.size();
    buffer.resize(offset + values.size() * sizeof(T));
    std::memcpy(buffer.data() + offset, values.data(), values.size() * sizeof(T));
    return offset;
}

GltfAsset gltf_asset(const MaterialDescription& material, PreviewMesh preview) {
    GltfAsset asset;
    OJson& j = asset.json;
    j["asset"] = {{"version", "2.0"}, {"generator", "texgraph"}};
    j["scene"] = 0;
    j["scenes"] = OJson::array({{{"nodes", {0}}}});
    j["nodes"] = OJson::array({{{"name", material.name}, {"mesh", 0}}});

    // The preview mesh: one bufferView per attribute, 4-byte aligned, tightly packed.
    const Mesh mesh = preview == PreviewMesh::Sphere ? make_sphere(64, 32) : make_plane(1);
    OJson views = OJson::array(), accessors = OJson::array();
    auto add_view = [&](size_t offset, size_t bytes, int target) {
        views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}, {"target", target}});
        return views.size() - 1;
    };
    auto add_vectors = [&](const auto& values, const char* type) {
        const size_t offset = append(asset.buffer, values);
        const size_t view = add_view(offset, values.size() * sizeof(values[0]), 34962);  // ARRAY_BUFFER
        accessors.push_back(
            {{"bufferView", view}, {"componentType", 5126}, {"count", values.size()}, {"type", type}});
        return accessors.size() - 1;
    };
    const size_t position = add_vectors(mesh.positions, "VEC3");
    glm::vec3 lo = mesh.positions[0], hi = mesh.positions[0];
    for (const glm::vec3& p : mesh.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    accessors[position]["min"] = {lo.x, lo.y, lo.z};
    accessors[position]["max"] = {hi.x, hi.y, hi.z};
    const size_t normal = add_vectors(mesh.normals, "VEC3");
    const size_t tangent = add_vectors(mesh.tangents, "VEC4");
    const size_t uv = add_vectors(mesh.uvs, "VEC2");
    size_t indices;
    if (mesh.vertex_count() <= 65535) {
        std::vector<uint16_t> short_indices(mesh.indices.begin(), mesh.indices.end());
        const size_t offset = append(asset.buffer, short_indices);
        const size_t view = add_view(offset, short_indices.size() * 2, 34963);  // ELEMENT_ARRAY_BUFFER
        accessors.push_back({{"bufferView", view},
                             {"componentType", 5123},
                             {"count", short_indices.size()},
                             {"type", "SCALAR"}});
    } else {
        const size_t offset = append(asset.buffer, mesh.indices);
        const size_t view = add_view(offset, mesh.indices.size() * 4, 34963);
        accessors.push_back({{"bufferView", view},
                             {"componentType", 5125},
                             {"count", mesh.indices.size()},
                             {"type", "SCALAR"}});
    }
    indices = accessors.size() - 1;
    while (asset.buffer.size() % 4) asset.buffer.push_back(0);
    j["meshes"] = OJson::array(
        {{{"name", material.name + "_preview"},
          {"primitives",
           OJson::array(
               {{{"attributes",
                  {{"POSITION", position}, {"NORMAL", normal}, {"TANGENT", tangent}, {"TEXCOORD_0", uv}}},
                 {"indices", indices},
                 {"material", 0}}})}}});

    // The material: each texture it uses once, in the order the slots are filled.
    OJson images = OJson::array(), textures = OJson::array();
    std::map<const DocTexture*, size_t> texture_index;
    auto texture = [&](const DocTexture* t) {
        if (const auto it = texture_index.find(t); it != texture_index.end()) return it->second;
        images.push_back({{"name", t->name}, {"uri", uri_encode(t->uri)}});
        textures.push_back({{"sampler", 0}, {"source", images.size() - 1}});
        texture_index[t] = textures.size() - 1;
        return textures.size() - 1;
    };
    auto usable = [](const std::optional<DocMap>& m) { return m && is_gltf_image(m->texture->uri); };
    OJson mat = {{"name", material.name}};
    OJson pbr = OJson::object();
    if (const auto base = find_doc_map(material, "albedo"); usable(base))
        pbr["baseColorTexture"] = {{"index", texture(base->texture)}};
    // glTF reads roughness from G and metalness from B of one texture, and occlusion from R:
    // the texture whose G and B hold roughness and metallic (or their constants).
    const DocTexture* orm = nullptr;
    for (const char* role : {"roughness", "metallic"}) {
        const auto m = find_doc_map(material, role);
        if (!usable(m) || m->invert || m->texture->channels.size() < 3) continue;
        if (m->channel != (std::string(role) == "roughness" ? 1 : 2)) continue;
        const DocChannel& g = m->texture->channels[1];
        const DocChannel& b = m->texture->channels[2];
        if ((g.output.empty() || g.output == "roughness") && (b.output.empty() || b.output == "metallic") &&
            !g.invert && !b.invert) {
            orm = m->texture;
            break;
        }
    }
    if (orm) {
        pbr["metallicRoughnessTexture"] = {{"index", texture(orm)}};
    } else {
        pbr["metallicFactor"] = 0.0;
        pbr["roughnessFactor"] = 0.5;
    }
    mat["pbrMetallicRoughness"] = pbr;
    if (const auto n = find_doc_map(material, "normal");
        usable(n) && n->texture->normal_convention == NormalConvention::OpenGl)
        mat["normalTexture"] = {{"index", texture(n->texture)}, {"scale", 1.0}};
    if (const auto ao = find_doc_map(material, "ao"); usable(ao) && ao->channel == 0 && !ao->invert)
        mat["occlusionTexture"] = {{"index", texture(ao->texture)}, {"strength", 1.0}};
    if (const auto e = find_doc_map(material, "emissive"); usable(e)) {
        mat["emissiveTexture"] = {{"index", texture(e->texture)}};
        mat["emissiveFactor"] = {1.0, 1.0, 1.0};  // the default, black, would hide the texture
    }
    j["materials"] = OJson::array({mat});
    if (!textures.empty()) {
        j["textures"] = textures;
        j["images"] = images;
        // Linear, trilinear mip filtering, repeat: texgraph's bakes tile.
        j["samplers"] =
            OJson::array({{{"magFilter", 9729}, {"minFilter", 9987}, {"wrapS", 10497}, {"wrapT", 10497}}});
    }
    j["accessors"] = accessors;
    j["bufferViews"] = views;
    j["buffers"] = OJson::array({{{"byteLength", asset.buffer.size()}}});
    return asset;
}

// --- MaterialX ---------------------------------------------------------------------------

std::string xml_escape(const std::string& s) {
    std::string r;
    for (char c : s) {
        switch (c) {
            case '&':
                r += "&amp;";
                break;
            case '<':
                r += "&lt;";
                break;
            case '>':
                r += "&gt;";
                break;
            case '"':
                r += "&quot;";
                break;
            default:
                r += c;
        }
    }
    return r;
}

/// A name MaterialX accepts for an element: letters, digits and '_', not starting with a digit.
std::string mtlx_name(const std::string& s) {
    std::string r;
    for (unsigned char c : s) r += std::isalnum(c) ? static_cast<char>(c) : '_';
    if (r.empty() || std::isdigit(static_cast<unsigned char>(r[0]))) r = "M_" + r;
    return r;
}

/// Builds the nodegraph of a MaterialX document: image nodes on the textures, and the
/// outputs the shaders connect to.
class MtlxGraph {
public:
    explicit MtlxGraph(std::string graph) : m_graph(std::move(graph)) {}

    /// The nodegraph output that carries `role` (a colour, a float, or the tangent-space
    /// normal), made on first use; "" when the textures do not hold it.
    std::string output(const MaterialDescription& material, const std::string& role) {
        if (const auto it = m_outputs.find(role); it != m_outputs.end()) return it->second;
        const auto map = find_doc_map(material, role);
        if (!map) return "";
        const DocTexture& t = *map->texture;
        std::string node;
        std::string type;
        if (role == "normal") {
            // Texture values in [0, 1]; normalmap maps them to [-1, 1] in tangent space. A DirectX
            // map's green is turned around first: g' = 1 - g.
            std::string image = this->image(t, "vector3", "");
            if (t.normal_convention == NormalConvention::DirectX) {
                const std::string flip = mtlx_name(t.name) + "_to_opengl";
                m_body << "    <multiply name=\"" << flip << "_scale\" type=\"vector3\">\n"
                       << "      <input name=\"in1\" type=\"vector3\" nodename=\"" << image << "\" />\n"
                       << "      <input name=\"in2\" type=\"vector3\" value=\"1, -1, 1\" />\n"
                       << "    </multiply>\n"
                       << "    <add name=\"" << flip << "\" type=\"vector3\">\n"
                       << "      <input name=\"in1\" type=\"vector3\" nodename=\"" << flip << "_scale\" />\n"
                       << "      <input name=\"in2\" type=\"vector3\" value=\"0, 1, 0\" />\n"
                       << "    </add>\n";
                image = flip;
            }
            node = "normalmap";
            m_body << "    <normalmap name=\"" << node << "\" type=\"vector3\">\n"
                   << "      <input name=\"in\" type=\"vector3\" nodename=\"" << image << "\" />\n"
                   << "      <input name=\"space\" type=\"string\" value=\"tangent\" />\n"
                   << "    </normalmap>\n";
            type = "vector3";
        } else if (map->channel < 0) {
            node = image(t, "color3", t.srgb ? "srgb_texture" : "lin_rec709");
            type = "color3";
        } else {
            // One channel: a float image of a one-channel file, else an extract from the vector.
            if (t.channels.size() == 1) {
                node = image(t, "float", "");
            } else {
                const std::string vtype = t.channels.size() == 4 ? "vector4" : "vector3";
                const std::string image = this->image(t, vtype, "");
                node = mtlx_name(t.name) + "_" + "rgba"[map->channel];
                if (m_nodes.insert(node).second)
                    m_body << "    <extract name=\"" << node << "\" type=\"float\">\n"
                           << "      <input name=\"in\" type=\"" << vtype << "\" nodename=\"" << image
                           << "\" />\n"
                           << "      <input name=\"index\" type=\"integer\" value=\"" << map->channel
                           << "\" />\n"
                           << "    </extract>\n";
            }
            if (map->invert) {
                const std::string inverted = node + "_inverted";
                m_body << "    <subtract name=\"" << inverted << "\" type=\"float\">\n"
                       << "      <input name=\"in1\" type=\"float\" value=\"1\" />\n"
                       << "      <input name=\"in2\" type=\"float\" nodename=\"" << node << "\" />\n"
                       << "    </subtract>\n";
                node = inverted;
            }
            type = "float";
        }
        const std::string out = role + "_out";
        m_outputs[role] = out;
        m_output_text << "    <output name=\"" << out << "\" type=\"" << type << "\" nodename=\"" << node
                      << "\" />\n";
        return out;
    }

    std::string text() const {
        return "  <nodegraph name=\"" + m_graph + "\">\n" + m_body.str() + m_output_text.str() +
               "  </nodegraph>\n";
    }

private:
    /// The image node of `t` read as `type`, made on first use. Colour images carry their
    /// colour space; data (vectors, floats) is not colour-managed.
    std::string image(const DocTexture& t, const std::string& type, const std::string& colorspace) {
        const std::string node = mtlx_name(t.name) + "_" + type;
        if (!m_nodes.insert(node).second) return node;
        m_body << "    <image name=\"" << node << "\" type=\"" << type << "\">\n"
               << "      <input name=\"file\" type=\"filename\" value=\"" << xml_escape(t.uri) << "\"";
        if (!colorspace.empty()) m_body << " colorspace=\"" << colorspace << "\"";
        m_body << " />\n"
               << "      <input name=\"uaddressmode\" type=\"string\" value=\"periodic\" />\n"
               << "      <input name=\"vaddressmode\" type=\"string\" value=\"periodic\" />\n"
               << "    </image>\n";
        return node;
    }

    std::string m_graph;
    std::ostringstream m_body, m_output_text;
    std::map<std::string, std::string> m_outputs;
    std::set<std::string> m_nodes;
};

// --- USD ---------------------------------------------------------------------------------

std::string usd_name(const std::string& s) { return mtlx_name(s); }

}  // namespace

std::optional<DocMap> find_doc_map(const MaterialDescription& material, const std::string& role) {
    const std::vector<std::string> names = role == "albedo"
                                               ? std::vector<std::string>{"albedo", "basecolor", "base_color"}
                                               : std::vector<std::string>{role};
    std::optional<DocMap> inverted;
    for (const std::string& n : names) {
        for (const DocTexture& t : material.textures) {
            if (is_colour_role(role)) {
                if (t.channels.size() < 3) continue;
                bool all = true;
                for (int c = 0; c < 3; ++c) {
                    const DocChannel& ch = t.channels[static_cast<size_t>(c)];
                    // A normal map's green may be flipped to the engine's convention.
                    const bool invert_ok = role == "normal" && c == 1;
                    all = all && ch.output == n && ch.component == c && (!ch.invert || invert_ok);
                }
                if (all && (role != "normal" || t.normal_map)) return DocMap{&t, -1, false};
                continue;
            }
            for (size_t c = 0; c < t.channels.size(); ++c) {
                const DocChannel& ch = t.channels[c];
                if (ch.output != n || ch.component != 0) continue;
                if (!ch.invert) return DocMap{&t, static_cast<int>(c), false};
                if (!inverted) inverted = DocMap{&t, static_cast<int>(c), true};
            }
        }
    }
    return inverted;
}

const char* document_kind_name(DocumentKind kind) {
    switch (kind) {
        case DocumentKind::Gltf:
            return "glTF 2.0";
        case DocumentKind::Glb:
            return "glTF 2.0 binary";
        case DocumentKind::MaterialX:
            return "MaterialX 1.38";
        case DocumentKind::Usd:
            return "USD";
        case DocumentKind::Godot:
            return "Godot 4 material";
    }
    return "?";
}

const char* document_extension(DocumentKind kind) {
    switch (kind) {
        case DocumentKind::Gltf:
            return ".gltf";
        case DocumentKind::Glb:
            return ".glb";
        case DocumentKind::MaterialX:
            return ".mtlx";
        case DocumentKind::Usd:
            return ".usda";
        case DocumentKind::Godot:
            return ".tres";
    }
    return "";
}

const char* preview_mesh_name(PreviewMesh mesh) { return mesh == PreviewMesh::Sphere ? "sphere" : "plane"; }

std::optional<PreviewMesh> parse_preview_mesh(const std::string& s) {
    if (s.empty() || s == "sphere") return PreviewMesh::Sphere;
    if (s == "plane") return PreviewMesh::Plane;
    return std::nullopt;
}

std::optional<std::vector<DocumentFile>> plan_documents(const BakeSettings& s,
                                                        std::optional<ExportProfile> profile,
                                                        const std::string& pattern, const std::string& name,
                                                        const std::vector<std::string>& image_paths,
                                                        std::vector<std::string>& notes, std::string& error) {
    const bool gltf = profile == ExportProfile::Gltf;
    if (!parse_preview_mesh(s.preview_mesh)) {
        error = "--preview-mesh: expected sphere or plane, got '" + s.preview_mesh + "'";
        return std::nullopt;
    }
    for (const auto& [given, flag] :
         {std::pair{s.glb, "--glb"}, std::pair{!s.preview_mesh.empty(), "--preview-mesh"}})
        if (given && !gltf) {
            error = std::string(flag) + ": only --profile gltf writes a glTF material";
            return std::nullopt;
        }
    for (const auto& [given, flag] : {std::pair{s.materialx, "--materialx"}, std::pair{s.usd, "--usd"}})
        if (given && !profile) {
            error = std::string(flag) +
                    ": a material document needs the textures of an export profile: add --profile (e.g. "
                    "--profile gltf)";
            return std::nullopt;
        }
    std::vector<DocumentFile> docs;
    if (!profile) return docs;
    bool gltf_images = true;
    for (const std::string& p : image_paths)
        if (gltf && gltf_images && !is_gltf_image(p)) {
            gltf_images = false;
            const std::string why = p + ": glTF 2.0 images are PNG or JPEG";
            if (s.glb || !s.preview_mesh.empty()) {
                error = std::string(s.glb ? "--glb" : "--preview-mesh") + ": " + why +
                        " (-o out/ or -o out/{output}.png)";
                return std::nullopt;
            }
            notes.push_back(why + ": no glTF material written (-o out/ or -o out/{output}.png writes one)");
        }
    const fs::path folder = fs::path(replace_all(pattern, "{output}", name)).parent_path();
    auto add = [&](DocumentKind kind) {
        docs.push_back({kind, (folder / (name + document_extension(kind))).string()});
    };
    if (gltf && gltf_images) add(DocumentKind::Gltf);
    if (gltf && gltf_images && s.glb) add(DocumentKind::Glb);
    if (profile == ExportProfile::Godot) add(DocumentKind::Godot);
    if (s.materialx) add(DocumentKind::MaterialX);
    if (s.usd) add(DocumentKind::Usd);
    return docs;
}

MaterialDescription describe_material(const Program& program, const std::string& name,
                                      const std::vector<const MaterialImage*>& images,
                                      const std::vector<std::string>& paths, const std::string& folder) {
    MaterialDescription m;
    m.name = name;
    const fs::path base = fs::absolute(folder.empty() ? fs::path(".") : fs::path(folder)).lexically_normal();
    for (size_t i = 0; i < images.size(); ++i) {
        const MaterialImage& img = *images[i];
        DocTexture t;
        t.name = img.name;
        t.uri = fs::absolute(paths.at(i)).lexically_normal().lexically_relative(base).generic_string();
        t.srgb = img.srgb;
        t.normal_map = img.normal_map;
        t.normal_convention = img.normal_convention;
        for (size_t c = 0; c < img.channels.size(); ++c) {
            const PackChannel& ch = img.channels[c];
            DocChannel d;
            d.invert = ch.invert != (img.flip_green && c == 1);
            if (ch.output < 0) {
                d.constant = d.invert ? 1 - ch.constant : ch.constant;
                d.invert = false;
            } else {
                d.output = program.outputs()[static_cast<size_t>(ch.output)].name;
                d.component = ch.component;
            }
            t.channels.push_back(d);
        }
        m.textures.push_back(std::move(t));
    }
    return m;
}

std::string gltf_document(const MaterialDescription& material, PreviewMesh mesh) {
    GltfAsset asset = gltf_asset(material, mesh);
    asset.json["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(asset.buffer);
    return asset.json.dump(2) + "\n";
}

std::vector<uint8_t> glb_document(const MaterialDescription& material, PreviewMesh mesh) {
    GltfAsset asset = gltf_asset(material, mesh);
    std::string json = asset.json.dump();
    while (json.size() % 4) json += ' ';  // the JSON chunk is padded with spaces
    const uint32_t total = static_cast<uint32_t>(12 + 8 + json.size() + 8 + asset.buffer.size());
    std::vector<uint8_t> out;
    auto u32 = [&](uint32_t v) {
        for (int i = 0; i < 4; ++i) out.push_back(static_cast<uint8_t>(v >> (8 * i)));
    };
    u32(0x46546C67);  // "glTF"
    u32(2);
    u32(total);
    u32(static_cast<uint32_t>(json.size()));
    u32(0x4E4F534A);  // "JSON"
    out.insert(out.end(), json.begin(), json.end());
    u32(static_cast<uint32_t>(asset.buffer.size()));  // a multiple of 4 already
    u32(0x004E4942);                                  // "BIN\0"
    out.insert(out.end(), asset.buffer.begin(), asset.buffer.end());
    return out;
}

std::string materialx_document(const MaterialDescription& material) {
    const std::string id = mtlx_name(material.name);
    MtlxGraph graph("NG_" + id);
    const std::string base = graph.output(material, "albedo"), rough = graph.output(material, "roughness"),
                      metal = graph.output(material, "metallic"), normal = graph.output(material, "normal"),
                      emissive = graph.output(material, "emissive"), ao = graph.output(material, "ao"),
                      height = graph.output(material, "height");
    std::ostringstream s;
    auto connect = [&](const char* input, const char* type, const std::string& out) {
        if (!out.empty())
            s << "    <input name=\"" << input << "\" type=\"" << type << "\" nodegraph=\"NG_" << id
              << "\" output=\"" << out << "\" />\n";
    };
    auto value = [&](const char* input, const char* type, const std::string& v) {
        s << "    <input name=\"" << input << "\" type=\"" << type << "\" value=\"" << v << "\" />\n";
    };
    s << "<?xml version=\"1.0\"?>\n<materialx version=\"1.38\" colorspace=\"lin_rec709\">\n" << graph.text();
    s << "  <standard_surface name=\"SR_" << id << "\" type=\"surfaceshader\">\n";
    value("base", "float", "1");
    connect("base_color", "color3", base);
    if (rough.empty()) value("specular_roughness", "float", "0.5");
    connect("specular_roughness", "float", rough);
    connect("metalness", "float", metal);
    connect("normal", "vector3", normal);
    if (!emissive.empty()) value("emission", "float", "1");
    connect("emission_color", "color3", emissive);
    s << "  </standard_surface>\n";
    s << "  <gltf_pbr name=\"SR_" << id << "_gltf\" type=\"surfaceshader\">\n";
    connect("base_color", "color3", base);
    if (rough.empty()) value("roughness", "float", "0.5");
    connect("roughness", "float", rough);
    if (metal.empty()) value("metallic", "float", "0");
    connect("metallic", "float", metal);
    connect("normal", "vector3", normal);
    connect("occlusion", "float", ao);
    connect("emissive", "color3", emissive);
    s << "  </gltf_pbr>\n";
    if (!height.empty()) {
        s << "  <displacement name=\"DS_" << id << "\" type=\"displacementshader\">\n";
        connect("displacement", "float", height);
        value("scale", "float", "0.05");
        s << "  </displacement>\n";
    }
    for (const std::string suffix : {"", "_gltf"}) {
        s << "  <surfacematerial name=\"M_" << id << suffix << "\" type=\"material\">\n"
          << "    <input name=\"surfaceshader\" type=\"surfaceshader\" nodename=\"SR_" << id << suffix
          << "\" />\n";
        if (!height.empty())
            s << "    <input name=\"displacementshader\" type=\"displacementshader\" nodename=\"DS_" << id
              << "\" />\n";
        s << "  </surfacematerial>\n";
    }
    s << "</materialx>\n";
    return s.str();
}

std::string usd_document(const MaterialDescription& material) {
    const std::string id = usd_name(material.name);
    const std::string root = "/" + id;
    std::ostringstream readers;
    std::ostringstream surface;
    std::set<std::string> made;
    // One UsdUVTexture per texture and scale/bias (an inverted channel needs its own reader).
    auto reader = [&](const DocTexture& t, bool invert) {
        std::string node = usd_name(t.name) + (invert ? "_inverted" : "");
        if (!made.insert(node).second) return node;
        readers << "    def Shader \"" << node << "\"\n    {\n"
                << "        uniform token info:id = \"UsdUVTexture\"\n"
                << "        asset inputs:file = @" << (t.uri.rfind("../", 0) == 0 ? "" : "./") << t.uri
                << "@\n"
                << "        token inputs:sourceColorSpace = \"" << (t.srgb ? "sRGB" : "raw") << "\"\n"
                << "        float2 inputs:st.connect = <" << root << "/TexCoord.outputs:result>\n"
                << "        token inputs:wrapS = \"repeat\"\n"
                << "        token inputs:wrapT = \"repeat\"\n";
        if (t.normal_map) {
            // [0, 1] to [-1, 1]; a DirectX map's green turned around too.
            const bool dx = t.normal_convention == NormalConvention::DirectX;
            readers << "        float4 inputs:scale = (2, " << (dx ? "-2" : "2") << ", 2, 1)\n"
                    << "        float4 inputs:bias = (-1, " << (dx ? "1" : "-1") << ", -1, 0)\n";
        } else if (invert) {
            readers << "        float4 inputs:scale = (-1, -1, -1, -1)\n"
                    << "        float4 inputs:bias = (1, 1, 1, 1)\n";
        }
        readers << "        float3 outputs:rgb\n";
        for (const char* c : {"r", "g", "b", "a"}) readers << "        float outputs:" << c << "\n";
        readers << "    }\n\n";
        return node;
    };
    auto connect = [&](const char* type, const char* input, const char* role) {
        const auto m = find_doc_map(material, role);
        if (!m) return;
        const std::string node = reader(*m->texture, m->invert);
        const std::string out = m->channel < 0 ? "rgb" : std::string(1, "rgba"[m->channel]);
        surface << "        " << type << " inputs:" << input << ".connect = <" << root << "/" << node
                << ".outputs:" << out << ">\n";
    };
    connect("color3f", "diffuseColor", "albedo");
    connect("float", "roughness", "roughness");
    connect("float", "metallic", "metallic");
    connect("normal3f", "normal", "normal");
    connect("float", "occlusion", "ao");
    connect("color3f", "emissiveColor", "emissive");
    connect("float", "displacement", "height");
    connect("float", "opacity", "opacity");
    if (!find_doc_map(material, "roughness")) surface << "        float inputs:roughness = 0.5\n";
    std::ostringstream s;
    s << "#usda 1.0\n(\n    defaultPrim = \"" << id << "\"\n    doc = \"texgraph material " << material.name
      << "\"\n)\n\n"
      << "def Material \"" << id << "\"\n{\n"
      << "    token outputs:surface.connect = <" << root << "/PreviewSurface.outputs:surface>\n"
      << "    token outputs:displacement.connect = <" << root << "/PreviewSurface.outputs:displacement>\n\n"
      << "    def Shader \"PreviewSurface\"\n    {\n"
      << "        uniform token info:id = \"UsdPreviewSurface\"\n"
      << surface.str() << "        token outputs:surface\n        token outputs:displacement\n    }\n\n"
      << "    def Shader \"TexCoord\"\n    {\n"
      << "        uniform token info:id = \"UsdPrimvarReader_float2\"\n"
      << "        token inputs:varname = \"st\"\n"
      << "        float2 outputs:result\n    }\n\n"
      << readers.str() << "}\n";
    return s.str();
}

std::string godot_document(const MaterialDescription& material) {
    std::vector<const DocTexture*> used;
    std::ostringstream props;
    auto ref = [&](const DocTexture* t) {
        const auto it = std::find(used.begin(), used.end(), t);
        if (it != used.end()) return static_cast<int>(it - used.begin()) + 1;
        used.push_back(t);
        return static_cast<int>(used.size());
    };
    auto texture = [&](const std::string& property, const DocTexture* t) {
        props << property << " = ExtResource(\"" << ref(t) << "_" << t->name << "\")\n";
    };
    if (const auto m = find_doc_map(material, "albedo")) texture("albedo_texture", m->texture);
    // Godot's metallic, roughness and occlusion each read one channel of a texture (0 red, 1 green,
    // 2 blue, 3 alpha), multiplied by the property's value.
    if (const auto m = find_doc_map(material, "metallic"); m && !m->invert) {
        props << "metallic = 1.0\n";
        texture("metallic_texture", m->texture);
        props << "metallic_texture_channel = " << m->channel << "\n";
    }
    if (const auto m = find_doc_map(material, "roughness"); m && !m->invert) {
        texture("roughness_texture", m->texture);
        props << "roughness_texture_channel = " << m->channel << "\n";
    } else {
        props << "roughness = 0.5\n";
    }
    if (const auto m = find_doc_map(material, "normal");
        m && m->texture->normal_convention == NormalConvention::OpenGl) {
        props << "normal_enabled = true\n";
        texture("normal_texture", m->texture);
    }
    if (const auto m = find_doc_map(material, "ao"); m && !m->invert) {
        props << "ao_enabled = true\n";
        texture("ao_texture", m->texture);
        props << "ao_texture_channel = " << m->channel << "\n";
    }
    if (const auto m = find_doc_map(material, "emissive")) {
        props << "emission_enabled = true\n";
        texture("emission_texture", m->texture);
    }
    if (const auto m = find_doc_map(material, "height");
        m && !m->invert && m->channel == 0 && m->texture->channels.size() == 1) {
        props << "heightmap_enabled = true\n";
        texture("heightmap_texture", m->texture);
    }
    std::ostringstream s;
    s << "[gd_resource type=\"StandardMaterial3D\" load_steps=" << used.size() + 1 << " format=3]\n\n";
    for (size_t i = 0; i < used.size(); ++i)
        s << "[ext_resource type=\"Texture2D\" path=\"" << used[i]->uri << "\" id=\"" << i + 1 << "_"
          << used[i]->name << "\"]\n";
    s << "\n[resource]\nresource_name = \"" << material.name << "\"\n" << props.str();
    return s.str();
}

bool write_documents(WriteTransaction& files, const std::vector<DocumentFile>& documents,
                     const Program& program, const std::string& name,
                     const std::vector<const MaterialImage*>& images, const std::vector<std::string>& paths,
                     PreviewMesh mesh, std::vector<std::string>& summary, std::string& error) {
    for (const DocumentFile& d : documents) {
        const MaterialDescription m =
            describe_material(program, name, images, paths, fs::path(d.path).parent_path().string());
        bool ok;
        if (d.kind == DocumentKind::Glb) {
            const std::vector<uint8_t> bytes = glb_document(m, mesh);
            ok = files.write_bytes(bytes.data(), bytes.size(), d.path, error);
        } else {
            const std::string text = d.kind == DocumentKind::Gltf        ? gltf_document(m, mesh)
                                     : d.kind == DocumentKind::MaterialX ? materialx_document(m)
                                     : d.kind == DocumentKind::Usd       ? usd_document(m)
                                                                         : godot_document(m);
            ok = files.write_text(text, d.path, error);
        }
        if (!ok) return false;
        summary.push_back("wrote " + d.path + " (" + document_kind_name(d.kind) + ", material '" + name +
                          "')");
    }
    return true;
}

}  // namespace texgraph
