#include "manifest.hpp"

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "bake/bake_fields.hpp"
#include "bake/material.hpp"
#include "bake/node_outputs.hpp"
#include "bake/size_text.hpp"
#include "common.hpp"
#include "file/read_file.hpp"
#include "graph/json.hpp"
#include "graph/json_checks.hpp"
#include "graph/parameters.hpp"
#include "image/image_io.hpp"
#include "mip/dds.hpp"
#include "mip/mip_pyramid.hpp"
#include "volume/vdb.hpp"

namespace texgraph::cli {

namespace {

namespace fs = std::filesystem;

constexpr int kMaxTiles = 256;  // per side

/// The fields a job (and "defaults") may have: the bake's settings (bake_fields()) with the
/// manifest's own ("grid", "seed" and "tiles" after "outputs", "description" last).
std::vector<std::string> job_fields() {
    std::vector<std::string> keys;
    for (const auto& f : bake_fields()) {
        if (!*f.key) continue;
        keys.push_back(f.key);
        if (keys.back() == "outputs") keys.insert(keys.end(), {"grid", "seed", "tiles"});
    }
    keys.push_back("description");
    return keys;
}
const std::vector<std::string> kJobFields = job_fields();
/// Placeholders of "output" that the batch fills in ({output} is the bake's own).
const std::vector<std::string> kPlaceholders = {"name", "job", "seed", "tile", "tile_x", "tile_y"};

/// A value as JSON text (for --set): numbers as written back exactly, strings quoted.
std::string value_json(const JsonValue& v) {
    switch (v.kind) {
        case JsonValue::Kind::Number:
            return json_number_text(v.number);
        case JsonValue::Kind::Bool:
            return v.boolean ? "true" : "false";
        case JsonValue::Kind::String:
            return nlohmann::json(v.string).dump();
        case JsonValue::Kind::Array: {
            std::string s = "[";
            for (size_t i = 0; i < v.items.size(); ++i) s += (i ? "," : "") + value_json(v.items[i]);
            return s + "]";
        }
        default:
            return "null";
    }
}

/// A value as it goes into a file name: strings as they are, arrays joined with '_'.
std::string value_placeholder(const JsonValue& v) {
    if (v.is_string()) return v.string;
    if (v.is_array()) {
        std::string s;
        for (size_t i = 0; i < v.items.size(); ++i) s += (i ? "_" : "") + value_placeholder(v.items[i]);
        return s;
    }
    return value_json(v);
}

/// A manifest job's fields: the defaults', replaced by the job's own ("set" merges).
struct Fields {
    std::map<std::string, const JsonMember*> members;
    std::vector<const JsonMember*> set;  // in order: the defaults', then the job's new names
    const JsonValue* get(const std::string& key) const {
        const auto it = members.find(key);
        return it == members.end() ? nullptr : &it->second->value;
    }
};

/// One entry of "jobs" while it is read: where it is, and what each stage found.
struct Entry {
    Entry(const Fields& fields, size_t index, SourceLoc at)
        : f(fields), source(index), loc(at), where("jobs[" + std::to_string(index) + "]: ") {}
    const Fields& f;
    size_t source;
    SourceLoc loc;
    std::string where;  // "jobs[3]: "
    BakeArgs a;
    std::string graph;   // as written
    std::string output;  // as written, placeholders and all
    std::string name;    // {name}
    int sides[3] = {512, 512, 0};
    int nsides = 1;
    bool volume = false;
    std::vector<std::array<int, 4>> regions;  // empty: the whole image
    int tile_columns = 0;
    std::vector<std::optional<int64_t>> seeds = {std::nullopt};
    std::map<std::string, const JsonValue*> fixed;  // "set", less the names "grid" gives
    std::vector<const JsonMember*> grid;
    bool has_output_placeholder = false;
};

class ManifestReader {
public:
    ManifestReader(std::string path, OutputNames names, GraphParameters parameters,
                   ProfileFiles profile_files)
        : m_path(std::move(path)),
          m_diags(m_path),
          m_output_names(std::move(names)),
          m_parameters(std::move(parameters)),
          m_profile_files(std::move(profile_files)) {}

