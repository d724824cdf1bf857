// `texgraph info GRAPH [--json]` through the real binary: the text and the JSON list what the
// graph file declares (checked key by key against the file itself), --set changes the values
// listed, and a graph with errors prints them as validate does and exits 2.

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;  // keys in file order, as the graph file has them
using test::contains;
using test::quote;

const fs::path kSamples = fs::path(test::source_dir()) / "samples";

struct Result {
    int status = -1;
    std::string out;  // stdout
    std::string err;  // stderr
};

Result texgraph(const std::string& args) {
    const fs::path err = fs::path(test::temp_dir()) / "stderr.txt";
    Result r;
    r.status = test::run_command(
        "(" + quote(test::texgraph_binary()) + " " + args + " 2>" + quote(err.string()) + ")", &r.out);
    r.err = test::read_file(err);
    return r;
}

json info_json(const fs::path& graph, const std::string& flags = "") {
    const Result r = texgraph("info " + quote(graph.string()) + " --json" + flags);
    EXPECT_EQ(r.status, 0) << r.err;
    try {
        return json::parse(r.out);
    } catch (const std::exception& e) {
        ADD_FAILURE() << "info --json is not JSON: " << e.what() << "\n" << r.out;
        return json::object();
    }
}

json read_json(const fs::path& path) { return json::parse(test::read_file(path)); }

/// A key of a JSON object, or null when it is absent.
json key_or_null(const json& o, const char* key) { return o.contains(key) ? o[key] : json(nullptr); }

/// Checks `info` (info --json's document) against the graph file `g` it describes, key by
/// key: everything the file declares is there, in the file's order, with the same values.
void expect_matches_file(const json& info, const json& g, const std::string& path) {
    EXPECT_EQ(info["texgraph_info"], 1);
    EXPECT_EQ(info["graph"], path);
    EXPECT_EQ(info["name"], key_or_null(g, "name"));
    EXPECT_EQ(info["description"], key_or_null(g, "description"));
    EXPECT_EQ(info["tileable"], g.value("tileable", true));
    EXPECT_EQ(info["seed"], key_or_null(g, "seed"));
    EXPECT_EQ(info["dimensions"], json::array({"2d", "3d"}));
    ASSERT_TRUE(info["varies_along_z"].is_boolean());

    const json params = g.value("parameters", json::object());
    ASSERT_EQ(info["parameters"].size(), params.size());
    size_t k = 0;
    for (const auto& [name, decl] : params.items()) {
        SCOPED_TRACE("parameter " + name);
        const json& p = info["parameters"][k++];
        EXPECT_EQ(p["name"], name);
        EXPECT_EQ(p["type"], decl["type"]);
        EXPECT_EQ(p["default"], decl["default"]);
        EXPECT_EQ(p["value"], decl["default"]);
        EXPECT_EQ(p["min"], key_or_null(decl, "min"));
        EXPECT_EQ(p["max"], key_or_null(decl, "max"));
        EXPECT_EQ(p["values"], key_or_null(decl, "values"));
        EXPECT_EQ(p["description"], key_or_null(decl, "description"));
        EXPECT_EQ(p.size(), 8u) << p.dump();
    }

    const json inputs = g.value("inputs", json::object());
    ASSERT_EQ(info["inputs"].size(), inputs.size());
    k = 0;
    for (const auto& [name, decl] : inputs.items()) {
        SCOPED_TRACE("input " + name);
        const json& in = info["inputs"][k++];
        EXPECT_EQ(in["name"], name);
        EXPECT_EQ(in["type"], decl["type"]);
        EXPECT_EQ(in["default"], decl["default"]);
        EXPECT_EQ(in["description"], key_or_null(decl, "description"));
    }

    const json outputs = g["outputs"];
    ASSERT_EQ(info["outputs"].size(), outputs.size());
    k = 0;
    for (const auto& [name, decl] : outputs.items()) {
        SCOPED_TRACE("output " + name);
        const json& o = info["outputs"][k++];
        EXPECT_EQ(o["name"], name);
        for (const char* key : {"type", "color_space", "bit_depth", "preferred_bit_depth", "material",
                                "normal_map", "normal_convention"})
            EXPECT_TRUE(o.contains(key)) << key;
        if (decl.is_object() && decl.contains("color_space")) {
            EXPECT_EQ(o["color_space"], decl["color_space"]);
        }
        if (decl.is_object() && decl.contains("bit_depth")) {
            EXPECT_EQ(o["bit_depth"], decl["bit_depth"].is_number()
                                          ? json(std::to_string(decl["bit_depth"].get<int>()))
                                          : decl["bit_depth"]);
        } else {
            EXPECT_TRUE(o["bit_depth"].is_null());
        }
    }

    const json packs = g.value("pack", json::object());
    ASSERT_EQ(info["packs"].size(), packs.size());
    k = 0;
    for (const auto& [name, channels] : packs.items()) {
        const json& p = info["packs"][k++];
        EXPECT_EQ(p["name"], name);
        ASSERT_EQ(p["channels"].size(), channels.size()) << p.dump();
        size_t c = 0;
        for (const auto& [channel, source] : channels.items()) {
            EXPECT_EQ(p["channels"][c]["channel"], channel);
            if (source.is_string()) {
                EXPECT_EQ(p["channels"][c]["output"], source);
            }
            ++c;
        }
    }
    EXPECT_TRUE(info["files"].is_array());
}

