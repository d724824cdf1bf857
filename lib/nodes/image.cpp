// Image family: textures stored in files, sampled at the point being evaluated. The files
// are read once, when the graph compiles; a node that cannot read its file is a located
// error, never a crash.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "image/color_space.hpp"
#include "image/image_io.hpp"
#include "nodes/luminance.hpp"
#include "nodes/nodes.hpp"
#include "volume/volume_file.hpp"

namespace texgraph {

namespace {

/// The node's `path`, relative paths taken from the graph file's folder.
std::filesystem::path resolved_path(const NodeArgs& a) {
    std::filesystem::path path(a.string("path"));
    if (path.is_relative() && !a.base_dir.empty()) path = std::filesystem::path(a.base_dir) / path;
    return path;
}

/// Trilinear sampling of a dense volume. Voxel centres sit at integer positions of the
/// continuous index f = (p - origin) / step; outside the volume, `repeat` wraps around its
/// box and clamp holds the edge voxels.
class VolumeNode final : public NodeImpl {
public:
    VolumeNode(std::shared_ptr<const SampledVolume> volume, bool repeat)
        : m_volume(std::move(volume)), m_repeat(repeat) {
        for (int a = 0; a < 3; ++a) {
            m_origin[a] = static_cast<float>(m_volume->origin[a]);
            m_inv_step[a] = static_cast<float>(1.0 / m_volume->step[a]);
        }
        m_n[0] = m_volume->voxels.width();
        m_n[1] = m_volume->voxels.height();
        m_n[2] = m_volume->voxels.depth();
    }

    void eval(EvalContext&, const Block& b, const Value& out) const override {
        const Volume& v = m_volume->voxels;
        const int nc = v.channels();
        const float* coords[3] = {b.x, b.y, b.z};
        for (size_t i = 0; i < b.n; ++i) {
            int lo[3], hi[3];
            float t[3];
            for (int a = 0; a < 3; ++a) {
                float f = (coords[a][i] - m_origin[a]) * m_inv_step[a];
                // Keeps the integer conversion defined for NaN and far-away points.
                f = std::isfinite(f) ? std::clamp(f, -1e9f, 1e9f) : 0.0f;
                const float fl = std::floor(f);
                t[a] = f - fl;
                const long long i0 = static_cast<long long>(fl);
                lo[a] = wrap(i0, m_n[a]);
                hi[a] = wrap(i0 + 1, m_n[a]);
            }
            for (int c = 0; c < nc; ++c) {
                auto at = [&](int x, int y, int z) { return v.voxel(x, y, z)[c]; };
                const float c00 = lerp(at(lo[0], lo[1], lo[2]), at(hi[0], lo[1], lo[2]), t[0]);
                const float c10 = lerp(at(lo[0], hi[1], lo[2]), at(hi[0], hi[1], lo[2]), t[0]);
                const float c01 = lerp(at(lo[0], lo[1], hi[2]), at(hi[0], lo[1], hi[2]), t[0]);
                const float c11 = lerp(at(lo[0], hi[1], hi[2]), at(hi[0], hi[1], hi[2]), t[0]);
                out.mutable_plane(c)[i] = lerp(lerp(c00, c10, t[1]), lerp(c01, c11, t[1]), t[2]);
            }
        }
    }

private:
    static float lerp(float a, float b, float t) { return a + (b - a) * t; }
    int wrap(long long i, int n) const {
        if (m_repeat) {
            const long long m = i % n;
            return static_cast<int>(m < 0 ? m + n : m);
        }
        return static_cast<int>(std::clamp<long long>(i, 0, n - 1));
    }

