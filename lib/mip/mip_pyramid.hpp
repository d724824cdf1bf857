#pragma once
// Mip pyramids: every level of a texture down to 1x1 (x1), in one contiguous block.
//
// Common principles:
// - Level 0 is the base; level k+1 halves each side of level k, rounding down and never
//   below 1 (as OpenImageIO and the graphics APIs do), so a W x H base has
//   1 + floor(log2(max(W, H))) levels. The levels lie one after the other in a single
//   allocation, level 0 first: 4/3 of the base for a square power-of-two image, 8/7 for a
//   cube volume.
// - Pixels are linear float, interleaved, row 0 at the top (as in Image and Volume). Data
//   that was sRGB-encoded is decoded before it reaches a pyramid (read_image does this), so
//   filtering happens in linear light and the writers re-encode.
// - Filters are separable. Level k+1 is made from level k: each destination texel is the
//   normalised weighted sum of source texels whose centres fall inside the filter's
//   support, scaled by the ratio of the two sizes (exactly 2, or a little more for odd
//   sizes, so odd sizes keep correct weights). `box` integrates the texel areas exactly.
// - Borders follow the texture's wrap mode: `repeat` (a tileable texture's coarse levels
//   still tile), `clamp` (edge texels extend) or `mirror` (reflection about the edge).
// - Results do not depend on the thread count.

#include <array>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "image/image.hpp"
#include "image/volume.hpp"

namespace texgraph {

enum class MipFilter { Box, Triangle, Kaiser, Lanczos3 };
const char* mip_filter_name(MipFilter f);  // "box", "triangle", "kaiser", "lanczos3"
std::optional<MipFilter> parse_mip_filter(const std::string& s);
/// The filter's radius in destination texels (box 0.5, triangle 1, kaiser 3, lanczos3 3).
double mip_filter_radius(MipFilter f);
/// The filter's unnormalised weight at x destination texels from the centre (|x| <= radius).
double mip_filter_weight(MipFilter f, double x);

enum class WrapMode { Repeat, Clamp, Mirror };
const char* wrap_mode_name(WrapMode w);  // "repeat", "clamp", "mirror"
std::optional<WrapMode> parse_wrap_mode(const std::string& s);
/// Index i of an axis of n texels, folded into [0, n) by the wrap mode.
int wrap_index(int i, int n, WrapMode w);

struct MipLevel {
    int width = 0, height = 0, depth = 1;
    size_t offset = 0;  // in floats from the start of the block
    size_t size = 0;    // floats in the level
};

struct MipOptions {
    MipFilter filter = MipFilter::Box;
    WrapMode wrap = WrapMode::Repeat;
    /// The channel that holds alpha, or -1 for none. Colour channels are premultiplied by
    /// it before filtering and divided by it after, so transparent texels do not bleed
    /// their colour into visible ones.
    int alpha_channel = -1;
    /// The colour channels are already multiplied by alpha (associated alpha, as OpenEXR
    /// stores it): they are filtered as they are, not premultiplied again.
    bool alpha_associated = false;
    /// Channels 0-2 hold a unit normal encoded as 0.5 * n + 0.5: each level is
    /// renormalised after filtering.
    bool normal_map = false;
    int threads = 0;  // 0: all cores
};

class MipPyramid {
public:
    MipPyramid() = default;
    /// The level layout of a width x height x depth texture with `channels` channels, with
    /// every level down to 1x1, or only the first `max_levels` when that is positive; the
    /// texels are not initialised. Throws std::invalid_argument for a size that is not
    /// positive.
    MipPyramid(int width, int height, int depth, int channels, int max_levels = 0);

    /// Number of levels of a width x height x depth texture.
    static int level_count(int width, int height, int depth = 1);
    /// Floats a pyramid of that size needs (all levels).
    static size_t total_floats(int width, int height, int depth, int channels);

    int levels() const { return static_cast<int>(m_levels.size()); }
    int channels() const { return m_channels; }
    bool is_3d() const { return !m_levels.empty() && m_levels[0].depth > 1; }
    const MipLevel& level(int k) const { return m_levels[static_cast<size_t>(k)]; }
    float* data(int k) { return m_data.get() + m_levels[static_cast<size_t>(k)].offset; }
    const float* data(int k) const { return m_data.get() + m_levels[static_cast<size_t>(k)].offset; }
    /// The whole block and its length in floats.
    const float* block() const { return m_data.get(); }
    size_t size() const { return m_size; }
    /// A copy of 2D level k as an Image.
    Image image(int k) const;

private:
    std::vector<MipLevel> m_levels;
    int m_channels = 0;
    size_t m_size = 0;
    std::unique_ptr<float[]> m_data;
};

/// The pyramid of a 2D image (level 0 is a copy of it).
MipPyramid build_mip_pyramid(const Image& base, const MipOptions& options);
/// The pyramid of a volume: each level halves width, height and depth.
MipPyramid build_mip_pyramid(const Volume& base, const MipOptions& options);

/// Fills levels 1.. of `pyramid` from its level 0 (already written by the caller).
void fill_mip_levels(MipPyramid& pyramid, const MipOptions& options);

/// Converts every level's colour channels (all but `alpha_channel`) between straight and
/// associated alpha: multiplied by alpha (`associate`), or divided by it (0 where alpha is 0).
/// Nothing happens for alpha_channel < 0.
void set_alpha_association(MipPyramid& pyramid, int alpha_channel, bool associate);

/// Level k+1 of a 2D pyramid made from level k while level k arrives band by band from the
/// top, for pyramids too large to hold (texgraph assemble --mips): only the source rows that
/// the vertical filter still needs are kept (the last few rows before each band, and the
/// first rows for the filters that wrap around the top or bottom). Every texel is computed by
/// the code fill_mip_levels() runs, from the same rows with the same weights, so the level is
/// bit for bit the one fill_mip_levels() makes from the whole of level k, for every filter
/// and wrap mode. Colour is filtered as given: options.alpha_channel must be -1 or
/// options.alpha_associated true. Normal maps are renormalised as fill_mip_levels() does.
class MipRowReducer {
public:
    /// The destination rows [j0, j1) of dw * channels floats each, row j0 first. False stops.
    using Sink = std::function<bool(int j0, int j1, const float* rows)>;

    /// For a sw x sh level of `channels` channels (can_stream() must hold, else
    /// std::invalid_argument).
    MipRowReducer(int sw, int sh, int channels, const MipOptions& options);
    ~MipRowReducer();
    MipRowReducer(const MipRowReducer&) = delete;
    MipRowReducer& operator=(const MipRowReducer&) = delete;

    /// Whether a sw x sh level is tall enough to be reduced by rows (at least four times the
    /// filter's vertical taps, and more than one row).
    static bool can_stream(int sw, int sh, MipFilter filter);
    /// The bytes a reducer holds for source bands of at most `band` rows.
    static size_t bytes(int sw, int sh, int channels, int band, MipFilter filter);

    int width() const;   // of the destination level
    int height() const;  // of the destination level

    /// Source rows [y0, y1) (y0 is the end of the previous push, 0 at first), y1 - y0 rows of
    /// sw * channels floats. The destination rows they complete go to `sink`, in increasing
    /// order; the rows whose filter wraps around the top or bottom edge wait for finish().
    /// False when the sink returned false.
    bool push(int y0, int y1, const float* rows, const Sink& sink);
    /// After the last source row: the rows that waited. False when the sink returned false.
    bool finish(const Sink& sink);

private:
    struct Impl;
    std::unique_ptr<Impl> m;
};

}  // namespace texgraph
