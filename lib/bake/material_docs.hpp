#pragma once
// Material documents: the files beside a material bake's textures that an engine or a DCC
// opens as a material, wired to those textures by relative path (docs/engines/*.md):
//
// - glTF 2.0 (`--profile gltf`): NAME.gltf (buffer embedded as a data URI) and, with --glb,
//   NAME.glb, holding a pbrMetallicRoughness material and a preview mesh (a UV sphere or a
//   plane, with normals, tangents and uvs);
// - MaterialX 1.38 (`--materialx`, any profile): NAME.mtlx, a standard_surface and a gltf_pbr
//   on `image` nodes;
// - USD (`--usd`, any profile): NAME.usda, a UsdPreviewSurface on UsdUVTexture readers;
// - Godot 4 (`--profile godot`): NAME.tres, a StandardMaterial3D.
//
// Common principles:
// - The documents are pure functions of a MaterialDescription (what each written texture
//   is: its path relative to the document, colour space, what each channel holds, normal
//   convention) and deterministic: the same description gives the same bytes.
// - A document lies in the folder of the bake's pattern (-o) and is named after the material
//   ({name}.gltf, ...); texture paths in it are relative to that folder, '/'-separated.
// - A map the textures do not hold is left out of the document (the engine's default
//   applies), with one exception: glTF's metallic and roughness factors default to 1, so a
//   glTF without a metallic-roughness texture states texgraph's defaults (metallic 0,
//   roughness 0.5).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bake/bake_fields.hpp"
#include "bake/material.hpp"
#include "graph/program.hpp"
#include "image/image_io.hpp"

namespace texgraph {

/// One channel of a written texture: which output (and component of a colour output) it
/// holds, inverted (1 - v) or not, or a constant.
struct DocChannel {
    std::string output;  // "" for a constant
    int component = 0;
    bool invert = false;
    float constant = 0.0f;
};

/// One written texture, as a document references it.
struct DocTexture {
    std::string name;  // the image's name: "rock_baseColor"
    std::string uri;   // relative to the document's folder, '/'-separated
    bool srgb = false;
    std::vector<DocChannel> channels;  // 1, 3 or 4
    bool normal_map = false;
    NormalConvention normal_convention = NormalConvention::OpenGl;
};

struct MaterialDescription {
    std::string name;
    std::vector<DocTexture> textures;
};

/// Where a material role is found among the textures: the texture, and the channel that
/// holds a float role (-1: channels 0-2 hold a colour role as r, g, b).
struct DocMap {
    const DocTexture* texture = nullptr;
    int channel = -1;
    bool invert = false;  // the channel holds 1 - v
};

/// The texture holding role `role` ("albedo", "normal", "emissive": channels 0-2 of one
/// colour output, as is; "roughness", "metallic", "ao", "height", "opacity": one channel that
/// reads the float output, a non-inverted one preferred), or nullopt. "albedo" is also found
/// under "basecolor" and "base_color".
std::optional<DocMap> find_doc_map(const MaterialDescription& material, const std::string& role);

enum class DocumentKind { Gltf, Glb, MaterialX, Usd, Godot };
/// "glTF 2.0", "glTF 2.0 binary", "MaterialX 1.38", "USD", "Godot 4 material".
const char* document_kind_name(DocumentKind kind);
/// ".gltf", ".glb", ".mtlx", ".usda", ".tres".
const char* document_extension(DocumentKind kind);

enum class PreviewMesh { Sphere, Plane };
/// "sphere", "plane"; parse_preview_mesh("") is Sphere (the default).
const char* preview_mesh_name(PreviewMesh mesh);
std::optional<PreviewMesh> parse_preview_mesh(const std::string& s);

/// One document a bake writes.
struct DocumentFile {
    DocumentKind kind;
    std::string path;
};

/// The documents that `settings` ask for beside the images at `image_paths` (the bake's
/// pattern with each image's name filled in), in the folder of `pattern`. nullopt with
/// `error` set (naming the flag) when the settings cannot make them: --glb or --preview-mesh
/// without --profile gltf, --materialx or --usd without a profile, a bad --preview-mesh, --glb
/// for textures that are not PNG or JPEG. `notes` say what was left out: under --profile gltf
/// without --glb, textures that are not PNG or JPEG (glTF 2.0's image formats) get no glTF.
std::optional<std::vector<DocumentFile>> plan_documents(const BakeSettings& settings,
                                                        std::optional<ExportProfile> profile,
                                                        const std::string& pattern, const std::string& name,
                                                        const std::vector<std::string>& image_paths,
                                                        std::vector<std::string>& notes, std::string& error);

/// The description of the textures `images` written at `paths` (one each, same order), with
/// URIs relative to `folder`.
MaterialDescription describe_material(const Program& program, const std::string& name,
                                      const std::vector<const MaterialImage*>& images,
                                      const std::vector<std::string>& paths, const std::string& folder);

/// glTF 2.0 JSON (buffer as a base64 data URI) and the GLB container (the buffer in its
/// BIN chunk). Textures that are not PNG or JPEG files are left out.
std::string gltf_document(const MaterialDescription& material, PreviewMesh mesh);
std::vector<uint8_t> glb_document(const MaterialDescription& material, PreviewMesh mesh);
/// MaterialX 1.38 XML: a nodegraph of image nodes, a standard_surface, a gltf_pbr, a
/// displacement from the height when there is one, and a surfacematerial for each shader.
std::string materialx_document(const MaterialDescription& material);
/// USD ASCII (usda 1.0): a Material with a UsdPreviewSurface and UsdUVTexture readers.
std::string usd_document(const MaterialDescription& material);
/// Godot 4 text resource (format=3): a StandardMaterial3D.
std::string godot_document(const MaterialDescription& material);

/// Writes `documents` through `files` (so they commit with the textures), each made from
/// the description of `images` at `paths`; adds "wrote PATH (WHAT)" lines to `summary`.
/// False with `error` set on a failed write.
bool write_documents(WriteTransaction& files, const std::vector<DocumentFile>& documents,
                     const Program& program, const std::string& name,
                     const std::vector<const MaterialImage*>& images, const std::vector<std::string>& paths,
                     PreviewMesh mesh, std::vector<std::string>& summary, std::string& error);

}  // namespace texgraph