    std::shared_ptr<const SampledVolume> m_volume;
    bool m_repeat;
    float m_origin[3];
    float m_inv_step[3];
    int m_n[3];
};

std::shared_ptr<const SampledVolume> loaded_volume(const NodeArgs& a) {
    return std::static_pointer_cast<const SampledVolume>(a.resource);
}

/// The most memory one image file may take as floats, all its channels (256 MiB: 4096^2
/// RGBA, 8192^2 greyscale). Larger files are refused from their header.
constexpr size_t kMaxImageBytes = size_t{256} << 20;

/// The pixels an image node samples: its channel selection, decoded to linear, interleaved
/// (1 or 3 floats a pixel), row 0 at the top.
struct SampledImage {
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;
};

enum class Wrap { Repeat, Clamp, Mirror };
enum class Filter { Nearest, Bilinear, Bicubic };

/// Samples an image in texture space: pixel (i, j)'s centre is at ((i + 0.5) / W,
/// (j + 0.5) / H), as a bake's pixels are, so a bake at the image's size gives its pixels
/// back. Bilinear and bicubic (Catmull-Rom) interpolate between the centres; both return a
/// pixel's value exactly at its centre. Catmull-Rom may overshoot at sharp edges (not
/// clamped).
class ImageNode final : public NodeImpl {
public:
    ImageNode(std::shared_ptr<const SampledImage> image, Wrap wrap, Filter filter)
        : m_image(std::move(image)), m_wrap(wrap), m_filter(filter) {}

    void eval(EvalContext&, const Block& b, const Value& out) const override {
        const SampledImage& im = *m_image;
        const int nc = im.channels;
        float* dst[3] = {out.mutable_plane(0), out.mutable_plane(nc > 1 ? 1 : 0),
                         out.mutable_plane(nc > 1 ? 2 : 0)};
        for (size_t i = 0; i < b.n; ++i) {
            // The continuous pixel index, in double so that far-away points keep their
            // fraction; clamped so the integer conversion stays defined (NaN: pixel 0).
            double fx = static_cast<double>(b.x[i]) * im.width - 0.5;
            double fy = static_cast<double>(b.y[i]) * im.height - 0.5;
            fx = std::isfinite(fx) ? std::clamp(fx, -1e12, 1e12) : 0.0;
            fy = std::isfinite(fy) ? std::clamp(fy, -1e12, 1e12) : 0.0;
            float v[3];
            switch (m_filter) {
                case Filter::Nearest:
                    fetch(static_cast<long long>(std::floor(fx + 0.5)),
                          static_cast<long long>(std::floor(fy + 0.5)), v);
                    break;
                case Filter::Bilinear:
                    bilinear(fx, fy, v);
                    break;
                case Filter::Bicubic:
                    bicubic(fx, fy, v);
                    break;
            }
            for (int c = 0; c < nc; ++c) dst[c][i] = v[c];
        }
    }

private:
    int wrap(long long i, int n) const {
        switch (m_wrap) {
            case Wrap::Repeat: {
                const long long m = i % n;
                return static_cast<int>(m < 0 ? m + n : m);
            }
            case Wrap::Clamp:
                return static_cast<int>(std::clamp<long long>(i, 0, n - 1));
            case Wrap::Mirror: {
                // Reflected about the image's edges, edge pixels repeated: period 2n.
                long long m = i % (2LL * n);
                if (m < 0) m += 2LL * n;
                return static_cast<int>(m < n ? m : 2LL * n - 1 - m);
            }
        }
        return 0;
    }
    const float* pixel(long long i, long long j) const {
        const SampledImage& im = *m_image;
        return im.pixels.data() +
               (static_cast<size_t>(wrap(j, im.height)) * im.width + wrap(i, im.width)) * im.channels;
    }
    void fetch(long long i, long long j, float* v) const {
        const float* p = pixel(i, j);
        for (int c = 0; c < m_image->channels; ++c) v[c] = p[c];
    }
    void bilinear(double fx, double fy, float* v) const {
        const double x0 = std::floor(fx), y0 = std::floor(fy);
        const float tx = static_cast<float>(fx - x0), ty = static_cast<float>(fy - y0);
        const long long i = static_cast<long long>(x0), j = static_cast<long long>(y0);
        const float *a = pixel(i, j), *b = pixel(i + 1, j), *c = pixel(i, j + 1), *d = pixel(i + 1, j + 1);
        for (int k = 0; k < m_image->channels; ++k) {
            const float top = a[k] + (b[k] - a[k]) * tx, bottom = c[k] + (d[k] - c[k]) * tx;
            v[k] = top + (bottom - top) * ty;
        }
    }
    /// Catmull-Rom weights of the four pixels around t in [0, 1): (0, 1, 0, 0) at t = 0.
    static void catmull_rom(float t, float w[4]) {
        w[0] = ((-0.5f * t + 1.0f) * t - 0.5f) * t;
        w[1] = (1.5f * t - 2.5f) * t * t + 1.0f;
        w[2] = ((-1.5f * t + 2.0f) * t + 0.5f) * t;
        w[3] = (0.5f * t - 0.5f) * t * t;
    }
    void bicubic(double fx, double fy, float* v) const {
        const double x0 = std::floor(fx), y0 = std::floor(fy);
        float wx[4], wy[4];
        catmull_rom(static_cast<float>(fx - x0), wx);
        catmull_rom(static_cast<float>(fy - y0), wy);
        const long long i = static_cast<long long>(x0) - 1, j = static_cast<long long>(y0) - 1;
        const int nc = m_image->channels;
        for (int k = 0; k < nc; ++k) v[k] = 0.0f;
        for (int r = 0; r < 4; ++r) {
            float row[3] = {0.0f, 0.0f, 0.0f};
            for (int q = 0; q < 4; ++q) {
                const float* p = pixel(i + q, j + r);
                for (int k = 0; k < nc; ++k) row[k] += wx[q] * p[k];
            }
            for (int k = 0; k < nc; ++k) v[k] += wy[r] * row[k];
        }
    }

