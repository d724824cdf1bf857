#include "raster/sampler.hpp"

#include <algorithm>
#include <cmath>

namespace texgraph {

const char* texture_filter_name(TextureFilter f) {
    switch (f) {
        case TextureFilter::Nearest:
            return "nearest";
        case TextureFilter::Bilinear:
            return "bilinear";
        case TextureFilter::Trilinear:
            return "trilinear";
    }
    return "?";
}

std::optional<TextureFilter> parse_texture_filter(const std::string& s) {
    if (s == "nearest") return TextureFilter::Nearest;
    if (s == "bilinear") return TextureFilter::Bilinear;
    if (s == "trilinear") return TextureFilter::Trilinear;
    return std::nullopt;
}

Texture::Texture(const Image& image, WrapMode wrap, int threads) : m_wrap(wrap) {
    const int w = image.width(), h = image.height(), c = image.channels();
    m_pyramid = MipPyramid(w, h, 1, 4);
    float* dst = m_pyramid.data(0);
    const float* src = image.data();
    for (size_t i = 0, n = static_cast<size_t>(w) * h; i < n; ++i, src += c, dst += 4) {
        if (c <= 2) {
            dst[0] = dst[1] = dst[2] = src[0];
            dst[3] = c == 2 ? src[1] : 1.0f;
        } else {
            dst[0] = src[0];
            dst[1] = src[1];
            dst[2] = src[2];
            dst[3] = c >= 4 ? src[3] : 1.0f;
        }
    }
    MipOptions mo;
    mo.filter = MipFilter::Box;
    mo.wrap = wrap;
    mo.threads = threads;
    fill_mip_levels(m_pyramid, mo);
}

glm::vec4 Texture::texel(int level, int i, int j) const {
    const MipLevel& l = m_pyramid.level(level);
    i = wrap_index(i, l.width, m_wrap);
    j = wrap_index(j, l.height, m_wrap);
    const float* p = m_pyramid.data(level) + (static_cast<size_t>(j) * l.width + i) * 4;
    return {p[0], p[1], p[2], p[3]};
}

namespace {
// a + (b - a) * t: exactly a where a == b, so a constant texture samples to its value.
glm::vec4 lerp(const glm::vec4& a, const glm::vec4& b, float t) { return a + (b - a) * t; }

// Texel index from a continuous texel coordinate, safe for huge or non-finite uv (a
// repeat texture at uv = 1e12 still gives a texel).
int floor_index(float x) {
    if (!(x > -1e9f)) return -1000000000;
    if (!(x < 1e9f)) return 1000000000;
    return static_cast<int>(std::floor(x));
}
}  // namespace

glm::vec4 Texture::nearest(int level, glm::vec2 uv) const {
    const MipLevel& l = m_pyramid.level(level);
    return texel(level, floor_index(uv.x * l.width), floor_index(uv.y * l.height));
}

glm::vec4 Texture::bilinear(int level, glm::vec2 uv) const {
    const MipLevel& l = m_pyramid.level(level);
    const float x = uv.x * l.width - 0.5f, y = uv.y * l.height - 0.5f;
    const int i = floor_index(x), j = floor_index(y);
    const float fx = std::isfinite(x) ? x - std::floor(x) : 0.0f,
                fy = std::isfinite(y) ? y - std::floor(y) : 0.0f;
    if (i >= 0 && j >= 0 && i + 1 < l.width && j + 1 < l.height) {
        // Inside the level every wrap mode is the identity: read the 2 x 2 block directly.
        const float* p = m_pyramid.data(level) + (static_cast<size_t>(j) * l.width + i) * 4;
        const float* q = p + static_cast<size_t>(l.width) * 4;
        const glm::vec4 a(p[0], p[1], p[2], p[3]), b(p[4], p[5], p[6], p[7]);
        const glm::vec4 c(q[0], q[1], q[2], q[3]), d(q[4], q[5], q[6], q[7]);
        return lerp(lerp(a, b, fx), lerp(c, d, fx), fy);
    }
    const glm::vec4 a = texel(level, i, j), b = texel(level, i + 1, j);
    const glm::vec4 c = texel(level, i, j + 1), d = texel(level, i + 1, j + 1);
    return lerp(lerp(a, b, fx), lerp(c, d, fx), fy);
}

float Texture::lod(glm::vec2 duv_dx, glm::vec2 duv_dy) const {
    const glm::vec2 size(static_cast<float>(width()), static_cast<float>(height()));
    const float rho = std::max(glm::length(duv_dx * size), glm::length(duv_dy * size));
    return std::log2(rho);
}

glm::vec4 Texture::sample_lod(glm::vec2 uv, float lambda, TextureFilter filter) const {
    if (!(lambda > 0.0f)) return bilinear(0, uv);  // magnification (or no derivative)
    const float top = static_cast<float>(levels() - 1);
    lambda = std::min(lambda, top);
    if (filter == TextureFilter::Bilinear) return bilinear(static_cast<int>(std::lround(lambda)), uv);
    const int l0 = static_cast<int>(std::floor(lambda));
    const float f = lambda - static_cast<float>(l0);
    if (l0 >= levels() - 1) return bilinear(levels() - 1, uv);
    return lerp(bilinear(l0, uv), bilinear(l0 + 1, uv), f);
}

glm::vec4 Texture::sample(glm::vec2 uv, glm::vec2 duv_dx, glm::vec2 duv_dy, TextureFilter filter,
                          int max_anisotropy) const {
    if (filter == TextureFilter::Nearest) return nearest(0, uv);
    if (max_anisotropy <= 1) return sample_lod(uv, lod(duv_dx, duv_dy), filter);
    const glm::vec2 size(static_cast<float>(width()), static_cast<float>(height()));
    const float lx = glm::length(duv_dx * size), ly = glm::length(duv_dy * size);
    const float pmax = std::max(lx, ly), pmin = std::min(lx, ly);
    if (!(pmax > 0.0f) || !std::isfinite(pmax)) return sample_lod(uv, lod(duv_dx, duv_dy), filter);
    const float ratio = pmin > 0.0f ? pmax / pmin : static_cast<float>(max_anisotropy);
    const int n = std::clamp(static_cast<int>(std::ceil(ratio)), 1, max_anisotropy);
    const float lambda = std::log2(pmax / static_cast<float>(n));
    const glm::vec2 axis = lx >= ly ? duv_dx : duv_dy;
    glm::vec4 sum(0.0f);
    for (int k = 0; k < n; ++k) {
        // Sample centres at -1/2 + (k + 1/2) / n of the axis: evenly over the footprint.
        const float t = (static_cast<float>(k) + 0.5f) / static_cast<float>(n) - 0.5f;
        sum += sample_lod(uv + axis * t, lambda, filter);
    }
    return sum / static_cast<float>(n);
}

}  // namespace texgraph
