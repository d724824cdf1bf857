#pragma once
// The checks a command makes of its settings before it bakes or writes: sizes of memory, the
// choice settings (bit depth, mip filter, wrap mode, DDS format), the outputs a bake selects,
// and output paths (the same file twice, a file the graph reads, a folder to create). One
// definition each, for the bake jobs of lib/bake and for the CLI's other commands.
//
// Common principles:
// - Each check returns its verdict and, when it refuses, one error worded as `texgraph` prints it
//   after "texgraph: error: ", naming the flag or the file it is about. Nothing here prints.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "graph/program.hpp"
#include "image/pixel_format.hpp"
#include "mip/dds.hpp"
#include "mip/mip_pyramid.hpp"

namespace texgraph {

/// Bytes of RAM of this machine (8 GiB when it cannot be told).
size_t physical_memory();
/// The most memory one run may plan to use: `value` is a number of bytes with an optional K, M,
/// G or T suffix (powers of 1024: "512M", "4G"), or when it is empty half of the machine's
/// memory. nullopt (error set, about --max-memory) for a value that is not a size.
std::optional<size_t> parse_memory_limit(const std::string& value, std::string& error);
/// "more than --max-memory allows (N MiB; the default is half of this machine's memory)".
std::string memory_limit_text(size_t limit);

/// The choice settings. An empty value leaves `out` empty (not given) and is accepted; a value
/// that is not one of the choices is refused with "FLAG: expected CHOICES, got 'VALUE'".
bool parse_bit_depth_setting(const std::string& value, std::optional<BitDepth>& out, std::string& error);
bool parse_mip_filter_setting(const std::string& flag, const std::string& value,
                              std::optional<MipFilter>& out, std::string& error);
bool parse_wrap_setting(const std::string& value, std::optional<WrapMode>& out, std::string& error);
bool parse_dds_format_setting(const std::string& value, std::optional<DdsFormat>& out, std::string& error);

/// Whether two paths name the same file: one existing file (links followed), or the same path
/// after making both absolute and normal.
bool same_path(const std::string& a, const std::string& b);

/// "" when `output` may be written, else why not: it would overwrite the graph file or a file
/// one of the program's nodes reads.
std::string overwrite_error(const std::string& output, const std::string& graph, const Program& program);

/// Creates the folder `path` goes in, when it has one. False (error set) when it cannot.
bool create_parent_folder(const std::string& path, std::string& error);

/// The outputs a bake writes, and a note to show when it leaves some out.
struct OutputSelection {
    std::vector<const ProgramOutput*> outputs;
    std::string note;  // "" or "baking the first output 'x' only; put {output} in -o ..."
};

/// The outputs named by `names` (--output; each once, in the order given), or every output when
/// `output_path` has {output} or `all_in_one_file` (a VDB file of grids), or else the graph's
/// first output, with a note naming the others. `example` is an output path with {output} for
/// the messages. nullopt (error set) for a name the graph lacks or several outputs for one file.
std::optional<OutputSelection> select_outputs(const Program& program, const std::vector<std::string>& names,
                                              const std::string& output_path, bool all_in_one_file,
                                              const std::string& example, std::string& error);

}  // namespace texgraph
