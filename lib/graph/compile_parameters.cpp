// Parameters in the compiler: overrides (`--set name=value`) of the compiled file's
// parameters and seed, and the substitution of "$name" references in fields by the
// parameter's bound value (its default, an override, or a sub-graph node's field).
// The declarations themselves are read by parameters.hpp.

#include "graph/compiler.hpp"

namespace texgraph {

namespace {

void set_locations(JsonValue& v, SourceLoc loc) {
    v.loc = loc;
    for (auto& item : v.items) set_locations(item, loc);
}

std::string with_article(ParamType t) {
    return (t == ParamType::Integer || t == ParamType::Enum ? "an " : "a ") + std::string(param_type_name(t));
}

}  // namespace

void Compiler::apply_overrides() {
    Scope& scope = *m_scopes[0];
    std::set<std::string> given;
    std::vector<std::string> names;
    for (const auto& p : scope.params) names.push_back(p.name);
    for (const auto& o : m_options.overrides) {
        const std::string value = o.value.size() > 64 ? o.value.substr(0, 64) + "..." : o.value;
        const std::string what = m_options.overrides_origin + " " + o.name + "=" + value + ": ";
        if (!given.insert(o.name).second) {
            error({}, nullptr, "", what + "'" + o.name + "' is set more than once");
            continue;
        }
        if (o.name == "seed") {
            JsonError err;
            const auto v = parse_json(o.value, err, 1);
            const std::optional<uint64_t> seed = v ? parse_seed(*v) : std::nullopt;
            if (!seed)
                error({}, nullptr, "",
                      what + "the graph seed must be an integer in [0, " + std::to_string(kMaxSeed) +
                          "], got '" + value + "'");
            else
                scope.seed = seed;
            continue;
        }
        const ParamDecl* decl = scope.param(o.name);
        if (!decl) {
            if (scope.bad_params.count(o.name)) continue;  // its declaration's error is reported
            std::string list;
            for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
            error({}, nullptr, "",
                  what + "the graph has no parameter '" + o.name + "'" + did_you_mean(o.name, names) +
                      (names.empty() ? "; it declares none (seed=N sets the graph seed)"
                                     : "; it has " + list + " (and seed=N sets the graph seed)"));
            continue;
        }
        std::string why;
        auto v = parse_parameter_text(*decl, o.value, why);
        if (!v) {
            error({}, nullptr, "", what + "parameter '" + o.name + "' " + why);
            continue;
        }
        scope.values[o.name] = {std::move(*v), "set by " + m_options.overrides_origin};
    }
}

bool Compiler::substitute(PendingNode& n, const FieldSpec& spec, const JsonValue& v, JsonValue& out,
                          bool whole) {
    if (v.is_array()) {
        out = v;
        for (size_t i = 0; i < v.items.size(); ++i)
            if (!substitute(n, spec, v.items[i], out.items[i], false)) return false;
        return true;
    }
    out = v;
    if (!v.is_string() || v.string.empty() || v.string[0] != '$') return true;
    const auto ref = parameter_reference(v.string);
    if (!ref) {  // "$$..." stands for "$..."
        out.string.erase(0, 1);
        return true;
    }
    const std::string name(*ref);
    Scope& scope = *m_scopes[static_cast<size_t>(n.scope)];
    const ParamDecl* p = scope.param(name);
    if (!p) {
        if (scope.bad_params.count(name)) return false;  // its declaration's error is reported
        std::vector<std::string> names;
        for (const auto& d : scope.params) names.push_back(d.name);
        error(v.loc, &n, spec.name,
              "refers to unknown parameter '" + name + "'" +
                  (names.empty() ? " (the graph declares no \"parameters\")" : did_you_mean(name, names)));
        return false;
    }
    scope.used.insert(name);
    const std::string declared =
        " (declared at " + loc_text(scope.file.empty() ? m_file.path : scope.file, p->loc) + ")";
    if (whole && !parameter_fits_field(p->type, spec)) {
        error(v.loc, &n, spec.name,
              "takes " + field_parameter_types(spec) + ", but parameter '" + name + "' is " +
                  with_article(p->type) + declared);
        return false;
    }
    if (!whole && p->type != ParamType::Float && p->type != ParamType::Integer &&
        p->type != ParamType::Color) {
        error(v.loc, &n, spec.name,
              "cannot take parameter '" + name + "', " + with_article(p->type) +
                  ", inside an array: only float, integer and color parameters can" + declared);
        return false;
    }
    const Scope::Bound& b = scope.values.at(name);
    out = b.value;
    set_locations(out, v.loc);
    m_refs.push_back({v.loc, " (parameter '" + name + "' is " + json_text(b.value) + ", " + b.origin + ")"});
    return true;
}

}  // namespace texgraph
