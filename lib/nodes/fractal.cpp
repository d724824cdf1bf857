// Fractal family: sums of an input evaluated at octaves of the coordinates.
//
// Octave i evaluates the input at lacunarity^i * p (optionally rotated by i * rotation about
// the z axis) and weights it by gain^i. With a tileable graph the lacunarity is rounded to an
// integer, so every octave of a tiling input tiles too.

#include <algorithm>
#include <cmath>

#include "nodes/lattice.hpp"
#include "nodes/nodes.hpp"
#include "noise/hash.hpp"
#include "noise/perlin.hpp"

namespace texgraph {

namespace {

enum class FractalMode { Fbm, Turbulence, Billow, Ridged };

struct FractalParams {
    FractalMode mode = FractalMode::Fbm;
    InputRef input;
    int octaves = 6;
    double lacunarity = 2.0;
    double gain = 0.5;
    double rotation = 0.0;  // radians per octave
    bool normalize = false;
    float ridge_offset = 1.0f;
    float sharpness = 2.0f;
    double input_bandwidth = 0.0;  // cycles per unit of the input at octave 0
};

/// How much of an octave a band-limited bake keeps: all of it while the octave's highest
/// frequency is at most a quarter cycle per sample, none from half a cycle (Nyquist), and a
/// linear fade between, so levels of a re-baked pyramid change smoothly.
float octave_fade(double cycles_per_sample) {
    return static_cast<float>(std::clamp((0.5 - cycles_per_sample) / 0.25, 0.0, 1.0));
}

/// Moments of improved Perlin noise (measured over many cells): what a faded octave of
/// turbulence or ridged contributes on average, so that fading keeps the mean.
struct NoiseMoments {
    float abs_mean, square_mean;
};
constexpr NoiseMoments kPlanarMoments{0.2039f, 0.0632f};  // on the z = 0 plane (2D bakes)
constexpr NoiseMoments kSolidMoments{0.2212f, 0.0737f};   // in 3D

alignas(64) constexpr float kZeros[kMaxBlock] = {};  // a dropped octave's input

/// The domain period octave i sees: the own period times lacunarity^i, with x and y
/// swapped after an odd number of quarter turns.
Period octave_period(const Period& own, double scale, double angle_rad) {
    const double quarters = angle_rad / (M_PI / 2);
    const bool swap = std::fabs(quarters - std::round(quarters)) < 1e-9 && (std::llround(quarters) & 1) != 0;
    return {own[swap ? 1 : 0] * scale, own[swap ? 0 : 1] * scale, own[2] * scale};
}

double effective_lacunarity(const NodeArgs& a) {
    const double l = a.number("lacunarity");
    return a.tileable ? std::max(1.0, std::round(l)) : l;
}

class FractalNode final : public NodeImpl {
public:
    explicit FractalNode(const FractalParams& p) : m_p(p) {
        double scale = 1.0, amp = 1.0, total = 0.0;
        for (int i = 0; i < p.octaves; ++i) {
            Octave o;
            o.scale_d = scale;
            o.angle = i * p.rotation;
            o.scale = static_cast<float>(scale);
            o.amplitude = static_cast<float>(amp);
            o.cos = static_cast<float>(std::cos(i * p.rotation));
            o.sin = static_cast<float>(std::sin(i * p.rotation));
            o.rotated = p.rotation != 0.0 && i > 0;
            m_octaves.push_back(o);
            total += amp;
            scale *= p.lacunarity;
            amp *= p.gain;
        }
        if (p.mode == FractalMode::Ridged) total *= static_cast<double>(p.ridge_offset) * p.ridge_offset;
        m_norm = p.normalize && total > 0.0 ? static_cast<float>(1.0 / total) : 1.0f;
    }

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const size_t n = b.n;
        const int channels = out.channels();
        for (int c = 0; c < channels; ++c) std::fill_n(out.mutable_plane(c), n, 0.0f);
        Value weight;
        if (m_p.mode == FractalMode::Ridged) {
            weight = ctx.alloc(channels);
            for (int c = 0; c < channels; ++c) std::fill_n(weight.mutable_plane(c), n, 1.0f);
        }
        const NoiseMoments moments = b.z_const ? kPlanarMoments : kSolidMoments;
        for (size_t i = 0; i < m_octaves.size(); ++i) {
            const Octave& o = m_octaves[i];
            const float keep =
                b.spacing > 0.0f ? octave_fade(b.spacing * m_p.input_bandwidth * o.scale_d) : 1.0f;
            // A band-limited bake fades octaves its spacing cannot carry; a dropped octave
            // is not evaluated at all (zeros stand for it).
            Value v;
            if (keep > 0.0f) v = octave_value(ctx, b, o);
            for (int c = 0; c < channels; ++c)
                accumulate(keep > 0.0f ? v.plane(c) : kZeros, o.amplitude, keep, moments, n,
                           weight.valid() ? weight.mutable_plane(c) : nullptr, out.mutable_plane(c));
        }
        if (m_norm != 1.0f)
            for (int c = 0; c < channels; ++c) {
                float* acc = out.mutable_plane(c);
                for (size_t k = 0; k < n; ++k) acc[k] *= m_norm;
            }
    }

private:
    struct Octave {
        double scale_d, angle;
        float scale, amplitude, cos, sin;
        bool rotated;
    };

