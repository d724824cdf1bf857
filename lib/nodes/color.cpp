// Colour family: ramps, colour adjustments, blending, and conversions between floats and
// colours. All point-wise.

#include <algorithm>
#include <cmath>
#include <string>

#include "nodes/luminance.hpp"
#include "nodes/nodes.hpp"

namespace texgraph {

namespace {

enum class RampInterpolation { Linear, Constant, Smooth };

class RampNode final : public NodeImpl {
public:
    RampNode(InputRef input, std::vector<RampStop> stops, RampInterpolation interpolation)
        : m_input(input), m_stops(std::move(stops)), m_interpolation(interpolation) {}

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const Value v = ctx.input(m_input, b);
        const float* t = v.plane(0);
        float* r = out.mutable_plane(0);
        float* g = out.mutable_plane(1);
        float* bl = out.mutable_plane(2);
        const size_t last = m_stops.size() - 1;
        for (size_t i = 0; i < b.n; ++i) {
            const float x = t[i];
            // Clamp outside the first and last stops; NaN input takes the first stop.
            if (!(x > m_stops[0].position)) {
                r[i] = m_stops[0].color[0], g[i] = m_stops[0].color[1], bl[i] = m_stops[0].color[2];
                continue;
            }
            if (x >= m_stops[last].position) {
                r[i] = m_stops[last].color[0], g[i] = m_stops[last].color[1], bl[i] = m_stops[last].color[2];
                continue;
            }
            size_t k = 1;
            while (m_stops[k].position <= x) ++k;
            const RampStop& s0 = m_stops[k - 1];
            const RampStop& s1 = m_stops[k];
            if (m_interpolation == RampInterpolation::Constant) {
                r[i] = s0.color[0], g[i] = s0.color[1], bl[i] = s0.color[2];
                continue;
            }
            float f = (x - s0.position) / (s1.position - s0.position);
            if (m_interpolation == RampInterpolation::Smooth) f = f * f * (3.0f - 2.0f * f);
            r[i] = s0.color[0] + (s1.color[0] - s0.color[0]) * f;
            g[i] = s0.color[1] + (s1.color[1] - s0.color[1]) * f;
            bl[i] = s0.color[2] + (s1.color[2] - s0.color[2]) * f;
        }
    }

private:
    InputRef m_input;
    std::vector<RampStop> m_stops;
    RampInterpolation m_interpolation;
};

class LuminanceNode final : public NodeImpl {
public:
    explicit LuminanceNode(InputRef input) : m_input(input) {}
    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const Value v = ctx.input(m_input, b);
        const float *r = v.plane(0), *g = v.plane(1), *bl = v.plane(2);
        float* o = out.mutable_plane(0);
        for (size_t i = 0; i < b.n; ++i) o[i] = luminance(r[i], g[i], bl[i]);
    }

private:
    InputRef m_input;
};

