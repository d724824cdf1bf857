// Analysis of the inlined graph: connections resolved to nodes, cycles and the longest
// chain, value types inferred producers first, which nodes the outputs use, the tiling
// periods each node is evaluated at, and bounds on the cost and memory of a bake.

#include <algorithm>
#include <functional>

#include "graph/compiler.hpp"

namespace texgraph {

bool Compiler::resolve_connections() {
    bool ok = true;
    for (auto& n : m_nodes) {
        for (const auto& c : n.connections) {
            if (m_index.count(c.target)) continue;
            n.ok = false;
            ok = false;
            const Scope& scope = *m_scopes[static_cast<size_t>(c.scope >= 0 ? c.scope : n.scope)];
            const PendingNode shown = as_written(n, c);
            // "rock:albedo": an output of sub-graph node 'rock'.
            const size_t colon = c.written.find(':');
            const auto base = colon == std::string::npos
                                  ? m_index.end()
                                  : m_index.find(scope.prefix + c.written.substr(0, colon));
            if (base != m_index.end()) {
                const std::string id = scope.prefix + c.written.substr(0, colon);
                const auto inst = std::find_if(m_instances.begin(), m_instances.end(),
                                               [&](const Instance& i) { return i.id == id; });
                const std::string output = c.written.substr(colon + 1);
                if (inst != m_instances.end()) {
                    std::string list;
                    for (const auto& o : inst->outputs) list += (list.empty() ? "" : ", ") + o;
                    error(c.loc, &shown, c.field,
                          "refers to output '" + output + "' of node '" + c.written.substr(0, colon) +
                              "', whose sub-graph has no such output" + did_you_mean(output, inst->outputs) +
                              " (it has: " + list + ")");
                } else if (m_nodes[static_cast<size_t>(base->second)].type &&
                           m_nodes[static_cast<size_t>(base->second)].display_id ==
                               c.written.substr(0, colon)) {
                    error(c.loc, &shown, c.field,
                          "refers to '" + c.written + "', but node '" + c.written.substr(0, colon) +
                              "' is not a sub-graph (only nodes of type graph have named outputs)");
                }
                continue;  // else a sub-graph node that failed: already reported
            }
            error(c.loc, &shown, c.field,
                  "refers to unknown node '" + c.written + "'" + did_you_mean(c.written, scope.names));
        }
    }
    return ok;
}

std::vector<int> Compiler::topological_order() {
    // Depth-first; a back edge is a cycle, reported once with its path. The nodes on a cycle
    // then never get typed (one of their inputs is always untyped), so the order is still
    // used to type and check the rest of the graph: its errors are reported too.
    enum Mark { White, Grey, Black };
    std::vector<Mark> mark(m_nodes.size(), White);
    std::vector<int> order, stack_nodes;
    std::vector<int> depth(m_nodes.size(), 0);
    std::function<void(int)> visit = [&](int i) {
        mark[i] = Grey;
        stack_nodes.push_back(i);
        for (const auto& c : m_nodes[i].connections) {
            const auto it = m_index.find(c.target);
            if (it == m_index.end()) continue;
            const int j = it->second;
            if (mark[j] == Grey) {
                // The cycle, each node consuming the next and the last the first. It is reported
                // at the connection written in the outermost file (a cycle through a sub-graph's
                // input is the including graph's doing), else at the one that closed it.
                const auto from = std::find(stack_nodes.begin(), stack_nodes.end(), j);
                const std::vector<int> cycle(from, stack_nodes.end());
                auto depth = [&](const PendingNode& u, const PendingNode::Connection& e) {
                    return m_scopes[static_cast<size_t>(e.scope >= 0 ? e.scope : u.scope)]->chain.size();
                };
                size_t at = cycle.size() - 1;
                const PendingNode::Connection* edge = &c;
                for (size_t k = 0; k + 1 < cycle.size(); ++k) {
                    const PendingNode& u = m_nodes[cycle[k]];
                    for (const auto& e : u.connections) {
                        const auto t = m_index.find(e.target);
                        if (t == m_index.end() || t->second != cycle[k + 1]) continue;
                        if (depth(u, e) < depth(m_nodes[cycle[at]], *edge)) {
                            at = k;
                            edge = &e;
                        }
                        break;
                    }
                }
                std::string path;
                for (size_t k = 0; k <= cycle.size(); ++k)
                    path += (k ? " -> " : "") + m_nodes[cycle[(at + 1 + k) % cycle.size()]].id;
                PendingNode& u = m_nodes[cycle[at]];
                const PendingNode shown = as_written(u, *edge);
                error(edge->loc, &shown, edge->field, "makes a cycle: " + path);
                u.ok = false;
            } else if (mark[j] == White) {
                visit(j);  // at most max_nodes deep
            }
        }
        stack_nodes.pop_back();
        mark[i] = Black;
        order.push_back(i);
    };
    for (size_t i = 0; i < m_nodes.size(); ++i)
        if (mark[i] == White) visit(static_cast<int>(i));

    // Evaluation recurses along connections: bound the longest chain. Producers come first
    // in `order`, so each node's inputs have their chain length already.
    std::vector<int> chain(m_nodes.size(), 0);
    for (int i : order) {
        int longest = 0;
        for (const auto& c : m_nodes[i].connections) {
            const auto it = m_index.find(c.target);
            if (it != m_index.end()) longest = std::max(longest, chain[it->second]);
        }
        chain[i] = longest + 1;
        if (chain[i] == m_options.max_depth + 1)
            error(m_nodes[i].loc, &m_nodes[i], "",
                  "ends a chain of more than " + std::to_string(m_options.max_depth) + " connected nodes");
        if (chain[i] > m_options.max_depth) m_nodes[i].ok = false;
    }
    return order;
}

void Compiler::infer_types(const std::vector<int>& order) {
    for (int i : order) {
        PendingNode& n = m_nodes[i];
        if (!n.type) continue;
        bool inputs_typed = true;
        for (auto& c : n.connections) {
            // A dangling connection is reported by resolve_connections; look it up without
            // inserting, or it would alias node 0 and hide an output naming the same id.
            const auto it = m_index.find(c.target);
            if (it == m_index.end()) {
                inputs_typed = false;
                continue;
            }
            const PendingNode& src = m_nodes[it->second];
            if (!src.typed) {
                inputs_typed = false;
                continue;
            }
            InputRef& in = n.args.input_ref(c.field);
            in.type = src.output;
            if (c.expects == InputType::Float && src.output == ValueType::Color) {
                const PendingNode shown = as_written(n, c);
                error(c.loc, &shown, c.field,
                      "expects a float, but node '" + (c.written.empty() ? src.id : c.written) + "' (" +
                          src.type->name + ") gives a color; convert it with a 'luminance' node");
                n.ok = false;
            }
        }
        // A node whose own fields have errors still has a type when its type fixes it, so the
        // nodes it feeds are checked too (every problem that can be determined is reported).
        const bool fixed = !n.type->output_type && n.type->fixed_output != InputType::Any;
        if (!fixed && (!inputs_typed || !n.ok)) continue;
        if (n.type->output_type) {
            n.output = n.type->output_type(n.args);
        } else if (n.type->fixed_output == InputType::Any) {
            n.output = ValueType::Float;
            for (const auto& f : n.type->fields)
                if (f.kind == FieldKind::Input && f.input_type == InputType::Any &&
                    n.args.input_ref(f.name).type == ValueType::Color)
                    n.output = ValueType::Color;
        } else {
            n.output = n.type->fixed_output == InputType::Color ? ValueType::Color : ValueType::Float;
        }
        n.typed = true;
    }
}

std::vector<bool> Compiler::used_nodes() {
    // Only nodes that some output reaches are compiled; the others are reported as unused.
    // Also called on a graph with errors: an output or a connection naming no node (already
    // reported) is looked up without inserting, so it cannot alias node 0.
    std::vector<bool> used(m_nodes.size(), false);
    std::vector<int> work;
    const auto push = [&](const std::string& id) {
        if (const auto it = m_index.find(id); it != m_index.end()) work.push_back(it->second);
    };
    for (const auto& o : m_output_specs) push(o.node);
    // Without outputs (an error already says so) every node would be "unused": say nothing more.
    if (work.empty()) return used;
    while (!work.empty()) {
        const int i = work.back();
        work.pop_back();
        if (used[i]) continue;
        used[i] = true;
        for (const auto& c : m_nodes[i].connections) push(c.target);
    }
    for (size_t i = 0; i < m_nodes.size(); ++i)
        if (!used[i] && m_nodes[i].scope == 0 && !m_nodes[i].graph_input)
            error(m_nodes[i].loc, &m_nodes[i], "", "is not used by any output", Severity::Warning);
    // A sub-graph's unused nodes are its author's business; an unused sub-graph node is not.
    for (const auto& inst : m_instances) {
        if (inst.scope != 0 ||
            std::any_of(used.begin() + static_cast<std::ptrdiff_t>(inst.first),
                        used.begin() + static_cast<std::ptrdiff_t>(inst.end), [](bool u) { return u; }))
            continue;
        PendingNode shown;
        shown.id = inst.id;
        shown.type_name = "graph";
        error(inst.loc, &shown, "", "is not used by any output", Severity::Warning);
    }
    return used;
}

void Compiler::analyse_periods(const std::vector<int>& order, const std::vector<bool>& used) {
    // Which domain periods each node is evaluated at: outputs see the unit domain, and
    // coordinate-moving nodes say what their inputs see. Consumers come before producers
    // in reverse topological order, so each node's set is complete when it is visited.
    // Graphs that do not tile need them too: each octave's lattice has its own shift
    // (nodes/lattice.hpp, lattice_shift); there, past the limit, the remaining periods
    // share the unit domain's lattice instead of failing.
    constexpr size_t kMaxPeriods = 64;
    auto add = [](std::vector<Period>& set, const Period& p) {
        if (set.size() > kMaxPeriods) return;  // already too many: reported below
        for (const auto& q : set)
            if (same_period(q, p)) return;
        set.push_back(p);
    };
    for (const auto& o : m_output_specs) add(m_nodes[m_index[o.node]].args.periods, Period{1.0, 1.0, 1.0});
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
        PendingNode& n = m_nodes[*it];
        if (!used[*it]) continue;
        if (n.args.periods.size() > kMaxPeriods && !m_tileable) {
            n.args.periods.resize(kMaxPeriods);
        } else if (n.args.periods.size() > kMaxPeriods) {
            error(n.loc, &n, "",
                  "is evaluated at " + std::to_string(n.args.periods.size()) +
                      " different tiling periods (at most " + std::to_string(kMaxPeriods) +
                      "): nest fewer fractals above it, or set \"tileable\": false");
            n.args.periods.resize(kMaxPeriods);
        }
        for (const Period& own : n.args.periods) {
            const std::vector<Period> inner =
                n.type->input_periods ? n.type->input_periods(n.args, own) : std::vector<Period>{own};
            for (const auto& c : n.connections)
                for (const Period& p : inner) add(m_nodes[m_index[c.target]].args.periods, p);
        }
    }
}

