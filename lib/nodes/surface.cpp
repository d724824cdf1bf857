// Surface family: what a material needs from a height field (normals, bumps, curvature,
// ambient occlusion). Each node evaluates its height input at points moved around the point
// being evaluated (finite differences, samples along rays), so it stays procedural: any
// height graph, at any resolution, and tileable when the height is, since the moves are
// translations that keep the domain period.
//
// Units: heights are in units of the texture's width (the u extent of the unit square) times
// `strength`, and distances in texture units, so slopes and results do not depend on the
// bake's resolution. The finite-difference step is one texel of the bake unless `distance`
// sets it (Block::texel; 1/1024 outside bakes).

#include <algorithm>
#include <cmath>

#include "nodes/nodes.hpp"
#include "nodes/surface_kernels.hpp"

namespace texgraph {

namespace {

/// The step used when neither the node nor the block names one (blocks outside a bake).
constexpr float kDefaultStep = 1.0f / 1024.0f;

/// The finite-difference step: the node's `distance`, else one texel of the bake.
float step_for(float distance, const Block& b) {
    if (distance > 0.0f) return distance;
    return b.texel > 0.0f ? b.texel : kDefaultStep;
}

/// The input at the block's points moved by (dx, dy), in the block's own period.
Value at_offset(EvalContext& ctx, const InputRef& in, const Block& b, float dx, float dy) {
    if (in.is_constant()) return ctx.input(in, b);
    Block moved = ctx.derive(b, b.z_const, b.z_value, b.period);
    float* x = moved.storage.mutable_plane(0);
    float* y = moved.storage.mutable_plane(1);
    float* z = moved.storage.mutable_plane(2);
    for (size_t i = 0; i < b.n; ++i) {
        x[i] = b.x[i] + dx;
        y[i] = b.y[i] + dy;
    }
    std::copy_n(b.z, b.n, z);
    return ctx.input(in, moved);
}

/// The height moved by (dx, dy) at every point of the block, for the kernels
/// (surface_kernels.hpp).
auto mover(EvalContext& ctx, const InputRef& height, const Block& b) {
    return [&ctx, &height, &b](float dx, float dy) { return at_offset(ctx, height, b, dx, dy); };
}

/// What normal_from_height and bump share: the height, its gradient's settings and the
/// normal-map convention.
struct SlopeSettings {
    explicit SlopeSettings(const NodeArgs& a)
        : height(a.input(a.has("height") ? "height" : "input")), normal(a) {}
    InputRef height;
    surface::NormalSettings normal;

    void slopes(EvalContext& ctx, const Block& b, float* sx, float* sy) const {
        if (height.is_constant()) {
            std::fill_n(sx, b.n, 0.0f);
            std::fill_n(sy, b.n, 0.0f);
            return;
        }
        normal.slopes(mover(ctx, height, b), b.n, step_for(normal.distance, b), sx, sy);
    }
};

/// Writes normalize(-sx, -sy, 1) encoded as 0.5 n + 0.5 into out's three planes.
void encode_normal(const float* sx, const float* sy, size_t n, const Value& out) {
    surface::encode_normal(sx, sy, n, out.mutable_plane(0), out.mutable_plane(1), out.mutable_plane(2));
}

class NormalFromHeightNode final : public NodeImpl {
public:
    explicit NormalFromHeightNode(const NodeArgs& a) : m_s(a) {}
    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const Value sx = ctx.alloc(1), sy = ctx.alloc(1);
        m_s.slopes(ctx, b, sx.mutable_plane(0), sy.mutable_plane(0));
        encode_normal(sx.plane(0), sy.plane(0), b.n, out);
    }

private:
    SlopeSettings m_s;
};

/// Adds the height's slopes to the base normal's: the normal of the base surface with the
/// scaled height added to it (exact when the base normal is itself a height's normal).
class BumpNode final : public NodeImpl {
public:
    explicit BumpNode(const NodeArgs& a) : m_s(a), m_normal(a.input("normal")) {}
    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        const Value sx = ctx.alloc(1), sy = ctx.alloc(1);
        float *x = sx.mutable_plane(0), *y = sy.mutable_plane(0);
        m_s.slopes(ctx, b, x, y);
        const Value base = ctx.input(m_normal, b);
        const float *r = base.plane(0), *g = base.plane(1), *bl = base.plane(2);
        for (size_t i = 0; i < b.n; ++i) {
            // The base normal's slopes: n = normalize(-sx, -sy, 1) <=> s = -n.xy / n.z. A base
            // facing sideways (or away) keeps a z of 1e-3, not 0, so slopes stay finite.
            const float nx = 2.0f * r[i] - 1.0f, ny = 2.0f * g[i] - 1.0f;
            const float nz = std::max(2.0f * bl[i] - 1.0f, 1e-3f);
            x[i] -= nx / nz;
            y[i] -= ny / nz;
        }
        encode_normal(x, y, b.n, out);
    }

private:
    SlopeSettings m_s;
    InputRef m_normal;
};

