// Field decoding: each node of a file's "nodes" read against its type's metadata. A field's
// JSON value (after parameter substitution) becomes a NodeArgs entry, a connection to
// resolve later, or a located error; fields the file leaves out take their defaults.

#include <algorithm>
#include <cmath>

#include "graph/compiler.hpp"
#include "graph/json_checks.hpp"

namespace texgraph {

void Compiler::read_nodes(int si) {
    Scope& scope = *m_scopes[static_cast<size_t>(si)];
    const JsonValue& root = *scope.root;
    const auto* nodes = root.find("nodes");
    if (!nodes) {
        error(root.loc, nullptr, "", "missing \"nodes\"");
    } else if (!nodes->value.is_object()) {
        error(nodes->value.loc, nullptr, "",
              "\"nodes\" must be an object of node id -> node, got " + nodes->value.describe());
    } else {
        if (static_cast<int>(nodes->value.members.size()) > m_options.max_nodes)
            error(nodes->value.loc, nullptr, "",
                  "too many nodes: " + std::to_string(nodes->value.members.size()) + " (at most " +
                      std::to_string(m_options.max_nodes) + ")");
        else
            for (const auto& m : nodes->value.members) {
                m_scope = si;
                read_node(m, si);
            }
    }
    m_scope = si;
    add_inputs(si);
    for (const auto& p : scope.params)
        if (!scope.used.count(p.name))
            error(p.loc, nullptr, "", "parameter '" + p.name + "' is not used by any field",
                  Severity::Warning);
}

void Compiler::read_node(const JsonValue::Member& m, int si) {
    Scope& scope = *m_scopes[static_cast<size_t>(si)];
    ++m_node_count;
    PendingNode n;
    n.id = scope.prefix + m.key;
    n.display_id = m.key;
    n.file = scope.file;
    n.scope = si;
    n.loc = m.key_loc;
    n.args.node_id = n.id;
    n.args.tileable = m_tileable;
    n.args.base_dir = scope.dir;
    scope.names.push_back(m.key);
    m_index[n.id] = static_cast<int>(m_nodes.size());
    if (!valid_name(m.key)) {
        error(m.key_loc, nullptr, "",
              "invalid node id \"" + m.key + "\": use letters, digits, '_', '-' and '.'");
        n.ok = false;
    }
    const JsonValue& v = m.value;
    if (!v.is_object()) {
        error(v.loc, &n, "", "must be an object with a \"type\", got " + v.describe());
        n.ok = false;
        m_nodes.push_back(std::move(n));
        return;
    }
    const auto* type = v.find("type");
    if (!type) {
        error(v.loc, &n, "", "has no \"type\"");
        n.ok = false;
    } else if (!type->value.is_string()) {
        error(type->value.loc, &n, "", "\"type\" must be a string, got " + type->value.describe());
        n.ok = false;
    } else if (type->value.string == "graph") {
        read_instance(m, n);
        return;
    } else if (!(n.type = m_registry.find(type->value.string))) {
        std::vector<std::string> names = {"graph"};
        for (const auto* t : m_registry.all()) names.push_back(t->name);
        error(type->value.loc, &n, "",
              "unknown node type '" + type->value.string + "'" + did_you_mean(type->value.string, names));
        n.ok = false;
    }
    if (!n.type) {
        m_nodes.push_back(std::move(n));
        return;
    }
    std::set<std::string> seen;
    for (const auto& f : v.members) {
        if (f.key == "type") continue;
        const FieldSpec* spec = n.type->field(f.key);
        if (!spec) {
            std::vector<std::string> names;
            for (const auto& fs : n.type->fields) names.push_back(fs.name);
            error(f.key_loc, &n, f.key,
                  "is not a field of '" + n.type->name + "'" + did_you_mean(f.key, names));
            n.ok = false;
            continue;
        }
        seen.insert(f.key);
        n.field_locs[f.key] = f.value.loc;
        // "$name" anywhere in the value: read the field as if the parameter's value stood there.
        JsonValue substituted;
        const JsonValue* value = &f.value;
        if (has_parameter_syntax(f.value)) {
            if (!substitute(n, *spec, f.value, substituted, true)) {
                n.ok = false;
                m_refs.clear();
                continue;
            }
            value = &substituted;
        }
        read_field(n, *spec, *value);
        m_refs.clear();
    }
    // Connections name nodes of the node's own file.
    for (auto& c : n.connections) {
        c.written = c.target;
        c.target = connection_target(scope.prefix, c.written);
    }
    for (const auto& spec : n.type->fields) {
        if (seen.count(spec.name)) continue;
        if (spec.required) {
            error(v.loc, &n, spec.name,
                  spec.kind == FieldKind::Input ? "is required (connect a node or give a constant)"
                                                : "is required");
            n.ok = false;
            continue;
        }
        n.args.set_default(spec);
    }
    // With a graph seed, a node's seed is derived from it, the node's id and its own seed.
    const FieldSpec* seed = n.type->field("seed");
    std::array<double, 3>* own = n.args.find_numbers("seed");
    if (scope.seed && seed && seed->kind == FieldKind::Integer && own) {
        const double d = derive_seed(*scope.seed, n.display_id, static_cast<uint64_t>((*own)[0]));
        *own = {d, d, d};
    }
    m_nodes.push_back(std::move(n));
}

void Compiler::read_field(PendingNode& n, const FieldSpec& spec, const JsonValue& v) {
    auto bad = [&](const std::string& msg) {
        error(v.loc, &n, spec.name, msg);
        n.ok = false;
    };
    auto in_range = [&](double x) { return x >= spec.min && x <= spec.max; };
    switch (spec.kind) {
        case FieldKind::Input: {
            InputRef in;
            if (v.is_string()) {
                n.connections.push_back({spec.name, v.string, v.loc, spec.input_type});
                in.node = 0;  // resolved later
                n.args.set_input(spec.name, in);
                return;
            }
            if (v.is_number()) {
                in.type = ValueType::Float;
                in.constant = {static_cast<float>(v.number), static_cast<float>(v.number),
                               static_cast<float>(v.number)};
            } else if (v.is_array() && v.items.size() == 3 &&
                       std::all_of(v.items.begin(), v.items.end(),
                                   [](const JsonValue& i) { return i.is_number(); })) {
                if (spec.input_type == InputType::Float)
                    return bad("expects a float (a number or a node id), got a colour [r, g, b]");
                in.type = ValueType::Color;
                for (int c = 0; c < 3; ++c) in.constant[c] = static_cast<float>(v.items[c].number);
            } else {
                const char* what = spec.input_type == InputType::Float ? "a number" : "a number, [r, g, b]";
                // A node written inline where its id belongs: say how connections are written.
                const std::string how =
                    v.is_object() ? " (inputs name nodes: declare the node under \"nodes\" with an id and "
                                    "write that id here, e.g. \"" +
                                        spec.name + "\": \"base\")"
                                  : "";
                return bad(std::string("must be ") + what + " or the id of a node, got " + v.describe() +
                           how);
            }
            // Constants are evaluated in float: a larger magnitude would silently become infinity.
            for (int c = 0; c < 3; ++c) {
                if (std::isfinite(in.constant[c])) continue;
                const JsonValue& x = v.is_number() ? v : v.items[c];
                error(x.loc, &n, spec.name,
                      "must be within the float range (magnitude at most 3.4e+38), got " +
                          format_field_number(x.number));
                n.ok = false;
                return;
            }
            n.args.set_input(spec.name, in);
            return;
        }
        case FieldKind::Number:
        case FieldKind::Integer: {
            const bool integer = spec.kind == FieldKind::Integer;
            const std::string what = integer ? "an integer" : "a number";
            if (v.is_string())
                return bad("must be " + what + range_text(spec) + ", got " + v.describe() + " (" + what +
                           " field takes no node id; to set it from outside the file, declare a graph "
                           "parameter and write \"$name\")");
            if (!v.is_number() || (integer && v.number != std::floor(v.number)) || !in_range(v.number))
                return bad("must be " + what + range_text(spec) + ", got " + v.describe());
            n.args.set_numbers(spec.name, {v.number, v.number, v.number});
            return;
        }
        case FieldKind::Bool:
            if (!v.is_bool()) return bad("must be true or false, got " + v.describe());
            n.args.set_numbers(spec.name, {v.boolean ? 1.0 : 0.0, 0, 0});
            return;
        case FieldKind::Enum: {
            if (!v.is_string() ||
                std::find(spec.choices.begin(), spec.choices.end(), v.string) == spec.choices.end()) {
                return bad("must be one of " + quoted_list(spec.choices) + ", got " + v.describe() +
                           (v.is_string() ? did_you_mean(v.string, spec.choices) : ""));
            }
            n.args.set_choice(spec.name, v.string);
            return;
        }
        case FieldKind::Vector: {
            std::array<double, 3> a{};
            if (v.is_number()) {
                a = {v.number, v.number, v.number};
            } else if (v.is_array() && v.items.size() == 3) {
                // A bad component is reported where it stands, not as "got an array".
                for (int c = 0; c < 3; ++c) {
                    const JsonValue& item = v.items[c];
                    if (!item.is_number() || !in_range(item.number)) {
                        error(item.loc, &n, spec.name,
                              std::string("component ") + "xyz"[c] + " must be a number" + range_text(spec) +
                                  ", got " +
                                  (item.is_number() ? format_field_number(item.number) : item.describe()));
                        n.ok = false;
                        return;
                    }
                    a[c] = item.number;
                }
            } else {
                return bad("must be a number or [x, y, z]" + range_text(spec) + ", got " +
                           (v.is_array() ? "an array of " + std::to_string(v.items.size()) + " elements"
                                         : v.describe()));
            }
            for (double x : a)
                if (!in_range(x))
                    return bad("must have components" + range_text(spec) + ", got " + format_field_number(x));
            n.args.set_numbers(spec.name, a);
            return;
        }
        case FieldKind::Stops: {
            if (v.is_array() && v.items.size() > 256)
                return bad("may have at most 256 stops, got " + std::to_string(v.items.size()));
            if (!v.is_array() || v.items.empty())
                return bad("must be a non-empty array of [position, value or [r, g, b]], got " +
                           (v.is_array() ? "an empty array" : v.describe()));
            // Every bad stop is reported, each at the stop (or its part) and by its number.
            std::vector<RampStop> stops;
            bool stops_ok = true;
            for (size_t i = 0; i < v.items.size(); ++i) {
                const JsonValue& item = v.items[i];
                const std::string which =
                    "stop " + std::to_string(i + 1) + " of " + std::to_string(v.items.size());
                const auto fail = [&](const JsonValue& at, const std::string& message) {
                    error(at.loc, &n, spec.name, which + " " + message);
                    stops_ok = false;
                };
                if (!item.is_array() || item.items.size() != 2) {
                    fail(item, "must be [position, value or [r, g, b]], got " +
                                   (item.is_array()
                                        ? "an array of " + std::to_string(item.items.size()) + " elements"
                                        : item.describe()));
                    continue;
                }
                const JsonValue& p = item.items[0];
                const JsonValue& c = item.items[1];
                RampStop s;
                bool value_ok = false;
                if (c.is_number()) {
                    s.color = {static_cast<float>(c.number), static_cast<float>(c.number),
                               static_cast<float>(c.number)};
                    value_ok = true;
                } else if (c.is_array() && c.items.size() == 3 &&
                           std::all_of(c.items.begin(), c.items.end(),
                                       [](const JsonValue& x) { return x.is_number(); })) {
                    for (int k = 0; k < 3; ++k) s.color[k] = static_cast<float>(c.items[k].number);
                    value_ok = true;
                }
                if (!p.is_number())
                    fail(p, "has a position that is not a number: got " + p.describe());
                else if (p.number < 0.0 || p.number > 1.0)
                    fail(p, "has its position outside [0, 1]: got " + format_field_number(p.number));
                if (!value_ok)
                    fail(c, "has a value that is neither a number nor [r, g, b]: got " +
                                (c.is_array()
                                     ? "an array of " + std::to_string(c.items.size()) +
                                           (c.items.size() == 3 ? " elements, not all numbers" : " elements")
                                     : c.describe()));
                else if (!std::all_of(s.color.begin(), s.color.end(),
                                      [](float x) { return std::isfinite(x); }))
                    fail(c, "has a value outside the float range (magnitude at most 3.4e+38)");
                if (!stops_ok || !p.is_number()) continue;
                s.position = static_cast<float>(p.number);
                stops.push_back(s);
            }
            if (!stops_ok) {
                n.ok = false;
                return;
            }
            std::stable_sort(stops.begin(), stops.end(),
                             [](const RampStop& a, const RampStop& b) { return a.position < b.position; });
            n.args.set_stops(spec.name, std::move(stops));
            return;
        }
        case FieldKind::String:
            if (!v.is_string()) return bad("must be a string, got " + v.describe());
            if (v.string.empty()) return bad("must not be empty");
            n.args.set_choice(spec.name, v.string);
            return;
    }
}

}  // namespace texgraph
