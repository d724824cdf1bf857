#pragma once
// Luminance of a linear colour: Rec. 709 weights (those of sRGB's primaries), the one
// definition the node families use (luminance, channel, bombing stamps, image channels).

namespace texgraph {

/// 0.2126 r + 0.7152 g + 0.0722 b, evaluated in that order (bakes depend on its bits).
inline float luminance(float r, float g, float b) { return 0.2126f * r + 0.7152f * g + 0.0722f * b; }

}  // namespace texgraph
