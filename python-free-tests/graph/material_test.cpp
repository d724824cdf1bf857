// Material outputs and the graph's "pack": the defaults of known output names, the output
// object's bit_depth and normal_convention, the packed images' channel maps, and one test
// per pack error (its exact message and where it points).

#include "graph/material.hpp"

#include <gtest/gtest.h>

#include <string>

#include "graph/program.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

/// A graph with a colour node `c` and float nodes `f` and `g`, the given outputs and extra
/// top-level members (e.g. a "pack").
std::string graph(const std::string& outputs, const std::string& extra = "") {
    return R"({"texgraph": 1, "nodes": {
  "c": {"type": "constant", "value": [0.2, 0.4, 0.6]},
  "f": {"type": "perlin", "frequency": 4},
  "g": {"type": "constant", "value": 0.25}},
"outputs": )" +
           outputs + (extra.empty() ? "" : ",\n" + extra) + "}";
}

/// The one error a graph gives, formatted (file:line:col: error: message).
std::string only_error(const std::string& text) {
    const Diagnostics d = test::compile_diags(text);
    std::string errors;
    int n = 0;
    for (const auto& item : d.items())
        if (item.severity == Severity::Error) {
            errors += d.format(item) + "\n";
            ++n;
        }
    EXPECT_EQ(n, 1) << errors;
    return errors.empty() ? "" : errors.substr(0, errors.size() - 1);
}

/// "test.json:L:C: error: " for the first occurrence of `needle` in `text`.
std::string at(const std::string& text, const std::string& needle) {
    const size_t pos = text.find(needle);
    EXPECT_NE(pos, std::string::npos) << needle;
    int line = 1, col = 1;
    for (size_t i = 0; i < pos; ++i) {
        if (text[i] == '\n') {
            ++line;
            col = 1;
        } else {
            ++col;
        }
    }
    return "test.json:" + std::to_string(line) + ":" + std::to_string(col) + ": error: ";
}

TEST(MaterialOutputs, KnownNamesGetTheirColourSpaceAndNormalMapDefaults) {
    const auto p = test::compile_ok(graph(R"({"albedo": "g", "emissive": "c", "normal": "c",
        "roughness": "f", "colour": "c", "height": "f"})"));
    ASSERT_TRUE(p);
    // A float albedo is still base colour: sRGB. A colour named normal is linear data.
    EXPECT_EQ(p->output("albedo")->color_space, ColorSpace::Srgb);
    EXPECT_EQ(p->output("emissive")->color_space, ColorSpace::Srgb);
    EXPECT_EQ(p->output("normal")->color_space, ColorSpace::Linear);
    EXPECT_TRUE(p->output("normal")->normal_map);
    EXPECT_EQ(p->output("normal")->normal_convention, NormalConvention::OpenGl);
    EXPECT_EQ(p->output("roughness")->color_space, ColorSpace::Linear);
    // Other names keep the generic rule: colours sRGB, floats linear.
    EXPECT_EQ(p->output("colour")->color_space, ColorSpace::Srgb);
    EXPECT_FALSE(p->output("colour")->normal_map);
    EXPECT_EQ(p->output("height")->color_space, ColorSpace::Linear);
    EXPECT_EQ(p->output("height")->bit_depth, std::nullopt);
    EXPECT_EQ(material_output_info("height")->preferred_bits, 16);
    EXPECT_EQ(material_output_info("roughness")->preferred_bits, 8);
    EXPECT_EQ(material_output_info("wood"), nullptr);
}

TEST(MaterialOutputs, OutputObjectTakesBitDepthAndNormalConvention) {
    const auto p = test::compile_ok(graph(R"({
        "normal": {"node": "c", "normal_convention": "directx", "bit_depth": 16},
        "bump": {"node": "c", "normal_convention": "opengl", "bit_depth": "half"},
        "height": {"node": "f", "bit_depth": "float"},
        "albedo": {"node": "c", "color_space": "linear", "bit_depth": 8}})"));
    ASSERT_TRUE(p);
    EXPECT_EQ(p->output("normal")->normal_convention, NormalConvention::DirectX);
    EXPECT_EQ(p->output("normal")->bit_depth, BitDepth::U16);
    EXPECT_TRUE(p->output("bump")->normal_map);  // any colour output with a convention is a normal map
    EXPECT_EQ(p->output("bump")->bit_depth, BitDepth::Half);
    EXPECT_EQ(p->output("height")->bit_depth, BitDepth::Float);
    EXPECT_EQ(p->output("albedo")->color_space, ColorSpace::Linear);  // what the file says wins
    EXPECT_EQ(p->output("albedo")->bit_depth, BitDepth::U8);
}

