#include "image/pixel_format.hpp"

namespace texgraph {

const char* bit_depth_name(BitDepth d) {
    switch (d) {
        case BitDepth::U8:
            return "8";
        case BitDepth::U16:
            return "16";
        case BitDepth::Half:
            return "half";
        case BitDepth::Float:
            return "float";
    }
    return "?";
}

std::optional<BitDepth> parse_bit_depth(const std::string& s) {
    if (s == "8") return BitDepth::U8;
    if (s == "16") return BitDepth::U16;
    if (s == "half") return BitDepth::Half;
    if (s == "float" || s == "32") return BitDepth::Float;
    return std::nullopt;
}

}  // namespace texgraph