    /// The input at octave o's coordinates.
    Value octave_value(EvalContext& ctx, const Block& b, const Octave& o) const {
        const Period period = octave_period(b.period, o.scale_d, o.angle);
        if (o.rotated) {
            Block turned = ctx.derive(b, b.z_const, b.z_value * o.scale, period, o.scale);
            float* x = turned.storage.mutable_plane(0);
            float* y = turned.storage.mutable_plane(1);
            float* z = turned.storage.mutable_plane(2);
            const float s = o.scale, cs = o.cos * s, sn = o.sin * s;
            for (size_t k = 0; k < b.n; ++k) {
                x[k] = cs * b.x[k] - sn * b.y[k];
                y[k] = sn * b.x[k] + cs * b.y[k];
                z[k] = s * b.z[k];
            }
            return ctx.input(m_p.input, turned);
        }
        if (o.scale != 1.0f) return ctx.input_scaled(m_p.input, b, o.scale, period);
        return ctx.input(m_p.input, b);  // octave 0: shared with other consumers
    }

    /// Adds one octave, `in` weighted by `amp`, to `acc`. The octave counts at `keep` in
    /// [0, 1] (1 unless a band-limited bake fades it); the rest of it is replaced by its mean,
    /// for an input with Perlin noise's moments. With keep = 1 the arithmetic is exactly the
    /// plain sum (the faded terms are exact zeros).
    void accumulate(const float* in, float amp, float keep, const NoiseMoments& moments, size_t n, float* w,
                    float* acc) const {
        const float drop = 1.0f - keep;
        switch (m_p.mode) {
            case FractalMode::Fbm: {
                const float a = amp * keep;
                for (size_t k = 0; k < n; ++k) acc[k] += a * in[k];
                break;
            }
            case FractalMode::Turbulence: {
                const float a = amp * keep, mean = amp * drop * moments.abs_mean;
                for (size_t k = 0; k < n; ++k) acc[k] += a * std::fabs(in[k]) + mean;
                break;
            }
            case FractalMode::Billow: {
                // |input| folded to [-1, 1]: rounded puffs with sharp creases between them.
                const float a = 2.0f * amp * keep, mean = amp * drop * (2.0f * moments.abs_mean - 1.0f);
                for (size_t k = 0; k < n; ++k) acc[k] += a * std::fabs(in[k]) - amp * keep + mean;
                break;
            }
            case FractalMode::Ridged: {
                // Musgrave's ridged multifractal: each octave's ridge is weighted by the
                // previous octave's, so ridges get detail and valleys stay smooth.
                const float off = m_p.ridge_offset, sharp = m_p.sharpness;
                const float mean = drop * (off * off - 2.0f * off * moments.abs_mean +
                                           moments.square_mean);  // E[(off - |n|)^2]
                for (size_t k = 0; k < n; ++k) {
                    const float r = off - std::fabs(in[k]);
                    const float s = (keep * r * r + mean) * w[k];
                    acc[k] += amp * s;
                    w[k] = std::clamp(s * sharp, 0.0f, 1.0f);
                }
                break;
            }
        }
    }

