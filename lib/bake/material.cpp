#include "bake/material.hpp"

#include <algorithm>
#include <cctype>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "mip/mip_io.hpp"

namespace texgraph {

namespace {

int output_index(const Program& program, const ProgramOutput& output) {
    return static_cast<int>(&output - program.outputs().data());
}

std::optional<BitDepth> bits_depth(int bits) { return bits == 16 ? BitDepth::U16 : BitDepth::U8; }

}  // namespace

const ProgramOutput* find_material_output(const Program& program, std::string_view role) {
    if (const ProgramOutput* o = program.output(role)) return o;
    if (role != "albedo") return nullptr;
    for (const char* alias : {"basecolor", "base_color"})
        if (const ProgramOutput* o = program.output(alias)) return o;
    return nullptr;
}

MaterialImage output_image(const Program& program, const ProgramOutput& output) {
    MaterialImage img;
    img.name = output.name;
    img.output = &output;
    const int index = output_index(program, output);
    for (int c = 0; c < channel_count(output.type); ++c) img.channels.push_back({index, c, 0.0f, false});
    img.srgb = output.color_space == ColorSpace::Srgb;
    img.depth = output.bit_depth;
    if (const MaterialOutputInfo* m = material_output_info(output.name))
        img.preferred_depth = bits_depth(m->preferred_bits);
    img.normal_map = output.normal_map;
    img.normal_convention = output.normal_convention;
    return img;
}

MaterialImage pack_image(const Program&, const PackedImage& pack) {
    MaterialImage img;
    img.name = pack.name;
    img.channels = pack.channels;
    img.preferred_depth = BitDepth::U8;
    return img;
}

std::vector<int> image_sources(const MaterialImage& image) {
    std::vector<int> sources;
    for (const auto& c : image.channels)
        if (c.output >= 0) sources.push_back(c.output);
    std::sort(sources.begin(), sources.end());
    sources.erase(std::unique(sources.begin(), sources.end()), sources.end());
    return sources;
}

BitDepth resolve_depth(const MaterialImage& image, const FormatInfo& format, std::optional<BitDepth> flag) {
    if (flag) return *flag;
    if (image.depth) return *image.depth;
    if (image.preferred_depth && format.supports(*image.preferred_depth)) return *image.preferred_depth;
    return format.default_depth(image.srgb);
}

void assemble_image(const MaterialImage& image, const std::vector<ImageView>& outputs, int width, int height,
                    Image& dst) {
    const int nc = static_cast<int>(image.channels.size());
    if (dst.width() != width || dst.height() != height || dst.channels() != nc)
        dst = Image::uninitialized(width, height, nc);
    const size_t pixels = static_cast<size_t>(width) * height;
    float* out = dst.data();
    for (int c = 0; c < nc; ++c) {
        const PackChannel& ch = image.channels[static_cast<size_t>(c)];
        // The green flip turns the encoded y of the normal around: g' = 1 - g.
        const bool invert = ch.invert != (image.flip_green && c == 1);
        if (ch.output < 0) {
            const float v = invert ? 1.0f - ch.constant : ch.constant;
            for (size_t i = 0; i < pixels; ++i) out[i * nc + c] = v;
            continue;
        }
        const ImageView& src = outputs.at(static_cast<size_t>(ch.output));
        if (src.width != width || src.height != height || ch.component >= src.channels)
            throw std::invalid_argument("assemble_image: output " + std::to_string(ch.output) +
                                        " is not baked at the image's size");
        const int sc = src.channels;
        const float* in = src.data + ch.component;
        if (invert)
            for (size_t i = 0; i < pixels; ++i) out[i * nc + c] = 1.0f - in[i * sc];
        else
            for (size_t i = 0; i < pixels; ++i) out[i * nc + c] = in[i * sc];
    }
}

const char* profile_name(ExportProfile p) {
    switch (p) {
        case ExportProfile::Unreal:
            return "unreal";
        case ExportProfile::Unity:
            return "unity";
        case ExportProfile::UnityHdrp:
            return "unity_hdrp";
        case ExportProfile::Godot:
            return "godot";
        case ExportProfile::Gltf:
            return "gltf";
        case ExportProfile::Blender:
            return "blender";
    }
    return "?";
}

const std::vector<ExportProfile>& all_profiles() {
    static const std::vector<ExportProfile> kAll = {ExportProfile::Unreal,    ExportProfile::Unity,
                                                    ExportProfile::UnityHdrp, ExportProfile::Godot,
                                                    ExportProfile::Gltf,      ExportProfile::Blender};
    return kAll;
}

std::optional<ExportProfile> parse_profile(const std::string& s) {
    for (ExportProfile p : all_profiles())
        if (s == profile_name(p)) return p;
    return std::nullopt;
}

NormalConvention profile_normal_convention(ExportProfile p) {
    return p == ExportProfile::Unreal ? NormalConvention::DirectX : NormalConvention::OpenGl;
}

const char* profile_engine_name(ExportProfile p) {
    switch (p) {
        case ExportProfile::Unreal:
            return "Unreal";
        case ExportProfile::Unity:
            return "Unity";
        case ExportProfile::UnityHdrp:
            return "Unity HDRP";
        case ExportProfile::Godot:
            return "Godot";
        case ExportProfile::Gltf:
            return "glTF";
        case ExportProfile::Blender:
            return "Blender";
    }
    return "?";
}

bool profile_imports_mip_chain(ExportProfile p) {
    return p != ExportProfile::Gltf && p != ExportProfile::Blender;
}

namespace {

/// One channel of a profile's packed map: an output (inverted or not), and the value it
/// takes when the graph has no such output.
struct ChannelSpec {
    const char* output;
    bool invert = false;
    float missing = 0.0f;
};

/// One file of a profile: a single output (`single`), or channels packed from several.
struct MapSpec {
    const char* stem;  // {name} is the material's name
    const char* single = nullptr;
    std::vector<ChannelSpec> channels;
    bool srgb = false;
    int bits = 8;
};

/// The defaults of a missing packed channel come from the material names' table.
ChannelSpec channel(const char* output, bool invert = false) {
    const MaterialOutputInfo* m = material_output_info(output);
    return {output, invert, m ? m->default_value : 0.0f};
}

std::vector<MapSpec> profile_maps(ExportProfile p) {
    switch (p) {
        case ExportProfile::Unreal:
            return {{"T_{name}_BC", "albedo", {}, true, 8},
                    {"T_{name}_N", "normal", {}, false, 8},
                    {"T_{name}_ORM",
                     nullptr,
                     {channel("ao"), channel("roughness"), channel("metallic")},
                     false,
                     8},
                    {"T_{name}_E", "emissive", {}, true, 8},
                    {"T_{name}_H", "height", {}, false, 16}};
        case ExportProfile::Unity:
            return {
                {"{name}_Albedo", "albedo", {}, true, 8},
                {"{name}_Normal", "normal", {}, false, 8},
                {"{name}_MetallicSmoothness",
                 nullptr,
                 {channel("metallic"), channel("metallic"), channel("metallic"), channel("roughness", true)},
                 false,
                 8},
                {"{name}_Occlusion", "ao", {}, false, 8},
                {"{name}_Height", "height", {}, false, 16},
                {"{name}_Emission", "emissive", {}, true, 8}};
        case ExportProfile::UnityHdrp:
            return {{"{name}_BaseColor", "albedo", {}, true, 8},
                    {"{name}_Normal", "normal", {}, false, 8},
                    {"{name}_MaskMap",
                     nullptr,
                     {channel("metallic"),
                      channel("ao"),
                      {"detail_mask", false, 1.0f},
                      channel("roughness", true)},
                     false,
                     8},
                    {"{name}_Height", "height", {}, false, 16},
                    {"{name}_Emission", "emissive", {}, true, 8}};
        case ExportProfile::Godot:
            return {
                {"{name}_albedo", "albedo", {}, true, 8},
                {"{name}_normal", "normal", {}, false, 8},
                {"{name}_orm", nullptr, {channel("ao"), channel("roughness"), channel("metallic")}, false, 8},
                {"{name}_height", "height", {}, false, 16},
                {"{name}_emission", "emissive", {}, true, 8}};
        case ExportProfile::Gltf:
            return {{"{name}_baseColor", "albedo", {}, true, 8},
                    {"{name}_normal", "normal", {}, false, 8},
                    {"{name}_occlusionRoughnessMetallic",
                     nullptr,
                     {channel("ao"), channel("roughness"), channel("metallic")},
                     false,
                     8},
                    {"{name}_emissive", "emissive", {}, true, 8}};
        case ExportProfile::Blender:
            return {{"{name}_base_color", "albedo", {}, true, 8},
                    {"{name}_roughness", "roughness", {}, false, 8},
                    {"{name}_metallic", "metallic", {}, false, 8},
                    {"{name}_normal", "normal", {}, false, 8},
                    {"{name}_height", "height", {}, false, 16},
                    {"{name}_ao", "ao", {}, false, 8},
                    {"{name}_emission", "emissive", {}, true, 8}};
    }
    return {};
}

/// The Node Wrangler socket (Principled texture setup, Ctrl+Shift+T) that one of the words of
/// `name` is a default tag of, and the word, or nothing. Node Wrangler drops digits, splits
/// names at '_', '.', '-', '#' and lower-to-upper case changes, lowercases the words, and gives
/// each socket the first file with one of its tags among them: a material name holding a tag
/// gives every file of the set that socket's tag (docs/engines/blender.md).
std::optional<std::pair<std::string, std::string>> node_wrangler_tag(const std::string& name) {
    static const std::vector<std::pair<const char*, const char*>> kTags = {
        {"Displacement", "displacement displace disp dsp height heightmap"},
        {"Base Color", "diffuse diff albedo base col color basecolor"},
        {"Metallic", "metallic metalness metal mtl"},
        {"Specular", "specularity specular spec spc"},
        {"Roughness", "roughness rough rgh gloss glossy glossiness"},
        {"Bump", "bump bmp"},
        {"Normal", "normal nor nrm nrml norm"},
        {"Transmission", "transmission transparency"},
        {"Emission", "emission emissive emit"},
        {"Alpha", "alpha opacity"},
        {"Ambient Occlusion", "ao ambient occlusion"}};
    std::vector<std::string> words(1);
    for (size_t i = 0; i < name.size(); ++i) {
        const unsigned char c = static_cast<unsigned char>(name[i]);
        if (std::isdigit(c)) continue;
        const bool split = c == '_' || c == '.' || c == '-' || c == '#' || c == ' ';
        const bool camel = i > 0 && std::isupper(c) && std::islower(static_cast<unsigned char>(name[i - 1]));
        if ((split || camel) && !words.back().empty()) words.emplace_back();
        if (!split) words.back() += static_cast<char>(std::tolower(c));
    }
    for (const auto& [socket, tags] : kTags) {
        std::istringstream in(tags);
        for (std::string tag; in >> tag;)
            if (std::find(words.begin(), words.end(), tag) != words.end()) return std::make_pair(socket, tag);
    }
    return std::nullopt;
}

}  // namespace

std::string format_constant(float v) {
    std::string s = std::to_string(v);
    s.erase(s.find_last_not_of('0') + 1);
    if (!s.empty() && s.back() == '.') s.pop_back();
    return s;
}

DdsFormat profile_dds_format(ExportProfile p, const MaterialImage& image, BitDepth depth) {
    const int nc = static_cast<int>(image.channels.size());
    const DdsFormat plain = default_dds_format(nc, image.srgb, depth);
    if (p == ExportProfile::Gltf || p == ExportProfile::Blender) return plain;
    if (depth == BitDepth::Half || depth == BitDepth::Float) return plain;
    if (nc == 1) return depth == BitDepth::U16 ? DdsFormat::R16 : DdsFormat::Bc4;
    if (image.normal_map) return DdsFormat::Bc5;
    return image.srgb ? DdsFormat::Bc7Srgb : DdsFormat::Bc7;
}

ProfilePlan plan_profile(ExportProfile profile, const Program& program, const std::string& name) {
    ProfilePlan plan;
    const NormalConvention convention = profile_normal_convention(profile);
    std::vector<bool> consumed(program.outputs().size(), false);
    for (const MapSpec& spec : profile_maps(profile)) {
        MaterialImage img;
        img.name = std::string(spec.stem);
        img.name.replace(img.name.find("{name}"), 6, name);
        img.srgb = spec.srgb;
        // The profile's depth is a preference (a Targa gets 8-bit heights); the graph's own
        // "bit_depth" for an output is a requirement.
        img.preferred_depth = bits_depth(spec.bits);
        if (spec.single) {
            const ProgramOutput* o = program.output(spec.single);
            if (!o) continue;
            consumed[static_cast<size_t>(output_index(program, *o))] = true;
            const MaterialImage own = output_image(program, *o);
            img.output = o;
            img.channels = own.channels;
            img.depth = own.depth;
            img.normal_map = o->normal_map;
            if (img.normal_map) {
                img.normal_convention = convention;
                img.flip_green = o->normal_convention != convention;
                if (img.flip_green) img.output = nullptr;  // assembled, with the flip
            }
            plan.images.push_back(std::move(img));
            continue;
        }
        bool any = false;
        std::vector<std::string> missing;
        for (size_t c = 0; c < spec.channels.size(); ++c) {
            const ChannelSpec& cs = spec.channels[c];
            PackChannel ch;
            ch.invert = cs.invert;
            const ProgramOutput* o = program.output(cs.output);
            if (!o) {
                ch.constant = cs.missing;
                if (material_output_info(cs.output))
                    missing.push_back(std::string(pack_channel_key(static_cast<int>(c))) + " = " +
                                      format_constant(cs.invert ? 1 - cs.missing : cs.missing) + " (no '" +
                                      cs.output + "' output)");
            } else if (o->type == ValueType::Color) {
                plan.errors.push_back("--profile " + std::string(profile_name(profile)) + ": output '" +
                                      o->name + "' is a colour, and " + img.name + " packs it into channel " +
                                      pack_channel_key(static_cast<int>(c)) +
                                      ": make it a float (a 'luminance' node)");
                continue;
            } else {
                ch.output = output_index(program, *o);
                consumed[static_cast<size_t>(ch.output)] = true;
                any = true;
            }
            img.channels.push_back(ch);
        }
        if (!any) continue;
        for (const auto& m : missing) plan.notes.push_back(img.name + ": " + m);
        plan.images.push_back(std::move(img));
    }
    for (const ProgramOutput& o : program.outputs()) {
        if (consumed[static_cast<size_t>(output_index(program, o))]) continue;
        MaterialImage img = output_image(program, o);
        img.name = name + "_" + o.name;
        plan.images.push_back(std::move(img));
    }
    for (const PackedImage& p : program.packs())
        plan.notes.push_back("the graph's packed image '" + p.name + "' is not written: --profile " +
                             profile_name(profile) + " packs its own maps");
    if (profile == ExportProfile::Blender)
        if (const auto tag = node_wrangler_tag(name))
            plan.notes.push_back("the name '" + name + "' holds '" + tag->second +
                                 "', a Node Wrangler tag for " + tag->first +
                                 " maps: its Principled texture setup would take one of these files for " +
                                 tag->first + " whatever it holds (--name without such words avoids it)");
    return plan;
}

}  // namespace texgraph
