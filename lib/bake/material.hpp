#pragma once
// Material bakes: which image files a bake of a material writes, and what each channel of
// each file holds. Without a profile, every output is one file and every packed image of
// the graph's "pack" another; an export profile (`--profile unreal|unity|...`) instead
// decides the set of files from the material outputs present, their channel packing,
// colour spaces, bit depths, normal-map convention and file names (docs/materials.md).
//
// All images hold linear float values as baked; sRGB encoding, quantisation and the
// normal map's green flip are applied when the file is written (see MaterialImage).

#include <optional>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "graph/material.hpp"
#include "graph/program.hpp"
#include "image/image_io.hpp"
#include "mip/dds.hpp"

namespace texgraph {

/// One image file of a material bake.
struct MaterialImage {
    /// The name `{output}` becomes: the output's, the pack's, or the profile file's stem
    /// (e.g. "T_rock_ORM").
    std::string name;
    /// Where each channel comes from (1, 3 or 4 channels). Output indices refer to
    /// Program::outputs().
    std::vector<PackChannel> channels;
    /// The output this image is, channel for channel (nothing to assemble), or null.
    const ProgramOutput* output = nullptr;
    bool srgb = false;
    /// A depth the graph or the profile asks for (an error if the format cannot store it),
    /// and one it prefers (used when the format can store it, else the format's default).
    std::optional<BitDepth> depth;
    std::optional<BitDepth> preferred_depth;
    /// A normal map (0.5 * n + 0.5 in channels 0-2): mips renormalise it.
    bool normal_map = false;
    /// The convention the file is written in, and whether that needs the green channel
    /// flipped from the output's own: g' = 1 - g on the encoded value, before quantising.
    NormalConvention normal_convention = NormalConvention::OpenGl;
    bool flip_green = false;
};

/// The output that plays material role `role` (a material_outputs() name): the output of
/// that name, and for "albedo" also "basecolor" or "base_color" (glTF's and Unreal's word).
/// Null when the graph has none.
const ProgramOutput* find_material_output(const Program& program, std::string_view role);

/// The image of one whole output, with the output's colour space, its "bit_depth" (or its
/// material name's preferred depth) and its normal-map setting.
MaterialImage output_image(const Program& program, const ProgramOutput& output);
/// The image of one of the graph's packed images: linear, 8-bit preferred.
MaterialImage pack_image(const Program& program, const PackedImage& pack);

/// The outputs (indices into Program::outputs()) that `image` reads, each once, ascending.
std::vector<int> image_sources(const MaterialImage& image);

/// The depth to write `image` with in `format`: `flag` (--bit-depth) if given, else the
/// image's depth, else its preferred depth when the format holds it, else the format's
/// default. The caller checks format.supports() on the result.
BitDepth resolve_depth(const MaterialImage& image, const FormatInfo& format, std::optional<BitDepth> flag);

/// Fills `dst` (width x height x image.channels.size(), resized as needed) from `outputs`,
/// one view per program output (views of outputs the image does not read may be empty).
/// Each channel is the output's value (or the constant), 1 - v when inverted, and for a
/// flipped normal map channel 1 becomes 1 - g. All sources must have dst's size.
void assemble_image(const MaterialImage& image, const std::vector<ImageView>& outputs, int width, int height,
                    Image& dst);

/// A constant for messages: "0.5", "1".
std::string format_constant(float v);

/// Export profiles (docs/engines/*.md says how each engine imports what they write).
enum class ExportProfile { Unreal, Unity, UnityHdrp, Godot, Gltf, Blender };
const char* profile_name(ExportProfile p);  // "unreal", "unity", "unity_hdrp", "godot", "gltf", "blender"
std::optional<ExportProfile> parse_profile(const std::string& s);
/// Every profile, in the order the docs list them.
const std::vector<ExportProfile>& all_profiles();
/// The normal-map convention the engine reads: DirectX (-Y) for Unreal, OpenGL (+Y) for
/// the others.
NormalConvention profile_normal_convention(ExportProfile p);
/// The engine's name for messages: "Unreal", "Unity", "Unity HDRP", "Godot", "glTF", "Blender".
const char* profile_engine_name(ExportProfile p);
/// Whether the engine imports a texture's mip chain from its file: a DDS with the chain for
/// Unreal, Unity and Godot. glTF's images are PNG or JPEG (one level), and Blender makes its
/// own levels from the image; neither imports a chain. No engine imports one file per level.
bool profile_imports_mip_chain(ExportProfile p);

/// The DDS format engine `p` expects for `image` written at `depth` (--dds-format overrides
/// it): for Unreal, Unity, Unity HDRP and Godot, block compression as those engines store
/// such maps: bc7_srgb for sRGB colour (base colour, emission), bc5 for normal maps (x and
/// y; the engines rebuild z), bc4 for one 8-bit channel (masks, 8-bit heights), r16 for a
/// 16-bit height (uncompressed: no BCn format keeps 16 bits), bc7 for packed linear maps (ORM,
/// mask maps); half and float data stay rgba16f. For glTF and Blender, which do not import
/// DDS as their textures, default_dds_format()'s uncompressed choice.
DdsFormat profile_dds_format(ExportProfile p, const MaterialImage& image, BitDepth depth);

/// The files a profile writes for a program's outputs. `errors` are problems that stop the
/// bake (a colour output where the profile packs one channel); `notes` say what was
/// defaulted or left out.
struct ProfilePlan {
    std::vector<MaterialImage> images;
    std::vector<std::string> notes;
    std::vector<std::string> errors;
};
/// `name` replaces {name} in the profile's file stems (e.g. "T_{name}_BC"). Maps whose
/// only source is missing are not written (with a note); packed maps are written when at
/// least one of their sources exists, a missing one taking the material name's default
/// value (ao 1, roughness 0.5, metallic 0, ...) with a note. Outputs the profile has no
/// map for are written as "{name}_{output}" with their own settings. The graph's own
/// "pack" is not written under a profile (a note says so): the profile packs its maps.
ProfilePlan plan_profile(ExportProfile profile, const Program& program, const std::string& name);

}  // namespace texgraph
