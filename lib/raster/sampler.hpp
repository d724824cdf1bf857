#pragma once
// Texture sampling for the rasterizer: wrap modes, bilinear magnification and mip-mapped
// minification with the level of detail from screen-space derivatives.
//
// Conventions: uv in image space ((0, 0) the top-left corner, v downward). Texel (i, j) of
// a W x H level has its centre at ((i + 1/2) / W, (j + 1/2) / H). Every texture holds 4
// channels (RGBA; a grey image is spread to RGB with alpha 1).
//
// Level of detail (OpenGL 4.6, section 8.14): with the derivatives of (u, v) over a 2 x 2
// pixel quad, in texels of level 0,
//   rho = max(|d(uW, vH)/dx|, |d(uW, vH)/dy|),  lambda = log2(rho).
// lambda <= 0 is magnification, always filtered within level 0.
//   nearest:   the nearest texel of level 0 (no mip-mapping: the aliased reference);
//   bilinear:  bilinear within the level nearest to lambda (GL_LINEAR_MIPMAP_NEAREST);
//   trilinear: bilinear in levels floor(lambda) and floor(lambda) + 1, blended by the
//              fraction of lambda (GL_LINEAR_MIPMAP_LINEAR).
// Anisotropic filtering (an option on top of bilinear or trilinear, as
// EXT_texture_filter_anisotropic): with the longer derivative P_max and the shorter P_min
// (lengths in texels), N = min(ceil(P_max / P_min), max_anisotropy) samples are taken along
// P_max at lambda = log2(P_max / N), evenly spaced over the footprint and averaged. With
// max_anisotropy 1 it is the isotropic filter.

#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "image/image.hpp"
#include "mip/mip_pyramid.hpp"

namespace texgraph {

enum class TextureFilter { Nearest, Bilinear, Trilinear };
const char* texture_filter_name(TextureFilter f);  // "nearest", "bilinear", "trilinear"
std::optional<TextureFilter> parse_texture_filter(const std::string& s);

class Texture {
public:
    Texture() = default;
    /// The pyramid (box filter, borders by `wrap`) of `image` (1 to 4 channels) in RGBA.
    Texture(const Image& image, WrapMode wrap, int threads = 0);

    bool empty() const { return m_pyramid.levels() == 0; }
    int width() const { return m_pyramid.level(0).width; }
    int height() const { return m_pyramid.level(0).height; }
    int levels() const { return m_pyramid.levels(); }
    WrapMode wrap() const { return m_wrap; }
    const MipPyramid& pyramid() const { return m_pyramid; }

    /// The texel (i, j) of `level`, with i and j folded by the wrap mode.
    glm::vec4 texel(int level, int i, int j) const;
    glm::vec4 nearest(int level, glm::vec2 uv) const;
    glm::vec4 bilinear(int level, glm::vec2 uv) const;
    /// The lecture's lambda from the quad's derivatives of uv along screen x and y.
    float lod(glm::vec2 duv_dx, glm::vec2 duv_dy) const;
    /// A filtered sample at uv (see the header comment).
    glm::vec4 sample(glm::vec2 uv, glm::vec2 duv_dx, glm::vec2 duv_dy, TextureFilter filter,
                     int max_anisotropy = 1) const;

private:
    glm::vec4 sample_lod(glm::vec2 uv, float lambda, TextureFilter filter) const;
    MipPyramid m_pyramid;
    WrapMode m_wrap = WrapMode::Repeat;
};

}  // namespace texgraph
