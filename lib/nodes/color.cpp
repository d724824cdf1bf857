// Colour family: ramps and conversions between floats and colours.

#include <algorithm>

#include "nodes/nodes.hpp"

namespace texgraph {

namespace {

class RampNode final : public NodeImpl {
public:
    RampNode(InputRef input, std::vector<RampStop> stops) : m_input(input), m_stops(std::move(stops)) {}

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
            const float f = (x - s0.position) / (s1.position - s0.position);
            r[i] = s0.color[0] + (s1.color[0] - s0.color[0]) * f;
            g[i] = s0.color[1] + (s1.color[1] - s0.color[1]) * f;
            bl[i] = s0.color[2] + (s1.color[2] - s0.color[2]) * f;
        }
    }

private:
    InputRef m_input;
    std::vector<RampStop> m_stops;
};

class LuminanceNode final : public NodeImpl {
public:
    explicit LuminanceNode(InputRef input) : m_input(input) {}
    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const Value v = ctx.input(m_input, b);
        const float *r = v.plane(0), *g = v.plane(1), *bl = v.plane(2);
        float* o = out.mutable_plane(0);
        for (size_t i = 0; i < b.n; ++i) o[i] = 0.2126f * r[i] + 0.7152f * g[i] + 0.0722f * bl[i];
    }

private:
    InputRef m_input;
};

}  // namespace

void register_color_nodes(NodeRegistry& r) {
    {
        NodeType t;
        t.name = "ramp";
        t.group = "color";
        t.description =
            "A colour ramp (gradient map): the input selects a colour between the stops, "
            "interpolated linearly, clamped to the first and last stop.";
        FieldSpec stops;
        stops.name = "stops";
        stops.kind = FieldKind::Stops;
        stops.doc = "[[position, value or [r, g, b]], ...] with positions in [0, 1]; linear colours.";
        stops.default_stops = {{0.0f, {0, 0, 0}}, {1.0f, {1, 1, 1}}};
        t.fields = {required_input("input", InputType::Float, "The value looked up, usually in [0, 1]."),
                    stops};
        t.fixed_output = InputType::Color;
        t.coordinate_free = true;
        t.create = [](const NodeArgs& a) {
            return std::make_unique<RampNode>(a.input("input"), a.stops("stops"));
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
}

}  // namespace texgraph
