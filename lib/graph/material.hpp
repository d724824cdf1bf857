#pragma once
// Materials: a graph's outputs read as a material (albedo, normal, roughness, metallic,
// height, ao, emissive, any others), and packed images whose channels come from several
// outputs (the graph's top-level "pack").
//
// The names below are the material outputs texgraph knows; an output with one of them
// gets that name's defaults (colour space, preferred bit depth, normal-map treatment)
// unless its entry in "outputs" says otherwise. Other names keep the generic defaults
// (srgb for colours, linear for floats, the format's default depth).

#include <string>
#include <string_view>
#include <vector>

#include "graph/diagnostics.hpp"

namespace texgraph {

/// What texgraph knows about a material output name.
struct MaterialOutputInfo {
    std::string_view name;
    bool srgb = false;         // default colour space: srgb (albedo, emissive) or linear
    int preferred_bits = 8;    // default integer depth: 16 for height, 8 for the rest
    bool normal_map = false;   // channels hold 0.5 * n + 0.5 (mips renormalise them)
    float default_value = 0;   // what a profile puts in a packed channel when it is missing
    std::string_view meaning;  // for docs and notes
};

/// The known material output names, in the order the docs list them.
const std::vector<MaterialOutputInfo>& material_outputs();
/// The entry for `name`, or null when it is not a known material output.
const MaterialOutputInfo* material_output_info(std::string_view name);

/// Which way a normal map's green channel points.
enum class NormalConvention { OpenGl, DirectX };
const char* normal_convention_name(NormalConvention c);  // "opengl", "directx"

/// One channel of a packed image: a float output (or one component of a colour output),
/// or a constant, optionally inverted (1 - v).
struct PackChannel {
    int output = -1;     // index into Program::outputs(); -1: the constant
    int component = 0;   // of a colour output (0 r, 1 g, 2 b); 0 for a float output
    float constant = 0;  // when output < 0
    bool invert = false;
};

/// An image whose channels are packed from outputs: `"pack": {"orm": {"r": "ao", ...}}`.
/// 3 channels (RGB), or 4 when the map names "a". Written linear.
struct PackedImage {
    std::string name;
    SourceLoc loc;
    std::vector<PackChannel> channels;
};

/// "r", "g", "b", "a" for channel 0..3.
const char* pack_channel_key(int channel);

}  // namespace texgraph
