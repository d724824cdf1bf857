// texgraph info GRAPH.json [--json]: what a graph exposes — its parameters, sub-graph inputs,
// outputs, packed images, seed, tiling and dimensions — as text or as JSON for wrappers and UIs
// (docs/cli.md, "texgraph info", has the schema).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bake.hpp"
#include "bake/material.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "graph/interface.hpp"
#include "graph/subgraph.hpp"
#include "nodes/nodes.hpp"
#include "report.hpp"

namespace texgraph::cli {

namespace {

/// The version of `info --json`'s schema: raised when a key changes meaning or goes away
/// (new keys may be added without it).
constexpr int kInfoVersion = 1;

Json to_json(const JsonValue& v) {
    switch (v.kind) {
        case JsonValue::Kind::Null:
            return nullptr;
        case JsonValue::Kind::Bool:
            return v.boolean;
        case JsonValue::Kind::Number:
            if (v.integral && std::fabs(v.number) < 9.0e15) return static_cast<int64_t>(v.number);
            return v.number;
        case JsonValue::Kind::String:
            return v.string;
        case JsonValue::Kind::Array: {
            Json a = Json::array();
            for (const auto& i : v.items) a.push_back(to_json(i));
            return a;
        }
        case JsonValue::Kind::Object: {
            Json o = Json::object();
            for (const auto& m : v.members) o[m.key] = to_json(m.value);
            return o;
        }
    }
    return nullptr;
}

Json text_or_null(const std::string& s) { return s.empty() ? Json(nullptr) : Json(s); }

Json bound_or_null(double b) { return std::isfinite(b) ? Json(b) : Json(nullptr); }

/// The depth an output is written with where neither --bit-depth nor the format decides:
/// its own "bit_depth" (required) or its material name's (preferred), as bakes resolve them
/// (resolve_depth).
struct DepthInfo {
    std::optional<BitDepth> required, preferred;
};

DepthInfo output_depth(const Program& program, const ProgramOutput& o) {
    const MaterialImage img = output_image(program, o);
    return {img.depth, img.preferred_depth};
}

std::string depth_text(const DepthInfo& d, bool srgb) {
    if (d.required) return std::string(bit_depth_name(*d.required)) + "-bit (its \"bit_depth\")";
    if (d.preferred) return std::string(bit_depth_name(*d.preferred)) + "-bit where the format holds it";
    return srgb ? "8-bit (half in EXR)" : "16-bit in PNG and TIFF, half in EXR";
}

Json info_json(const std::string& path, const Program& program, const GraphInterface& g) {
    Json j;
    j["texgraph_info"] = kInfoVersion;
    j["graph"] = path;
    j["name"] = text_or_null(g.name);
    j["description"] = text_or_null(g.description);
    j["tileable"] = g.tileable;
    j["seed"] = g.seed ? Json(*g.seed) : Json(nullptr);
    j["dimensions"] = Json::array({"2d", "3d"});
    j["varies_along_z"] = g.varies_along_z;

    Json params = Json::array();
    for (const ParameterInfo& p : g.parameters) {
        const ParamDecl& d = p.decl;
        const bool numeric = d.type == ParamType::Float || d.type == ParamType::Integer;
        Json e;
        e["name"] = d.name;
        e["type"] = param_type_name(d.type);
        e["default"] = to_json(d.default_value);
        e["value"] = to_json(p.value);
        e["min"] = numeric ? bound_or_null(d.min) : Json(nullptr);
        e["max"] = numeric ? bound_or_null(d.max) : Json(nullptr);
        e["values"] = d.type == ParamType::Enum ? Json(d.values) : Json(nullptr);
        e["description"] = text_or_null(d.description);
        params.push_back(std::move(e));
    }
    j["parameters"] = std::move(params);

    Json inputs = Json::array();
    for (const GraphInputInfo& in : g.inputs)
        inputs.push_back({{"name", in.name},
                          {"type", value_type_name(in.type)},
                          {"default", to_json(in.default_value)},
                          {"description", text_or_null(in.description)}});
    j["inputs"] = std::move(inputs);

    Json outputs = Json::array();
    for (const ProgramOutput& o : program.outputs()) {
        const DepthInfo depth = output_depth(program, o);
        const MaterialOutputInfo* m = material_output_info(o.name);
        outputs.push_back(
            {{"name", o.name},
             {"type", value_type_name(o.type)},
             {"color_space", color_space_name(o.color_space)},
             {"bit_depth", depth.required ? Json(bit_depth_name(*depth.required)) : Json(nullptr)},
             {"preferred_bit_depth",
              depth.preferred ? Json(bit_depth_name(*depth.preferred)) : Json(nullptr)},
             {"material", m ? Json(std::string(m->name)) : Json(nullptr)},
             {"normal_map", o.normal_map},
             {"normal_convention",
              o.normal_map ? Json(normal_convention_name(o.normal_convention)) : Json(nullptr)}});
    }
    j["outputs"] = std::move(outputs);

    Json packs = Json::array();
    for (const PackedImage& p : program.packs())
        packs.push_back({{"name", p.name}, {"channels", channel_json(program, pack_image(program, p))}});
    j["packs"] = std::move(packs);

    Json files = Json::array();
    for (const auto& f : program.input_files()) files.push_back({{"path", f.path}, {"node", f.node}});
    j["files"] = std::move(files);
    return j;
}

/// Rows of cells printed as columns, two spaces apart, each line indented by two; the last
/// cell of a row is not padded.
void print_table(const std::vector<std::vector<std::string>>& rows) {
    std::vector<size_t> width;
    for (const auto& r : rows)
        for (size_t c = 0; c + 1 < r.size(); ++c) {
            if (width.size() <= c) width.resize(c + 1, 0);
            width[c] = std::max(width[c], r[c].size());
        }
    for (const auto& r : rows) {
        std::string line = " ";
        for (size_t c = 0; c < r.size(); ++c) {
            line += " " + r[c];
            if (c + 1 < r.size()) line += std::string(width[c] - r[c].size() + 1, ' ');
        }
        while (!line.empty() && line.back() == ' ') line.pop_back();
        std::cout << line << "\n";
    }
}

void print_info(const std::string& path, const Program& program, const GraphInterface& g) {
    std::cout << path << (g.name.empty() ? "" : ": " + g.name) << "\n";
    if (!g.description.empty()) std::cout << "  " << g.description << "\n";
    std::cout << "tileable: " << (g.tileable ? "yes" : "no") << "\n";
    std::cout << "seed: "
              << (g.seed ? std::to_string(*g.seed) + (g.seed_overridden ? " (set by --set)" : "")
                         : std::string("none (each node uses its own seed field)"))
              << "\n";
    std::cout << "dimensions: 2D and 3D, "
              << (g.varies_along_z ? "varies along z (a 3D bake is a volume)"
                                   : "constant along z (a 3D bake repeats the 2D texture in every slice)")
              << "\n";

    if (!g.parameters.empty()) {
        std::cout << "parameters (" << g.parameters.size() << "; --set NAME=VALUE):\n";
        std::vector<std::vector<std::string>> rows;
        for (const ParameterInfo& p : g.parameters) {
            const ParamDecl& d = p.decl;
            std::string range;
            if (d.type == ParamType::Enum) {
                for (const auto& v : d.values) range += (range.empty() ? "" : " | ") + v;
            } else if (d.type == ParamType::Float || d.type == ParamType::Integer) {
                FieldSpec bounds;
                bounds.min = d.min;
                bounds.max = d.max;
                range = field_range_text(bounds);
            }
            std::string value = json_text(d.default_value);
            if (p.overridden) value = json_text(p.value) + " (--set; default " + value + ")";
            rows.push_back({d.name, param_type_name(d.type), value, range, d.description});
        }
        print_table(rows);
    }
    if (!g.inputs.empty()) {
        std::cout << "inputs (" << g.inputs.size() << "; fields of a graph node using this file):\n";
        std::vector<std::vector<std::string>> rows;
        for (const GraphInputInfo& in : g.inputs) {
            const std::string def = in.default_value.is_string() ? "node '" + in.default_value.string + "'"
                                                                 : json_text(in.default_value);
            rows.push_back({in.name, value_type_name(in.type), def, in.description});
        }
        print_table(rows);
    }
    std::cout << "outputs (" << program.outputs().size() << "):\n";
    std::vector<std::vector<std::string>> rows;
    for (const ProgramOutput& o : program.outputs()) {
        std::string role;
        if (const MaterialOutputInfo* m = material_output_info(o.name))
            role = "material " + std::string(m->name) + ": " + std::string(m->meaning);
        if (o.normal_map)
            role += std::string(role.empty() ? "" : "; ") + "normal map, " +
                    normal_convention_name(o.normal_convention);
        rows.push_back({o.name, value_type_name(o.type), color_space_name(o.color_space),
                        depth_text(output_depth(program, o), o.color_space == ColorSpace::Srgb), role});
    }
    print_table(rows);
    if (!program.packs().empty()) {
        std::cout << "packed images (" << program.packs().size() << "; linear):\n";
        rows.clear();
        for (const PackedImage& p : program.packs())
            rows.push_back({p.name, channel_text(program, pack_image(program, p))});
        print_table(rows);
    }
    if (!program.input_files().empty()) {
        std::cout << "files read (" << program.input_files().size() << "):\n";
        rows.clear();
        for (const auto& f : program.input_files()) rows.push_back({f.path, "node '" + f.node + "'"});
        print_table(rows);
    }
}

}  // namespace

Run add_info_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "info", "Print what a graph exposes: parameters, inputs, outputs, packed images, seed, tiling");
    auto path = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    auto sets = std::make_shared<std::vector<std::string>>();
    cmd->add_option("graph", *path, "Graph file (JSON)")->required();
    cmd->add_flag("--json", *json, "Print JSON (docs/cli.md has the schema) instead of text");
    cmd->add_option("--set", *sets, kSetFlagHelp)->allow_extra_args(false);
    return [path, json, sets] {
        const auto overrides = parse_set_flags(*sets);
        if (!overrides) return kExitBadInput;
        // As load_graph() compiles and reports, keeping the parsed file for its declarations.
        std::string text, error;
        if (!read_graph_text(*path, text, error)) {
            print_error(error);
            return kExitBadInput;
        }
        Diagnostics diags(*path);
        const auto file = parse_graph(text, *path, diags);
        const CompileOptions options = set_flag_compile_options(*overrides);
        const auto program = file ? compile(*file, builtin_nodes(), diags, options) : nullptr;
        for (const auto& d : diags.items()) std::cerr << diags.format(d) << "\n";
        if (!program) {
            if (!diags.has_errors()) print_error(*path + ": the graph did not compile");
            return kExitBadInput;
        }
        const GraphInterface g = describe_graph(*file, *program, options);
        if (*json)
            std::cout << info_json(*path, *program, g).dump(2) << "\n";
        else
            print_info(*path, *program, g);
        return kExitOk;
    };
}

}  // namespace texgraph::cli
