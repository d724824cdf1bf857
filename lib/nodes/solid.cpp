// Solid (volumetric) texture family: functions of the 3D point, such as marble's bands and
// the spherical falloff of a cloud.

#include <algorithm>
#include <cmath>

#include "nodes/nodes.hpp"

namespace texgraph {

namespace {

class BandsNode final : public NodeImpl {
public:
    explicit BandsNode(const NodeArgs& a)
        : m_distortion_input(a.input("distortion")),
          m_strength(static_cast<float>(a.number("strength"))),
          m_phase(static_cast<float>(a.number("phase"))) {
        const auto w = a.vector("waves");
        for (int k = 0; k < 3; ++k) m_waves[k] = static_cast<float>(a.tileable ? std::round(w[k]) : w[k]);
    }

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const Value d = ctx.input(m_distortion_input, b);
        const float* dist = d.plane(0);
        float* o = out.mutable_plane(0);
        for (size_t i = 0; i < b.n; ++i) {
            float ph = m_waves[0] * b.x[i] + m_waves[1] * b.y[i] + m_waves[2] * b.z[i] +
                       m_strength * dist[i] + m_phase;
            ph -= std::floor(ph);  // keeps sin's argument small, hence accurate
            o[i] = 0.5f + 0.5f * std::sin(6.28318530717958647692f * ph);
        }
    }

private:
    InputRef m_distortion_input;
    float m_strength, m_phase;
    float m_waves[3];
};

/// 1 inside the sphere's core, a smoothstep down to 0 at its radius.
class SphereNode final : public NodeImpl {
public:
    explicit SphereNode(const NodeArgs& a) {
        const auto c = a.vector("center");
        for (int k = 0; k < 3; ++k) m_center[k] = static_cast<float>(c[k]);
        m_radius = static_cast<float>(a.number("radius"));
        m_inner = m_radius * (1.0f - static_cast<float>(a.number("softness")));
    }

    void eval(EvalContext&, const Block& b, const Value& out) const override {
        float* o = out.mutable_plane(0);
        const float width = m_radius - m_inner;
        for (size_t i = 0; i < b.n; ++i) {
            const float dx = b.x[i] - m_center[0], dy = b.y[i] - m_center[1], dz = b.z[i] - m_center[2];
            const float d = std::sqrt(dx * dx + dy * dy + dz * dz);
            if (!(width > 0.0f)) {  // a hard edge
                o[i] = d < m_radius ? 1.0f : 0.0f;
                continue;
            }
            const float t = std::clamp((m_radius - d) / width, 0.0f, 1.0f);
            o[i] = t * t * (3.0f - 2.0f * t);
        }
    }

private:
    float m_center[3];
    float m_radius, m_inner;
};

}  // namespace

void register_solid_nodes(NodeRegistry& r) {
    {
        NodeType t;
        t.name = "sphere";
        t.group = "solid";
        t.description =
            "A spherical falloff, the envelope of a cloud or a puff of smoke: 1 within (1 - softness) * "
            "radius of the centre, a smoothstep down to 0 at the radius, 0 beyond. A 2D bake sees its "
            "z = 0 cross-section.";
        t.fields = {
            vector_field("center", {0.5, 0.5, 0.5}, -1e6, 1e6, "Centre of the sphere, [x, y, z]."),
            number_field("radius", 0.5, 1e-6, 1e6, "Radius: the value is 0 from here out."),
            number_field("softness", 0.5, 0.0, 1.0,
                         "Fraction of the radius over which the value falls from 1 to 0 (0: a hard edge)."),
        };
        t.fixed_output = InputType::Float;
        t.tileable = false;
        t.create = [](const NodeArgs& a) { return std::make_unique<SphereNode>(a); };
        r.add(std::move(t));
    }
    NodeType t;
    t.name = "bands";
    t.group = "solid";
    t.description =
        "Parallel sine bands, the base of marble: 0.5 + 0.5 sin(2 pi (waves . p + strength * "
        "distortion + phase)), in [0, 1]. With a tileable graph the wave counts are rounded to "
        "integers, so the bands tile whenever the distortion does.";
    t.fields = {
        vector_field("waves", {4, 0, 0}, -4096, 4096, "Number of bands per unit along x, y and z."),
        input_field("distortion", InputType::Float, 0.0,
                    "Shifts the bands, e.g. a turbulence for marble veins."),
        number_field("strength", 1.0, -1e4, 1e4,
                     "Distortion amount, in band periods per unit of distortion."),
        number_field("phase", 0.0, -1e4, 1e4, "Phase offset, in band periods."),
    };
    t.fixed_output = InputType::Float;
    t.check = [](const NodeArgs& a, NodeReporter& rep) {
        if (!a.tileable) return;
        for (double w : a.vector("waves"))
            if (w != std::round(w)) {
                rep.warning("waves", "is rounded to whole bands so that the texture tiles");
                return;
            }
    };
    t.bandwidth = [](const NodeArgs& a, double inputs) {
        double waves = 0.0;
        for (double w : a.vector("waves")) waves = std::max(waves, std::fabs(w));
        return waves + std::fabs(a.number("strength")) * inputs;
    };
    t.create = [](const NodeArgs& a) { return std::make_unique<BandsNode>(a); };
    r.add(std::move(t));
}

}  // namespace texgraph
