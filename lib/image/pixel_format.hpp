#pragma once
// Pixel formats: the bit depths texgraph writes and their names. No I/O: the graph, bake and
// command-line layers name depths without including the image writers.

#include <optional>
#include <string>

namespace texgraph {

/// A channel's storage: 8- or 16-bit unsigned integers (normalised), half or float.
enum class BitDepth { U8, U16, Half, Float };
/// "8", "16", "half", "float": the names --bit-depth and graph files use.
const char* bit_depth_name(BitDepth d);
/// The depth a name means ("8", "16", "half", "float"; "32" is float too), or nullopt.
std::optional<BitDepth> parse_bit_depth(const std::string& s);

}  // namespace texgraph
