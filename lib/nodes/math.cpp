// Math family: point-wise arithmetic on floats and colours.
//
// Inputs of type "any" take floats or colours; the result is a colour if any of them is,
// and a float input is applied to each of the three channels.

#include <algorithm>
#include <cmath>
#include <functional>

#include "nodes/nodes.hpp"

namespace texgraph {

namespace {

/// Applies f(a, b, ...) point by point to every channel of the output.
template <size_t K, class F>
class PointwiseNode final : public NodeImpl {
public:
    PointwiseNode(std::array<InputRef, K> inputs, F f) : m_inputs(inputs), m_f(f) {}

    void eval(EvalContext& ctx, const Block& b, const Value& out) const override {
        std::array<Value, K> v;
        for (size_t k = 0; k < K; ++k) v[k] = ctx.input(m_inputs[k], b);
        for (int c = 0; c < out.channels(); ++c) {
            float* o = out.mutable_plane(c);
            if constexpr (K == 1) {
                const float* a = v[0].plane(c);
                for (size_t i = 0; i < b.n; ++i) o[i] = m_f(a[i]);
            } else if constexpr (K == 2) {
                const float *a = v[0].plane(c), *bb = v[1].plane(c);
                for (size_t i = 0; i < b.n; ++i) o[i] = m_f(a[i], bb[i]);
            } else {
                const float *a = v[0].plane(c), *bb = v[1].plane(c), *t = v[2].plane(c);
                for (size_t i = 0; i < b.n; ++i) o[i] = m_f(a[i], bb[i], t[i]);
            }
        }
    }

private:
    std::array<InputRef, K> m_inputs;
    F m_f;
};

template <size_t K, class F>
std::unique_ptr<NodeImpl> pointwise(std::array<InputRef, K> inputs, F f) {
    return std::make_unique<PointwiseNode<K, F>>(inputs, f);
}

NodeType math_type(std::string name, std::string description, std::vector<FieldSpec> fields) {
    NodeType t;
    t.name = std::move(name);
    t.group = "math";
    t.description = std::move(description);
    t.fields = std::move(fields);
    t.fixed_output = InputType::Any;
    t.coordinate_free = true;
    return t;
}

template <class Op>
void add_binary(NodeRegistry& r, const char* name, const char* description, double a_default,
                double b_default, Op op) {
    NodeType t = math_type(name, description,
                           {input_field("a", InputType::Any, a_default, "First operand."),
                            input_field("b", InputType::Any, b_default, "Second operand.")});
    t.create = [op](const NodeArgs& a) { return pointwise<2>({a.input("a"), a.input("b")}, op); };
    r.add(std::move(t));
}

}  // namespace

void register_math_nodes(NodeRegistry& r) {
    {
        NodeType t =
            math_type("constant", "A constant float or colour.",
                      {input_field("value", InputType::Any, 0.0, "The value: a number or [r, g, b].")});
        t.create = [](const NodeArgs& a) {
            return pointwise<1>({a.input("value")}, [](float v) { return v; });
        };
        r.add(std::move(t));
    }
    add_binary(r, "add", "Sum a + b, per channel.", 0.0, 0.0, [](float a, float b) { return a + b; });
    add_binary(r, "subtract", "Difference a - b, per channel.", 0.0, 0.0,
               [](float a, float b) { return a - b; });
    add_binary(r, "multiply", "Product a * b, per channel.", 1.0, 1.0,
               [](float a, float b) { return a * b; });
    add_binary(r, "divide",
               "a / b, and 0 where b is 0 or the quotient is not finite (never infinity or NaN).", 1.0, 1.0,
               [](float a, float b) {
                   const float q = b == 0.0f ? 0.0f : a / b;
                   return std::isfinite(q) ? q : 0.0f;
               });
    {
        NodeType t = math_type("mix", "Linear interpolation a + (b - a) * factor.",
                               {input_field("a", InputType::Any, 0.0, "Value where factor is 0."),
                                input_field("b", InputType::Any, 1.0, "Value where factor is 1."),
                                input_field("factor", InputType::Float, 0.5, "Blend factor (not clamped).")});
        t.create = [](const NodeArgs& a) {
            return pointwise<3>({a.input("a"), a.input("b"), a.input("factor")},
                                [](float x, float y, float f) { return x + (y - x) * f; });
        };
        r.add(std::move(t));
    }
    {
        NodeType t = math_type("clamp", "Limits the input to [min, max].",
                               {required_input("input", InputType::Any, "The value to clamp."),
                                number_field("min", 0.0, -1e9, 1e9, "Lower bound."),
                                number_field("max", 1.0, -1e9, 1e9, "Upper bound.")});
        t.check = [](const NodeArgs& a, NodeReporter& rep) {
            if (a.number("min") > a.number("max")) rep.error("max", "must be at least 'min'");
        };
        t.create = [](const NodeArgs& a) {
            const auto lo = static_cast<float>(a.number("min")), hi = static_cast<float>(a.number("max"));
            return pointwise<1>({a.input("input")}, [lo, hi](float v) { return std::clamp(v, lo, hi); });
        };
        r.add(std::move(t));
    }
    {
        NodeType t = math_type(
            "remap", "Maps [from_min, from_max] linearly onto [to_min, to_max] (not clamped unless 'clamp').",
            {required_input("input", InputType::Any, "The value to remap."),
             number_field("from_min", -1.0, -1e9, 1e9, "Input value that maps to to_min."),
             number_field("from_max", 1.0, -1e9, 1e9, "Input value that maps to to_max."),
             number_field("to_min", 0.0, -1e9, 1e9, "Output for from_min."),
             number_field("to_max", 1.0, -1e9, 1e9, "Output for from_max."),
             bool_field("clamp", false, "Clamp the result to the output range.")});
        t.check = [](const NodeArgs& a, NodeReporter& rep) {
            if (a.number("from_min") == a.number("from_max"))
                rep.error("from_max", "must differ from 'from_min'");
        };
        t.create = [](const NodeArgs& a) {
            const double f0 = a.number("from_min"), f1 = a.number("from_max");
            const double t0 = a.number("to_min"), t1 = a.number("to_max");
            const auto scale = static_cast<float>((t1 - t0) / (f1 - f0));
            const auto bias = static_cast<float>(t0 - f0 * (t1 - t0) / (f1 - f0));
            const auto lo = static_cast<float>(std::min(t0, t1)), hi = static_cast<float>(std::max(t0, t1));
            if (a.flag("clamp"))
                return pointwise<1>({a.input("input")},
                                    [=](float v) { return std::clamp(v * scale + bias, lo, hi); });
            return pointwise<1>({a.input("input")}, [=](float v) { return v * scale + bias; });
        };
        r.add(std::move(t));
    }
    {
        NodeType t = math_type("abs", "Absolute value |input|, per channel.",
                               {required_input("input", InputType::Any, "The value.")});
        t.create = [](const NodeArgs& a) {
            return pointwise<1>({a.input("input")}, [](float v) { return std::fabs(v); });
        };
        r.add(std::move(t));
    }
    {
        NodeType t = math_type("power", "max(input, 0) ^ exponent (negative inputs give 0, never NaN).",
                               {required_input("input", InputType::Any, "The base."),
                                number_field("exponent", 2.0, -64.0, 64.0, "The exponent.")});
        t.create = [](const NodeArgs& a) {
            const auto e = static_cast<float>(a.number("exponent"));
            return pointwise<1>({a.input("input")}, [e](float v) {
                return v <= 0.0f ? (e == 0.0f ? 1.0f : 0.0f) : std::pow(v, e);
            });
        };
        r.add(std::move(t));
    }
    {
        NodeType t = math_type(
            "sine",
            "sin(2 pi (scale * input + phase)): a wave of period 1/scale in the input. Tiles when "
            "its input tiles, or when the input is a coordinate and scale is an integer.",
            {required_input("input", InputType::Any, "The phase source (a pattern or a coordinate)."),
             number_field("scale", 1.0, -1e4, 1e4, "Waves per unit of input."),
             number_field("phase", 0.0, -1e4, 1e4, "Phase offset, in periods.")});
        t.create = [](const NodeArgs& a) {
            const auto s = static_cast<float>(a.number("scale")), p = static_cast<float>(a.number("phase"));
            return pointwise<1>({a.input("input")}, [s, p](float v) {
                // Reduce the phase to [0, 1) first: sin of a large argument loses precision.
                float ph = s * v + p;
                ph -= std::floor(ph);
                return std::sin(6.28318530717958647692f * ph);
            });
        };
        r.add(std::move(t));
    }
    {
        NodeType t = math_type(
            "smoothstep",
            "Hermite smoothstep: t = clamp((input - edge0) / (edge1 - edge0), 0, 1), then t^2 (3 - 2t), "
            "per channel; a step (0 below edge0, 1 from it on) where the edges are equal. Edges "
            "reversed (edge0 > edge1) give a falling step.",
            {required_input("input", InputType::Any, "The value."),
             input_field("edge0", InputType::Any, 0.0, "Where the result leaves 0."),
             input_field("edge1", InputType::Any, 1.0, "Where the result reaches 1.")});
        t.create = [](const NodeArgs& a) {
            return pointwise<3>({a.input("input"), a.input("edge0"), a.input("edge1")},
                                [](float x, float e0, float e1) {
                                    if (e0 == e1) return x < e0 ? 0.0f : 1.0f;
                                    const float u = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
                                    return u * u * (3.0f - 2.0f * u);
                                });
        };
        r.add(std::move(t));
    }
    {
        NodeType t =
            math_type("threshold",
                      "1 where input > threshold, else 0, per channel. With a softness w > 0 the step is a "
                      "smoothstep from threshold - w/2 to threshold + w/2 (0.5 at the threshold).",
                      {required_input("input", InputType::Any, "The value."),
                       input_field("threshold", InputType::Any, 0.5, "The level."),
                       number_field("softness", 0.0, 0.0, 1e6, "Width of the soft step (0: a hard step).")});
        t.create = [](const NodeArgs& a) {
            const auto w = static_cast<float>(a.number("softness"));
            if (w == 0.0f)
                return pointwise<2>({a.input("input"), a.input("threshold")},
                                    [](float x, float th) { return x > th ? 1.0f : 0.0f; });
            const float inv = 1.0f / w;
            return pointwise<2>({a.input("input"), a.input("threshold")}, [inv](float x, float th) {
                const float u = std::clamp((x - th) * inv + 0.5f, 0.0f, 1.0f);
                return u * u * (3.0f - 2.0f * u);
            });
        };
        r.add(std::move(t));
    }
}

}  // namespace texgraph