/// HSV adjustment in the hexcone model (Smith 1978), written with the chroma c = max - min
/// rather than s = c / max: a colour is max - c * hexagon(hue) per channel, with no division
/// by max and no special case at black, so any linear values (negative, or above 1) come
/// back unchanged at hue 0, saturation 1, value 1.
class HsvAdjustNode final : public NodeImpl {
public:
    HsvAdjustNode(InputRef input, InputRef hue, InputRef saturation, InputRef value)
        : m_input(input), m_hue(hue), m_saturation(saturation), m_value(value) {}

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const Value v = ctx.input(m_input, b), vh = ctx.input(m_hue, b), vs = ctx.input(m_saturation, b),
                    vv = ctx.input(m_value, b);
        const float *r = v.plane(0), *g = v.plane(1), *bl = v.plane(2);
        const float *hue = vh.plane(0), *sat = vs.plane(0), *val = vv.plane(0);
        float* o[3] = {out.mutable_plane(0), out.mutable_plane(1), out.mutable_plane(2)};
        for (size_t i = 0; i < b.n; ++i) {
            const float mx = std::max({r[i], g[i], bl[i]}), mn = std::min({r[i], g[i], bl[i]});
            const float c = mx - mn;
            // Hue in sextants, [0, 6).
            float h = 0.0f;
            if (c > 0.0f) {
                if (mx == r[i])
                    h = (g[i] - bl[i]) / c;
                else if (mx == g[i])
                    h = (bl[i] - r[i]) / c + 2.0f;
                else
                    h = (r[i] - g[i]) / c + 4.0f;
            }
            h += 6.0f * hue[i];
            h -= 6.0f * std::floor(h * (1.0f / 6.0f));
            // Saturation scales the chroma; raised, it stops at full saturation (min = 0), or
            // where the input already was beyond it.
            const float s = std::max(sat[i], 0.0f);
            float chroma = c * s;
            if (s > 1.0f) chroma = std::min(chroma, std::max(mx, c));
            const float top = mx * val[i];
            chroma *= val[i];
            static constexpr float kOffset[3] = {5.0f, 3.0f, 1.0f};  // r, g, b on the hexagon
            for (int k = 0; k < 3; ++k) {
                float e = kOffset[k] + h;
                if (e >= 6.0f) e -= 6.0f;
                o[k][i] = top - chroma * std::clamp(std::min(e, 4.0f - e), 0.0f, 1.0f);
            }
        }
    }

private:
    InputRef m_input, m_hue, m_saturation, m_value;
};

enum class BlendMode {
    Normal,
    Multiply,
    Screen,
    Overlay,
    HardLight,
    SoftLight,
    Darken,
    Lighten,
    ColorDodge,
    ColorBurn,
    Difference,
    Exclusion,
    Add,
    Subtract,
    Divide,
};

const std::vector<std::string>& blend_mode_names() {
    static const std::vector<std::string> names = {"normal",      "multiply",   "screen",     "overlay",
                                                   "hard_light",  "soft_light", "darken",     "lighten",
                                                   "color_dodge", "color_burn", "difference", "exclusion",
                                                   "add",         "subtract",   "divide"};
    return names;
}

BlendMode blend_mode(const std::string& s) {
    const auto& names = blend_mode_names();
    return static_cast<BlendMode>(std::find(names.begin(), names.end(), s) - names.begin());
}

/// B(cb, cs) of the separable blend modes of W3C Compositing and Blending Level 1 (cb the
/// backdrop: background; cs the source: foreground), and add, subtract, divide.
float hard_light(float cb, float cs) {
    return cs <= 0.5f ? cb * (2.0f * cs) : cb + (2.0f * cs - 1.0f) - cb * (2.0f * cs - 1.0f);
}

float soft_light(float cb, float cs) {
    if (cs <= 0.5f) return cb - (1.0f - 2.0f * cs) * cb * (1.0f - cb);
    const float d = cb <= 0.25f ? ((16.0f * cb - 12.0f) * cb + 4.0f) * cb : std::sqrt(cb);
    return cb + (2.0f * cs - 1.0f) * (d - cb);
}

template <class F>
void blend_plane(const float* bg, const float* fg, const float* opacity, size_t n, float* o, F f) {
    for (size_t i = 0; i < n; ++i) {
        const float a = std::clamp(opacity[i], 0.0f, 1.0f);
        o[i] = (1.0f - a) * bg[i] + a * f(bg[i], fg[i]);  // exactly B at opacity 1
    }
}

class BlendNode final : public NodeImpl {
public:
    BlendNode(const NodeArgs& a)
        : m_fg(a.input("foreground")),
          m_bg(a.input("background")),
          m_opacity(a.input("opacity")),
          m_mode(blend_mode(a.choice("mode"))) {}

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const Value fg = ctx.input(m_fg, b), bg = ctx.input(m_bg, b), op = ctx.input(m_opacity, b);
        for (int c = 0; c < out.channels(); ++c)
            blend(bg.plane(c), fg.plane(c), op.plane(0), b.n, out.mutable_plane(c));
    }