TEST(CliInfo, JsonMatchesEverySampleFileKeyByKey) {
    std::vector<fs::path> graphs;
    for (const auto& dir : {kSamples, kSamples / "subgraphs"})
        for (const auto& e : fs::directory_iterator(dir))
            if (e.path().extension() == ".json") graphs.push_back(e.path());
    ASSERT_GE(graphs.size(), 15u);
    for (const auto& path : graphs) {
        SCOPED_TRACE(path.string());
        expect_matches_file(info_json(path), read_json(path), path.string());
    }
}

TEST(CliInfo, ParametersSample) {
    const fs::path graph = kSamples / "parameters.json";
    const json info = info_json(graph);
    ASSERT_EQ(info["parameters"].size(), 7u);
    const json& grain = info["parameters"][0];
    EXPECT_EQ(grain["name"], "grain");
    EXPECT_EQ(grain["type"], "float");
    EXPECT_EQ(grain["default"], 6);
    EXPECT_EQ(grain["min"], 1);
    EXPECT_EQ(grain["max"], 32);
    EXPECT_EQ(grain["values"], nullptr);
    const json& mode = info["parameters"][5];
    EXPECT_EQ(mode["name"], "stain_mode");
    EXPECT_EQ(mode["values"], json::array({"multiply", "overlay", "soft_light"}));
    EXPECT_EQ(mode["min"], nullptr);
    EXPECT_EQ(info["seed"], 1);
    EXPECT_EQ(info["varies_along_z"], true);  // 3D perlin

    const Result text = texgraph("info " + quote(graph.string()));
    ASSERT_EQ(text.status, 0) << text.err;
    EXPECT_TRUE(contains(text.out, "seed: 1\n")) << text.out;
    EXPECT_TRUE(contains(text.out, "tileable: yes\n")) << text.out;
    EXPECT_TRUE(contains(text.out, "dimensions: 2D and 3D, varies along z")) << text.out;
    EXPECT_TRUE(contains(text.out, "parameters (7; --set NAME=VALUE):\n")) << text.out;
    // One line per parameter: name, type, default, range or values, description.
    for (const char* line :
         {"grain +float +6 +\\[1, 32\\] +Noise cells across the tile\\.",
          "detail +integer +5 +\\[1, 8\\] +Octaves of fine detail\\.",
          "light +color +\\[0\\.74, 0\\.7, 0\\.63\\] +The stone's light colour\\.",
          "stain_mode +enum +\"multiply\" +multiply \\| overlay \\| soft_light +How the stains",
          "albedo +color +srgb +8-bit", "height +float +linear +16-bit where the format holds it"})
        EXPECT_TRUE(std::regex_search(text.out, std::regex(std::string("\n  ") + line))) << line << "\n"
                                                                                         << text.out;
}

TEST(CliInfo, SetChangesTheValuesListedNotTheDefaults) {
    const fs::path graph = kSamples / "parameters.json";
    const json info = info_json(graph, " --set grain=10 --set stain_mode=overlay --set seed=7");
    EXPECT_EQ(info["parameters"][0]["value"], 10);
    EXPECT_EQ(info["parameters"][0]["default"], 6);
    EXPECT_EQ(info["parameters"][5]["value"], "overlay");
    EXPECT_EQ(info["parameters"][1]["value"], 5);
    EXPECT_EQ(info["seed"], 7);
    const Result text = texgraph("info " + quote(graph.string()) + " --set grain=10 --set seed=7");
    ASSERT_EQ(text.status, 0) << text.err;
    EXPECT_TRUE(contains(text.out, "10 (--set; default 6)")) << text.out;
    EXPECT_TRUE(contains(text.out, "seed: 7 (set by --set)")) << text.out;
    // A value outside the range is refused as bake refuses it.
    const Result bad = texgraph("info " + quote(graph.string()) + " --set grain=40");
    EXPECT_EQ(bad.status, 2);
    EXPECT_TRUE(bad.out.empty()) << bad.out;
    EXPECT_TRUE(contains(bad.err, "--set grain=40: parameter 'grain' must be")) << bad.err;
}

