#pragma once
// The sizes and regions of bakes as text: `--size`, `--region`, the `texgraph:size` and
// `texgraph:region` metadata of region files, and batch manifests all read and write them
// here, so that every reader accepts exactly what every writer writes.

#include <array>
#include <string>
#include <vector>

namespace texgraph {

/// The largest side of a bake, in pixels or voxels.
inline constexpr int kMaxSide = 65536;

/// The sides of "N", "WxH" or "WxHxD": 1 to 3 sides of decimal digits only, each in
/// [1, kMaxSide]. Empty when the text is anything else.
std::vector<int> parse_sides(const std::string& text);

/// "x0,y0,x1,y1": pixels [x0, x1) x [y0, y1) of a w x h image, non-empty and inside it.
bool parse_region(const std::string& text, int w, int h, std::array<int, 4>& out);

/// The text parse_region() reads: "x0,y0,x1,y1".
std::string region_text(const std::array<int, 4>& region);

}  // namespace texgraph