/// 0.5 + 0.5 tanh(-strength * laplacian): above 0.5 on convex ground (ridges, bump tops),
/// below in concave (creases, pits).
class CurvatureNode final : public NodeImpl {
public:
    explicit CurvatureNode(const NodeArgs& a)
        : m_height(a.input("input")),
          m_strength(static_cast<float>(a.number("strength"))),
          m_distance(static_cast<float>(a.number("distance"))) {}
    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        float* o = out.mutable_plane(0);
        if (m_height.is_constant()) {
            std::fill_n(o, b.n, 0.5f);
            return;
        }
        surface::curvature(mover(ctx, m_height, b), b.n, step_for(m_distance, b), m_strength, o);
    }

private:
    InputRef m_height;
    float m_strength;
    float m_distance;
};

/// Horizon-based ambient occlusion of a height field: along `directions` lines through the
/// point, searched both ways at `samples` steps out to `radius`, the highest elevation of the
/// height above the point's tangent line; each side of a line sees the sky above that
/// horizon, cos^2 of its elevation (cosine-weighted), and the result is the mean over sides.
class AmbientOcclusionNode final : public NodeImpl {
public:
    explicit AmbientOcclusionNode(const NodeArgs& a) : m_height(a.input("input")), m_s(a) {}

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        float* o = out.mutable_plane(0);
        if (m_height.is_constant()) {
            std::fill_n(o, b.n, 1.0f);
            return;
        }
        const Value best_pos = ctx.alloc(1), best_neg = ctx.alloc(1), slope = ctx.alloc(1);
        m_s.run(mover(ctx, m_height, b), b.n, o, best_pos.mutable_plane(0), best_neg.mutable_plane(0),
                slope.mutable_plane(0));
    }

private:
    InputRef m_height;
    surface::OcclusionSettings m_s;
};

FieldSpec strength_field(double default_value, std::string doc) {
    return number_field("strength", default_value, 0, 1e4, std::move(doc));
}

FieldSpec distance_field() {
    return number_field("distance", 0, 0, 1,
                        "The finite-difference step in texture units; 0: one texel of the bake (1/1024 "
                        "outside bakes). Larger steps smooth out fine detail.");
}

std::vector<FieldSpec> slope_fields() {
    return {
        strength_field(1,
                       "Height scale: the height is taken in units of the texture's width times this (with "
                       "1, a height rising by 1 across the texture slopes at 45 degrees)."),
        enum_field(
            "method", "sobel", {"sobel", "central"},
            "'sobel' (central differences smoothed across, 8 samples) or 'central' (4 samples). Both are "
            "exact on linear slopes."),
        enum_field("convention", "opengl", {"opengl", "directx"},
                   "Normal-map convention: 'opengl' has green pointing up the image (+Y, Blender, Godot, "
                   "Unity, glTF), 'directx' down (-Y, Unreal)."),
        distance_field(),
    };
}

FieldSpec mode_field() {
    return enum_field(
        "mode", "procedural", {"procedural", "raster"},
        "'procedural': the height is evaluated again at every sample's point (exact at any point, through "
        "transforms and previews). 'raster': the height is baked once into a buffer over the bake's domain "
        "(a raster stage, docs/graph-format.md) and the samples read it, bilinearly between texels: much "
        "cheaper for an expensive height; within 1e-3 of 'procedural' where the samples fall on texels (a "
        "square bake's default step), interpolated elsewhere.");
}

/// The mode field, and what the raster mode changes: the height is baked once per texel at
/// the domain's own period, and the node is a raster node.
template <class Procedural>
void add_modes(NodeType& t, surface::Kind kind) {
    t.fields.push_back(mode_field());
    const auto evaluations = t.input_evaluations;
    t.input_evaluations = [evaluations](const NodeArgs& a) {
        return a.choice("mode") == "raster" ? 1.0 : evaluations(a);
    };
    t.input_periods = [](const NodeArgs& a, const Period& own) {
        return std::vector<Period>{a.choice("mode") == "raster" ? Period{1, 1, 1} : own};
    };
    t.create = [kind](const NodeArgs& a) -> std::unique_ptr<NodeImpl> {
        if (a.choice("mode") == "raster") return surface::make_raster(a, kind);
        return std::make_unique<Procedural>(a);
    };
}

}  // namespace

