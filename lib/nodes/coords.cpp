// Coordinate family: the point being evaluated, and nodes that move it.

#include <algorithm>
#include <cmath>

#include "nodes/nodes.hpp"

namespace texgraph {

namespace {

using Mat3 = std::array<std::array<double, 3>, 3>;

Mat3 mul(const Mat3& a, const Mat3& b) {
    Mat3 m{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) m[i][j] += a[i][k] * b[k][j];
    return m;
}

/// Rotation by `deg` degrees about axis `axis` (0 = x, 1 = y, 2 = z), right-handed.
Mat3 rotation(int axis, double deg) {
    const double r = deg * M_PI / 180.0;
    // Exact values for quarter turns keep tileable 90-degree rotations exact.
    double c = std::cos(r), s = std::sin(r);
    if (std::fmod(deg, 90.0) == 0.0) {
        c = std::round(c);
        s = std::round(s);
    }
    const int i = (axis + 1) % 3, j = (axis + 2) % 3;
    Mat3 m{};
    m[axis][axis] = 1.0;
    m[i][i] = c;
    m[i][j] = -s;
    m[j][i] = s;
    m[j][j] = c;
    return m;
}

class TransformNode final : public NodeImpl {
public:
    explicit TransformNode(const NodeArgs& a) : m_input(a.input("input")) {
        const auto t = a.vector("translate"), r = a.vector("rotate"), s = a.vector("scale"),
                   pv = a.vector("pivot");
        // The texture is scaled, then rotated (x, then y, then z), then translated, about the
        // pivot. The input therefore sees p' = pivot + S^-1 R^-1 (p - pivot - translate).
        const Mat3 rot = mul(rotation(2, r[2]), mul(rotation(1, r[1]), rotation(0, r[0])));
        Mat3 inv{};
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) inv[i][j] = rot[j][i] / s[i];  // S^-1 R^T
        double off[3];
        for (int i = 0; i < 3; ++i) {
            off[i] = pv[i];
            for (int j = 0; j < 3; ++j) off[i] -= inv[i][j] * (pv[j] + t[j]);
        }
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) m_m[i][j] = static_cast<float>(inv[i][j]);
            m_off[i] = static_cast<float>(off[i]);
        }
        m_keeps_z_const = m_m[2][0] == 0.0f && m_m[2][1] == 0.0f;
        m_inv = inv;
        // How far apart the input's samples are: the longest image of a unit step.
        for (int j = 0; j < 3; ++j) {
            double len = 0.0;
            for (int i = 0; i < 3; ++i) len += inv[i][j] * inv[i][j];
            m_stretch = std::max(m_stretch, static_cast<float>(std::sqrt(len)));
        }
    }

    /// How much the transform stretches distances into its input's coordinates (the longest
    /// image of a unit step): it scales sample spacings and frequencies.
    float stretch() const { return m_stretch; }

    /// The domain period the input sees: each input axis takes the period of the output axis
    /// it comes from, divided by the scale. (Exact for quarter turns; other rotations do not
    /// tile, and validation says so.)
    Period input_period(const Period& own) const {
        Period p{};
        for (int i = 0; i < 3; ++i) {
            int from = -1, nonzero = 0;
            for (int j = 0; j < 3; ++j)
                if (m_inv[i][j] != 0.0) {
                    from = j;
                    ++nonzero;
                }
            p[i] = nonzero == 1 ? own[from] * std::fabs(m_inv[i][from]) : own[i];
        }
        return p;
    }

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const float zc = m_m[2][2] * b.z_value + m_off[2];
        Block moved = ctx.derive(b, b.z_const && m_keeps_z_const, zc, input_period(b.period), m_stretch);
        float* x = moved.storage.mutable_plane(0);
        float* y = moved.storage.mutable_plane(1);
        float* z = moved.storage.mutable_plane(2);
        for (size_t i = 0; i < b.n; ++i) {
            const float px = b.x[i], py = b.y[i], pz = b.z[i];
            x[i] = m_m[0][0] * px + m_m[0][1] * py + m_m[0][2] * pz + m_off[0];
            y[i] = m_m[1][0] * px + m_m[1][1] * py + m_m[1][2] * pz + m_off[1];
            z[i] = m_m[2][0] * px + m_m[2][1] * py + m_m[2][2] * pz + m_off[2];
        }
        const Value v = ctx.input(m_input, moved);
        for (int c = 0; c < out.channels(); ++c) std::copy_n(v.plane(c), b.n, out.mutable_plane(c));
    }

