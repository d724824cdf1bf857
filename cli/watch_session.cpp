#include "watch_session.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "bake/bake.hpp"
#include "bake/bake_job.hpp"
#include "bake/material.hpp"
#include "bake/node_outputs.hpp"
#include "graph/interface.hpp"
#include "graph/subgraph.hpp"
#include "mesh/mesh.hpp"
#include "nodes/nodes.hpp"
#include "raster/render.hpp"
#include "raster/sampler.hpp"

namespace texgraph::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// JSON text of `v` without its locations, the same for the same value: cache keys, and the
/// page's copy of parameter values.
std::string canonical(const JsonValue& v) {
    switch (v.kind) {
        case JsonValue::Kind::Null:
            return "null";
        case JsonValue::Kind::Bool:
            return v.boolean ? "true" : "false";
        case JsonValue::Kind::Number:
            return json(v.number).dump();
        case JsonValue::Kind::String:
            return json(v.string).dump();
        case JsonValue::Kind::Array: {
            std::string s = "[";
            for (const auto& i : v.items) s += (s.size() > 1 ? "," : "") + canonical(i);
            return s + "]";
        }
        case JsonValue::Kind::Object: {
            std::string s = "{";
            for (const auto& m : v.members)
                s += (s.size() > 1 ? "," : "") + json(m.key).dump() + ":" + canonical(m.value);
            return s + "}";
        }
    }
    return "null";
}

const JsonValue* member(const JsonValue& v, std::string_view key) {
    if (!v.is_object()) return nullptr;
    const JsonValue::Member* m = v.find(key);
    return m ? &m->value : nullptr;
}

/// Every string in `v`, nested ones included.
void strings_in(const JsonValue& v, std::vector<std::string>& out) {
    if (v.is_string()) out.push_back(v.string);
    for (const auto& i : v.items) strings_in(i, out);
    for (const auto& m : v.members) strings_in(m.value, out);
}

/// "size:mtime" of a file, "" when there is none.
std::string file_stamp(const fs::path& p) {
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) return "";
    const auto size = fs::file_size(p, ec);
    const auto time = fs::last_write_time(p, ec).time_since_epoch().count();
    return std::to_string(size) + ":" + std::to_string(time);
}

/// The node a declared output's value names.
std::string output_node(const JsonValue& v) {
    if (v.is_string()) return v.string;
    if (const JsonValue* n = member(v, "node"); n && n->is_string()) return n->string;
    return "";
}

/// The cache key of every node of the file (see the header).
std::map<std::string, std::string> node_keys(const GraphFile& file,
                                             const std::vector<ParameterOverride>& overrides,
                                             const std::vector<std::string>& input_stamps) {
    const JsonValue& root = file.root;
    const JsonValue* nodes = member(root, "nodes");
    std::map<std::string, const JsonValue*> by_id;
    if (nodes && nodes->is_object())
        for (const auto& m : nodes->members) by_id[m.key] = &m.value;
    std::string header;
    for (const char* k : {"seed", "tileable", "texgraph"})
        if (const JsonValue* v = member(root, k)) header += std::string(k) + "=" + canonical(*v) + ";";
    for (const auto& o : overrides)
        if (o.name == "seed") header += "seed=" + o.value + ";";
    const JsonValue* params = member(root, "parameters");
    auto param_value = [&](const std::string& name) {
        for (const auto& o : overrides)
            if (o.name == name) return "set:" + o.value;
        const JsonValue* p = params ? member(*params, name) : nullptr;
        return p ? canonical(*p) : std::string("none");
    };
    const fs::path dir = fs::path(file.path).parent_path();
    std::string all_inputs;
    for (const auto& s : input_stamps) all_inputs += s + ";";
    std::map<std::string, std::string> keys;
    std::set<std::string> visiting;
    std::function<std::string(const std::string&)> key_of = [&](const std::string& id) -> std::string {
        if (const auto it = keys.find(id); it != keys.end()) return it->second;
        if (!visiting.insert(id).second) return "cycle";  // the compiler reports cycles
        const JsonValue& v = *by_id.at(id);
        std::string k = header + canonical(v);
        std::vector<std::string> strings;
        strings_in(v, strings);
        for (const auto& s : strings) {
            const std::string target = s.substr(0, s.find(':'));
            if (target != id && by_id.count(target)) k += "|" + target + "=" + key_of(target);
            if (s.size() > 1 && s[0] == '$') k += "|$" + s.substr(1) + "=" + param_value(s.substr(1));
            if (s.find('.') != std::string::npos) k += "|file=" + file_stamp(dir / s);
        }
        // A sub-graph reads files of its own: any of them changing changes it.
        if (const JsonValue* t = member(v, "type"); t && t->is_string() && t->string == "graph")
            k += "|" + all_inputs;
        visiting.erase(id);
        return keys[id] = std::to_string(std::hash<std::string>{}(k));
    };
    for (const auto& [id, v] : by_id) key_of(id);
    return keys;
}