TEST(MaterialOutputs, ReportsABadBitDepthWithItsLocation) {
    const std::string text = graph(R"({"height": {"node": "f", "bit_depth": 12}})");
    EXPECT_EQ(only_error(text),
              at(text, "12") + "output 'height': \"bit_depth\" must be 8, 16, \"half\" or \"float\", got 12");
}

TEST(MaterialOutputs, ReportsANormalConventionOnAFloat) {
    const std::string text = graph(R"({"normal": {"node": "f", "normal_convention": "directx"}})");
    EXPECT_EQ(only_error(text),
              at(text, "\"directx\"") +
                  "output 'normal': \"normal_convention\" is for normal maps, and node 'f' gives a float");
}

TEST(MaterialPack, ReadsChannelMapsOfEveryForm) {
    const auto p = test::compile_ok(graph(R"({"albedo": "c", "ao": "f", "roughness": "g"})",
                                          R"("pack": {
  "orm": {"r": "ao", "g": "roughness", "b": 0.25},
  "mask": {"r": "albedo.g", "g": {"output": "albedo", "channel": "b"}, "a": {"output": "roughness", "invert": true}},
  "flat": {"b": {"value": 1, "invert": true}}})"));
    ASSERT_TRUE(p);
    ASSERT_EQ(p->packs().size(), 3u);
    const PackedImage* orm = p->pack("orm");
    ASSERT_TRUE(orm);
    ASSERT_EQ(orm->channels.size(), 3u);
    EXPECT_EQ(orm->channels[0].output, 1);  // outputs in file order: albedo, ao, roughness
    EXPECT_EQ(orm->channels[1].output, 2);
    EXPECT_EQ(orm->channels[2].output, -1);
    EXPECT_FLOAT_EQ(orm->channels[2].constant, 0.25f);

    const PackedImage* mask = p->pack("mask");
    ASSERT_TRUE(mask);
    ASSERT_EQ(mask->channels.size(), 4u);  // "a" makes it RGBA
    EXPECT_EQ(mask->channels[0].output, 0);
    EXPECT_EQ(mask->channels[0].component, 1);
    EXPECT_EQ(mask->channels[1].output, 0);
    EXPECT_EQ(mask->channels[1].component, 2);
    EXPECT_EQ(mask->channels[2].output, -1);  // not given: 0
    EXPECT_FLOAT_EQ(mask->channels[2].constant, 0.0f);
    EXPECT_EQ(mask->channels[3].output, 2);
    EXPECT_TRUE(mask->channels[3].invert);

    const PackedImage* flat = p->pack("flat");
    ASSERT_TRUE(flat);
    EXPECT_EQ(flat->channels.size(), 3u);
    EXPECT_TRUE(flat->channels[2].invert);
    EXPECT_FLOAT_EQ(flat->channels[2].constant, 1.0f);
}

TEST(MaterialPack, AnOutputNamedWithADotIsNotAChannel) {
    const auto p =
        test::compile_ok(graph(R"({"albedo": "c", "albedo.r": "f"})", R"("pack": {"m": {"r": "albedo.r"}})"));
    ASSERT_TRUE(p);
    EXPECT_EQ(p->pack("m")->channels[0].output, 1);
    EXPECT_EQ(p->pack("m")->channels[0].component, 0);
}

struct PackError {
    std::string pack;     // the "pack" member's value
    std::string needle;   // where the error points (first occurrence in the whole text)
    std::string message;  // after "error: "
};