private:
    InputRef m_input;
    float m_m[3][3];
    float m_off[3];
    bool m_keeps_z_const = true;
    Mat3 m_inv{};
    float m_stretch = 0.0f;
};

bool is_integer(double v) { return v == std::round(v); }

class PositionNode final : public NodeImpl {
public:
    explicit PositionNode(int axis) : m_axis(axis) {}
    void eval(EvalContext&, const Block& b, const Value& out) const override {
        const float* src[3] = {b.x, b.y, b.z};
        if (m_axis >= 0) {
            std::copy_n(src[m_axis], b.n, out.mutable_plane(0));
            return;
        }
        for (int c = 0; c < 3; ++c) std::copy_n(src[c], b.n, out.mutable_plane(c));
    }

private:
    int m_axis;  // -1: all three as a colour
};

int position_axis(const NodeArgs& a) {
    const std::string& s = a.choice("axis");
    return s == "x" ? 0 : s == "y" ? 1 : s == "z" ? 2 : -1;
}

}  // namespace

void register_coords_nodes(NodeRegistry& r) {
    {
        NodeType t;
        t.name = "transform";
        t.group = "coords";
        t.description =
            "Scales, rotates and translates its input (in that order, about the pivot): the input "
            "is evaluated at pivot + S^-1 R^-1 (p - pivot - translate). Keeps tiling for "
            "translations, quarter turns about z and scales of 1/n.";
        t.fields = {
            required_input("input", InputType::Any, "The texture to move."),
            vector_field("translate", {0, 0, 0}, -1e6, 1e6, "Offset of the texture, [x, y, z]."),
            vector_field("rotate", {0, 0, 0}, -3600, 3600,
                         "Rotation in degrees about x, y, z (applied x first); 2D textures use z."),
            vector_field("scale", {1, 1, 1}, -1e6, 1e6,
                         "Size of the texture, per axis; 0.5 repeats it twice. Must not be 0."),
            vector_field("pivot", {0.5, 0.5, 0.5}, -1e6, 1e6, "Centre of rotation and scaling."),
        };
        t.fixed_output = InputType::Any;
        t.check = [](const NodeArgs& a, NodeReporter& rep) {
            const auto s = a.vector("scale"), rot = a.vector("rotate");
            for (double v : s)
                if (std::fabs(v) < 1e-6)
                    return rep.error("scale", "must not have a component within 1e-6 of zero");
            if (!a.tileable) return;
            if (rot[0] != 0.0 || rot[1] != 0.0 || std::fmod(rot[2], 90.0) != 0.0)
                rep.warning("rotate", "makes the texture stop tiling (only quarter turns about z tile)");
            if (!is_integer(1.0 / s[0]) || !is_integer(1.0 / s[1]))
                rep.warning("scale", "makes the texture stop tiling (only scales 1/n tile)");
        };
        t.input_periods = [](const NodeArgs& a, const Period& own) {
            return std::vector<Period>{TransformNode(a).input_period(own)};
        };
        t.bandwidth = [](const NodeArgs& a, double inputs) {
            // Samples `stretch` times further apart in the input: frequencies that much higher.
            return inputs * TransformNode(a).stretch();
        };
        t.create = [](const NodeArgs& a) { return std::make_unique<TransformNode>(a); };
        r.add(std::move(t));
    }
    {
        NodeType t;
        t.name = "position";
        t.group = "coords";
        t.description =
            "The point being evaluated: (u, v, 0) in a 2D bake, (x, y, z) in a 3D bake. 'xyz' "
            "gives a colour, 'x', 'y' or 'z' a float. The coordinates themselves do not wrap, so "
            "this node does not tile (periodic functions of it, like 'bands', do).";
        t.fields = {enum_field("axis", "xyz", {"xyz", "x", "y", "z"}, "Which coordinates.")};
        t.output_type = [](const NodeArgs& a) {
            return position_axis(a) < 0 ? ValueType::Color : ValueType::Float;
        };
        t.tileable = false;
        t.create = [](const NodeArgs& a) { return std::make_unique<PositionNode>(position_axis(a)); };
        r.add(std::move(t));
    }
}

}  // namespace texgraph