/// Where line `loc.line`, column `loc.column` (1-based bytes) is in `text`; npos if outside.
size_t offset_of(const std::string& text, SourceLoc loc) {
    size_t pos = 0;
    for (int line = 1; line < loc.line; ++line) {
        pos = text.find('\n', pos);
        if (pos == std::string::npos) return pos;
        ++pos;
    }
    pos += static_cast<size_t>(loc.column - 1);
    return pos < text.size() ? pos : std::string::npos;
}

/// The end of the JSON value that starts at `pos` (a valid file: the parser accepted it).
size_t value_end(const std::string& text, size_t pos) {
    int depth = 0;
    bool in_string = false;
    for (size_t i = pos; i < text.size(); ++i) {
        const char c = text[i];
        if (in_string) {
            if (c == '\\')
                ++i;
            else if (c == '"') {
                in_string = false;
                if (depth == 0) return i + 1;
            }
            continue;
        }
        if (c == '"')
            in_string = true;
        else if (c == '[' || c == '{')
            ++depth;
        else if (c == ']' || c == '}') {
            if (depth == 0) return i;
            if (--depth == 0) return i + 1;
        } else if (depth == 0 && (c == ',' || c == ' ' || c == '\n' || c == '\r' || c == '\t'))
            return i;
    }
    return text.size();
}

}  // namespace

WatchSession::WatchSession(WatchOptions options) : m_options(std::move(options)) {
    m_watched = {fs::absolute(m_options.graph).lexically_normal().string()};
}

void WatchSession::publish_errors(std::vector<std::string> lines) {
    std::lock_guard lock(m_mutex);
    m_diagnostics = std::move(lines);
    m_ok = false;
    ++m_version;
    m_changed.notify_all();
}