TEST(CliInfo, MaterialSample) {
    const fs::path graph = kSamples / "painted_metal.json";
    const json info = info_json(graph);
    ASSERT_EQ(info["outputs"].size(), 6u);
    std::map<std::string, json> by_name;
    for (const auto& o : info["outputs"]) by_name[o["name"].get<std::string>()] = o;
    for (const char* name : {"albedo", "normal", "roughness", "metallic", "height", "ao"})
        EXPECT_EQ(by_name[name]["material"], name);
    EXPECT_EQ(by_name["albedo"]["color_space"], "srgb");
    EXPECT_EQ(by_name["albedo"]["type"], "color");
    EXPECT_EQ(by_name["roughness"]["color_space"], "linear");
    EXPECT_EQ(by_name["roughness"]["type"], "float");
    EXPECT_EQ(by_name["normal"]["color_space"], "linear");
    EXPECT_EQ(by_name["normal"]["normal_map"], true);
    EXPECT_EQ(by_name["normal"]["normal_convention"], "opengl");
    EXPECT_EQ(by_name["albedo"]["normal_map"], false);
    EXPECT_EQ(by_name["albedo"]["normal_convention"], nullptr);
    EXPECT_EQ(by_name["height"]["preferred_bit_depth"], "16");
    EXPECT_EQ(by_name["ao"]["preferred_bit_depth"], "8");
    ASSERT_EQ(info["packs"].size(), 1u);
    EXPECT_EQ(info["packs"][0]["name"], "orm");
    EXPECT_EQ(info["packs"][0]["channels"], json::parse(R"([{"channel": "r", "output": "ao", "invert": false},
                              {"channel": "g", "output": "roughness", "invert": false},
                              {"channel": "b", "output": "metallic", "invert": false}])"));
    EXPECT_EQ(info["seed"], nullptr);
    EXPECT_EQ(info["parameters"], json::array());

    const Result text = texgraph("info " + quote(graph.string()));
    ASSERT_EQ(text.status, 0) << text.err;
    EXPECT_TRUE(contains(text.out, "seed: none")) << text.out;
    EXPECT_TRUE(contains(text.out, "packed images (1; linear):\n  orm  r=ao g=roughness b=metallic\n"))
        << text.out;
    EXPECT_TRUE(std::regex_search(text.out,
                                  std::regex("\n  normal +color +linear +8-bit [^\n]*normal map, opengl\n")))
        << text.out;
    EXPECT_FALSE(contains(text.out, "parameters")) << text.out;
}

TEST(CliInfo, SubGraphInputsAndFiles) {
    const json rust = info_json(kSamples / "subgraphs" / "weathering.json");
    ASSERT_EQ(rust["inputs"].size(), 2u);
    EXPECT_EQ(rust["inputs"][0], json::parse(R"({"name": "base", "type": "color", "default": [0.5, 0.5, 0.5],
                                                 "description": "The surface colour to weather."})"));
    EXPECT_EQ(rust["inputs"][1]["name"], "mask");
    EXPECT_EQ(rust["inputs"][1]["type"], "float");
    EXPECT_EQ(rust["inputs"][1]["default"], "blotches");
    const Result text = texgraph("info " + quote((kSamples / "subgraphs" / "weathering.json").string()));
    ASSERT_EQ(text.status, 0) << text.err;
    EXPECT_TRUE(std::regex_search(text.out, std::regex("\n  mask +float +node 'blotches' +Where rust grows")))
        << text.out;

    // The including graph reads stone.json through both of its nodes.
    const json patchwork = info_json(kSamples / "subgraphs" / "patchwork.json");
    std::vector<std::string> nodes;
    for (const auto& f : patchwork["files"]) {
        EXPECT_EQ(fs::path(f["path"].get<std::string>()).filename(), "stone.json");
        nodes.push_back(f["node"].get<std::string>());
    }
    EXPECT_EQ(nodes, (std::vector<std::string>{"cool", "warm"}));
    EXPECT_EQ(patchwork["inputs"], json::array());
}