    FractalParams m_p;
    std::vector<Octave> m_octaves;
    float m_norm = 1.0f;
};

void check_fractal(const NodeArgs& a, NodeReporter& r) {
    if (!a.tileable) return;
    const double l = a.number("lacunarity");
    if (l != std::round(l))
        r.warning("lacunarity", "is rounded to " + format_field_number(effective_lacunarity(a)) +
                                    " so that every octave tiles (set \"tileable\": false to keep it)");
    const double rot = a.number("rotation");
    if (std::fmod(std::fabs(rot), 90.0) != 0.0)
        r.warning("rotation",
                  "of " + format_field_number(rot) +
                      " degrees per octave makes the texture stop tiling (only multiples of 90 tile)");
}

NodeType fractal_type(const char* name, FractalMode mode, const char* description) {
    NodeType t;
    t.name = name;
    t.group = "fractal";
    t.description = description;
    t.fields = {
        required_input("input", InputType::Any, "The signal summed over octaves (usually a noise)."),
        integer_field("octaves", 6, 1, 16, "Number of octaves."),
        number_field("lacunarity", 2.0, 1.0, 16.0,
                     "Frequency ratio between octaves (rounded to an integer in a tileable graph)."),
        number_field("gain", 0.5, 0.0, 1.0, "Amplitude ratio between octaves: octave i weighs gain^i."),
        number_field("rotation", 0.0, -360.0, 360.0,
                     "Opt-in rotation of each octave about z, in degrees per octave (breaks tiling "
                     "unless a multiple of 90)."),
        bool_field("normalize", false, "Divide by the sum of the octave weights."),
    };
    if (mode == FractalMode::Ridged) {
        t.fields.push_back(
            number_field("offset", 1.0, 0.0, 2.0, "Ridge height: each octave is (offset - |input|)^2."));
        t.fields.push_back(number_field("sharpness", 2.0, 0.0, 8.0,
                                        "How strongly each octave's ridges gate the next octave's detail."));
    }
    t.fixed_output = InputType::Any;
    t.check = check_fractal;
    t.input_periods = [](const NodeArgs& a, const Period& own) {
        std::vector<Period> v;
        const double l = effective_lacunarity(a), rot = a.number("rotation") * M_PI / 180.0;
        double scale = 1.0;
        for (int i = 0; i < a.integer("octaves"); ++i, scale *= l)
            v.push_back(octave_period(own, scale, i * rot));
        return v;
    };
    t.bandwidth = [](const NodeArgs& a, double inputs) {
        return inputs * std::pow(effective_lacunarity(a), a.integer("octaves") - 1);
    };
    t.create = [mode](const NodeArgs& a) {
        FractalParams p;
        p.mode = mode;
        p.input = a.input("input");
        p.octaves = a.integer("octaves");
        p.lacunarity = effective_lacunarity(a);
        p.gain = a.number("gain");
        p.rotation = a.number("rotation") * M_PI / 180.0;
        p.normalize = a.flag("normalize");
        if (mode == FractalMode::Ridged) {
            p.ridge_offset = static_cast<float>(a.number("offset"));
            p.sharpness = static_cast<float>(a.number("sharpness"));
        }
        p.input_bandwidth = a.input_bandwidth;
        return std::make_unique<FractalNode>(p);
    };
    return t;
}

// ---- domain_warp ----------------------------------------------------------------------

/// Warp noise settings: component c of octave i is Perlin noise with its own seed at
/// frequency * lacunarity^i * p, weighted by gain^i.
struct WarpParams {
    std::array<double, 3> frequency{};
    int octaves = 1;
    double lacunarity = 2.0;
    double gain = 0.5;
    uint32_t seed = 0;
    bool tileable = true;
};

WarpParams warp_params(const NodeArgs& a) {
    WarpParams w;
    const auto f = a.vector("frequency");
    w.tileable = a.tileable;
    for (int k = 0; k < 3; ++k) w.frequency[k] = a.tileable ? tiling_frequency(f[k]) : f[k];
    w.octaves = a.integer("octaves");
    w.lacunarity = effective_lacunarity(a);
    w.gain = a.number("gain");
    w.seed = static_cast<uint32_t>(a.integer("seed"));
    return w;
}

/// The seed of displacement component c: decorrelated from the others and from a perlin
/// node with the same seed.
uint32_t component_seed(uint32_t seed, int c) {
    return static_cast<uint32_t>(noise::mix64((uint64_t{seed} << 8) ^ (0x5741u + static_cast<unsigned>(c))));
}

/// The lattice periods of octave i at domain period d.
std::array<int, 3> warp_octave_periods(const WarpParams& w, int i, const Period& d) {
    std::array<int, 3> period{noise::kMaxPeriod, noise::kMaxPeriod, noise::kMaxPeriod};
    if (!w.tileable) return period;
    const double scale = std::pow(w.lacunarity, i);
    for (int k = 0; k < 3; ++k) period[k] = lattice_period(w.frequency[k] * scale * d[k]);
    return period;
}

/// How much the warp stretches its input's coordinates, as an estimate: 1 plus strength
/// times the typical gradient of the displacement (Perlin noise's gradient is about twice
/// its frequency). It scales the input's sample spacing and bandwidth.
double warp_stretch(const NodeArgs& a) {
    const WarpParams w = warp_params(a);
    double f = 0.0;
    for (double v : w.frequency) f = std::max(f, std::fabs(v));
    double grad = 0.0, scale = 1.0, amp = 1.0;
    for (int i = 0; i < w.octaves; ++i, scale *= w.lacunarity, amp *= w.gain) grad += 2.0 * f * scale * amp;
    return 1.0 + std::fabs(a.number("strength")) * grad;
}

/// The distinct lattices a warp needs: one per (component, lattice period); every octave
/// at every announced domain period points at one of them.
struct WarpPlan {
    std::vector<std::pair<int, noise::PerlinParams>> lattices;  // (component, params)
    struct PeriodEntry {
        Period domain;
        std::vector<std::array<size_t, 3>> octave_lattice;  // [octave][component]
    };
    std::vector<PeriodEntry> by_period;
};

WarpPlan plan_warp(const NodeArgs& a) {
    const WarpParams w = warp_params(a);
    WarpPlan plan;
    std::vector<Period> periods = a.periods;
    if (periods.empty()) periods.push_back({1.0, 1.0, 1.0});
    for (const Period& d : periods) {
        WarpPlan::PeriodEntry e{d, {}};
        for (int i = 0; i < w.octaves; ++i) {
            std::array<size_t, 3> idx{};
            for (int c = 0; c < 3; ++c) {
                noise::PerlinParams prm;
                for (int k = 0; k < 3; ++k) prm.frequency[k] = static_cast<float>(w.frequency[k]);
                prm.period = warp_octave_periods(w, i, d);
                // Each octave's lattice shifted, as the perlin node's (lattice_shift): else
                // every octave's displacement vanishes on the tile border together.
                const double scale = std::pow(w.lacunarity, i);
                prm.offset =
                    lattice_shift(component_seed(w.seed, c), {d[0] * scale, d[1] * scale, d[2] * scale});
                idx[c] = plan.lattices.size();
                for (size_t j = 0; j < plan.lattices.size(); ++j)
                    if (plan.lattices[j].first == c && same_lattice(plan.lattices[j].second, prm)) idx[c] = j;
                if (idx[c] == plan.lattices.size()) plan.lattices.push_back({c, prm});
            }
            e.octave_lattice.push_back(idx);
        }
        plan.by_period.push_back(std::move(e));
    }
    return plan;
}

/// input(p + strength * D(p)), where D is a vector of fBm Perlin noises, one per axis (x
/// and y only in a 2D bake, so the input stays on its plane).
class DomainWarpNode final : public NodeImpl {
public:
    explicit DomainWarpNode(const NodeArgs& a)
        : m_input(a.input("input")),
          m_strength(static_cast<float>(a.number("strength"))),
          m_stretch(static_cast<float>(warp_stretch(a))) {
        const WarpParams w = warp_params(a);
        WarpPlan plan = plan_warp(a);
        for (const auto& [c, prm] : plan.lattices) m_lattices.add(component_seed(w.seed, c), prm);
        m_by_period = std::move(plan.by_period);
        double scale = 1.0, amp = 1.0;
        for (int i = 0; i < w.octaves; ++i, scale *= w.lacunarity, amp *= w.gain) {
            m_scales.push_back(static_cast<float>(scale));
            m_amps.push_back(static_cast<float>(amp));
        }
    }

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const WarpPlan::PeriodEntry& e = entry_for(b.period);
        const int axes = b.z_const ? 2 : 3;
        Block moved = ctx.derive(b, b.z_const, b.z_value, b.period, m_stretch);
        const float* src[3] = {b.x, b.y, b.z};
        Value octave = ctx.alloc(1);
        float* o = octave.mutable_plane(0);
        for (int c = 0; c < 3; ++c) {
            float* dst = moved.storage.mutable_plane(c);
            std::copy_n(src[c], b.n, dst);
            if (c >= axes) continue;
            for (size_t i = 0; i < m_scales.size(); ++i) {
                const noise::PerlinLattice& lat = m_lattices[e.octave_lattice[i][c]];
                if (b.z_const)
                    noise::perlin_block_planar(lat, b.x, b.y, b.z_value, b.n, o, m_scales[i]);
                else
                    noise::perlin_block(lat, b.x, b.y, b.z, b.n, o, m_scales[i]);
                const float a = m_strength * m_amps[i];
                for (size_t k = 0; k < b.n; ++k) dst[k] += a * o[k];
            }
        }
        const Value v = ctx.input(m_input, moved);
        for (int c = 0; c < out.channels(); ++c) std::copy_n(v.plane(c), b.n, out.mutable_plane(c));
    }

private:
    const WarpPlan::PeriodEntry& entry_for(const Period& p) const {
        for (const auto& e : m_by_period)
            if (same_period(e.domain, p)) return e;
        return m_by_period.front();
    }

