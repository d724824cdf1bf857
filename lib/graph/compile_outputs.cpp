// Outputs and packing: the compiled file's "outputs" (which node each output bakes, its
// colour space, bit depth, normal convention) and "pack" (images whose channels come from
// several outputs, material.hpp's PackedImage).

#include <algorithm>
#include <cmath>

#include "graph/compiler.hpp"

namespace texgraph {

void Compiler::read_outputs(const JsonValue& root) {
    const auto* outputs = root.find("outputs");
    if (!outputs) {
        error(root.loc, nullptr, "", "missing \"outputs\" (which nodes to bake)");
        return;
    }
    const JsonValue& o = outputs->value;
    if (!o.is_object() || o.members.empty()) {
        error(o.loc, nullptr, "",
              "\"outputs\" must be a non-empty object of output name -> node, got " +
                  (o.is_object() ? "an empty object" : o.describe()));
        return;
    }
    // The file's own nodes, inputs and sub-graph outputs ("rock:height"), not the ids of
    // inlined sub-graph nodes ("rock/n"): those are the compiler's, not the file's.
    const std::vector<std::string>& ids = m_scopes[0]->names;
    for (const auto& m : o.members) {
        OutputSpec spec;
        spec.name = m.key;
        if (!valid_name(m.key)) {
            error(m.key_loc, nullptr, "",
                  "invalid output name \"" + m.key + "\": use letters, digits, '_', '-' and '.'");
            continue;
        }
        const JsonValue* node = nullptr;
        if (m.value.is_string()) {
            node = &m.value;
        } else if (m.value.is_object()) {
            for (const auto& f : m.value.members) {
                if (f.key == "node") {
                    node = &f.value;
                } else if (f.key == "color_space") {
                    if (f.value.is_string() && f.value.string == "srgb")
                        spec.color_space = ColorSpace::Srgb;
                    else if (f.value.is_string() && f.value.string == "linear")
                        spec.color_space = ColorSpace::Linear;
                    else
                        error(f.value.loc, nullptr, "",
                              "output '" + m.key + "': \"color_space\" must be \"srgb\" or \"linear\", got " +
                                  f.value.describe());
                } else if (f.key == "bit_depth") {
                    const JsonValue& d = f.value;
                    if (d.is_number() && (d.number == 8 || d.number == 16))
                        spec.bit_depth = d.number == 8 ? BitDepth::U8 : BitDepth::U16;
                    else if (d.is_string() && (d.string == "half" || d.string == "float"))
                        spec.bit_depth = d.string == "half" ? BitDepth::Half : BitDepth::Float;
                    else
                        error(d.loc, nullptr, "",
                              "output '" + m.key +
                                  "': \"bit_depth\" must be 8, 16, \"half\" or \"float\", got " +
                                  d.describe());
                } else if (f.key == "normal_convention") {
                    if (f.value.is_string() && f.value.string == "opengl")
                        spec.normal_convention = NormalConvention::OpenGl;
                    else if (f.value.is_string() && f.value.string == "directx")
                        spec.normal_convention = NormalConvention::DirectX;
                    else
                        error(f.value.loc, nullptr, "",
                              "output '" + m.key +
                                  "': \"normal_convention\" must be \"opengl\" or \"directx\", got " +
                                  f.value.describe());
                } else {
                    error(f.key_loc, nullptr, "",
                          "output '" + m.key + "': unknown key \"" + f.key + "\"" +
                              did_you_mean(f.key, {"node", "color_space", "bit_depth", "normal_convention"}));
                }
            }
            if (!node) {
                error(m.value.loc, nullptr, "", "output '" + m.key + "' has no \"node\"");
                continue;
            }
        } else {
            error(m.value.loc, nullptr, "",
                  "output '" + m.key + "' must be a node id or {\"node\": id, \"color_space\": ...}, got " +
                      m.value.describe());
            continue;
        }
        if (!node->is_string()) {
            error(node->loc, nullptr, "",
                  "output '" + m.key + "': \"node\" must be a node id, got " + node->describe());
            continue;
        }
        if (const size_t slash = node->string.find('/'); slash != std::string::npos) {
            // "rock/n": a node inside sub-graph node 'rock', which only the compiler names.
            const std::string base = node->string.substr(0, slash);
            const auto inst = std::find_if(m_instances.begin(), m_instances.end(),
                                           [&](const Instance& i) { return i.scope == 0 && i.id == base; });
            std::string list;
            if (inst != m_instances.end())
                for (const auto& name : inst->outputs)
                    list += (list.empty() ? "'" : ", '") + base + ":" + name + "'";
            error(node->loc, nullptr, "",
                  "output '" + m.key + "' refers to unknown node '" + node->string + "'" +
                      (list.empty() ? ""
                                    : ": the nodes of sub-graph node '" + base +
                                          "' are not the graph's; name one of its outputs (" + list + ")"));
            continue;
        }
        if (!m_index.count(node->string)) {
            error(node->loc, nullptr, "",
                  "output '" + m.key + "' refers to unknown node '" + node->string + "'" +
                      did_you_mean(node->string, ids));
            continue;
        }
        spec.node = node->string;
        spec.loc = node->loc;
        if (const PendingNode& n = m_nodes[m_index[spec.node]];
            spec.normal_convention && n.typed && n.output != ValueType::Color) {
            error(m.value.find("normal_convention")->value.loc, nullptr, "",
                  "output '" + m.key + "': \"normal_convention\" is for normal maps, and node '" + n.id +
                      "' gives a float");
            continue;
        }
        m_output_specs.push_back(spec);
    }
}

void Compiler::read_pack(const JsonValue& root) {
    const auto* pack = root.find("pack");
    if (!pack) return;
    const JsonValue& p = pack->value;
    if (!p.is_object()) {
        error(p.loc, nullptr, "",
              "\"pack\" must be an object of image name -> channel map (e.g. {\"orm\": {\"r\": \"ao\", "
              "\"g\": \"roughness\", \"b\": \"metallic\"}}), got " +
                  p.describe());
        return;
    }
    constexpr size_t kMaxPacks = 64;  // each is a full-size image in memory
    if (p.members.size() > kMaxPacks) {
        error(p.loc, nullptr, "",
              "too many packed images: " + std::to_string(p.members.size()) + " (at most " +
                  std::to_string(kMaxPacks) + ")");
        return;
    }
    // The channel map itself in place of image name -> channel map: one error, with the fix.
    if (!p.members.empty() && std::all_of(p.members.begin(), p.members.end(), [](const JsonValue::Member& m) {
            return (m.key == "r" || m.key == "g" || m.key == "b" || m.key == "a") && !m.value.is_object();
        })) {
        error(
            p.loc, nullptr, "",
            "\"pack\" maps image names to channel maps: put the channels under the packed image's name, e.g. "
            "\"pack\": {\"orm\": {\"r\": \"ao\", \"g\": \"roughness\", \"b\": \"metallic\"}}");
        return;
    }
    for (const auto& m : p.members) {
        if (!valid_name(m.key)) {
            error(m.key_loc, nullptr, "",
                  "invalid packed image name \"" + m.key + "\": use letters, digits, '_', '-' and '.'");
            continue;
        }
        if (std::any_of(m_output_specs.begin(), m_output_specs.end(),
                        [&](const OutputSpec& o) { return o.name == m.key; })) {
            error(m.key_loc, nullptr, "",
                  "pack '" + m.key +
                      "': an output has that name too (packed images and outputs share the "
                      "{output} file names)");
            continue;
        }
        if (!m.value.is_object() || m.value.members.empty()) {
            error(m.value.loc, nullptr, "",
                  "pack '" + m.key +
                      "' must be an object of channel (\"r\", \"g\", \"b\", \"a\") -> output " +
                      "or constant, got " + (m.value.is_object() ? "an empty object" : m.value.describe()));
            continue;
        }
        PackedImage img;
        img.name = m.key;
        img.loc = m.key_loc;
        img.channels.resize(m.value.find("a") ? 4 : 3);  // absent r, g, b channels hold 0
        bool ok = true;
        for (const auto& c : m.value.members) {
            static const std::vector<std::string> kChannels = {"r", "g", "b", "a"};
            const auto it = std::find(kChannels.begin(), kChannels.end(), c.key);
            if (it == kChannels.end()) {
                error(c.key_loc, nullptr, "",
                      "pack '" + m.key + "': unknown channel \"" + c.key +
                          "\" (use \"r\", \"g\", \"b\" or \"a\")");
                ok = false;
                continue;
            }
            ok = read_pack_channel(m.key, c, img.channels[static_cast<size_t>(it - kChannels.begin())]) && ok;
        }
        if (ok) m_packs.push_back(std::move(img));
    }
}

bool Compiler::read_pack_channel(const std::string& pack, const JsonValue::Member& m, PackChannel& ch) {
    const std::string where = "pack '" + pack + "': channel '" + m.key + "': ";
    const JsonValue& v = m.value;
    const JsonValue* output = nullptr;   // a string naming an output ("ao", "albedo.r")
    const JsonValue* channel = nullptr;  // {"channel": "r"}
    const JsonValue* value = nullptr;    // a constant
    if (v.is_string()) {
        output = &v;
    } else if (v.is_number()) {
        value = &v;
    } else if (v.is_object()) {
        for (const auto& f : v.members) {
            if (f.key == "output") {
                output = &f.value;
            } else if (f.key == "channel") {
                channel = &f.value;
            } else if (f.key == "value") {
                value = &f.value;
            } else if (f.key == "invert") {
                if (!f.value.is_bool()) {
                    error(f.value.loc, nullptr, "",
                          where + "\"invert\" must be true or false, got " + f.value.describe());
                    return false;
                }
                ch.invert = f.value.boolean;
            } else {
                error(f.key_loc, nullptr, "",
                      where + "unknown key \"" + f.key + "\"" +
                          did_you_mean(f.key, {"output", "channel", "value", "invert"}));
                return false;
            }
        }
        if ((output != nullptr) == (value != nullptr)) {
            error(v.loc, nullptr, "",
                  where + (output ? "give \"output\" or \"value\", not both"
                                  : "needs \"output\" (an output's name) or \"value\" (a constant)"));
            return false;
        }
        if (channel && !output) {
            error(channel->loc, nullptr, "", where + "\"channel\" picks a channel of an \"output\"");
            return false;
        }
    } else {
        error(v.loc, nullptr, "",
              where +
                  "must be an output's name, a constant in [0, 1] or {\"output\": name, \"invert\": true}, "
                  "got " +
                  v.describe());
        return false;
    }
    if (value) {
        if (!value->is_number() || !std::isfinite(value->number) || value->number < 0 || value->number > 1) {
            error(value->loc, nullptr, "",
                  where + "a constant must be a number in [0, 1], got " + value->describe());
            return false;
        }
        ch.constant = static_cast<float>(value->number);
        return true;
    }
    if (!output->is_string()) {
        error(output->loc, nullptr, "",
              where + "\"output\" must be an output's name, got " + output->describe());
        return false;
    }
    // "albedo.r" is channel r of output albedo, unless an output is named "albedo.r" itself.
    std::string name = output->string;
    std::string component;
    const auto index_of = [&](const std::string& n) {
        for (size_t i = 0; i < m_output_specs.size(); ++i)
            if (m_output_specs[i].name == n) return static_cast<int>(i);
        return -1;
    };
    int index = index_of(name);
    const size_t dot = name.rfind('.');
    if (index < 0 && dot != std::string::npos && index_of(name.substr(0, dot)) >= 0) {
        component = name.substr(dot + 1);
        name = name.substr(0, dot);
        index = index_of(name);
    }
    if (index < 0) {
        std::vector<std::string> names;
        for (const auto& o : m_output_specs) names.push_back(o.name);
        error(output->loc, nullptr, "", where + "unknown output '" + name + "'" + did_you_mean(name, names));
        return false;
    }
    if (channel) {
        if (!component.empty()) {
            error(channel->loc, nullptr, "",
                  where + "the output '" + output->string + "' already names a channel");
            return false;
        }
        if (!channel->is_string()) {
            error(channel->loc, nullptr, "",
                  where + "\"channel\" must be \"r\", \"g\" or \"b\", got " + channel->describe());
            return false;
        }
        component = channel->string;
    }
    const PendingNode& n = m_nodes[m_index[m_output_specs[static_cast<size_t>(index)].node]];
    const bool colour = n.typed && n.output == ValueType::Color;
    if (!component.empty()) {
        const std::string kComponents = "rgb";
        if (component.size() != 1 || kComponents.find(component[0]) == std::string::npos) {
            error(channel ? channel->loc : output->loc, nullptr, "",
                  where + "a colour output's channel is r, g or b, got '" + component + "'");
            return false;
        }
        if (n.typed && !colour) {
            error(channel ? channel->loc : output->loc, nullptr, "",
                  where + "output '" + name + "' is a float and has no channel '" + component + "'");
            return false;
        }
        ch.component = static_cast<int>(kComponents.find(component[0]));
    } else if (colour) {
        error(output->loc, nullptr, "",
              where + "output '" + name +
                  "' is a colour; one channel holds a float: name one of its channels ('" + name +
                  ".r') or convert it with a 'luminance' node");
        return false;
    }
    ch.output = index;
    return true;
}

}  // namespace texgraph
