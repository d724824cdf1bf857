#include "graph/material.hpp"

namespace texgraph {

const std::vector<MaterialOutputInfo>& material_outputs() {
    static const std::vector<MaterialOutputInfo> kOutputs = {
        {"albedo", true, 8, false, 0.5f, "base colour (sRGB)"},
        {"normal", false, 8, true, 0.5f, "tangent-space normal, 0.5 * n + 0.5, OpenGL (+Y) unless it says"},
        {"roughness", false, 8, false, 0.5f, "perceptual roughness, 0 smooth to 1 rough"},
        {"metallic", false, 8, false, 0.0f, "metalness, 0 dielectric to 1 metal"},
        {"height", false, 16, false, 0.5f, "height (displacement, parallax), 0 low to 1 high"},
        {"ao", false, 8, false, 1.0f, "ambient occlusion, 0 occluded to 1 open"},
        {"emissive", true, 8, false, 0.0f, "emitted colour (sRGB)"},
    };
    return kOutputs;
}

const MaterialOutputInfo* material_output_info(std::string_view name) {
    for (const auto& m : material_outputs())
        if (m.name == name) return &m;
    return nullptr;
}

const char* normal_convention_name(NormalConvention c) {
    return c == NormalConvention::DirectX ? "directx" : "opengl";
}

const char* pack_channel_key(int channel) {
    static const char* kKeys[] = {"r", "g", "b", "a"};
    return channel >= 0 && channel < 4 ? kKeys[channel] : "?";
}

}  // namespace texgraph
