#pragma once
// Graph files and their compilation into a Program.
//
// parse_graph() reads the JSON text into a GraphFile that keeps every location;
// compile() validates it against a NodeRegistry, reporting every problem it finds, and
// produces a Program: nodes typed, in topological order, constant sub-graphs folded.
// A Program is immutable and may be evaluated by any number of threads at once, each with
// its own EvalContext.

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "graph/diagnostics.hpp"
#include "graph/eval.hpp"
#include "graph/json.hpp"
#include "graph/material.hpp"
#include "graph/node_type.hpp"
#include "image/pixel_format.hpp"

namespace texgraph {

class StagePlan;  // graph/stage.hpp

enum class ColorSpace { Srgb, Linear };
const char* color_space_name(ColorSpace c);

/// The parsed file, before validation against the registry.
struct GraphFile {
    std::string path;  // as given, for messages
    JsonValue root;
};

/// Parses text; a syntax error is added to diags and yields nullopt.
std::optional<GraphFile> parse_graph(std::string_view text, std::string path, Diagnostics& diags);

/// A value for one of a graph's declared parameters, as `texgraph bake --set name=value`
/// gives it (docs/graph-format.md, "Parameters").
struct ParameterOverride {
    std::string name;   // a declared parameter, or "seed" for the graph's top-level seed
    std::string value;  // JSON text (0.4, true, [1, 0.5, 0]); enum and string parameters also take bare text
};

struct CompileOptions {
    /// Values for the graph's parameters, replacing their defaults; each name at most once.
    /// Unknown names, values that do not parse and values outside a parameter's range are
    /// errors. Compiling one GraphFile with several override sets is safe (a GraphFile is
    /// never changed by compile()).
    std::vector<ParameterOverride> overrides;
    /// How messages name an override: "OVERRIDES_ORIGIN name=value: ...". The CLI says "--set".
    std::string overrides_origin = "override";
    /// Sub-graphs (nodes of type `graph`) nested at most this deep.
    int max_subgraph_depth = 8;
    /// Nodes in all, sub-graphs' inlined nodes included.
    int max_nodes = 4096;
    int max_depth = 256;  // longest chain of connections
    /// Node evaluations per point, summed over the graph (nested fractals multiply their
    /// octaves): bounds the cost of a bake before it starts.
    double max_evaluations_per_point = 4096;
    /// Memory the compiled program may hold (noise tables, constants).
    size_t max_memory = size_t{512} << 20;
    /// The side of the grid a graph with raster nodes bakes its stages at when it is evaluated
    /// outside a bake (an EvalContext with no stages bound: previews, probes, tests); see
    /// kDefaultStageSize in graph/stage.hpp. The fuzz targets make it small.
    int unbound_stage_size = 1024;
};

struct ProgramNode {
    std::string id;
    SourceLoc loc;  // where the node is declared in the graph file
    /// The sub-graph file the node is declared in, as the including file names it; empty
    /// for the compiled file itself. Nodes inlined from a sub-graph node 'rock' have ids
    /// "rock/ID" (nested: "rock/inner/ID").
    std::string file;
    std::vector<int> inputs;  // the program nodes its inputs come from (not folded constants)
    const NodeType* type = nullptr;
    ValueType output = ValueType::Float;
    std::unique_ptr<NodeImpl> impl;
};

struct ProgramOutput {
    std::string name;
    InputRef source;
    ColorSpace color_space = ColorSpace::Linear;
    ValueType type = ValueType::Float;
    /// The output's `"bit_depth"` (8, 16, "half" or "float"); nullopt when the file gives
    /// none (the material name's or the format's default applies).
    std::optional<BitDepth> bit_depth;
    /// Whether the channels hold a normal map (0.5 * n + 0.5): a colour output named
    /// `normal`, or one with "normal_convention". Mips renormalise it; profiles flip it.
    bool normal_map = false;
    NormalConvention normal_convention = NormalConvention::OpenGl;
};

class Program {
public:
    const std::vector<ProgramNode>& nodes() const { return m_nodes; }
    const std::vector<ProgramOutput>& outputs() const { return m_outputs; }
    const ProgramOutput* output(std::string_view name) const;
    /// The packed images of the graph's "pack", in file order (material.hpp).
    const std::vector<PackedImage>& packs() const { return m_packs; }
    const PackedImage* pack(std::string_view name) const;
    bool tileable() const { return m_tileable; }
    /// A file a node of the program reads, and the node's id.
    struct InputFile {
        std::string path;
        std::string node;
    };
    /// Every file the program's nodes read (the `volume` node's path, sub-graph files, ...).
    const std::vector<InputFile>& input_files() const { return m_input_files; }
    /// The graph file's path, as given to compile().
    const std::string& path() const { return m_path; }
    /// The raster stages (graph/stage.hpp): how the graph is cut at its raster nodes; null
    /// for a point-wise graph (no raster node), which bakes exactly as it always did.
    const StagePlan* stage_plan() const { return m_stage_plan.get(); }

private:
    friend class Compiler;
    std::string m_path;
    bool m_tileable = true;
    std::vector<InputFile> m_input_files;
    std::vector<ProgramNode> m_nodes;
    std::vector<ProgramOutput> m_outputs;
    std::vector<PackedImage> m_packs;
    std::vector<std::unique_ptr<float[]>> m_constants;
    std::shared_ptr<StagePlan> m_stage_plan;
};

/// Validates and compiles. Returns null when diags has errors (every error found is in
/// diags); warnings do not stop compilation.
std::unique_ptr<Program> compile(const GraphFile& file, const NodeRegistry& registry, Diagnostics& diags,
                                 const CompileOptions& options = {});

/// parse_graph + compile.
std::unique_ptr<Program> compile_text(std::string_view text, std::string path, const NodeRegistry& registry,
                                      Diagnostics& diags, const CompileOptions& options = {});

}  // namespace texgraph