    std::optional<std::vector<BatchJob>> read();

private:
    void error(SourceLoc loc, const std::string& where, const std::string& message) {
        m_diags.error(loc, where + message);
    }
    void check_fields(const JsonValue& object, const std::string& where);
    /// Expands one entry of "jobs" (its fields merged with "defaults") into jobs, stage by stage;
    /// each stage reports its fields' errors and goes on, and no job is added when any was found.
    void expand(const Fields& f, size_t source, SourceLoc loc);
    void field_error(const Entry& entry, const std::string& field, const std::string& message);
    bool string_field(const Entry& entry, const std::string& field, std::string& out);
    void bool_field(const Entry& entry, const std::string& field, bool& out);
    void choice_field(const Entry& entry, const std::string& field, std::string& out,
                      const std::vector<std::string>& choices, bool number_ok = false);
    void read_graph_and_output(Entry& entry);  // "graph", "output"
    void read_size(Entry& entry);              // "size"
    void read_outputs_and_name(Entry& entry);  // "outputs", "name"
    void read_settings(Entry& entry);          // the fields bake_fields() checks, 2D or 3D only
    void read_regions(Entry& entry);           // "region", "tiles"
    bool read_seeds(Entry& entry);             // "seed"; false: too many jobs, stop
    void read_parameters(Entry& entry);        // "set", "grid", against the graph's declarations
    void check_placeholders(Entry& entry);     // of "output"
    bool count_fits(const Entry& entry);       // the jobs it expands into, against the limit
    void add_jobs(Entry& entry);
    std::string resolve(const std::string& p) const {
        if (fs::path(p).is_absolute() || m_folder.empty()) return fs::path(p).lexically_normal().string();
        return (m_folder / p).lexically_normal().string();
    }