void WatchSession::rebuild(std::chrono::steady_clock::time_point seen) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<ParameterOverride> overrides;
    {
        std::lock_guard lock(m_mutex);
        overrides = m_overrides;
    }
    const std::string& path = m_options.graph;
    std::string text, error;
    if (!read_graph_text(path, text, error)) return publish_errors({"error: " + error});
    Diagnostics diags(path);
    auto file = parse_graph(text, path, diags);
    CompileOptions options = set_flag_compile_options(overrides);
    options.overrides_origin = "the page's value";
    std::shared_ptr<const Program> program;
    if (file) program = compile(*file, builtin_nodes(), diags, options);
    std::vector<std::string> lines;
    for (const auto& d : diags.items()) lines.push_back(diags.format(d));
    if (!program) {
        if (lines.empty()) lines.push_back(path + ": the graph did not compile");
        return publish_errors(std::move(lines));
    }
    // One output per node of the file (a sub-graph node's: its first output); without the
    // sub-graph nodes if that does not compile.
    std::vector<std::string> ids, plain_ids;
    json nodes = json::array();
    const JsonValue* file_nodes = member(file->root, "nodes");
    for (const auto& m : file_nodes->members) {
        const JsonValue* t = member(m.value, "type");
        const std::string type = t && t->is_string() ? t->string : "";
        ids.push_back(m.key);
        if (type != "graph") plain_ids.push_back(m.key);
        std::vector<std::string> strings, inputs;
        strings_in(m.value, strings);
        for (const auto& s : strings) {
            const std::string target = s.substr(0, s.find(':'));
            if (target != m.key && member(*file_nodes, target) &&
                std::find(inputs.begin(), inputs.end(), target) == inputs.end())
                inputs.push_back(target);
        }
        nodes.push_back({{"id", m.key}, {"type", type}, {"inputs", inputs}, {"line", m.key_loc.line}});
    }
    // Every node an output adds up the evaluations of every sub-graph: a large graph passes
    // the per-point bound of a bake as a whole but not with each node its own output. The
    // thumbnails have (size / thumb)^2 times fewer pixels than the full pass, so they may cost
    // that many times more per point for the same total work.
    CompileOptions node_options = options;
    const double fewer = static_cast<double>(m_options.size) / std::max(1, m_options.thumb);
    node_options.max_evaluations_per_point *= std::max(1.0, fewer * fewer);
    std::shared_ptr<const Program> node_program;
    for (const auto* chosen : {&ids, &plain_ids})
        if (auto copy = with_node_outputs(*file, *chosen, error); copy && !node_program) {
            Diagnostics ignored(path);
            node_program = compile(*copy, builtin_nodes(), ignored, node_options);
        }
    std::vector<std::string> watched = {fs::absolute(path).lexically_normal().string()};
    std::vector<std::string> stamps;
    for (const auto& f : program->input_files()) {
        watched.push_back(fs::absolute(f.path).lexically_normal().string());
        stamps.push_back(f.path + "=" + file_stamp(f.path));
    }
    const auto keys = node_keys(*file, overrides, stamps);
    for (auto& n : nodes) n["key"] = keys.count(n["id"]) ? keys.at(n["id"]) : "";
    const GraphInterface info = describe_graph(*file, *program, options);
    json params = json::array();
    for (const ParameterInfo& p : info.parameters) {
        const ParamDecl& d = p.decl;
        json e = {{"name", d.name},
                  {"type", param_type_name(d.type)},
                  {"default", json::parse(canonical(d.default_value))},
                  {"value", json::parse(canonical(p.value))},
                  {"description", d.description}};
        if (std::isfinite(d.min)) e["min"] = d.min;
        if (std::isfinite(d.max)) e["max"] = d.max;
        if (d.type == ParamType::Enum) e["values"] = d.values;
        params.push_back(std::move(e));
    }

    // The keys of the declared outputs: their node's and their own declaration.
    std::map<std::string, std::string> output_keys;
    if (const JsonValue* outs = member(file->root, "outputs"))
        for (const auto& m : outs->members) {
            const std::string node = output_node(m.value);
            const std::string id = node.substr(0, node.find(':'));
            output_keys[m.key] = canonical(m.value) + (keys.count(id) ? keys.at(id) : "");
        }

    // Pass 1: thumbnails of the nodes whose keys changed, and the outputs small.
    std::map<std::string, Cached> thumbs, low_outputs, full_outputs, full_nodes;
    {
        std::lock_guard lock(m_mutex);
        thumbs = m_thumbs;
        low_outputs = m_low_outputs;
        full_outputs = m_full_outputs;
        full_nodes = m_full_nodes;
    }
    size_t baked = 0, reused = 0;
    try {
        if (node_program) {
            BakeOptions bo;
            bo.width = bo.height = m_options.thumb;
            bo.threads = m_options.threads;
            for (const auto& o : node_program->outputs()) {
                const auto it = thumbs.find(o.name);
                if (it != thumbs.end() && keys.count(o.name) && it->second.key == keys.at(o.name))
                    ++reused;
                else
                    bo.outputs.push_back(o.name);
            }
            baked = bo.outputs.size();
            if (!bo.outputs.empty())
                for (auto& b : bake_2d(*node_program, bo))
                    thumbs[b.output->name] = {keys.count(b.output->name) ? keys.at(b.output->name) : "",
                                              std::make_shared<const Image>(std::move(b.image))};
        }
        auto bake_outputs = [&](int size, std::map<std::string, Cached>& cache) {
            BakeOptions bo;
            bo.width = bo.height = size;
            bo.threads = m_options.threads;
            for (const auto& o : program->outputs()) {
                const auto it = cache.find(o.name);
                if (it == cache.end() || it->second.key != output_keys[o.name]) bo.outputs.push_back(o.name);
            }
            if (!bo.outputs.empty())
                for (auto& b : bake_2d(*program, bo))
                    cache[b.output->name] = {output_keys[b.output->name],
                                             std::make_shared<const Image>(std::move(b.image))};
        };
        // The page's image list: the outputs, then the packed images assembled from them.
        auto entries = [&](const std::map<std::string, Cached>& cache, int size) {
            std::vector<OutputEntry> v;
            std::vector<ImageView> views(program->outputs().size());
            for (size_t i = 0; i < program->outputs().size(); ++i) {
                const ProgramOutput& o = program->outputs()[i];
                const MaterialImage img = texgraph::output_image(*program, o);
                const auto& image = cache.at(o.name).image;
                views[i] = image->view();
                v.push_back(
                    {o.name, "output", img.srgb, static_cast<int>(img.channels.size()), image, nullptr});
            }
            for (const auto& p : program->packs()) {
                const MaterialImage img = pack_image(*program, p);
                auto assembled = std::make_shared<Image>();
                assemble_image(img, views, size, size, *assembled);
                v.push_back(
                    {p.name, "pack", img.srgb, static_cast<int>(img.channels.size()), assembled, nullptr});
            }
            return v;
        };
        bake_outputs(m_options.low, low_outputs);
        std::vector<OutputEntry> low = entries(low_outputs, m_options.low);
        {
            std::lock_guard lock(m_mutex);
            m_program = program;
            m_node_program = node_program;
            m_node_keys = keys;
            m_thumbs = thumbs;
            m_low_outputs = low_outputs;
            // Large node images of changed nodes are baked again when asked for.
            for (auto it = full_nodes.begin(); it != full_nodes.end();)
                it = keys.count(it->first) && keys.at(it->first) == it->second.key ? std::next(it)
                                                                                   : full_nodes.erase(it);
            m_full_nodes = full_nodes;
            m_outputs = low;
            m_nodes = nodes;
            m_parameters = params;
            m_diagnostics = lines;
            m_watched = watched;
            m_ok = true;
            m_pass = "low";
            m_nodes_baked = baked;
            m_nodes_reused = reused;
            ++m_version;
            m_changed.notify_all();
        }
        // Pass 2: the outputs at full size.
        bake_outputs(m_options.size, full_outputs);
        std::vector<OutputEntry> full = entries(full_outputs, m_options.size);
        std::lock_guard lock(m_mutex);
        if (m_program != program) return;  // a newer rebuild is not possible (one worker), but be safe
        for (size_t i = 0; i < full.size() && i < m_outputs.size(); ++i) m_outputs[i].full = full[i].low;
        m_full_outputs = full_outputs;
        m_pass = "full";
        const auto t1 = std::chrono::steady_clock::now();
        m_last_seconds = std::chrono::duration<double>(t1 - t0).count();
        m_latency_seconds = std::chrono::duration<double>(t1 - seen).count();
        ++m_version;
        m_changed.notify_all();
    } catch (const std::exception& e) {
        lines.push_back(path + ": error: the bake failed: " + e.what());
        publish_errors(std::move(lines));
    }
}