    InputRef m_input;
    float m_strength;
    float m_stretch;
    PerlinLatticeSet m_lattices;
    std::vector<WarpPlan::PeriodEntry> m_by_period;
    std::vector<float> m_scales, m_amps;
};

NodeType domain_warp_type() {
    NodeType t;
    t.name = "domain_warp";
    t.group = "fractal";
    t.description =
        "Domain warping: evaluates its input at p + strength * D(p), where each component of the "
        "displacement D is an fBm of Perlin noise (its own seed per axis; x and y only in a 2D "
        "bake). Swirls, folds and flowing distortion of any texture. In a tileable graph the "
        "warp noise's frequency and lacunarity are rounded to integers, so a tiling input stays "
        "tiling. Each octave's lattice is shifted by a seeded fraction of a cell, as perlin's, so "
        "the displacement does not vanish along the tile border.";
    t.fields = {
        required_input("input", InputType::Any, "The texture to warp."),
        number_field("strength", 0.1, -16.0, 16.0,
                     "Displacement scale, in units of the coordinates per unit of noise."),
        vector_field("frequency", {4, 4, 4}, -256, 256,
                     "Lattice cells per unit of the warp noise, a number or per axis [x, y, z]."),
        integer_field("octaves", 3, 1, 8, "Octaves of the warp noise."),
        number_field("lacunarity", 2.0, 1.0, 16.0,
                     "Frequency ratio between warp octaves (rounded to an integer in a tileable graph)."),
        number_field("gain", 0.5, 0.0, 1.0, "Amplitude ratio between warp octaves."),
        seed_field(),
    };
    t.fixed_output = InputType::Any;
    t.check = [](const NodeArgs& a, NodeReporter& r) {
        if (!a.tileable) return;
        check_tiling_frequency(a, r, "the warp");
        const double l = a.number("lacunarity");
        if (l != std::round(l))
            r.warning("lacunarity", "is rounded to " + format_field_number(effective_lacunarity(a)) +
                                        " so that every warp octave tiles");
        const WarpParams w = warp_params(a);
        for (double v : w.frequency)
            if (std::fabs(v) * std::pow(w.lacunarity, w.octaves - 1) > 1099511627776.0)
                return r.error("octaves", "make the warp noise's frequency too high to resolve");
    };
    t.memory_bytes = [](const NodeArgs& a) {
        std::vector<std::pair<uint32_t, noise::PerlinParams>> lattices;
        for (const auto& [c, prm] : plan_warp(a).lattices)
            lattices.push_back({static_cast<uint32_t>(c), prm});
        return PerlinLatticeSet::table_bytes(lattices);
    };
    t.bandwidth = [](const NodeArgs& a, double inputs) { return inputs * warp_stretch(a); };
    t.create = [](const NodeArgs& a) { return std::make_unique<DomainWarpNode>(a); };
    return t;
}

}  // namespace

void register_fractal_nodes(NodeRegistry& registry) {
    registry.add(fractal_type("fbm", FractalMode::Fbm,
                              "Fractional Brownian motion: sum of gain^i * input(lacunarity^i * p)."));
    registry.add(fractal_type("turbulence", FractalMode::Turbulence,
                              "Perlin's turbulence: sum of gain^i * |input(lacunarity^i * p)|."));
    registry.add(fractal_type("billow", FractalMode::Billow,
                              "Billowy noise: sum of gain^i * (2 |input(lacunarity^i * p)| - 1), rounded "
                              "puffs (clouds, cotton, rocks) with creases where the input crosses zero."));
    registry.add(fractal_type("ridged", FractalMode::Ridged,
                              "Musgrave's ridged multifractal: octave i adds gain^i * w_i * (offset - "
                              "|input(lacunarity^i * p)|)^2, where the weight w_i is the previous "
                              "octave's value times sharpness, clamped to [0, 1] (w_0 = 1)."));
    registry.add(domain_warp_type());
}

}  // namespace texgraph