private:
    void blend(const float* bg, const float* fg, const float* op, size_t n, float* o) const {
        switch (m_mode) {
            case BlendMode::Normal:
                return blend_plane(bg, fg, op, n, o, [](float, float cs) { return cs; });
            case BlendMode::Multiply:
                return blend_plane(bg, fg, op, n, o, [](float cb, float cs) { return cb * cs; });
            case BlendMode::Screen:
                return blend_plane(bg, fg, op, n, o, [](float cb, float cs) { return cb + cs - cb * cs; });
            case BlendMode::Overlay:
                return blend_plane(bg, fg, op, n, o, [](float cb, float cs) { return hard_light(cs, cb); });
            case BlendMode::HardLight:
                return blend_plane(bg, fg, op, n, o, hard_light);
            case BlendMode::SoftLight:
                return blend_plane(bg, fg, op, n, o, soft_light);
            case BlendMode::Darken:
                return blend_plane(bg, fg, op, n, o, [](float cb, float cs) { return std::min(cb, cs); });
            case BlendMode::Lighten:
                return blend_plane(bg, fg, op, n, o, [](float cb, float cs) { return std::max(cb, cs); });
            case BlendMode::ColorDodge:
                return blend_plane(bg, fg, op, n, o, [](float cb, float cs) {
                    if (cb <= 0.0f) return 0.0f;
                    if (cs >= 1.0f) return 1.0f;
                    return std::min(1.0f, cb / (1.0f - cs));
                });
            case BlendMode::ColorBurn:
                return blend_plane(bg, fg, op, n, o, [](float cb, float cs) {
                    if (cb >= 1.0f) return 1.0f;
                    if (cs <= 0.0f) return 0.0f;
                    return 1.0f - std::min(1.0f, (1.0f - cb) / cs);
                });
            case BlendMode::Difference:
                return blend_plane(bg, fg, op, n, o, [](float cb, float cs) { return std::fabs(cb - cs); });
            case BlendMode::Exclusion:
                return blend_plane(bg, fg, op, n, o,
                                   [](float cb, float cs) { return cb + cs - 2.0f * cb * cs; });
            case BlendMode::Add:
                return blend_plane(bg, fg, op, n, o, [](float cb, float cs) { return cb + cs; });
            case BlendMode::Subtract:
                return blend_plane(bg, fg, op, n, o, [](float cb, float cs) { return cb - cs; });
            case BlendMode::Divide:
                return blend_plane(bg, fg, op, n, o, [](float cb, float cs) {
                    const float q = cs == 0.0f ? 0.0f : cb / cs;
                    return std::isfinite(q) ? q : 0.0f;
                });
        }
    }

    InputRef m_fg, m_bg, m_opacity;
    BlendMode m_mode;
};

/// Applies f to every channel of the input.
template <class F>
class ChannelwiseNode final : public NodeImpl {
public:
    ChannelwiseNode(InputRef input, F f) : m_input(input), m_f(f) {}
    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const Value v = ctx.input(m_input, b);
        for (int c = 0; c < out.channels(); ++c) {
            const float* in = v.plane(c);
            float* o = out.mutable_plane(c);
            for (size_t i = 0; i < b.n; ++i) o[i] = m_f(in[i]);
        }
    }

private:
    InputRef m_input;
    F m_f;
};

template <class F>
std::unique_ptr<NodeImpl> channelwise(InputRef input, F f) {
    return std::make_unique<ChannelwiseNode<F>>(input, f);
}

class CombineNode final : public NodeImpl {
public:
    CombineNode(InputRef r, InputRef g, InputRef b) : m_in{r, g, b} {}
    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        for (int c = 0; c < 3; ++c) std::copy_n(ctx.input(m_in[c], b).plane(0), b.n, out.mutable_plane(c));
    }

private:
    InputRef m_in[3];
};

class SplitNode final : public NodeImpl {
public:
    SplitNode(InputRef input, int channel) : m_input(input), m_channel(channel) {}
    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const Value v = ctx.input(m_input, b);
        float* o = out.mutable_plane(0);
        if (m_channel >= 0) {
            std::copy_n(v.plane(m_channel), b.n, o);
            return;
        }
        const float *r = v.plane(0), *g = v.plane(1), *bl = v.plane(2);
        for (size_t i = 0; i < b.n; ++i) o[i] = luminance(r[i], g[i], bl[i]);
    }

