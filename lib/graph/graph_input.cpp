// The internal node type of sub-graph inputs. It is no node type of graph files and is
// not in any registry: the compiler creates one per declared input of an inlined sub-graph.

#include <algorithm>

#include "graph/compiler.hpp"

namespace texgraph {

namespace {

// The node a sub-graph input becomes. build() drops it where its value has the declared
// type (consumers then read the connected node or the constant directly, as if it had been
// written in their field); it is evaluated only to broadcast a float into a colour input.
class GraphInputImpl : public NodeImpl {
public:
    explicit GraphInputImpl(const InputRef& in) : m_in(in) {}
    void eval(EvalContext& ctx, const Block& block, const Value& out) const override {
        const Value v = ctx.input(m_in, block);
        for (int c = 0; c < out.channels(); ++c) std::copy_n(v.plane(c), block.n, out.mutable_plane(c));
    }

private:
    InputRef m_in;
};

}  // namespace

const NodeType& graph_input_type(ValueType t) {
    auto make = [](ValueType v) {
        NodeType type;
        type.name = "input";
        type.description = "A sub-graph's input (internal: not a node type of graph files).";
        type.fixed_output = v == ValueType::Color ? InputType::Color : InputType::Float;
        type.coordinate_free = true;
        type.create = [](const NodeArgs& args) -> std::unique_ptr<NodeImpl> {
            return std::make_unique<GraphInputImpl>(args.inputs().begin()->second);
        };
        return type;
    };
    static const NodeType kFloat = make(ValueType::Float), kColor = make(ValueType::Color);
    return t == ValueType::Color ? kColor : kFloat;
}

}  // namespace texgraph
