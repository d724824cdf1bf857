#include "bake/bake_fields.hpp"

#include <type_traits>
#include <variant>

#include "bake/material.hpp"
#include "image/pixel_format.hpp"
#include "mip/dds.hpp"
#include "mip/mip_pyramid.hpp"
#include "volume/vdb.hpp"

namespace texgraph {

namespace {

using S = BakeSettings;
using K = BakeFieldKind;

/// Every name of an enumeration, from its own name function: a manifest takes exactly what
/// the flags take.
template <class F, class... V>
std::vector<std::string> names(F name_of, V... values) {
    return {name_of(values)...};
}

std::vector<std::string> dds_format_names() {
    std::vector<std::string> v;
    for (DdsFormat f : all_dds_formats()) v.push_back(dds_format_name(f));
    return v;
}

std::vector<std::string> profile_names() {
    std::vector<std::string> v;
    for (ExportProfile p : all_profiles()) v.push_back(profile_name(p));
    return v;
}

std::vector<BakeField> make_fields() {
    return {
        {"graph", "graph", K::Graph, &S::graph, "Graph file (JSON)", BakeDims::Any, 0, 0, {}, true},
        {"name", "--name", K::Text, &S::name,
         "The material's name, {name} in -o and in profile file names (default: the graph file's "
         "name without extension)"},
        {"size", "--size", K::Text, &S::size, "Image size W or WxH (default 512), or volume size WxHxD"},
        {"output",
         "-o,--output-path",
         K::Text,
         &S::output_path,
         "Output file; {output} is replaced by each output's name. The extension picks the "
         "format (.png, .tif, .exr, .jpg, .tga, .hdr, .dds; .vdb for volumes)",
         BakeDims::Any,
         0,
         0,
         {},
         true},
        {"set", "--set", K::List, &S::sets, kSetFlagHelpText},
        {"outputs", "--output", K::List, &S::outputs,
         "Bake only this output (repeatable: --output a --output b)"},
        {"node", "--node", K::Text, &S::node,
         "Bake this node's result instead of the outputs: a node id, or ID:OUTPUT for an output of a "
         "sub-graph node; {output} in -o is the node id"},
        {"region", "--region", K::Text, &S::region,
         "Bake only pixels x0,y0,x1,y1 (x0 <= x < x1, y0 <= y < y1) of the --size image, for "
         "texgraph assemble",
         BakeDims::Flat},
        {"bit_depth", "--bit-depth", K::Choice, &S::bit_depth,
         "8, 16, half or float (default: 8 for srgb outputs; 16 for linear outputs in PNG/TIFF, "
         "half in EXR)",
         BakeDims::Any, 0, 0,
         names(bit_depth_name, BitDepth::U8, BitDepth::U16, BitDepth::Half, BitDepth::Float)},
        {"profile", "--profile", K::Choice, &S::profile,
         "Export profile: unreal, unity, unity_hdrp, godot, gltf or blender. Writes the engine's set of "
         "files (packing, normal convention, colour spaces, bit depths, names), and for gltf and godot "
         "the material (NAME.gltf, NAME.tres); -o is then a folder (out/) or a pattern with {output}",
         BakeDims::Flat, 0, 0, profile_names()},
        {"glb", "--glb", K::Flag, &S::glb,
         "With --profile gltf: also write the material as a binary glTF (NAME.glb) beside NAME.gltf",
         BakeDims::Flat},
        {"preview_mesh",
         "--preview-mesh",
         K::Choice,
         &S::preview_mesh,
         "With --profile gltf: the mesh the glTF material is on, sphere (a UV sphere) or plane (default "
         "sphere)",
         BakeDims::Flat,
         0,
         0,
         {"sphere", "plane"}},
        {"materialx", "--materialx", K::Flag, &S::materialx,
         "With --profile: also write NAME.mtlx, a MaterialX 1.38 document (standard_surface and gltf_pbr) "
         "on the written textures",
         BakeDims::Flat},
        {"usd", "--usd", K::Flag, &S::usd,
         "With --profile: also write NAME.usda, a USD material (UsdPreviewSurface) on the written textures",
         BakeDims::Flat},
        {"mips", "--mips", K::Flag, &S::mips,
         "Write each output's mip pyramid: one tiled mipmapped file for .exr/.tif, the full "
         "chain for .dds, one file per level (name.mip0.png, ...) otherwise"},
        {"mip_filter", "--mip-filter", K::Choice, &S::mip_filter,
         "box, triangle, kaiser or lanczos3 (default box)", BakeDims::Any, 0, 0,
         names(mip_filter_name, MipFilter::Box, MipFilter::Triangle, MipFilter::Kaiser, MipFilter::Lanczos3)},
        {"mip_mode",
         "--mip-mode",
         K::Choice,
         &S::mip_mode,
         "filter (filter each level from the one above) or rebake (evaluate the graph at each "
         "level's size with the octaves it can carry) (default filter)",
         BakeDims::Any,
         0,
         0,
         {"filter", "rebake"}},
        {"wrap", "--wrap", K::Choice, &S::wrap,
         "Mip border rule: repeat, clamp or mirror (default repeat for tileable graphs, clamp "
         "otherwise)",
         BakeDims::Any, 0, 0, names(wrap_mode_name, WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror)},
        {"dds_format", "--dds-format", K::Choice, &S::dds_format,
         "For .dds outputs: rgba8, rgba8_srgb, rgba16f, r16, or block-compressed bc1, bc1_srgb, bc3, "
         "bc3_srgb, bc4 (one channel), bc5 (two: a normal map's x and y), bc7 or bc7_srgb (default: with "
         "--profile "
         "unreal, unity, unity_hdrp or godot the engine's block compression per map, else from the output's "
         "channels, colour space and bit depth, uncompressed)",
         BakeDims::Any, 0, 0, dds_format_names()},
        {"level_files", "--level-files", K::Flag, &S::level_files,
         "With --mips: one file per level, also for .exr/.tif"},
        {"tile_size", "--tile-size", K::Integer, &S::tile_size,
         "Unit of parallel work: about N^2 pixels, a strip of whole rows (results do not depend on it)",
         BakeDims::Any, 1, 4096},
        {"bounds", "--bounds", K::Bounds, &S::bounds,
         "3D bakes: the box x0,y0,z0,x1,y1,z1 to bake (default 0,0,0,1,1,1)", BakeDims::Volume},
        {"volume_format",
         "--volume-format",
         K::Choice,
         &S::volume_format,
         "3D bakes: vdb (OpenVDB grids), atlas (slices tiled in one image, with a .json sidecar) or "
         "stack (one image per slice, NAME.z0000.EXT); default: vdb for .vdb, else atlas",
         BakeDims::Volume,
         0,
         0,
         {"vdb", "atlas", "stack", "dds"}},
        {"vdb_tolerance", "--vdb-tolerance", K::Number, &S::vdb_tolerance,
         "VDB: voxels within this of 0 become inactive background (default 0)", BakeDims::Volume, 0, 0},
        {"vdb_compression", "--vdb-compression", K::Choice, &S::vdb_compression,
         "VDB: none, zip or blosc (default blosc)", BakeDims::Volume, 0, 0,
         names(vdb_compression_name, VdbCompression::None, VdbCompression::Zip, VdbCompression::Blosc)},
        {"vdb_half", "--vdb-half", K::Flag, &S::vdb_half, "VDB: store floats as 16-bit halves",
         BakeDims::Volume},
        {"slab_depth", "--slab-depth", K::Integer, &S::slab_depth,
         "3D bakes: z slices baked at a time (default: about 64 MiB of voxels; results do not "
         "depend on it)",
         BakeDims::Volume, 1, 65536},
        {"", "--threads", K::Integer, &S::threads, "Worker threads (default: all cores)", BakeDims::Any, 0,
         1024},
        {"", "-q,--quiet", K::Flag, &S::quiet, "No progress bar and no summary"},
        {"", "--report", K::Text, &S::report,
         "Write a JSON report of the bake (every file: path, bytes, format, size, channels, bit "
         "depth, colour space, contents), also when the bake fails"},
        {"", "--max-memory", K::Text, &S::max_memory,
         "Refuse bakes that need more memory than this: 512M, 4G, ... (default: half of this "
         "machine's memory)"},
    };
}

/// Whether setting `f` of `s` differs from its default.
bool given(const BakeField& f, const BakeSettings& s) {
    static const BakeSettings defaults;
    return std::visit([&](auto member) { return s.*member != defaults.*member; }, f.member);
}

}  // namespace

std::string shell_word(const std::string& s) {
    if (!s.empty() &&
        s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.,/=:+@%") ==
            std::string::npos)
        return s;
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

const std::vector<BakeField>& bake_fields() {
    static const std::vector<BakeField> fields = make_fields();
    return fields;
}

const BakeField* find_bake_field(std::string_view key) {
    for (const auto& f : bake_fields())
        if (*f.key && key == f.key) return &f;
    return nullptr;
}

std::string long_flag(const BakeField& f) {
    const std::string flag = f.flag;
    const size_t comma = flag.rfind(',');
    return comma == std::string::npos ? flag : flag.substr(comma + 1);
}

std::string first_given(const BakeSettings& s, BakeDims dims) {
    for (const auto& f : bake_fields())
        if (f.dims == dims && given(f, s)) return long_flag(f);
    return "";
}

std::string bake_command_line(const BakeSettings& s) {
    std::string line = "texgraph bake " + shell_word(s.graph) + " --size " + s.size;
    for (const auto& f : bake_fields()) {
        // The graph and --size lead, -o ends the line; how a bake runs is no part of it.
        if (!*f.key || f.kind == BakeFieldKind::Graph || f.member == BakeField::Member(&S::size) ||
            f.member == BakeField::Member(&S::output_path) || !given(f, s))
            continue;
        const std::string flag = " " + long_flag(f);
        std::visit(
            [&](auto member) {
                using T = std::decay_t<decltype(s.*member)>;
                if constexpr (std::is_same_v<T, bool>) {
                    line += flag;
                } else if constexpr (std::is_same_v<T, int>) {
                    line += flag + " " + std::to_string(s.*member);
                } else if constexpr (std::is_same_v<T, std::string>) {
                    line += flag + " " + shell_word(s.*member);
                } else {
                    for (const auto& v : s.*member) line += flag + " " + shell_word(v);
                }
            },
            f.member);
    }
    return line + " -o " + shell_word(s.output_path);
}

}  // namespace texgraph