    std::string m_path;
    fs::path m_folder;
    Diagnostics m_diags;
    OutputNames m_output_names;
    GraphParameters m_parameters;
    ProfileFiles m_profile_files;
    std::map<std::string, std::optional<std::vector<ParamDecl>>> m_decls;    // by graph
    std::map<std::string, std::optional<std::vector<std::string>>> m_names;  // by graph
    std::vector<BatchJob> m_jobs;
    bool m_too_many = false;
};

void ManifestReader::check_fields(const JsonValue& object, const std::string& where) {
    for (const auto& m : object.members)
        if (std::find(kJobFields.begin(), kJobFields.end(), m.key) == kJobFields.end())
            error(m.key_loc, where, "unknown field '" + m.key + "'" + did_you_mean(m.key, kJobFields));
}

std::optional<std::vector<BatchJob>> ManifestReader::read() {
    m_folder = fs::path(m_path).parent_path();
    std::string text;
    {
        using Kind = FileReadFailure::Kind;
        FileReadFailure failure;
        std::optional<std::string> bytes = read_file(m_path, kMaxManifestBytes, failure);
        if (!bytes) {
            print_error(m_path + (failure.kind == Kind::Missing ? ": cannot open the manifest: no such file"
                                  : failure.kind == Kind::NotRegular ? ": not a regular file"
                                  : failure.kind == Kind::SizeUnknown || failure.kind == Kind::TooLarge
                                      ? ": manifests are at most 16 MiB"
                                      : ": cannot read the manifest"));
            return std::nullopt;
        }
        text = std::move(*bytes);
    }
    JsonError jerr;
    const auto root = parse_json(text, jerr);
    if (!root) {
        m_diags.error(jerr.loc, jerr.message);
        std::cerr << m_diags.format();
        return std::nullopt;
    }
    if (!root->is_object()) {
        m_diags.error(root->loc, "a manifest is a JSON object {\"texgraph_batch\": 1, \"jobs\": [...]}");
        std::cerr << m_diags.format();
        return std::nullopt;
    }
    const std::vector<std::string> top = {"texgraph_batch", "defaults", "jobs", "description"};
    for (const auto& m : root->members)
        if (std::find(top.begin(), top.end(), m.key) == top.end())
            error(m.key_loc, "", "unknown field '" + m.key + "'" + did_you_mean(m.key, top));
    const auto* version = root->find("texgraph_batch");
    if (!version)
        error(root->loc, "", "missing \"texgraph_batch\": 1 (the manifest format's version)");
    else if (!is_json_integer(version->value, 1, 1))
        error(version->value.loc, "", "\"texgraph_batch\" must be 1, got " + version->value.describe());
    const JsonValue* defaults = nullptr;
    if (const auto* d = root->find("defaults")) {
        if (!d->value.is_object())
            error(d->value.loc, "",
                  "\"defaults\" must be an object of job fields, got " + d->value.describe());
        else
            defaults = &d->value;
    }
    if (defaults) check_fields(*defaults, "defaults: ");
    const auto* jobs = root->find("jobs");
    if (!jobs) {
        error(root->loc, "", "missing \"jobs\" (an array of jobs)");
    } else if (!jobs->value.is_array() || jobs->value.items.empty()) {
        error(jobs->value.loc, "",
              "\"jobs\" must be a non-empty array of jobs, got " + jobs->value.describe());
    } else {
        for (size_t k = 0; k < jobs->value.items.size(); ++k) {
            const JsonValue& job = jobs->value.items[k];
            const std::string where = "jobs[" + std::to_string(k) + "]: ";
            if (!job.is_object()) {
                error(job.loc, where, "a job is an object of fields, got " + job.describe());
                continue;
            }
            check_fields(job, where);
            Fields f;
            auto add = [&](const JsonValue& object) {
                for (const auto& m : object.members) {
                    if (m.key != "set") {
                        f.members[m.key] = &m;
                        continue;
                    }
                    if (!m.value.is_object()) continue;  // reported in expand
                    for (const auto& p : m.value.members) {
                        auto it = std::find_if(f.set.begin(), f.set.end(),
                                               [&](const JsonMember* q) { return q->key == p.key; });
                        if (it == f.set.end())
                            f.set.push_back(&p);
                        else
                            *it = &p;
                    }
                    f.members["set"] = &m;
                }
            };
            if (defaults) add(*defaults);
            add(job);
            expand(f, k, job.loc);
            if (m_too_many) break;
            if (m_diags.error_count() >= 100) {
                error(job.loc, "",
                      "too many errors; the jobs after jobs[" + std::to_string(k) + "] were not checked");
                break;
            }
        }
    }
    if (m_diags.has_errors()) {
        std::cerr << m_diags.format();
        return std::nullopt;
    }
    // Two jobs writing one file: the later one is the error, with both named. A key with
    // {output} stands for every file name in its folder that starts and ends as it does.
    std::map<std::string, size_t> concrete;                                        // key -> job
    std::map<std::string, std::vector<std::pair<std::string, size_t>>> wildcards;  // prefix -> (suffix, job)
    auto clash = [&](size_t a, size_t b, const std::string& file) {
        const BatchJob& j = m_jobs[std::max(a, b)];
        const BatchJob& o = m_jobs[std::min(a, b)];
        if (m_diags.error_count() < 20)
            error(j.loc, "jobs[" + std::to_string(j.source) + "]: ",
                  "expanded job " + std::to_string(j.index) + " writes " + file + ", as expanded job " +
                      std::to_string(o.index) + " (jobs[" + std::to_string(o.source) +
                      "]) does; put {job}, {seed}, {tile} or a parameter's {NAME} in \"output\"");
    };
    for (const BatchJob& j : m_jobs)
        for (const auto& key : j.output_keys) {
            const size_t p = key.find("{output}");
            if (p == std::string::npos) {
                if (const auto [it, added] = concrete.emplace(key, j.index); !added)
                    clash(it->second, j.index, key);
                continue;
            }
            auto& list = wildcards[key.substr(0, p)];
            const std::string suffix = key.substr(p + 8);
            const auto it =
                std::find_if(list.begin(), list.end(), [&](const auto& w) { return w.first == suffix; });
            if (it != list.end())
                clash(it->second, j.index, key);
            else
                list.emplace_back(suffix, j.index);
        }
    for (const auto& [key, job] : concrete) {
        const size_t slash = key.rfind('/');
        for (size_t len = slash == std::string::npos ? 0 : slash + 1; len <= key.size(); ++len) {
            const auto it = wildcards.find(key.substr(0, len));
            if (it == wildcards.end()) continue;
            for (const auto& [suffix, other] : it->second)
                if (key.size() >= len + suffix.size() &&
                    key.compare(key.size() - suffix.size(), suffix.size(), suffix) == 0)
                    clash(other, job, key);
        }
    }
    if (m_diags.has_errors()) {
        std::cerr << m_diags.format();
        return std::nullopt;
    }
    return std::move(m_jobs);
}

void ManifestReader::field_error(const Entry& entry, const std::string& field, const std::string& message) {
    const auto it = entry.f.members.find(field);
    error(it == entry.f.members.end() ? entry.loc : it->second->value.loc, entry.where,
          "field '" + field + "' " + message);
}

bool ManifestReader::string_field(const Entry& entry, const std::string& field, std::string& out) {
    const JsonValue* v = entry.f.get(field);
    if (!v) return false;
    if (!v->is_string()) {
        field_error(entry, field, "must be a string, got " + v->describe());
        return false;
    }
    out = v->string;
    return true;
}

void ManifestReader::bool_field(const Entry& entry, const std::string& field, bool& out) {
    const JsonValue* v = entry.f.get(field);
    if (!v) return;
    if (!v->is_bool())
        field_error(entry, field, "must be true or false, got " + v->describe());
    else
        out = v->boolean;
}

void ManifestReader::choice_field(const Entry& entry, const std::string& field, std::string& out,
                                  const std::vector<std::string>& choices, bool number_ok) {
    const JsonValue* v = entry.f.get(field);
    if (!v) return;
    std::string s;
    if (number_ok && v->is_number())
        s = value_json(*v);
    else if (v->is_string())
        s = v->string;
    std::string all;
    for (const auto& c : choices) all += (all.empty() ? "" : ", ") + c;
    if (std::find(choices.begin(), choices.end(), s) == choices.end()) {
        field_error(entry, field, "must be one of " + all + ", got " + v->describe());
        return;
    }
    out = s;
}

void ManifestReader::expand(const Fields& f, size_t source, SourceLoc loc) {
    Entry entry(f, source, loc);
    const size_t errors_before = m_diags.error_count();
    read_graph_and_output(entry);
    read_size(entry);
    read_outputs_and_name(entry);
    read_settings(entry);
    read_regions(entry);
    if (!read_seeds(entry)) return;
    read_parameters(entry);
    check_placeholders(entry);
    if (m_diags.error_count() > errors_before || !count_fits(entry)) return;
    add_jobs(entry);
}

void ManifestReader::read_graph_and_output(Entry& entry) {
    if (!entry.f.get("graph"))
        error(entry.loc, entry.where, "missing field 'graph' (the graph file, relative to the manifest)");
    else if (string_field(entry, "graph", entry.graph) && entry.graph.empty())
        field_error(entry, "graph", "must name a graph file");
    entry.a.graph = entry.graph.empty() ? "" : resolve(entry.graph);
    if (!entry.f.get("output"))
        error(entry.loc, entry.where,
              "missing field 'output' (the output path, e.g. \"out/{name}_{seed}.png\")");
    else if (string_field(entry, "output", entry.output) && entry.output.empty())
        field_error(entry, "output", "must be a path");
}

void ManifestReader::read_size(Entry& entry) {
    // Size: 512, "512x256", "64x64x64" or [512, 256].
    if (const JsonValue* v = entry.f.get("size")) {
        std::vector<double> n;
        bool ok = true;
        if (v->is_number()) {
            n = {v->number};
            ok = v->integral;
        } else if (v->is_array()) {
            for (const auto& e : v->items) {
                n.push_back(e.number);
                ok = ok && e.is_number() && e.integral;
            }
        } else if (v->is_string()) {
            // As --size reads it (size_text.hpp).
            const std::vector<int> parsed = parse_sides(v->string);
            ok = !parsed.empty();
            n.assign(parsed.begin(), parsed.end());
        } else {
            ok = false;
        }
        ok = ok && !n.empty() && n.size() <= 3;
        for (double d : n) ok = ok && d >= 1 && d <= kMaxSide;
        if (!ok) {
            field_error(
                entry, "size",
                "must be W, WxH or WxHxD (a number, a string \"1024x512\" or an array [1024, 512]) with "
                "sides in [1, " +
                    std::to_string(kMaxSide) + "], got " + v->describe());
        } else {
            entry.nsides = static_cast<int>(n.size());
            for (int k = 0; k < entry.nsides; ++k) entry.sides[k] = static_cast<int>(n[k]);
            if (entry.nsides == 1) entry.sides[1] = entry.sides[0];
        }
    }
    entry.volume = entry.nsides == 3;
    entry.a.size = std::to_string(entry.sides[0]) +
                   (entry.nsides == 1 ? "" : "x" + std::to_string(entry.sides[1])) +
                   (entry.volume ? "x" + std::to_string(entry.sides[2]) : "");
}

void ManifestReader::read_outputs_and_name(Entry& entry) {
    // Outputs of the graph to bake.
    if (const JsonValue* v = entry.f.get("outputs")) {
        bool ok = v->is_array() && !v->items.empty();
        if (ok)
            for (const auto& e : v->items) {
                ok = ok && e.is_string() && !e.string.empty();
                if (ok) entry.a.outputs.push_back(e.string);
            }
        if (!ok)
            field_error(entry, "outputs", "must be a non-empty array of output names, got " + v->describe());
    }

    // Name: {name}, default the graph file's name without extension.
    entry.name = fs::path(entry.graph).stem().string();
    if (string_field(entry, "name", entry.name)) {
        if (!is_material_name(entry.name))
            field_error(
                entry, "name",
                "must be letters, digits, '_', '-' and '.' (at most 128), got \"" + entry.name + "\"");
    }
}

void ManifestReader::read_settings(Entry& entry) {
    // The bake's settings of the kinds the table checks (the others have rules of their own, above
    // and below), then which bakes take them.
    for (const BakeField& bf : bake_fields()) {
        const JsonValue* v = *bf.key ? entry.f.get(bf.key) : nullptr;
        if (!v) continue;
        const std::string field = bf.key;
        switch (bf.kind) {
            case BakeFieldKind::Choice:
                choice_field(entry, field, entry.a.*std::get<std::string BakeSettings::*>(bf.member),
                             bf.choices, field == "bit_depth");
                break;
            case BakeFieldKind::Flag:
                bool_field(entry, field, entry.a.*std::get<bool BakeSettings::*>(bf.member));
                break;
            case BakeFieldKind::Integer:
                if (!is_json_integer(*v, bf.min, bf.max))
                    field_error(entry, field,
                                "must be an integer in [" + format_field_number(bf.min) + ", " +
                                    format_field_number(bf.max) + "], got " + v->describe());
                else
                    entry.a.*std::get<int BakeSettings::*>(bf.member) = static_cast<int>(v->number);
                break;
            case BakeFieldKind::Number:
                if (!v->is_number() || v->number < bf.min)
                    field_error(
                        entry, field,
                        "must be a number >= " + format_field_number(bf.min) + ", got " + v->describe());
                else
                    entry.a.*std::get<std::string BakeSettings::*>(bf.member) = value_json(*v);
                break;
            case BakeFieldKind::Bounds: {
                bool ok = v->is_array() && v->items.size() == 6;
                std::string s;
                for (size_t k = 0; ok && k < 6; ++k) {
                    ok = v->items[k].is_number();
                    s += (k ? "," : "") + value_json(v->items[k]);
                }
                if (!ok)
                    field_error(
                        entry, field,
                        "must be an array of 6 numbers [x0, y0, z0, x1, y1, z1], got " + v->describe());
                else
                    entry.a.*std::get<std::string BakeSettings::*>(bf.member) = s;
                break;
            }
            default:
                break;
        }
    }
    for (const BakeField& bf : bake_fields())
        if (!entry.volume && bf.dims == BakeDims::Volume && *bf.key && entry.f.get(bf.key))
            field_error(entry, bf.key, "applies to 3D bakes (a \"size\" of WxHxD)");
    for (const BakeField& bf : bake_fields())
        if (entry.volume && bf.dims == BakeDims::Flat && *bf.key && entry.f.get(bf.key))
            field_error(entry, bf.key, "applies to 2D bakes (a \"size\" of W or WxH)");
    if (entry.volume && entry.f.get("tiles"))
        field_error(entry, "tiles", "applies to 2D bakes (a \"size\" of W or WxH)");
    // "node": bake that node's result instead of the outputs (bake --node); checked against the
    // graph's nodes when the job runs, as --node is.
    if (entry.f.get("node") && string_field(entry, "node", entry.a.node)) {
        if (entry.a.node.empty())
            field_error(entry, "node", "must be a node id, got \"\"");
        else if (!entry.a.outputs.empty() || !entry.a.profile.empty())
            field_error(entry, "node",
                        std::string("bakes one node; the job takes no \"") +
                            (entry.a.outputs.empty() ? "profile" : "outputs") + "\"");
    }
}

void ManifestReader::read_regions(Entry& entry) {
    if (const JsonValue* v = entry.f.get("region")) {
        // An array of four integers, checked as --region checks its text (size_text.hpp).
        bool ok = v->is_array() && v->items.size() == 4;
        std::string text;
        for (size_t k = 0; ok && k < 4; ++k) {
            ok = is_json_integer(v->items[k], 0, kMaxSide);
            text += (k ? "," : "") + value_json(v->items[k]);
        }
        std::array<int, 4> r{};
        ok = ok && parse_region(text, entry.sides[0], entry.sides[1], r);
        if (!ok)
            field_error(entry, "region",
                        "must be [x0, y0, x1, y1] with 0 <= x0 < x1 <= " + std::to_string(entry.sides[0]) +
                            " and 0 <= y0 < y1 <= " + std::to_string(entry.sides[1]) +
                            " (pixels of the \"size\" image), got " + v->describe());
        else
            entry.regions.push_back(r);
    }
    if (const JsonValue* v = entry.f.get("tiles")) {
        int cols = 0, rows = 0;
        if (is_json_integer(*v, 1, kMaxTiles)) {
            cols = rows = static_cast<int>(v->number);
        } else if (v->is_array() && v->items.size() == 2 && is_json_integer(v->items[0], 1, kMaxTiles) &&
                   is_json_integer(v->items[1], 1, kMaxTiles)) {
            cols = static_cast<int>(v->items[0].number);
            rows = static_cast<int>(v->items[1].number);
        }
        if (cols == 0) {
            field_error(entry, "tiles",
                        "must be N or [columns, rows], each an integer in [1, " + std::to_string(kMaxTiles) +
                            "], got " + v->describe());
        } else if (entry.f.get("region")) {
            field_error(entry, "tiles", "and \"region\" do not combine: tiles are regions");
        } else if (cols > entry.sides[0] || rows > entry.sides[1]) {
            field_error(entry, "tiles", "asks for more tiles than the " + entry.a.size + " image has pixels");
        } else {
            entry.regions.clear();
            entry.tile_columns = cols;
            for (int ty = 0; ty < rows; ++ty)
                for (int tx = 0; tx < cols; ++tx)
                    entry.regions.push_back({static_cast<int>(int64_t{entry.sides[0]} * tx / cols),
                                             static_cast<int>(int64_t{entry.sides[1]} * ty / rows),
                                             static_cast<int>(int64_t{entry.sides[0]} * (tx + 1) / cols),
                                             static_cast<int>(int64_t{entry.sides[1]} * (ty + 1) / rows)});
        }
    }
}

bool ManifestReader::read_seeds(Entry& entry) {
    // Seeds: none (the graph's own), one, or an inclusive range.
    if (const JsonValue* v = entry.f.get("seed")) {
        const double max = static_cast<double>(kMaxSeed);
        const std::string range = "[0, " + std::to_string(kMaxSeed) + "]";
        if (is_json_integer(*v, 0, max)) {
            entry.seeds = {static_cast<int64_t>(v->number)};
        } else if (v->is_object()) {
            const auto* from = v->find("from");
            const auto* to = v->find("to");
            for (const auto& m : v->members)
                if (m.key != "from" && m.key != "to")
                    error(m.key_loc, entry.where,
                          "field 'seed': unknown field '" + m.key + "' (a range has \"from\" and \"to\")");
            if (!from || !to) {
                field_error(entry, "seed", "a range needs \"from\" and \"to\": {\"from\": 1, \"to\": 500}");
            } else if (!is_json_integer(from->value, 0, max) || !is_json_integer(to->value, 0, max)) {
                error((is_json_integer(from->value, 0, max) ? to : from)->value.loc, entry.where,
                      "field 'seed': \"from\" and \"to\" must be integers in " + range + ", got " +
                          (is_json_integer(from->value, 0, max) ? to : from)->value.describe());
            } else if (to->value.number < from->value.number) {
                error(to->value.loc, entry.where,
                      "field 'seed': \"to\" must be at least \"from\" (" + value_json(from->value) +
                          "), got " + value_json(to->value));
            } else {
                entry.seeds.clear();
                const auto lo = static_cast<int64_t>(from->value.number),
                           hi = static_cast<int64_t>(to->value.number);
                if (hi - lo >= static_cast<int64_t>(kMaxBatchJobs)) {
                    field_error(entry, "seed",
                                "expands into " + std::to_string(hi - lo + 1) + " jobs, more than the " +
                                    std::to_string(kMaxBatchJobs) + " a manifest may have");
                    m_too_many = true;
                    return false;
                }
                for (int64_t s = lo; s <= hi; ++s) entry.seeds.push_back(s);
            }
        } else {
            field_error(entry, "seed",
                        "must be an integer in " + range + " or a range {\"from\": 1, \"to\": 500}, got " +
                            v->describe());
        }
    }
    return true;
}

void ManifestReader::read_parameters(Entry& entry) {
    // Parameters: "set" (one value each) and "grid" (a list each, expanded).
    auto parameter_value_ok = [&](const JsonValue& v) {
        if (v.is_number() || v.is_bool() || v.is_string()) return true;
        if (!v.is_array() || v.items.empty() || v.items.size() > 4) return false;
        for (const auto& e : v.items)
            if (!e.is_number()) return false;
        return true;
    };
    if (const JsonValue* v = entry.f.get("set"); v && !v->is_object())
        field_error(entry, "set",
                    "must be an object of parameter values {\"roughness\": 0.4}, got " + v->describe());
    for (const JsonMember* m : entry.f.set) {
        if (m->key == "seed") {
            error(m->key_loc, entry.where,
                  "field 'set': the graph seed is the job's \"seed\" field, not a parameter");
            continue;
        }
        if (!parameter_value_ok(m->value)) {
            error(m->value.loc, entry.where,
                  "field 'set': parameter '" + m->key +
                      "' must be a number, true/false, a string or an array of "
                      "1 to 4 numbers, got " +
                      m->value.describe());
            continue;
        }
        entry.fixed[m->key] = &m->value;
    }
    if (const JsonValue* v = entry.f.get("grid")) {
        if (!v->is_object() || v->members.empty()) {
            field_error(entry, "grid",
                        "must be an object of value lists {\"roughness\": [0.2, 0.5]}, got " + v->describe());
        } else {
            for (const auto& m : v->members) {
                if (m.key == "seed") {
                    error(m.key_loc, entry.where,
                          "field 'grid': seeds go in the job's \"seed\" field as a range {\"from\": 1, "
                          "\"to\": 10}");
                    continue;
                }
                bool ok = m.value.is_array() && !m.value.items.empty();
                for (const auto& e : m.value.items) ok = ok && parameter_value_ok(e);
                if (!ok) {
                    error(m.value.loc, entry.where,
                          "field 'grid': parameter '" + m.key +
                              "' must be a non-empty array of values, got " + m.value.describe());
                    continue;
                }
                entry.fixed.erase(m.key);  // the grid's values replace a "set" one
                entry.grid.push_back(&m);
            }
        }
    }

    // Names and values against the graph's declarations, when it can be read.
    if (m_parameters && !entry.a.graph.empty()) {
        auto it = m_decls.find(entry.a.graph);
        if (it == m_decls.end()) it = m_decls.emplace(entry.a.graph, m_parameters(entry.a.graph)).first;
        if (const auto& decls = it->second) {
            std::vector<std::string> names;
            for (const auto& d : *decls) names.push_back(d.name);
            auto check = [&](const JsonMember& m, const std::string& field,
                             const std::vector<const JsonValue*>& values) {
                const auto d = std::find_if(decls->begin(), decls->end(),
                                            [&](const ParamDecl& p) { return p.name == m.key; });
                if (d == decls->end()) {
                    std::string all;
                    for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
                    error(m.key_loc, entry.where,
                          "field '" + field + "': the graph " + entry.graph + " has no parameter '" + m.key +
                              "'" + did_you_mean(m.key, names) +
                              (all.empty() ? " (it declares none)" : " (it has: " + all + ")"));
                    return;
                }
                for (const JsonValue* v : values)
                    if (const std::string e = check_parameter_value(*d, *v); !e.empty())
                        error(v->loc, entry.where, "field '" + field + "': parameter '" + m.key + "' " + e);
            };
            for (const JsonMember* m : entry.f.set) {
                const auto fx = entry.fixed.find(m->key);
                if (fx != entry.fixed.end() && fx->second == &m->value) check(*m, "set", {&m->value});
            }
            for (const JsonMember* g : entry.grid) {
                std::vector<const JsonValue*> values;
                for (const auto& v : g->value.items) values.push_back(&v);
                check(*g, "grid", values);
            }
        }
    }
}

void ManifestReader::check_placeholders(Entry& entry) {
    // Placeholders in "output": each must be one the job has.
    for (size_t p = entry.output.find('{'); p != std::string::npos; p = entry.output.find('{', p + 1)) {
        const size_t e = entry.output.find('}', p);
        if (e == std::string::npos) break;
        const std::string key = entry.output.substr(p + 1, e - p - 1);
        if (key == "output") {
            entry.has_output_placeholder = true;
            continue;
        }
        const bool builtin =
            std::find(kPlaceholders.begin(), kPlaceholders.end(), key) != kPlaceholders.end();
        bool param = entry.fixed.count(key) > 0;
        for (const auto* g : entry.grid) param = param || g->key == key;
        if (!builtin && !param) {
            std::string all = "{name}, {job}, {output}";
            if (entry.f.get("seed")) all += ", {seed}";
            if (entry.tile_columns) all += ", {tile}, {tile_x}, {tile_y}";
            for (const auto& [k, unused] : entry.fixed) all += ", {" + k + "}";
            for (const auto* g : entry.grid) all += ", {" + g->key + "}";
            field_error(entry, "output",
                        "has an unknown placeholder {" + key + "} (this job has " + all + ")");
        } else if (key == "seed" && !entry.f.get("seed")) {
            field_error(entry, "output", "has {seed} but the job has no \"seed\"");
        } else if (key.rfind("tile", 0) == 0 && builtin && !entry.tile_columns) {
            field_error(entry, "output", "has {" + key + "} but the job has no \"tiles\"");
        }
    }
}

bool ManifestReader::count_fits(const Entry& entry) {
    // How many: checked before expanding.
    size_t count = entry.seeds.size() * std::max<size_t>(entry.regions.size(), 1);
    for (const auto* g : entry.grid) {
        count *= g->value.items.size();
        if (count > kMaxBatchJobs) break;
    }
    if (count > kMaxBatchJobs || m_jobs.size() + count > kMaxBatchJobs) {
        error(entry.loc, entry.where,
              "expands into " +
                  (count > kMaxBatchJobs ? "more than " + std::to_string(kMaxBatchJobs)
                                         : std::to_string(count)) +
                  " jobs; a manifest may have at most " + std::to_string(kMaxBatchJobs) + " in all");
        m_too_many = true;
        return false;
    }
    return true;
}

void ManifestReader::add_jobs(Entry& entry) {
    entry.a.name = entry.volume ? "" : entry.name;  // 3D bakes take no --name; {name} is filled in here
    // What {output} becomes, when the graph says.
    std::vector<std::string> output_names = entry.a.outputs;
    if (!entry.a.node.empty()) {
        output_names = {node_output_name(entry.a.node)};  // "node": the one output it bakes
    } else if (entry.has_output_placeholder && output_names.empty() && entry.a.profile.empty() &&
               m_output_names) {
        auto it = m_names.find(entry.a.graph);
        if (it == m_names.end()) it = m_names.emplace(entry.a.graph, m_output_names(entry.a.graph)).first;
        if (it->second) output_names = *it->second;
    }
    // Under a profile, the files it writes: in the folder "output" names (as PNG, or DDS with mips),
    // or in place of {output}.
    std::optional<std::vector<std::string>> profile_files;
    if (!entry.a.profile.empty() && m_profile_files && !entry.volume)
        profile_files = m_profile_files(entry.a.graph, entry.a.profile, entry.name);
    const auto parsed_profile = parse_profile(entry.a.profile);
    const std::string profile_extension =
        parsed_profile ? profile_folder_extension(*parsed_profile, entry.a.mips, entry.a.level_files)
                       : ".png";
    std::vector<size_t> pick(entry.grid.size(), 0);
    for (const auto& seed : entry.seeds) {
        std::fill(pick.begin(), pick.end(), 0);
        for (bool more = true; more;) {
            // This combination's parameters, by name.
            std::map<std::string, const JsonValue*> values = entry.fixed;
            for (size_t g = 0; g < entry.grid.size(); ++g)
                values[entry.grid[g]->key] = &entry.grid[g]->value.items[pick[g]];
            for (size_t t = 0; t < std::max<size_t>(entry.regions.size(), 1); ++t) {
                BatchJob j;
                j.index = m_jobs.size();
                j.source = entry.source;
                j.loc = entry.loc;
                j.name = entry.name;
                j.seed = seed;
                j.args = entry.a;
                std::string path = replace_all(entry.output, "{name}", entry.name);
                path = replace_all(path, "{job}", std::to_string(j.index));
                if (seed) path = replace_all(path, "{seed}", std::to_string(*seed));
                for (const auto& [k, v] : values) {
                    j.parameters.emplace_back(k, value_json(*v));
                    j.args.sets.push_back(k + "=" + value_json(*v));
                    path = replace_all(path, "{" + k + "}", value_placeholder(*v));
                }
                if (seed) j.args.sets.push_back("seed=" + std::to_string(*seed));
                if (!entry.regions.empty()) {
                    const auto& r = entry.regions[t];
                    j.args.region = region_text(r);
                    if (entry.tile_columns) {
                        j.tile = static_cast<int>(t);
                        path = replace_all(path, "{tile}", std::to_string(t));
                        path = replace_all(path, "{tile_x}",
                                           std::to_string(static_cast<int>(t) % entry.tile_columns));
                        path = replace_all(path, "{tile_y}",
                                           std::to_string(static_cast<int>(t) / entry.tile_columns));
                    }
                }
                j.args.output_path = resolve(path);
                // The files it writes, for the same-path check.
                const std::string abs = fs::absolute(j.args.output_path).lexically_normal().string();
                if (profile_files && !profile_files->empty()) {
                    for (const auto& o : *profile_files)
                        j.output_keys.push_back(entry.has_output_placeholder
                                                    ? replace_all(abs, "{output}", o)
                                                    : (fs::path(abs) / (o + profile_extension)).string());
                } else if (!entry.a.profile.empty() && !entry.has_output_placeholder) {
                    j.output_keys.push_back((fs::path(abs) / "{output}").string());
                } else if (entry.has_output_placeholder && !output_names.empty()) {
                    for (const auto& o : output_names)
                        j.output_keys.push_back(replace_all(abs, "{output}", o));
                } else {
                    j.output_keys.push_back(abs);
                }
                m_jobs.push_back(std::move(j));
            }
            // Next combination: the last key fastest.
            more = false;
            for (size_t g = entry.grid.size(); g-- > 0;) {
                if (++pick[g] < entry.grid[g]->value.items.size()) {
                    more = true;
                    break;
                }
                pick[g] = 0;
            }
        }
    }
}

}  // namespace

std::optional<std::vector<BatchJob>> read_manifest(const std::string& path, const OutputNames& output_names,
                                                   const GraphParameters& parameters,
                                                   const ProfileFiles& profile_files) {
    return ManifestReader(path, output_names, parameters, profile_files).read();
}

std::string bake_command_line(const BatchJob& job) { return texgraph::bake_command_line(job.args); }

}  // namespace texgraph::cli
