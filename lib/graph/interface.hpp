#pragma once
// A graph's interface: what a compiled graph file exposes to the tools that drive it
// (`texgraph info`, wrappers, UIs) — its parameters and their values, the inputs a sub-graph
// node may connect, its seed, and whether its textures change along z. Its outputs and
// packed images are the Program's own (Program::outputs(), Program::packs()).
//
// describe_graph() reads the declarations of a file that compile() accepted, with the same
// readers the compiler uses where they are public (read_parameter_declarations,
// parse_parameter_text), so what it lists is what a bake with the same options uses.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "graph/json.hpp"
#include "graph/parameters.hpp"
#include "graph/program.hpp"

namespace texgraph {

/// One declared parameter and the value a compile with the given options uses.
struct ParameterInfo {
    ParamDecl decl;
    JsonValue value;          // the default, or the override's value
    bool overridden = false;  // the value comes from CompileOptions::overrides
};

/// One input a sub-graph node using this file may connect (the file's "inputs").
struct GraphInputInfo {
    std::string name;
    SourceLoc loc;  // of its key in "inputs"
    ValueType type = ValueType::Float;
    /// What the input is when nothing connects it: a number, [r, g, b], or (is_string()) the
    /// id of a node of the file, an input, or "node:output".
    JsonValue default_value;
    std::string description;
};

struct GraphInterface {
    std::string name;                       // the file's "name", "" when it has none
    std::string description;                // the file's "description", "" when it has none
    std::vector<ParameterInfo> parameters;  // in file order
    std::vector<GraphInputInfo> inputs;     // in file order
    /// The graph seed nodes derive their seeds from: a "seed" override, else the file's
    /// "seed"; nullopt when neither is given (each node uses its own seed field as written).
    std::optional<int64_t> seed;
    bool seed_overridden = false;
    bool tileable = true;
    /// Whether some output changes along z over the unit box, i.e. whether a 3D bake shows
    /// more than the 2D texture repeated in every slice. Sampled: every output at
    /// kZSamplePoints points (x, y) of the unit square, each at several z in [0, 1); false
    /// when every sample equals the z = 0 sample at its (x, y). Raster stages' inputs are
    /// sampled too (a 3D bake runs the stage over a volume).
    bool varies_along_z = false;
};

/// Points (x, y) describe_graph() samples to tell whether a graph varies along z.
inline constexpr int kZSamplePoints = 64;

/// The interface of `program`, compiled from `file` with `options` (compile() succeeded:
/// the declarations are valid). Evaluates the program at a few hundred points (see
/// GraphInterface::varies_along_z); deterministic, and safe while other threads evaluate
/// the program.
GraphInterface describe_graph(const GraphFile& file, const Program& program,
                              const CompileOptions& options = {});

}  // namespace texgraph