void Compiler::check_costs(const std::vector<int>& order, const std::vector<bool>& used) {
    // Evaluations per point: each output evaluates its node once per point, and a node
    // evaluates each input once per domain period it asks for (an octave each, for
    // fractals). Shared results make this an upper bound.
    std::vector<double> evals(m_nodes.size(), 0.0);
    for (const auto& o : m_output_specs) evals[m_index[o.node]] += 1.0;
    double total = 0.0;
    int worst = -1;
    size_t memory = 0;
    for (auto it = order.rbegin(); it != order.rend(); ++it) {
        const int i = *it;
        if (!used[i]) continue;
        PendingNode& n = m_nodes[i];
        total += evals[i];
        if (worst < 0 || evals[i] > evals[worst]) worst = i;
        const double per_input =
            (n.type->input_periods
                 ? static_cast<double>(n.type->input_periods(n.args, Period{1, 1, 1}).size())
                 : 1.0) *
            (n.type->input_evaluations ? n.type->input_evaluations(n.args) : 1.0);
        for (const auto& c : n.connections) evals[m_index[c.target]] += evals[i] * per_input;
        memory += 3 * kMaxBlock * sizeof(float) * n.args.inputs().size();  // constant inputs
        if (n.type->memory_bytes) memory += n.type->memory_bytes(n.args);
        if (memory > m_options.max_memory) {
            error(
                n.loc, &n, "",
                "brings the graph's tables to more than " + std::to_string(m_options.max_memory >> 20) +
                    " MiB (noise tables are about 0.8 MiB per noise node and tiling period): use fewer noise "
                    "nodes or nested fractals");
            return;
        }
    }
    if (total > m_options.max_evaluations_per_point && worst >= 0)
        error(m_nodes[worst].loc, &m_nodes[worst], "",
              "is evaluated " + format_field_number(evals[worst]) + " times per point, and the graph " +
                  format_field_number(total) + " times (at most " +
                  format_field_number(m_options.max_evaluations_per_point) +
                  "): nested fractals multiply their octaves");
}

}  // namespace texgraph