json WatchSession::state() const {
    std::lock_guard lock(m_mutex);
    json outputs = json::array();
    for (const auto& o : m_outputs)
        outputs.push_back({{"name", o.name}, {"kind", o.kind}, {"channels", o.channels}, {"srgb", o.srgb}});
    json overrides = json::object();
    for (const auto& o : m_overrides) overrides[o.name] = o.value;
    return {{"version", m_version},
            {"pass", m_pass},
            {"graph", fs::path(m_options.graph).filename().string()},
            {"ok", m_ok},
            {"diagnostics", m_diagnostics},
            {"nodes", m_nodes},
            {"outputs", outputs},
            {"parameters", m_parameters},
            {"overrides", overrides},
            {"size", m_options.size},
            {"stats",
             {{"nodes_baked", m_nodes_baked},
              {"nodes_reused", m_nodes_reused},
              {"seconds", m_last_seconds},
              {"latency_seconds", m_latency_seconds}}}};
}

uint64_t WatchSession::version() const {
    std::lock_guard lock(m_mutex);
    return m_version;
}

bool WatchSession::settled() const {
    std::lock_guard lock(m_mutex);
    return !m_ok || m_pass == "full";
}

uint64_t WatchSession::wait_newer(uint64_t seen, std::chrono::milliseconds timeout) const {
    std::unique_lock lock(m_mutex);
    m_changed.wait_for(lock, timeout, [&] { return m_version > seen; });
    return m_version;
}