void register_surface_nodes(NodeRegistry& r) {
    {
        NodeType t;
        t.name = "normal_from_height";
        t.group = "surface";
        t.description =
            "The tangent-space normal map of a height: n = normalize(-strength dh/dx, -strength dh/dy, 1) "
            "with x right and y up the image (OpenGL) or down (DirectX), encoded as the colour 0.5 n + 0.5 "
            "(a flat height gives (0.5, 0.5, 1)). The height is evaluated at points around each point "
            "(one texel apart by default), so the result is procedural and tiles when the height does; with "
            "mode 'raster' it is read from a buffer of the height instead.";
        t.fields = {required_input("input", InputType::Float, "The height.")};
        for (auto& f : slope_fields()) t.fields.push_back(std::move(f));
        t.fixed_output = InputType::Color;
        t.input_evaluations = [](const NodeArgs& a) { return a.choice("method") == "sobel" ? 8.0 : 4.0; };
        add_modes<NormalFromHeightNode>(t, surface::Kind::Normal);
        r.add(std::move(t));
    }
    {
        NodeType t;
        t.name = "bump";
        t.group = "surface";
        t.description =
            "Perturbs a normal map by a height: the slopes of strength * height (as normal_from_height "
            "measures them) are added to the base normal's, which gives the normal of the base surface "
            "with the height added on top. Normals in and out are encoded as 0.5 n + 0.5, in the same "
            "convention.";
        t.fields = {
            required_input("height", InputType::Float, "The height to add."),
            color_input_field("normal", {0.5, 0.5, 1.0},
                              "The base normal map (encoded 0.5 n + 0.5); the default is flat."),
        };
        for (auto& f : slope_fields()) t.fields.push_back(std::move(f));
        t.fixed_output = InputType::Color;
        t.input_evaluations = [](const NodeArgs& a) { return a.choice("method") == "sobel" ? 8.0 : 4.0; };
        t.create = [](const NodeArgs& a) { return std::make_unique<BumpNode>(a); };
        r.add(std::move(t));
    }
    {
        NodeType t;
        t.name = "curvature";
        t.group = "surface";
        t.description =
            "Convexity of a height from its Laplacian (five samples): 0.5 + 0.5 tanh(-strength * "
            "laplacian), in (0, 1): 0.5 is flat or saddle-like, above 0.5 convex (ridges, bump tops), "
            "below concave (creases, pits). The Laplacian is in 1/texture widths, height in texture "
            "widths: h = c (u^2 + v^2) has laplacian 4c.";
        t.fields = {
            required_input("input", InputType::Float, "The height."),
            strength_field(0.01,
                           "Gain on the Laplacian before tanh: with 0.01, a spherical cap of radius 1/100 "
                           "texture widths (laplacian -200) gives 0.5 + 0.5 tanh(2) = 0.98."),
            distance_field(),
        };
        t.input_evaluations = [](const NodeArgs&) { return 5.0; };
        add_modes<CurvatureNode>(t, surface::Kind::Curvature);
        r.add(std::move(t));
    }
    {
        NodeType t;
        t.name = "ambient_occlusion";
        t.group = "surface";
        t.description =
            "Ambient occlusion estimated from a height (horizon-based): along `directions` lines through "
            "the point, searched both ways in `samples` steps out to `radius`, the highest rise of the "
            "height above the point's tangent line sets a horizon; each side sees cos^2 of its "
            "elevation of the sky (cosine-weighted), and the result is the mean: 1 unoccluded (a flat or "
            "evenly sloped height), lower in pits and creases, in [0, 1]. Costs 1 + 2 * directions * "
            "samples evaluations of the height per point (one with mode 'raster').";
        t.fields = {
            required_input("input", InputType::Float, "The height."),
            number_field("radius", 0.05, 1e-4, 0.5, "How far to search for occluders, in texture units."),
            integer_field("directions", 4, 1, 16,
                          "Lines through the point, evenly spaced in angle, each searched both ways."),
            integer_field("samples", 4, 1, 16, "Steps along each way, evenly spaced out to the radius."),
            strength_field(1,
                           "Height scale: the height is taken in units of the texture's width times this (as "
                           "normal_from_height)."),
        };
        t.input_evaluations = [](const NodeArgs& a) {
            return 1.0 + 2.0 * a.integer("directions") * a.integer("samples");
        };
        add_modes<AmbientOcclusionNode>(t, surface::Kind::Occlusion);
        r.add(std::move(t));
    }
}

}  // namespace texgraph
