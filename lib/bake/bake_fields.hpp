#pragma once
// A bake job's settings: everything `texgraph bake` takes and a batch manifest's job says,
// as one struct and one table that names each setting once.
//
// Common principles:
// - bake_fields() lists every setting once: its manifest field, its flag, its kind, whether
//   it applies to 2D or 3D bakes only, its range or choices and its help. The `bake` command
//   builds its flags from the table, a manifest's job is checked against it (unknown fields,
//   types, choices, ranges, 2D or 3D only), and bake_command_line() writes a job back as the
//   flags that bake it: the graph, --size, the others in the table's order, -o last.
// - Settings are kept as text in their flag spelling ("8", "x0,y0,x1,y1", "0,0,0,1,1,1");
//   the bake checks them.

#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace texgraph {

/// The help of --set, which every command that compiles a graph takes.
inline constexpr const char* kSetFlagHelpText =
    "Set a parameter of the graph: NAME=VALUE (repeatable); seed=N sets the graph seed. VALUE is JSON "
    "(0.4, true, [1,0.5,0]) or, for enum and string parameters, plain text";

/// Every setting of a bake job, text as given (flag spelling).
struct BakeSettings {
    std::string graph;
    std::string size = "512";
    std::string name;                  // {name}; "": the graph file's stem
    std::vector<std::string> sets;     // NAME=VALUE
    std::vector<std::string> outputs;  // graph outputs and packed images to bake
    std::string node;                  // bake this node's result instead ("": the outputs)
    std::string region;                // x0,y0,x1,y1; "": the whole image
    std::string bit_depth;
    std::string profile;
    // Material documents beside a profile's textures (bake/material_docs.hpp)
    bool glb = false;
    std::string preview_mesh;  // "": sphere
    bool materialx = false;
    bool usd = false;
    // Mip pyramids
    bool mips = false;
    std::string mip_filter = "box";
    std::string mip_mode = "filter";
    std::string wrap;  // "": repeat for tileable graphs, clamp otherwise
    std::string dds_format;
    bool level_files = false;
    int tile_size = 64;
    // 3D bakes only ("" or 0: not given)
    std::string bounds;
    std::string volume_format;
    std::string vdb_tolerance;
    std::string vdb_compression;
    bool vdb_half = false;
    int slab_depth = 0;
    std::string output_path;
    // How a bake runs, not what it makes: no manifest field, not written back.
    int threads = 0;
    bool quiet = false;
    std::string max_memory;  // "": the default
    std::string report;      // a report file, checked against the outputs
};

enum class BakeFieldKind {
    Graph,    // the graph file (the command's positional argument)
    Text,     // text with rules of its own, checked where it is read (size, output, name, region)
    List,     // repeatable text (--set, --output)
    Choice,   // one of `choices`; "bit_depth" also takes 8 and 16 as numbers in a manifest
    Flag,     // true or false
    Integer,  // an integer in [min, max]
    Number,   // a number >= min, kept as written
    Bounds,   // six numbers x0,y0,z0,x1,y1,z1
};

/// Which bakes take a setting.
enum class BakeDims { Any, Flat, Volume };

struct BakeField {
    using Member = std::variant<std::string BakeSettings::*, bool BakeSettings::*, int BakeSettings::*,
                                std::vector<std::string> BakeSettings::*>;
    const char* key;   // manifest field; "" for settings a manifest does not take
    const char* flag;  // CLI11 spelling ("graph", "--bit-depth", "-o,--output-path")
    BakeFieldKind kind;
    Member member;
    const char* help;
    BakeDims dims = BakeDims::Any;
    double min = 0.0, max = 0.0;            // Integer, Number
    std::vector<std::string> choices = {};  // Choice
    bool required = false;                  // the command needs it
};

/// Every setting, in the order `texgraph bake --help` lists them.
const std::vector<BakeField>& bake_fields();
/// The field with manifest key `key`, or null.
const BakeField* find_bake_field(std::string_view key);
/// The flag's long name: "--output-path" for "-o,--output-path".
std::string long_flag(const BakeField& f);

/// The flag of the first setting in `s` that only `dims` bakes take and that is not at its
/// default, or "" when there is none (for "only 3D bakes take it").
std::string first_given(const BakeSettings& s, BakeDims dims);

/// `s` as one word of a POSIX shell command line: as it is when it has only letters, digits and
/// `_-.,/=:+@%`, else in single quotes (each ' written as '\'').
std::string shell_word(const std::string& s);

/// The `texgraph bake` command line that bakes `s` (its graph, --size, every setting not at its
/// default, -o), words quoted for a POSIX shell where they need it. The settings of how a bake
/// runs (threads, quiet, max_memory, report) are left out.
std::string bake_command_line(const BakeSettings& s);

}  // namespace texgraph
