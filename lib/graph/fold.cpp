// Building: the used nodes' kernels created in topological order, their inputs resolved to
// program nodes or to constants, and coordinate-free nodes whose inputs are all constant
// folded into a constant (evaluated once). The Program's outputs are made last.

#include <algorithm>

#include "graph/compiler.hpp"

namespace texgraph {

const float* Compiler::constant_block(const std::array<float, 3>& v) {
    auto block = std::make_unique<float[]>(3 * kMaxBlock);
    for (int c = 0; c < 3; ++c) std::fill_n(block.get() + c * kMaxBlock, kMaxBlock, v[c]);
    const float* p = block.get();
    m_program->m_constants.push_back(std::move(block));
    return p;
}

void Compiler::build(const std::vector<int>& order, const std::vector<bool>& used) {
    auto& nodes = m_program->m_nodes;
    std::vector<std::optional<std::array<float, 3>>> folded(m_nodes.size());
    std::vector<double> bandwidth(m_nodes.size(), 0.0);
    for (int i : order) {
        if (!used[i]) continue;
        PendingNode& n = m_nodes[i];
        // Frequency analysis, producers first: what fractal nodes fade by the sample spacing.
        for (const auto& c : n.connections)
            n.args.input_bandwidth = std::max(n.args.input_bandwidth, bandwidth[m_index[c.target]]);
        bandwidth[i] =
            n.type->bandwidth ? n.type->bandwidth(n.args, n.args.input_bandwidth) : n.args.input_bandwidth;
        if (n.graph_input) {
            // An input is what it is given: a constant, or a node whose type is the input's
            // (only a float connected to a colour input needs the node, to broadcast it).
            if (n.connections.empty()) {
                folded[i] = n.args.inputs().begin()->second.constant;
                continue;
            }
            const int src = m_index[n.connections.front().target];
            if (folded[src] || m_nodes[src].output == n.output) {
                folded[i] = folded[src];
                n.program_index = m_nodes[src].program_index;
                continue;
            }
        }
        // Resolve connections to program indices, or to the constants they folded into.
        bool all_constant = true;
        std::vector<int> node_inputs;
        for (const auto& c : n.connections) {
            const int src = m_index[c.target];
            InputRef& in = n.args.input_ref(c.field);
            in.type = m_nodes[src].output;
            if (folded[src]) {
                in.node = -1;
                in.constant = *folded[src];
            } else {
                in.node = m_nodes[src].program_index;
                all_constant = false;
                node_inputs.push_back(in.node);
            }
        }
        for (auto& [name, in] : n.args.inputs())
            if (in.is_constant()) in.constant_planes = constant_block(in.constant);

        ProgramNode pn;
        pn.id = n.id;
        pn.type = n.type;
        pn.loc = n.loc;
        pn.file = n.file;
        pn.inputs = std::move(node_inputs);
        pn.output = n.output;
        pn.impl = n.type->create(n.args);
        n.program_index = static_cast<int>(nodes.size());
        nodes.push_back(std::move(pn));

        if (n.type->coordinate_free && all_constant) {
            // Evaluate once on a dummy block: the value is the same at every point.
            EvalContext ctx(*m_program);
            alignas(64) float zero[kMaxBlock] = {};
            const Value v = ctx.eval(n.program_index, ctx.block(zero, zero, zero, 16));
            std::array<float, 3> c{};
            for (int k = 0; k < 3; ++k) c[k] = v.plane(k)[0];
            folded[i] = c;
        }
    }
    for (const auto& o : m_output_specs) {
        const PendingNode& n = m_nodes[m_index[o.node]];
        ProgramOutput out;
        out.name = o.name;
        out.type = n.output;
        // A known material name (albedo, normal, ...) sets the colour space it is stored in.
        const MaterialOutputInfo* material = material_output_info(o.name);
        const bool srgb = material ? material->srgb : n.output == ValueType::Color;
        out.color_space = o.color_space.value_or(srgb ? ColorSpace::Srgb : ColorSpace::Linear);
        out.bit_depth = o.bit_depth;
        out.normal_map =
            n.output == ValueType::Color && (o.normal_convention || (material && material->normal_map));
        out.normal_convention = o.normal_convention.value_or(NormalConvention::OpenGl);
        out.source.type = n.output;
        if (folded[m_index[o.node]]) {
            out.source.constant = *folded[m_index[o.node]];
            out.source.constant_planes = constant_block(out.source.constant);
        } else {
            out.source.node = n.program_index;
        }
        m_program->m_outputs.push_back(out);
    }
    m_program->m_packs = std::move(m_packs);
}

}  // namespace texgraph