private:
    InputRef m_input;
    int m_channel;  // -1: luminance
};

NodeType color_type(std::string name, std::string description, std::vector<FieldSpec> fields,
                    InputType output) {
    NodeType t;
    t.name = std::move(name);
    t.group = "color";
    t.description = std::move(description);
    t.fields = std::move(fields);
    t.fixed_output = output;
    t.coordinate_free = true;
    return t;
}

}  // namespace

void register_color_nodes(NodeRegistry& r) {
    {
        NodeType t;
        t.name = "ramp";
        t.group = "color";
        t.description =
            "A colour ramp (gradient map): the input selects a colour between the stops, "
            "interpolated as 'interpolation' says (linearly by default), clamped to the first and "
            "last stop.";
        FieldSpec stops;
        stops.name = "stops";
        stops.kind = FieldKind::Stops;
        stops.doc = "[[position, value or [r, g, b]], ...] with positions in [0, 1]; linear colours.";
        stops.default_stops = {{0.0f, {0, 0, 0}}, {1.0f, {1, 1, 1}}};
        t.fields = {required_input("input", InputType::Float, "The value looked up, usually in [0, 1]."),
                    stops,
                    enum_field("interpolation", "linear", {"linear", "constant", "smooth"},
                               "Between two stops: linear; constant (the colour of the stop below); smooth "
                               "(smoothstep, flat at the stops).")};
        t.fixed_output = InputType::Color;
        t.coordinate_free = true;
        t.create = [](const NodeArgs& a) {
            const std::string& m = a.choice("interpolation");
            const RampInterpolation interpolation = m == "constant" ? RampInterpolation::Constant
                                                    : m == "smooth" ? RampInterpolation::Smooth
                                                                    : RampInterpolation::Linear;
            return std::make_unique<RampNode>(a.input("input"), a.stops("stops"), interpolation);
        };
        r.add(std::move(t));
    }
    {
        NodeType t;
        t.name = "luminance";
        t.group = "color";
        t.description =
            "Colour to float: Rec. 709 luminance 0.2126 r + 0.7152 g + 0.0722 b of linear values.";
        t.fields = {required_input("input", InputType::Color, "The colour.")};
        t.fixed_output = InputType::Float;
        t.coordinate_free = true;
        t.create = [](const NodeArgs& a) { return std::make_unique<LuminanceNode>(a.input("input")); };
        r.add(std::move(t));
    }
    {
        NodeType t = color_type(
            "hsv_adjust",
            "Shifts the hue and scales the saturation and value of a colour (hexcone HSV, on linear "
            "values). Hue 0, saturation 1 and value 1 leave the colour as it is; saturation 0 gives "
            "the grey max(r, g, b) * value.",
            {required_input("input", InputType::Color, "The colour."),
             input_field("hue", InputType::Float, 0.0, "Hue shift, in turns (1 is a full turn: no change)."),
             input_field(
                 "saturation", InputType::Float, 1.0,
                 "Saturation factor (0: grey; above 1 stops at full saturation; negatives count as 0)."),
             input_field("value", InputType::Float, 1.0, "Value (brightness) factor.")},
            InputType::Color);
        t.create = [](const NodeArgs& a) {
            return std::make_unique<HsvAdjustNode>(a.input("input"), a.input("hue"), a.input("saturation"),
                                                   a.input("value"));
        };
        r.add(std::move(t));
    }
    {
        NodeType t = color_type(
            "blend",
            "Blends a foreground over a background: (1 - opacity) * background + opacity * "
            "B(background, foreground), per channel, with B the mode's function. The modes from normal "
            "to exclusion are the separable blend modes of W3C Compositing and Blending Level 1 (overlay "
            "is hard_light with the layers swapped; soft_light is the W3C and PDF formula, which departs "
            "from Photoshop's for backgrounds below 0.25); add and subtract are background + and - "
            "foreground, divide is background / foreground (0 where that is not finite). Floats or "
            "colours.",
            {input_field("foreground", InputType::Any, 1.0, "The layer on top (the W3C source)."),
             input_field("background", InputType::Any, 0.0, "The layer below (the W3C backdrop)."),
             input_field(
                 "opacity", InputType::Float, 1.0,
                 "How much of the blend replaces the background, clamped to [0, 1]: a constant or a mask."),
             enum_field("mode", "normal", blend_mode_names(), "The blend function B.")},
            InputType::Any);
        t.create = [](const NodeArgs& a) { return std::make_unique<BlendNode>(a); };
        r.add(std::move(t));
    }
    {
        NodeType t = color_type(
            "levels",
            "Levels, as in Photoshop and Substance: per channel, t = clamp((input - in_low) / (in_high - "
            "in_low), 0, 1) ^ (1 / gamma), then out_low + t * (out_high - out_low).",
            {required_input("input", InputType::Any, "The value or colour."),
             number_field("in_low", 0.0, -1e6, 1e6, "Input black point: maps to out_low."),
             number_field("in_high", 1.0, -1e6, 1e6, "Input white point: maps to out_high."),
             number_field("gamma", 1.0, 0.01, 100.0, "Midtone gamma: above 1 brightens the midtones."),
             number_field("out_low", 0.0, -1e6, 1e6, "Output black level."),
             number_field("out_high", 1.0, -1e6, 1e6, "Output white level (below out_low inverts).")},
            InputType::Any);
        t.check = [](const NodeArgs& a, NodeReporter& rep) {
            if (!(a.number("in_high") > a.number("in_low")))
                rep.error("in_high", "must be greater than 'in_low'");
        };
        t.create = [](const NodeArgs& a) {
            const auto lo = static_cast<float>(a.number("in_low"));
            const auto scale = static_cast<float>(1.0 / (a.number("in_high") - a.number("in_low")));
            const auto out_lo = static_cast<float>(a.number("out_low"));
            const auto out_range = static_cast<float>(a.number("out_high") - a.number("out_low"));
            const double gamma = a.number("gamma");
            if (gamma == 1.0)
                return channelwise(a.input("input"), [=](float v) {
                    return out_lo + std::clamp((v - lo) * scale, 0.0f, 1.0f) * out_range;
                });
            const auto e = static_cast<float>(1.0 / gamma);
            return channelwise(a.input("input"), [=](float v) {
                return out_lo + std::pow(std::clamp((v - lo) * scale, 0.0f, 1.0f), e) * out_range;
            });
        };
        r.add(std::move(t));
    }
    {
        NodeType t =
            color_type("invert", "1 - input, per channel (a negative of values in [0, 1]).",
                       {required_input("input", InputType::Any, "The value or colour.")}, InputType::Any);
        t.create = [](const NodeArgs& a) {
            return channelwise(a.input("input"), [](float v) { return 1.0f - v; });
        };
        r.add(std::move(t));
    }
    {
        NodeType t = color_type("combine", "Three floats to a colour (r, g, b).",
                                {input_field("r", InputType::Float, 0.0, "Red channel."),
                                 input_field("g", InputType::Float, 0.0, "Green channel."),
                                 input_field("b", InputType::Float, 0.0, "Blue channel.")},
                                InputType::Color);
        t.create = [](const NodeArgs& a) {
            return std::make_unique<CombineNode>(a.input("r"), a.input("g"), a.input("b"));
        };
        r.add(std::move(t));
    }
    {
        NodeType t = color_type(
            "split",
            "One channel of a colour as a float: r, g, b, or the Rec. 709 luminance (as 'luminance').",
            {required_input("input", InputType::Color, "The colour."),
             enum_field("channel", "r", {"r", "g", "b", "luminance"}, "Which channel.")},
            InputType::Float);
        t.create = [](const NodeArgs& a) {
            const std::string& c = a.choice("channel");
            const int channel = c == "r" ? 0 : c == "g" ? 1 : c == "b" ? 2 : -1;
            return std::make_unique<SplitNode>(a.input("input"), channel);
        };
        r.add(std::move(t));
    }
}

}  // namespace texgraph