    std::shared_ptr<const SampledImage> m_image;
    Wrap m_wrap;
    Filter m_filter;
};

std::shared_ptr<const SampledImage> loaded_image(const NodeArgs& a) {
    return std::static_pointer_cast<const SampledImage>(a.resource);
}

/// Loads and converts the node's file, or reports why not.
std::shared_ptr<const void> load_image(const NodeArgs& a, NodeReporter& rep) {
    const std::filesystem::path path = resolved_path(a);
    std::string error;
    ImageFileInfo info;
    auto img = read_image_bounded(path.string(), kMaxImageBytes, info, error);
    if (!img) {
        // The path as the graph gives it (relative to the graph file) reads best beside it.
        const std::string resolved = path.string();
        if (error.compare(0, resolved.size(), resolved) == 0)
            error = a.string("path") + error.substr(resolved.size());
        rep.error("path", "cannot load " + error);
        return nullptr;
    }
    const int nc = img->channels();
    // The file's alpha: the channel the file names, else the last of 2 or 4.
    int alpha = info.alpha_channel;
    if (alpha < 0 && (nc == 2 || nc == 4)) alpha = nc - 1;
    const std::string& cs = a.choice("color_space");
    const bool decode = cs == "srgb" || (cs == "auto" && info.srgb);
    const std::string& ch = a.choice("channel");
    if (ch == "a" && alpha < 0) {
        rep.error("channel", "is 'a' but " + path.filename().string() + " has no alpha channel (it has " +
                                 std::to_string(nc) + " channel" + (nc == 1 ? "" : "s") + ")");
        return nullptr;
    }
    // The file's colour channels: the first three that are not alpha, or its grey three times.
    std::vector<int> colour_channels;
    for (int c = 0; c < nc; ++c)
        if (c != alpha) colour_channels.push_back(c);
    if (colour_channels.empty()) colour_channels.push_back(0);
    const bool grey = colour_channels.size() < 3;
    const int rgb[3] = {colour_channels[0], colour_channels[grey ? 0 : 1], colour_channels[grey ? 0 : 2]};
    auto colour = [&](const float* p, int c) {
        const float x = p[rgb[c]];
        return decode ? srgb_decode(x) : x;
    };
    auto out = std::make_shared<SampledImage>();
    out->width = img->width();
    out->height = img->height();
    out->channels = ch == "rgb" ? 3 : 1;
    const size_t count = static_cast<size_t>(out->width) * out->height;
    out->pixels.resize(count * out->channels);
    for (size_t k = 0; k < count; ++k) {
        const float* p = img->data() + k * nc;
        float* q = out->pixels.data() + k * out->channels;
        if (ch == "rgb") {
            for (int c = 0; c < 3; ++c) q[c] = colour(p, c);
        } else if (ch == "r" || ch == "g" || ch == "b") {
            q[0] = colour(p, ch == "r" ? 0 : ch == "g" ? 1 : 2);
        } else if (ch == "a") {
            q[0] = p[alpha];
        } else {  // luminance, Rec. 709 weights of the linear colour
            q[0] = luminance(colour(p, 0), colour(p, 1), colour(p, 2));
        }
    }
    return out;
}

}  // namespace

void register_image_nodes(NodeRegistry& r) {
    {
        NodeType t;
        t.name = "image";
        t.group = "image";
        t.description =
            "Samples an image file (anything OpenImageIO reads: PNG, JPEG, TIFF, EXR, TGA, ...), read once "
            "when the graph compiles. Pixel (i, j) of a W x H image has its centre at u = (i + 0.5) / W, "
            "v = (j + 0.5) / H (row 0 at the top), as a bake's pixels do, so baking the node at the image's "
            "size gives the file's pixels back. Colour is decoded to linear; alpha is never decoded, never "
            "multiplied into the colour, and is read only by \"channel\": \"a\". Files may hold at most "
            "256 MiB as floats (4096 x 4096 RGBA), and no NaN or infinity.";
        t.fields = {
            string_field("path", "The image file, relative to the graph file."),
            enum_field(
                "channel", "rgb", {"rgb", "r", "g", "b", "a", "luminance"},
                "What the node gives: 'rgb' a colour (a greyscale file gives its grey in all three); 'r', "
                "'g', 'b' or 'a' that channel as a float (a greyscale file's grey for r, g and b); "
                "'luminance' the Rec. 709 luminance of the linear colour as a float."),
            enum_field("wrap", "repeat", {"repeat", "clamp", "mirror"},
                       "Outside [0, 1]: 'repeat' tiles the image, 'clamp' holds its edge pixels, 'mirror' "
                       "reflects it at each edge."),
            enum_field(
                "filter", "bilinear", {"nearest", "bilinear", "bicubic"},
                "Between pixel centres: 'nearest' takes the closest pixel, 'bilinear' interpolates the "
                "four around the point, 'bicubic' the sixteen (Catmull-Rom: sharper, may overshoot)."),
            enum_field("color_space", "auto", {"auto", "srgb", "linear"},
                       "How the file's colour is encoded: 'srgb' is decoded to linear, 'linear' is used as "
                       "is, 'auto' takes 8- and 16-bit files tagged sRGB or untagged as sRGB and float and "
                       "half files (EXR) as linear (as texgraph mip --colorspace auto)."),
        };
        t.output_type = [](const NodeArgs& a) {
            return a.choice("channel") == "rgb" ? ValueType::Color : ValueType::Float;
        };
        t.check = [](const NodeArgs& a, NodeReporter& rep) {
            if (a.tileable && a.choice("wrap") != "repeat")
                rep.warning("wrap",
                            "'" + a.choice("wrap") + "' makes the texture stop tiling (use 'repeat')");
        };
        t.input_files = [](const NodeArgs& a) { return std::vector<std::string>{resolved_path(a).string()}; };
        t.load = load_image;
        t.memory_bytes = [](const NodeArgs& a) {
            const auto im = loaded_image(a);
            return im ? im->pixels.size() * sizeof(float) : size_t{0};
        };
        t.bandwidth = [](const NodeArgs& a, double) {
            // The finest detail: half a cycle per pixel.
            const auto im = loaded_image(a);
            return im ? 0.5 * std::max(im->width, im->height) : 0.0;
        };
        t.create = [](const NodeArgs& a) {
            const std::string& w = a.choice("wrap");
            const std::string& f = a.choice("filter");
            return std::make_unique<ImageNode>(loaded_image(a),
                                               w == "repeat"  ? Wrap::Repeat
                                               : w == "clamp" ? Wrap::Clamp
                                                              : Wrap::Mirror,
                                               f == "nearest"    ? Filter::Nearest
                                               : f == "bilinear" ? Filter::Bilinear
                                                                 : Filter::Bicubic);
        };
        r.add(std::move(t));
    }
    NodeType t;
    t.name = "volume";
    t.group = "image";
    t.description =
        "Samples a baked volume with trilinear filtering: an OpenVDB file (.vdb, a float or vec3s "
        "grid) or a slice atlas image with its .json sidecar, as `texgraph bake` writes them. The "
        "point is in the volume's world space (a texgraph bake over the unit box fills [0, 1]^3). "
        "The file is read when the graph compiles, and may hold at most 256 MiB as dense floats.";
    t.fields = {
        string_field("path",
                     "The volume file, relative to the graph file: a .vdb, or an atlas image (.png, .exr, "
                     "...) with its sidecar beside it (atlas.png.json)."),
        optional_string_field(
            "grid", "",
            "The VDB grid to sample; empty: 'density' if the file has one, else its first grid by name."),
        enum_field("channels", "float", {"float", "color"},
                   "What the volume holds: 'float' (a float grid, a greyscale atlas) or 'color' (a vec3s "
                   "grid, an RGB atlas)."),
        enum_field("wrap", "repeat", {"repeat", "clamp"},
                   "Outside the volume's box: 'repeat' tiles it, 'clamp' holds its edge voxels."),
    };
    t.output_type = [](const NodeArgs& a) {
        return a.choice("channels") == "color" ? ValueType::Color : ValueType::Float;
    };
    t.check = [](const NodeArgs& a, NodeReporter& rep) {
        if (a.tileable && a.choice("wrap") == "clamp")
            rep.warning("wrap", "'clamp' makes the texture stop tiling (use 'repeat')");
    };
    t.input_files = [](const NodeArgs& a) { return std::vector<std::string>{resolved_path(a).string()}; };
    t.load = [](const NodeArgs& a, NodeReporter& rep) -> std::shared_ptr<const void> {
        const std::filesystem::path path = resolved_path(a);
        std::string error;
        auto v = read_volume_file(path.string(), a.string("grid"), kMaxSampledVolumeBytes, error);
        if (!v) {
            rep.error("path", "cannot load " + error);
            return nullptr;
        }
        const bool color = a.choice("channels") == "color";
        if ((v->voxels.channels() == 3) != color) {
            rep.error("channels", std::string("is '") + (color ? "color" : "float") + "' but " +
                                      v->description + " holds " + (color ? "floats" : "colours") +
                                      "; set \"channels\": \"" + (color ? "float" : "color") + "\"");
            return nullptr;
        }
        return std::make_shared<const SampledVolume>(std::move(*v));
    };
    t.memory_bytes = [](const NodeArgs& a) {
        const auto v = loaded_volume(a);
        return v ? v->voxels.size() * sizeof(float) : size_t{0};
    };
    t.create = [](const NodeArgs& a) {
        return std::make_unique<VolumeNode>(loaded_volume(a), a.choice("wrap") == "repeat");
    };
    r.add(std::move(t));
}

}  // namespace texgraph
