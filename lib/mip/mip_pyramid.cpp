#include "mip/mip_pyramid.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "parallel/parallel.hpp"

namespace texgraph {

const char* mip_filter_name(MipFilter f) {
    switch (f) {
        case MipFilter::Box:
            return "box";
        case MipFilter::Triangle:
            return "triangle";
        case MipFilter::Kaiser:
            return "kaiser";
        case MipFilter::Lanczos3:
            return "lanczos3";
    }
    return "?";
}

std::optional<MipFilter> parse_mip_filter(const std::string& s) {
    for (MipFilter f : {MipFilter::Box, MipFilter::Triangle, MipFilter::Kaiser, MipFilter::Lanczos3})
        if (s == mip_filter_name(f)) return f;
    return std::nullopt;
}

double mip_filter_radius(MipFilter f) {
    switch (f) {
        case MipFilter::Box:
            return 0.5;
        case MipFilter::Triangle:
            return 1.0;
        case MipFilter::Kaiser:
        case MipFilter::Lanczos3:
            return 3.0;
    }
    return 0.5;
}

namespace {

double sinc(double x) {
    if (std::fabs(x) < 1e-9) return 1.0;
    const double px = M_PI * x;
    return std::sin(px) / px;
}

/// The zeroth-order modified Bessel function of the first kind, by its power series.
double bessel_i0(double x) {
    double sum = 1.0, term = 1.0;
    const double q = x * x / 4.0;
    for (int k = 1; k < 64 && term > 1e-16 * sum; ++k) {
        term *= q / (static_cast<double>(k) * k);
        sum += term;
    }
    return sum;
}

}  // namespace

double mip_filter_weight(MipFilter f, double x) {
    const double r = mip_filter_radius(f), ax = std::fabs(x);
    if (ax > r) return 0.0;
    switch (f) {
        case MipFilter::Box:
            return 1.0;
        case MipFilter::Triangle:
            return 1.0 - ax;
        case MipFilter::Kaiser: {
            // A Kaiser-windowed sinc (alpha 4, as NVIDIA's texture tools use for mipmaps).
            constexpr double kAlpha = 4.0;
            const double t = x / r;
            return sinc(x) * bessel_i0(kAlpha * std::sqrt(std::max(0.0, 1.0 - t * t))) / bessel_i0(kAlpha);
        }
        case MipFilter::Lanczos3:
            return sinc(x) * sinc(x / 3.0);
    }
    return 0.0;
}

const char* wrap_mode_name(WrapMode w) {
    switch (w) {
        case WrapMode::Repeat:
            return "repeat";
        case WrapMode::Clamp:
            return "clamp";
        case WrapMode::Mirror:
            return "mirror";
    }
    return "?";
}

std::optional<WrapMode> parse_wrap_mode(const std::string& s) {
    for (WrapMode w : {WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror})
        if (s == wrap_mode_name(w)) return w;
    return std::nullopt;
}

int wrap_index(int i, int n, WrapMode w) {
    switch (w) {
        case WrapMode::Repeat: {
            const int r = i % n;
            return r < 0 ? r + n : r;
        }
        case WrapMode::Clamp:
            return std::clamp(i, 0, n - 1);
        case WrapMode::Mirror: {
            // Reflection about each edge: ... 1 0 | 0 1 ... n-1 | n-1 n-2 ..., period 2n.
            int r = i % (2 * n);
            if (r < 0) r += 2 * n;
            return r < n ? r : 2 * n - 1 - r;
        }
    }
    return 0;
}

MipPyramid::MipPyramid(int width, int height, int depth, int channels, int max_levels) {
    if (width <= 0 || height <= 0 || depth <= 0 || channels <= 0)
        throw std::invalid_argument("mip pyramid size must be positive");
    m_channels = channels;
    int w = width, h = height, d = depth;
    for (;;) {
        MipLevel l;
        l.width = w;
        l.height = h;
        l.depth = d;
        l.offset = m_size;
        l.size = static_cast<size_t>(w) * h * d * channels;
        m_size += l.size;
        m_levels.push_back(l);
        if ((w == 1 && h == 1 && d == 1) || static_cast<int>(m_levels.size()) == max_levels) break;
        w = std::max(1, w / 2);
        h = std::max(1, h / 2);
        d = std::max(1, d / 2);
    }
    m_data.reset(new float[m_size]);
}

int MipPyramid::level_count(int width, int height, int depth) {
    int n = 1;
    for (int m = std::max({width, height, depth}); m > 1; m /= 2) ++n;
    return n;
}

size_t MipPyramid::total_floats(int width, int height, int depth, int channels) {
    size_t total = 0;
    for (;;) {
        total += static_cast<size_t>(width) * height * depth * channels;
        if (width == 1 && height == 1 && depth == 1) return total;
        width = std::max(1, width / 2);
        height = std::max(1, height / 2);
        depth = std::max(1, depth / 2);
    }
}

Image MipPyramid::image(int k) const {
    const MipLevel& l = level(k);
    Image img = Image::uninitialized(l.width, l.height * l.depth, m_channels);
    std::copy_n(data(k), l.size, img.data());
    return img;
}

// The inner loops are compiled for AVX-512, AVX2 + FMA and the baseline, and the
// loader picks the widest the CPU runs (GCC function multiversioning): the same binary
// runs everywhere. Not under ThreadSanitizer: the loader runs the clones' resolvers before
// the sanitizer's runtime is up, and instrumented resolvers crash there.
#if defined(__SANITIZE_THREAD__)
#define TEXGRAPH_MIP_CLONES
#else
#define TEXGRAPH_MIP_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif

namespace {

/// The weights that take one axis from n to m texels: destination texel j is
/// sum over t of weight[j * taps + t] * source[first[j] + t], where source indices beyond
/// [0, n) wrap (the callers pad their rows, or fold the index with wrap_index).
struct AxisFilter {
    int n = 0, m = 0, taps = 1;
    std::vector<int> first;
    std::vector<float> weight;
};

AxisFilter axis_filter(int n, int m, MipFilter f) {
    AxisFilter a;
    a.n = n;
    a.m = m;
    if (n == m) {  // an axis of 1 texel stays as it is
        a.first.resize(static_cast<size_t>(m));
        for (int j = 0; j < m; ++j) a.first[static_cast<size_t>(j)] = j;
        a.weight.assign(static_cast<size_t>(m), 1.0f);
        return a;
    }
    const double s = static_cast<double>(n) / m;  // source texels per destination texel
    const double support = mip_filter_radius(f) * s;
    std::vector<std::vector<double>> rows(static_cast<size_t>(m));
    a.first.resize(static_cast<size_t>(m));
    for (int j = 0; j < m; ++j) {
        // Texel i covers [i, i + 1] and has its centre at i + 0.5; the destination texel's
        // centre is at (j + 0.5) * s in the same units.
        const double c = (j + 0.5) * s;
        const int lo = static_cast<int>(std::floor(c - support - 0.5));
        const int hi = static_cast<int>(std::ceil(c + support - 0.5));
        std::vector<double>& w = rows[static_cast<size_t>(j)];
        for (int i = lo; i <= hi; ++i) {
            double v;
            if (f == MipFilter::Box)  // the overlap of the texel with the footprint
                v = std::max(0.0, std::min<double>(i + 1, c + 0.5 * s) - std::max<double>(i, c - 0.5 * s));
            else
                v = mip_filter_weight(f, (i + 0.5 - c) / s);
            w.push_back(v);
        }
        // Trim zero weights at both ends so the tap count stays minimal.
        int b = 0, e = static_cast<int>(w.size());
        while (b < e && w[static_cast<size_t>(b)] == 0.0) ++b;
        while (e > b && w[static_cast<size_t>(e - 1)] == 0.0) --e;
        w = std::vector<double>(w.begin() + b, w.begin() + e);
        a.first[static_cast<size_t>(j)] = lo + b;
        a.taps = std::max(a.taps, static_cast<int>(w.size()));
    }
    a.weight.assign(static_cast<size_t>(m) * a.taps, 0.0f);
    for (int j = 0; j < m; ++j) {
        const std::vector<double>& w = rows[static_cast<size_t>(j)];
        double sum = 0.0;
        for (double v : w) sum += v;
        for (size_t t = 0; t < w.size(); ++t)
            a.weight[static_cast<size_t>(j) * a.taps + t] = static_cast<float>(w[t] / sum);
    }
    return a;
}

/// out[x] = sum_t w[x][t] * in[first[x] + t] for one row of interleaved texels, where
/// `in` points at texel 0 of a row padded by `pad` wrapped texels on each side.
template <int C>
[[gnu::always_inline]] inline void filter_row(const AxisFilter& a, const float* in, float* out,
                                              int channels) {
    const int nc = C > 0 ? C : channels;
    const int taps = a.taps;
    for (int x = 0; x < a.m; ++x) {
        float acc[4] = {0, 0, 0, 0};
        const float* w = a.weight.data() + static_cast<size_t>(x) * taps;
        const float* src = in + static_cast<ptrdiff_t>(a.first[static_cast<size_t>(x)]) * nc;
        if constexpr (C > 0) {
            for (int t = 0; t < taps; ++t)
                for (int c = 0; c < C; ++c) acc[c] += w[t] * src[t * C + c];
            for (int c = 0; c < C; ++c) out[x * C + c] = acc[c];
        } else {
            for (int c = 0; c < nc; ++c) {
                float sum = 0.0f;
                for (int t = 0; t < taps; ++t) sum += w[t] * src[t * nc + c];
                out[x * nc + c] = sum;
            }
        }
    }
}

TEXGRAPH_MIP_CLONES
void horizontal_taps(const AxisFilter& a, const float* in, float* out, int nc) {
    switch (nc) {
        case 1:
            return filter_row<1>(a, in, out, nc);
        case 2:
            return filter_row<2>(a, in, out, nc);
        case 3:
            return filter_row<3>(a, in, out, nc);
        case 4:
            return filter_row<4>(a, in, out, nc);
        default:
            return filter_row<0>(a, in, out, nc);
    }
}

/// How many texels a row needs on each side so that every tap of `a` lands inside it.
int row_padding(const AxisFilter& a) {
    int pad = 0;
    for (int j = 0; j < a.m; ++j) {
        const int first = a.first[static_cast<size_t>(j)];
        pad = std::max({pad, -first, first + a.taps - a.n});
    }
    return pad;
}

struct Scratch {
    std::vector<float> row;  // one padded source-width row
    std::vector<const float*> rows;
    std::vector<float> weights;
};

/// out[k] = sum_t weights[t] * rows[t][k]: the sums for a stretch of the row stay in
/// registers across all taps, so each input element is loaded once and each output stored
/// once.
TEXGRAPH_MIP_CLONES
void vertical_taps(const float* const* rows, const float* weights, size_t taps, float* out, size_t n) {
    // GCC vector extensions: 16 floats, lowered to whatever the clone's target has.
    using V = float __attribute__((vector_size(64)));
    constexpr size_t kLanes = sizeof(V) / sizeof(float), kChunk = 2 * kLanes;
    size_t k0 = 0;
    for (; k0 + kChunk <= n; k0 += kChunk) {
        V a0 = {}, a1 = {};
        for (size_t t = 0; t < taps; ++t) {
            V x0, x1;
            std::memcpy(&x0, rows[t] + k0, sizeof(V));
            std::memcpy(&x1, rows[t] + k0 + kLanes, sizeof(V));
            a0 += weights[t] * x0;
            a1 += weights[t] * x1;
        }
        std::memcpy(out + k0, &a0, sizeof(V));
        std::memcpy(out + k0 + kLanes, &a1, sizeof(V));
    }
    for (size_t k = k0; k < n; ++k) {
        float acc = 0.0f;
        for (size_t t = 0; t < taps; ++t) acc += weights[t] * rows[t][k];
        out[k] = acc;
    }
}

/// Destination rows [rb, re) of a 2D level into dst (row rb first): vertical taps first (whole
/// rows, which vectorise), then horizontal taps from a padded row. Source row i (0 <= i < sh,
/// folded by the wrap mode) is src_row(i). The one place a level's texels are computed, for
/// whole pyramids and for streamed ones (MipRowReducer) alike.
template <class SrcRow>
void downsample_rows(const AxisFilter& fx, const AxisFilter& fy, int pad, int sh, int nc, WrapMode wrap,
                     const SrcRow& src_row, float* dst, int rb, int re, Scratch& s) {
    const size_t row_floats = static_cast<size_t>(fx.n) * nc;
    s.row.resize(row_floats + 2 * static_cast<size_t>(pad) * nc);
    float* row = s.row.data() + static_cast<size_t>(pad) * nc;
    const int sw = fx.n;
    for (int j = rb; j < re; ++j) {
        const float* w = fy.weight.data() + static_cast<size_t>(j) * fy.taps;
        const int first = fy.first[static_cast<size_t>(j)];
        s.rows.clear();
        s.weights.clear();
        for (int t = 0; t < fy.taps; ++t) {
            if (w[t] == 0.0f) continue;
            s.rows.push_back(src_row(wrap_index(first + t, sh, wrap)));
            s.weights.push_back(w[t]);
        }
        vertical_taps(s.rows.data(), s.weights.data(), s.rows.size(), row, row_floats);
        for (int p = 1; p <= pad; ++p) {
            std::copy_n(row + static_cast<size_t>(wrap_index(-p, sw, wrap)) * nc, nc, row - p * nc);
            std::copy_n(row + static_cast<size_t>(wrap_index(sw - 1 + p, sw, wrap)) * nc, nc,
                        row + static_cast<size_t>(sw - 1 + p) * nc);
        }
        horizontal_taps(fx, row, dst + static_cast<size_t>(j - rb) * fx.m * nc, nc);
    }
}

/// One 2D level from the previous one. Parallel over destination rows.
void downsample_2d(const float* src, int sw, int sh, float* dst, int dw, int dh, int nc,
                   const MipOptions& o) {
    const AxisFilter fx = axis_filter(sw, dw, o.filter), fy = axis_filter(sh, dh, o.filter);
    const int pad = row_padding(fx);
    const size_t row_floats = static_cast<size_t>(sw) * nc;
    const auto src_row = [&](int i) { return src + static_cast<size_t>(i) * row_floats; };
    parallel::ThreadLocal<Scratch> scratch;
    parallel::parallel_for_ranges(0, dh, 1, [&](int rb, int re) {
        downsample_rows(fx, fy, pad, sh, nc, o.wrap, src_row, dst + static_cast<size_t>(rb) * dw * nc, rb, re,
                        scratch.local());
    });
}

/// One 3D level: the z taps make a filtered slice, which the 2D pass then reduces.
void downsample_3d(const float* src, const MipLevel& s, float* dst, const MipLevel& d, int nc,
                   const MipOptions& o) {
    const AxisFilter fz = axis_filter(s.depth, d.depth, o.filter);
    const size_t slice = static_cast<size_t>(s.width) * s.height * nc;
    const size_t out_slice = static_cast<size_t>(d.width) * d.height * nc;
    parallel::ThreadLocal<std::vector<float>> scratch;
    parallel::parallel_for(0, d.depth, [&](int k) {
        std::vector<float>& tmp = scratch.local();
        tmp.assign(slice, 0.0f);
        const float* w = fz.weight.data() + static_cast<size_t>(k) * fz.taps;
        for (int t = 0; t < fz.taps; ++t) {
            if (w[t] == 0.0f) continue;
            const float* in =
                src + static_cast<size_t>(wrap_index(fz.first[static_cast<size_t>(k)] + t, s.depth, o.wrap)) *
                          slice;
            for (size_t i = 0; i < slice; ++i) tmp[i] += w[t] * in[i];
        }
        downsample_2d(tmp.data(), s.width, s.height, dst + static_cast<size_t>(k) * out_slice, d.width,
                      d.height, nc, o);
    });
}

void premultiply(float* p, size_t texels, int nc, int alpha) {
    for (size_t i = 0; i < texels; ++i, p += nc)
        for (int c = 0; c < nc; ++c)
            if (c != alpha) p[c] *= p[alpha];
}

void unpremultiply(float* p, size_t texels, int nc, int alpha) {
    for (size_t i = 0; i < texels; ++i, p += nc) {
        const float a = p[alpha];
        for (int c = 0; c < nc; ++c)
            if (c != alpha) p[c] = a > 0.0f ? p[c] / a : 0.0f;
    }
}

void renormalise(float* p, size_t texels, int nc) {
    for (size_t i = 0; i < texels; ++i, p += nc) {
        float n[3] = {2 * p[0] - 1, 2 * p[1] - 1, 2 * p[2] - 1};
        const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (len <= 1e-12f) {
            n[0] = n[1] = 0;
            n[2] = 1;
        } else {
            for (float& v : n) v /= len;
        }
        for (int c = 0; c < 3; ++c) p[c] = 0.5f * n[c] + 0.5f;
    }
}

}  // namespace

struct MipRowReducer::Impl {
    int sw = 0, sh = 0, dw = 0, dh = 0, nc = 0;
    MipOptions o;
    AxisFilter fx, fy;
    int pad = 0;
    int halo = 0;         // source rows kept from one push to the next
    int top_rows = 0;     // source rows [0, top_rows) kept to the end, for the wrapping rows
    int top_wrap = 0;     // destination rows [0, top_wrap) reach above source row 0
    int bottom_wrap = 0;  // destination rows [bottom_wrap, dh) reach below the last source row
    int next = 0;         // the first destination row neither made nor waiting
    std::vector<float> top, window, out;
    int win_lo = 0, win_hi = 0;  // the source rows in `window`
    parallel::ThreadLocal<Scratch> scratch;

