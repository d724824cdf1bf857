#include "image/color_space.hpp"

#include <algorithm>
#include <cmath>

namespace texgraph {

float srgb_encode(float linear) {
    const float x = std::clamp(linear, 0.0f, 1.0f);
    if (!(x > 0.0031308f)) return x != x ? 0.0f : 12.92f * x;
    if (x >= 1.0f) return 1.0f;  // exact white, whatever pow's rounding
    return std::min(1.0f, 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f);
}

float srgb_decode(float encoded) {
    const float x = std::clamp(encoded, 0.0f, 1.0f);
    if (!(x > 0.04045f)) return x != x ? 0.0f : x / 12.92f;
    if (x >= 1.0f) return 1.0f;
    return std::min(1.0f, std::pow((x + 0.055f) / 1.055f, 2.4f));
}

}  // namespace texgraph