std::optional<WatchImage> WatchSession::node_image(const std::string& id, bool full) {
    std::shared_ptr<const Program> program;
    std::string key;
    {
        std::lock_guard lock(m_mutex);
        if (!m_node_program || !m_node_program->output(id)) return std::nullopt;
        const bool srgb = m_node_program->output(id)->color_space == ColorSpace::Srgb;
        const auto& cache = full ? m_full_nodes : m_thumbs;
        if (const auto it = cache.find(id); it != cache.end()) return WatchImage{it->second.image, srgb};
        if (!full) return std::nullopt;
        program = m_node_program;
        key = m_node_keys.count(id) ? m_node_keys.at(id) : "";
    }
    std::lock_guard bake(m_bake_mutex);
    BakeOptions bo;
    bo.width = bo.height = m_options.size;
    bo.threads = m_options.threads;
    bo.outputs = {id};
    auto baked = bake_2d(*program, bo);
    auto image = std::make_shared<const Image>(std::move(baked.at(0).image));
    std::lock_guard lock(m_mutex);
    if (m_node_program == program) m_full_nodes[id] = {key, image};
    return WatchImage{image, program->output(id)->color_space == ColorSpace::Srgb};
}

std::optional<WatchImage> WatchSession::output_image(const std::string& name) const {
    std::lock_guard lock(m_mutex);
    for (const auto& o : m_outputs)
        if (o.name == name) return WatchImage{o.full ? o.full : o.low, o.srgb};
    return std::nullopt;
}

std::optional<Image> WatchSession::preview(float yaw, float pitch, int width, int height) {
    std::shared_ptr<const Program> program;
    std::map<std::string, std::shared_ptr<const Image>> images;
    {
        std::lock_guard lock(m_mutex);
        if (!m_program) return std::nullopt;
        program = m_program;
        for (const auto& o : m_outputs)
            if (o.kind == "output") images[o.name] = o.full ? o.full : o.low;
    }
    Mesh mesh;
    try {
        const std::string& m = m_options.mesh;
        mesh =
            (m == "sphere" || m == "cube" || m == "plane" || m == "torus") ? make_primitive(m) : load_obj(m);
    } catch (const MeshError&) {
        return std::nullopt;  // checked when the command started
    }
    RenderOptions ro;
    ro.width = width;
    ro.height = height;
    ro.threads = m_options.threads;
    const bool pbr =
        find_material_output(*program, "roughness") || find_material_output(*program, "metallic");
    ro.shading = pbr ? Shading::Pbr : Shading::Phong;
    Scene scene;
    scene.mesh = &mesh;
    // Textures for the roles preview reads (pbr), or the first output's colour.
    std::vector<std::unique_ptr<Texture>> textures;
    auto texture_of = [&](const ProgramOutput* o) -> const Texture* {
        if (!o || !images.count(o->name)) return nullptr;
        const WrapMode wrap = program->tileable() ? WrapMode::Repeat : WrapMode::Clamp;
        textures.push_back(std::make_unique<Texture>(*images.at(o->name), wrap, m_options.threads));
        return textures.back().get();
    };
    std::unique_ptr<ImageBasedLight> ibl;
    if (pbr) {
        scene.texture = texture_of(find_material_output(*program, "albedo"));
        scene.normal_map = texture_of(find_material_output(*program, "normal"));
        scene.roughness_map = texture_of(find_material_output(*program, "roughness"));
        scene.metallic_map = texture_of(find_material_output(*program, "metallic"));
        scene.ao_map = texture_of(find_material_output(*program, "ao"));
        scene.emissive_map = texture_of(find_material_output(*program, "emissive"));
        ibl = std::make_unique<ImageBasedLight>(glm::vec3(ro.material.ka));
        scene.ibl = ibl.get();
    } else if (!program->outputs().empty()) {
        scene.texture = texture_of(&program->outputs()[0]);
    }
    glm::vec3 centre;
    float radius;
    mesh.bounds(centre, radius);
    radius = std::max(radius, 1e-6f);
    Camera camera;
    camera.target = centre;
    const float dist = radius / std::sin(glm::radians(camera.fov_deg) * 0.5f) * 1.05f;
    const float p = std::clamp(pitch, -1.5f, 1.5f);
    camera.position =
        centre + dist * glm::vec3(std::sin(yaw) * std::cos(p), std::sin(p), std::cos(yaw) * std::cos(p));
    camera.far_plane = dist + 2.0f * radius;
    camera.near_plane = camera.far_plane * 1e-4f;
    const ClosedParts closed = find_closed_parts(mesh);
    scene.closed = &closed;
    return render(scene, camera, ro);
}