TEST(CliInfo, VolumeSampleVariesAlongZAndA2DGraphDoesNot) {
    const json cloud = info_json(kSamples / "cloud_volume.json");
    EXPECT_EQ(cloud["varies_along_z"], true);
    EXPECT_EQ(cloud["tileable"], false);
    const Result text = texgraph("info " + quote((kSamples / "cloud_volume.json").string()));
    EXPECT_TRUE(contains(text.out, "tileable: no\n")) << text.out;

    const fs::path dir = test::temp_dir();
    test::write_file(dir / "flat.json", R"({"texgraph": 1,
  "nodes": {"n": {"type": "simplex", "dimensions": "2d", "frequency": 8},
            "c": {"type": "cellular", "dimensions": "2d", "frequency": 5},
            "m": {"type": "mix", "a": "n", "b": "c", "factor": 0.5}},
  "outputs": {"height": "m"}})");
    const json flat = info_json(dir / "flat.json");
    EXPECT_EQ(flat["varies_along_z"], false);
    const Result flat_text = texgraph("info " + quote((dir / "flat.json").string()));
    EXPECT_TRUE(contains(flat_text.out, "dimensions: 2D and 3D, constant along z")) << flat_text.out;
    // The same graph with 3D cells changes along z.
    test::write_file(dir / "deep.json", R"({"texgraph": 1,
  "nodes": {"n": {"type": "simplex", "dimensions": "2d", "frequency": 8},
            "c": {"type": "cellular", "frequency": 5},
            "m": {"type": "mix", "a": "n", "b": "c", "factor": 0.5}},
  "outputs": {"height": "m"}})");
    EXPECT_EQ(info_json(dir / "deep.json")["varies_along_z"], true);
    // Behind a raster node: a 3D bake blurs a volume, so 3D cells change along z there too,
    // though the probe's own (2D) stage buffers cannot; 2D cells under the blur do not.
    for (const auto& [dims, varies] : {std::pair{"2d", false}, std::pair{"3d", true}}) {
        test::write_file(dir / "blurred.json", std::string(R"({"texgraph": 1,
  "nodes": {"c": {"type": "cellular", "frequency": 5, "dimensions": ")") +
                                                   dims + R"("},
            "b": {"type": "blur", "input": "c", "radius": 0.01}},
  "outputs": {"height": "b"}})");
        EXPECT_EQ(info_json(dir / "blurred.json")["varies_along_z"], varies) << dims;
    }
}

TEST(CliInfo, BadGraphPrintsLocatedErrorsAsValidateAndExitsTwo) {
    const fs::path dir = test::temp_dir();
    const std::string text = R"({"texgraph": 1,
  "parameters": {"grain": {"type": "float", "default": 6, "min": 1, "max": 32}},
  "nodes": {"base": {"type": "perlin", "frequency": "$grain"},
            "turb": {"type": "turbulence", "input": "base", "octaves": 40},
            "veins": {"type": "sine", "input": "trub"}},
  "outputs": {"height": "veins"}})";
    const fs::path graph = dir / "bad.json";
    test::write_file(graph, text);
    const std::string path = graph.string();
    for (const char* flags : {"", " --json"}) {
        SCOPED_TRACE(flags);
        const Result info = texgraph("info " + quote(path) + flags);
        const Result validate = texgraph("validate " + quote(path));
        EXPECT_EQ(info.status, 2);
        EXPECT_EQ(validate.status, 2);
        EXPECT_TRUE(info.out.empty()) << info.out;
        EXPECT_EQ(info.err, validate.err);
        EXPECT_TRUE(
            contains(info.err, path + ":" + test::at(text, "40") +
                                   ": error: node 'turb' (turbulence): field 'octaves' must be an integer"))
            << info.err;
        EXPECT_TRUE(contains(info.err,
                             path + ":" + test::at(text, "\"trub\"") +
                                 ": error: node 'veins' (sine): field 'input' refers to unknown node 'trub'"))
            << info.err;
    }
    // A file that is not there, or not JSON, is bad input too.
    EXPECT_EQ(texgraph("info " + quote((dir / "missing.json").string())).status, 2);
    test::write_file(dir / "broken.json", "{\"texgraph\": 1,\n  \"nodes\": {\n");
    const Result broken = texgraph("info " + quote((dir / "broken.json").string()) + " --json");
    EXPECT_EQ(broken.status, 2);
    EXPECT_TRUE(contains(broken.err, (dir / "broken.json").string() + ":3:1: error:")) << broken.err;
}

}  // namespace
}  // namespace texgraph
