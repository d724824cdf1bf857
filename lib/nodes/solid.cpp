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

/// The distance from p to a point, a line through the centre along `direction`, or the
/// plane through the centre with normal `direction`.
enum class DistanceTo { Point, Line, Plane };

struct DistanceGeometry {
    DistanceTo to = DistanceTo::Point;
    float center[3] = {};
    float dir[3] = {0, 0, 1};  // unit length

    DistanceGeometry(DistanceTo t, const std::array<double, 3>& c, const std::array<double, 3>& d) : to(t) {
        const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int k = 0; k < 3; ++k) {
            center[k] = static_cast<float>(c[k]);
            dir[k] = static_cast<float>(d[k] / len);
        }
    }

    /// Distances for every point of the block.
    void eval(const Block& b, float* out) const {
        for (size_t i = 0; i < b.n; ++i) {
            const float dx = b.x[i] - center[0], dy = b.y[i] - center[1], dz = b.z[i] - center[2];
            const float along = dx * dir[0] + dy * dir[1] + dz * dir[2];
            switch (to) {
                case DistanceTo::Point:
                    out[i] = std::sqrt(dx * dx + dy * dy + dz * dz);
                    break;
                case DistanceTo::Line: {
                    const float ex = dx - along * dir[0], ey = dy - along * dir[1], ez = dz - along * dir[2];
                    out[i] = std::sqrt(ex * ex + ey * ey + ez * ez);
                    break;
                }
                case DistanceTo::Plane:
                    out[i] = std::fabs(along);
                    break;
            }
        }
    }
};

DistanceTo distance_to(const std::string& s) {
    return s == "line" ? DistanceTo::Line : s == "plane" ? DistanceTo::Plane : DistanceTo::Point;
}

void check_direction(const NodeArgs& a, NodeReporter& r, const char* field) {
    const auto d = a.vector(field);
    if (std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) < 1e-9)
        r.error(field, "must not be the zero vector");
}

class DistanceNode final : public NodeImpl {
public:
    explicit DistanceNode(const NodeArgs& a)
        : m_geometry(distance_to(a.choice("to")), a.vector("center"), a.vector("direction")) {}
    void eval(EvalContext&, const Block& b, const Value& out) const override {
        m_geometry.eval(b, out.mutable_plane(0));
    }

private:
    DistanceGeometry m_geometry;
};

enum class RingProfile { Sine, Saw, Triangle };

/// Growth rings: a periodic profile of the distance to the trunk's axis, shifted by a
/// distortion so that the rings wobble like real wood.
class RingsNode final : public NodeImpl {
public:
    explicit RingsNode(const NodeArgs& a)
        : m_geometry(DistanceTo::Line, a.vector("center"), a.vector("axis")),
          m_distortion(a.input("distortion")),
          m_rings(static_cast<float>(a.number("rings"))),
          m_strength(static_cast<float>(a.number("strength"))),
          m_phase(static_cast<float>(a.number("phase"))),
          m_profile(a.choice("profile") == "saw"        ? RingProfile::Saw
                    : a.choice("profile") == "triangle" ? RingProfile::Triangle
                                                        : RingProfile::Sine) {}

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        float* o = out.mutable_plane(0);
        m_geometry.eval(b, o);
        const Value d = ctx.input(m_distortion, b);
        const float* dist = d.plane(0);
        for (size_t i = 0; i < b.n; ++i) {
            float t = m_rings * o[i] + m_strength * dist[i] + m_phase;
            t -= std::floor(t);
            switch (m_profile) {
                case RingProfile::Sine:
                    o[i] = 0.5f - 0.5f * std::cos(6.28318530717958647692f * t);
                    break;
                case RingProfile::Saw:
                    o[i] = t;
                    break;
                case RingProfile::Triangle:
                    o[i] = 1.0f - std::fabs(2.0f * t - 1.0f);
                    break;
            }
        }
    }

private:
    DistanceGeometry m_geometry;
    InputRef m_distortion;
    float m_rings, m_strength, m_phase;
    RingProfile m_profile;
};

enum class SphericalOutput { Gradient, Radius, Longitude, Latitude };

/// Spherical coordinates about a centre, with the pole along +z.
class SphericalNode final : public NodeImpl {
public:
    explicit SphericalNode(const NodeArgs& a) : m_radius(static_cast<float>(a.number("radius"))) {
        const auto c = a.vector("center");
        for (int k = 0; k < 3; ++k) m_center[k] = static_cast<float>(c[k]);
        const std::string& o = a.choice("output");
        m_output = o == "radius"      ? SphericalOutput::Radius
                   : o == "longitude" ? SphericalOutput::Longitude
                   : o == "latitude"  ? SphericalOutput::Latitude
                                      : SphericalOutput::Gradient;
    }