    size_t row_floats() const { return static_cast<size_t>(sw) * static_cast<size_t>(nc); }
    const float* row(int i, bool finishing) const {
        if (i >= win_lo && i < win_hi) return window.data() + static_cast<size_t>(i - win_lo) * row_floats();
        if (finishing && i < top_rows) return top.data() + static_cast<size_t>(i) * row_floats();
        throw std::logic_error("MipRowReducer: source row " + std::to_string(i) + " is not kept");
    }
    /// Destination rows [j0, j1) to the sink.
    bool make(int j0, int j1, bool finishing, const Sink& sink) {
        if (j0 >= j1) return true;
        out.resize(static_cast<size_t>(j1 - j0) * static_cast<size_t>(dw) * static_cast<size_t>(nc));
        const auto src_row = [&](int i) { return row(i, finishing); };
        parallel::parallel_for_ranges(j0, j1, 1, [&](int rb, int re) {
            downsample_rows(fx, fy, pad, sh, nc, o.wrap, src_row,
                            out.data() + static_cast<size_t>(rb - j0) * dw * nc, rb, re, scratch.local());
        });
        if (o.normal_map && nc >= 3) renormalise(out.data(), out.size() / static_cast<size_t>(nc), nc);
        return sink(j0, j1, out.data());
    }
};

namespace {

/// The vertical taps of a level's filter (what the reducer's window and kept rows follow).
int vertical_taps_of(int sh, MipFilter f) { return axis_filter(sh, std::max(1, sh / 2), f).taps; }

}  // namespace

bool MipRowReducer::can_stream(int sw, int sh, MipFilter filter) {
    return sw >= 1 && sh >= 2 && sh >= 4 * (vertical_taps_of(sh, filter) + 1);
}

size_t MipRowReducer::bytes(int sw, int sh, int channels, int band, MipFilter filter) {
    const size_t taps = static_cast<size_t>(vertical_taps_of(sh, filter)) + 1;
    const size_t row = static_cast<size_t>(sw) * static_cast<size_t>(channels) * sizeof(float);
    const size_t threads = static_cast<size_t>(parallel::max_concurrency());
    // The window (a band and the rows kept before it), the first rows, the destination rows
    // of a band (half a source row each), and each thread's padded row.
    return (static_cast<size_t>(band) + taps) * row + taps * row +
           (static_cast<size_t>(band) + taps) * row / 2 +
           threads * (row + 2 * 16 * static_cast<size_t>(channels) * sizeof(float));
}

MipRowReducer::MipRowReducer(int sw, int sh, int channels, const MipOptions& options)
    : m(std::make_unique<Impl>()) {
    if (channels <= 0 || !can_stream(sw, sh, options.filter))
        throw std::invalid_argument("MipRowReducer: a " + std::to_string(sw) + "x" + std::to_string(sh) +
                                    " level is too small to reduce by rows");
    if (options.alpha_channel >= 0 && !options.alpha_associated)
        throw std::invalid_argument("MipRowReducer: straight alpha is not filtered by rows");
    Impl& i = *m;
    i.sw = sw;
    i.sh = sh;
    i.dw = std::max(1, sw / 2);
    i.dh = std::max(1, sh / 2);
    i.nc = channels;
    i.o = options;
    i.fx = axis_filter(sw, i.dw, options.filter);
    i.fy = axis_filter(sh, i.dh, options.filter);
    i.pad = row_padding(i.fx);
    i.halo = i.fy.taps + 1;
    i.top_rows = std::min(sh, i.fy.taps + 1);
    // first[] grows with the row: the rows reaching past either edge are a prefix and a suffix.
    while (i.top_wrap < i.dh && i.fy.first[static_cast<size_t>(i.top_wrap)] < 0) ++i.top_wrap;
    i.bottom_wrap = i.dh;
    while (i.bottom_wrap > i.top_wrap && i.fy.first[static_cast<size_t>(i.bottom_wrap - 1)] + i.fy.taps > sh)
        --i.bottom_wrap;
    i.next = i.top_wrap;
}

MipRowReducer::~MipRowReducer() = default;

int MipRowReducer::width() const { return m->dw; }
int MipRowReducer::height() const { return m->dh; }

bool MipRowReducer::push(int y0, int y1, const float* rows, const Sink& sink) {
    Impl& i = *m;
    if (y0 != i.win_hi || y1 <= y0 || y1 > i.sh)
        throw std::invalid_argument("MipRowReducer: rows pushed out of order");
    const size_t rf = i.row_floats();
    if (y0 < i.top_rows) {
        const int n = std::min(y1, i.top_rows) - y0;
        i.top.resize(static_cast<size_t>(i.top_rows) * rf);
        std::copy_n(rows, static_cast<size_t>(n) * rf, i.top.data() + static_cast<size_t>(y0) * rf);
    }
    // Keep the last `halo` rows of the window, then append the band.
    const int keep_lo = std::max(i.win_lo, i.win_hi - i.halo);
    if (keep_lo > i.win_lo) {
        i.window.erase(
            i.window.begin(),
            i.window.begin() + static_cast<ptrdiff_t>(static_cast<size_t>(keep_lo - i.win_lo) * rf));
        i.win_lo = keep_lo;
    }
    i.window.insert(i.window.end(), rows, rows + static_cast<size_t>(y1 - y0) * rf);
    i.win_hi = y1;
    int j1 = i.next;
    while (j1 < i.bottom_wrap && i.fy.first[static_cast<size_t>(j1)] + i.fy.taps <= y1) ++j1;
    const bool ok = i.make(i.next, j1, false, sink);
    i.next = j1;
    return ok;
}

bool MipRowReducer::finish(const Sink& sink) {
    Impl& i = *m;
    if (i.win_hi != i.sh) throw std::invalid_argument("MipRowReducer: finished before the last row");
    const bool ok = i.make(0, i.top_wrap, true, sink) && i.make(i.next, i.dh, true, sink);
    i.next = i.dh;
    i.window = {};
    i.top = {};
    i.out = {};
    return ok;
}

void fill_mip_levels(MipPyramid& pyramid, const MipOptions& options) {
    const int nc = pyramid.channels();
    int alpha = options.alpha_channel >= 0 && options.alpha_channel < nc ? options.alpha_channel : -1;
    if (alpha >= 0) {
        // Opaque everywhere: premultiplying would change nothing but rounding.
        const float* p = pyramid.data(0);
        const size_t texels = pyramid.level(0).size / nc;
        bool opaque = true;
        for (size_t i = 0; i < texels && opaque; ++i) opaque = p[i * nc + alpha] >= 1.0f;
        if (opaque) alpha = -1;
    }
    const bool normals = options.normal_map && nc >= 3;
    const int threads = options.threads > 0 ? options.threads : parallel::max_concurrency();
    parallel::Arena arena(threads);
    arena.execute([&] {
        // Filter premultiplied colour; level 0 is restored afterwards, exactly. Associated
        // colour is premultiplied already, and stays so.
        const bool convert = alpha >= 0 && !options.alpha_associated;
        std::vector<float> base;
        if (convert) {
            base.assign(pyramid.data(0), pyramid.data(0) + pyramid.level(0).size);
            premultiply(pyramid.data(0), pyramid.level(0).size / nc, nc, alpha);
        }
        for (int k = 1; k < pyramid.levels(); ++k) {
            const MipLevel &s = pyramid.level(k - 1), &d = pyramid.level(k);
            if (s.depth > 1 || d.depth > 1)
                downsample_3d(pyramid.data(k - 1), s, pyramid.data(k), d, nc, options);
            else
                downsample_2d(pyramid.data(k - 1), s.width, s.height, pyramid.data(k), d.width, d.height, nc,
                              options);
            if (normals) {
                // Renormalise before the next level is made from this one (with straight
                // colour when there is alpha, then premultiply again).
                if (alpha >= 0) unpremultiply(pyramid.data(k), d.size / nc, nc, alpha);
                renormalise(pyramid.data(k), d.size / nc, nc);
                if (alpha >= 0) premultiply(pyramid.data(k), d.size / nc, nc, alpha);
            }
        }
        if (convert) {
            for (int k = 1; k < pyramid.levels(); ++k)
                unpremultiply(pyramid.data(k), pyramid.level(k).size / nc, nc, alpha);
            std::copy(base.begin(), base.end(), pyramid.data(0));
        }
    });
}

void set_alpha_association(MipPyramid& pyramid, int alpha_channel, bool associate) {
    const int nc = pyramid.channels();
    if (alpha_channel < 0 || alpha_channel >= nc) return;
    for (int k = 0; k < pyramid.levels(); ++k) {
        const size_t texels = pyramid.level(k).size / static_cast<size_t>(nc);
        if (associate)
            premultiply(pyramid.data(k), texels, nc, alpha_channel);
        else
            unpremultiply(pyramid.data(k), texels, nc, alpha_channel);
    }
}

MipPyramid build_mip_pyramid(const Image& base, const MipOptions& options) {
    MipPyramid p(base.width(), base.height(), 1, base.channels());
    std::copy_n(base.data(), base.size(), p.data(0));
    fill_mip_levels(p, options);
    return p;
}

MipPyramid build_mip_pyramid(const Volume& base, const MipOptions& options) {
    MipPyramid p(base.width(), base.height(), base.depth(), base.channels());
    std::copy_n(base.data(), base.size(), p.data(0));
    fill_mip_levels(p, options);
    return p;
}

}  // namespace texgraph
