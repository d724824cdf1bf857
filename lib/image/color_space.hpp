#pragma once
// The sRGB transfer function (IEC 61966-2-1), exact piecewise form.

namespace texgraph {

/// Linear [0, 1] -> sRGB-encoded [0, 1]. Values outside [0, 1] are clamped first.
float srgb_encode(float linear);
/// sRGB-encoded [0, 1] -> linear [0, 1]. Values outside [0, 1] are clamped first.
float srgb_decode(float encoded);

}  // namespace texgraph