    void eval(EvalContext&, const Block& b, const Value& out) const override {
        constexpr float kInvTwoPi = 0.159154943091895335769f, kInvPi = 0.318309886183790671538f;
        float* o = out.mutable_plane(0);
        for (size_t i = 0; i < b.n; ++i) {
            const float dx = b.x[i] - m_center[0], dy = b.y[i] - m_center[1], dz = b.z[i] - m_center[2];
            const float r = std::sqrt(dx * dx + dy * dy + dz * dz);
            switch (m_output) {
                case SphericalOutput::Gradient:
                    o[i] = std::max(0.0f, 1.0f - r / m_radius);
                    break;
                case SphericalOutput::Radius:
                    o[i] = r;
                    break;
                case SphericalOutput::Longitude: {
                    const float lon = std::atan2(dy, dx) * kInvTwoPi;  // (-0.5, 0.5]
                    o[i] = lon < 0.0f ? lon + 1.0f : lon;
                    break;
                }
                case SphericalOutput::Latitude:
                    // 0 at the +z pole, 1 at the -z pole; the centre itself counts as the equator.
                    o[i] = r > 0.0f ? std::acos(std::clamp(dz / r, -1.0f, 1.0f)) * kInvPi : 0.5f;
                    break;
            }
        }
    }

private:
    float m_center[3];
    float m_radius;
    SphericalOutput m_output;
};

void add_distance_nodes(NodeRegistry& r) {
    {
        NodeType t;
        t.name = "distance";
        t.group = "solid";
        t.description =
            "The distance from the point to a point (the centre), a line (through the centre along "
            "the direction) or a plane (through the centre, normal to the direction), in units of "
            "the coordinates: the raw material of rings, shells and falloffs.";
        t.fields = {
            enum_field("to", "point", {"point", "line", "plane"}, "What the distance is measured to."),
            vector_field("center", {0.5, 0.5, 0.5}, -1e6, 1e6,
                         "The point, a point of the line or of the plane."),
            vector_field("direction", {0, 0, 1}, -1e6, 1e6,
                         "The line's direction or the plane's normal (any length but zero)."),
        };
        t.fixed_output = InputType::Float;
        t.tileable = false;
        t.check = [](const NodeArgs& a, NodeReporter& rep) { check_direction(a, rep, "direction"); };
        t.create = [](const NodeArgs& a) { return std::make_unique<DistanceNode>(a); };
        r.add(std::move(t));
    }
    {
        NodeType t;
        t.name = "rings";
        t.group = "solid";
        t.description =
            "Wood's growth rings: a periodic profile of rings * d + strength * distortion + phase, "
            "where d is the distance to the trunk axis (the line through the centre along the "
            "axis), in [0, 1]. Cut across the axis it shows end grain (circles), along it a "
            "plank's stripes.";
        t.fields = {
            vector_field("center", {0.5, 0.5, 0.5}, -1e6, 1e6, "A point on the trunk axis."),
            vector_field("axis", {0, 0, 1}, -1e6, 1e6, "Direction of the trunk (any length but zero)."),
            number_field("rings", 8.0, 0.0, 1e4, "Rings per unit of distance from the axis."),
            input_field("distortion", InputType::Float, 0.0, "Shifts the rings, e.g. a noise for wobble."),
            number_field("strength", 1.0, -1e4, 1e4, "Distortion amount, in rings per unit of distortion."),
            number_field("phase", 0.0, -1e4, 1e4, "Phase offset, in rings."),
            enum_field("profile", "sine", {"sine", "saw", "triangle"},
                       "Shape of one ring: sine (0.5 - 0.5 cos), saw (rises, then drops: early and late "
                       "wood) or triangle."),
        };
        t.fixed_output = InputType::Float;
        t.tileable = false;
        t.check = [](const NodeArgs& a, NodeReporter& rep) { check_direction(a, rep, "axis"); };
        t.bandwidth = [](const NodeArgs& a, double inputs) {
            return std::fabs(a.number("rings")) + std::fabs(a.number("strength")) * inputs;
        };
        t.create = [](const NodeArgs& a) { return std::make_unique<RingsNode>(a); };
        r.add(std::move(t));
    }
    NodeType t;
    t.name = "spherical";
    t.group = "solid";
    t.description =
        "Spherical coordinates about a centre, pole along +z: 'gradient' falls linearly from 1 at "
        "the centre to 0 at the radius (0 beyond), 'radius' is the distance, 'longitude' the angle "
        "about z in [0, 1) (0 along +x, a quarter along +y), 'latitude' the angle from the +z "
        "pole in [0, 1].";
    t.fields = {
        vector_field("center", {0.5, 0.5, 0.5}, -1e6, 1e6, "Centre, [x, y, z]."),
        number_field("radius", 0.5, 1e-6, 1e6, "Where the gradient reaches 0."),
        enum_field("output", "gradient", {"gradient", "radius", "longitude", "latitude"},
                   "Which coordinate."),
    };
    t.fixed_output = InputType::Float;
    t.tileable = false;
    t.create = [](const NodeArgs& a) { return std::make_unique<SphericalNode>(a); };
    r.add(std::move(t));
}

}  // namespace

void register_solid_nodes(NodeRegistry& r) {
    add_distance_nodes(r);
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