std::string WatchSession::set_overrides(const json& values) {
    if (!values.is_object()) return "expected an object of parameter name -> value";
    std::vector<ParameterOverride> overrides;
    std::lock_guard lock(m_mutex);
    for (const auto& [name, v] : values.items()) {
        const bool known = name == "seed" || std::any_of(m_parameters.begin(), m_parameters.end(),
                                                         [&](const json& p) { return p["name"] == name; });
        if (!known) return "no parameter '" + name + "'";
        if (!(v.is_number() || v.is_boolean() || v.is_string() || (v.is_array() && v.size() <= 4)))
            return "parameter '" + name + "': expected a number, text, true/false or [r, g, b]";
        overrides.push_back({name, v.is_string() ? v.get<std::string>() : v.dump()});
    }
    m_overrides = std::move(overrides);
    return "";
}

std::string WatchSession::save_defaults() {
    std::vector<ParameterOverride> overrides;
    {
        std::lock_guard lock(m_mutex);
        overrides = m_overrides;
    }
    const std::string& path = m_options.graph;
    std::string text, error;
    if (!read_graph_text(path, text, error)) return error;
    Diagnostics diags(path);
    auto file = parse_graph(text, path, diags);
    if (!file) return diags.format();
    // Values that do not fit their parameters (or a file with errors) write nothing.
    CompileOptions options = set_flag_compile_options(overrides);
    options.overrides_origin = "the page's value";
    if (!compile(*file, builtin_nodes(), diags, options)) {
        for (const auto& d : diags.items())
            if (d.severity == Severity::Error) return diags.format(d) + "; nothing was written";
        return path + ": the graph did not compile; nothing was written";
    }
    // Each value's text span, replaced from the last to the first.
    std::vector<std::pair<size_t, std::pair<size_t, std::string>>> edits;
    const JsonValue* params = member(file->root, "parameters");
    for (const auto& o : overrides) {
        const JsonValue* target = nullptr;
        if (o.name == "seed") {
            target = member(file->root, "seed");
        } else if (const JsonValue* p = params ? member(*params, o.name) : nullptr) {
            target = member(*p, "default");
        }
        if (!target) return path + ": no \"default\" of parameter '" + o.name + "' to write";
        const size_t begin = offset_of(text, target->loc);
        if (begin == std::string::npos) return path + ": cannot find parameter '" + o.name + "'";
        json parsed = json::parse(o.value, nullptr, false);
        const std::string value = parsed.is_discarded() ? json(o.value).dump() : parsed.dump();
        edits.push_back({begin, {value_end(text, begin), value}});
    }
    std::sort(edits.begin(), edits.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& [begin, e] : edits) text.replace(begin, e.first - begin, e.second);
    const std::string tmp = path + ".texgraph-watch.tmp";
    {
        std::ofstream out(tmp, std::ios::binary);
        out << text;
        out.close();
        if (!out.good()) {
            std::error_code ec;
            fs::remove(tmp, ec);
            return tmp + ": cannot write";
        }
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        return path + ": cannot replace: " + ec.message();
    }
    std::lock_guard lock(m_mutex);
    m_overrides.clear();
    return "";
}

bool WatchSession::watch_whole_folders() const {
    std::lock_guard lock(m_mutex);
    return !m_ok;
}

std::vector<std::string> WatchSession::watched_files() const {
    std::lock_guard lock(m_mutex);
    return m_watched;
}

}  // namespace texgraph::cli