TEST(MaterialPack, ReportsEachBadSpecWithItsLocation) {
    const std::string outputs = R"({"albedo": "c", "ao": "f", "roughness": "g"})";
    const std::vector<PackError> cases = {
        {R"([1, 2])", "[1, 2]",
         "\"pack\" must be an object of image name -> channel map (e.g. {\"orm\": {\"r\": \"ao\", \"g\": "
         "\"roughness\", \"b\": \"metallic\"}}), got an array"},
        {R"({"orm": {"r": "a0"}})", "\"a0\"",
         "pack 'orm': channel 'r': unknown output 'a0' (did you mean 'ao'?)"},
        {R"({"orm": {"r": "albedo"}})", "\"albedo\"}",
         "pack 'orm': channel 'r': output 'albedo' is a colour; one channel holds a float: name one of its "
         "channels "
         "('albedo.r') or convert it with a 'luminance' node"},
        {R"({"orm": {"x": "ao"}})", "\"x\"",
         "pack 'orm': unknown channel \"x\" (use \"r\", \"g\", \"b\" or \"a\")"},
        {R"({"orm": {"r": 2}})", "2}",
         "pack 'orm': channel 'r': a constant must be a number in [0, 1], got 2"},
        {R"({"orm": {"r": "ao.r"}})", "\"ao.r\"",
         "pack 'orm': channel 'r': output 'ao' is a float and has no channel 'r'"},
        {R"({"orm": {"r": "albedo.w"}})", "\"albedo.w\"",
         "pack 'orm': channel 'r': a colour output's channel is r, g or b, got 'w'"},
        {R"({"orm": {"a": {"output": "roughness", "invert": 1}}})", "1}",
         "pack 'orm': channel 'a': \"invert\" must be true or false, got 1"},
        {R"({"orm": {"a": {"output": "roughness", "inverse": true}}})", "\"inverse\"",
         "pack 'orm': channel 'a': unknown key \"inverse\" (did you mean 'invert'?)"},
        {R"({"orm": {"a": {"output": "ao", "value": 1}}})", "{\"output\": \"ao\"",
         "pack 'orm': channel 'a': give \"output\" or \"value\", not both"},
        {R"({"orm": {"a": {"invert": true}}})", "{\"invert\"",
         "pack 'orm': channel 'a': needs \"output\" (an output's name) or \"value\" (a constant)"},
        {R"({"orm": {"r": true}})", "true",
         "pack 'orm': channel 'r': must be an output's name, a constant in [0, 1] or {\"output\": name, "
         "\"invert\": "
         "true}, got true"},
        {R"({"orm": {}})", "{}}",
         "pack 'orm' must be an object of channel (\"r\", \"g\", \"b\", \"a\") -> output or constant, got an "
         "empty object"},
        {R"({"ao": {"r": "ao"}})", "\"ao\": {",
         "pack 'ao': an output has that name too (packed images and outputs share the {output} file names)"},
        {R"({"o/rm": {"r": "ao"}})", "\"o/rm\"",
         "invalid packed image name \"o/rm\": use letters, digits, '_', '-' and '.'"},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.pack);
        const std::string text = graph(outputs, "\"pack\": " + c.pack);
        const size_t pack_at = text.find("\"pack\"");
        const std::string after = text.substr(pack_at);
        // The needle is looked for inside the pack (the outputs may hold the same text).
        const size_t pos = pack_at + after.find(c.needle);
        int line = 1, col = 1;
        for (size_t i = 0; i < pos; ++i) {
            if (text[i] == '\n') {
                ++line;
                col = 1;
            } else {
                ++col;
            }
        }
        EXPECT_EQ(only_error(text),
                  "test.json:" + std::to_string(line) + ":" + std::to_string(col) + ": error: " + c.message);
    }
}

TEST(MaterialPack, ReportsEveryBadChannelNotJustTheFirst) {
    const std::string text =
        graph(R"({"ao": "f"})", R"("pack": {"orm": {"r": "nope", "g": "zilch", "q": 1}})");
    const Diagnostics d = test::compile_diags(text);
    EXPECT_EQ(d.error_count(), 3u) << d.format();
}

}  // namespace
}  // namespace texgraph
