#pragma once
// Reading the files of sub-graph nodes (`"type": "graph"`). The compiler inlines their
// nodes into the including graph (subgraph.cpp, with the Compiler stages of compiler.hpp);
// this is the part that touches the disk.

#include <cstdint>
#include <optional>
#include <string>

#include "graph/json.hpp"

namespace texgraph {

/// Graph files (and so sub-graph files) are at most this large.
inline constexpr std::uintmax_t kMaxGraphFileBytes = std::uintmax_t{16} << 20;

/// Reads and parses the graph file at `path`. On failure returns nullopt and sets `error`
/// to the reason: "no such file", "not a regular file", "larger than 16 MiB", "cannot read
/// it", or a JSON syntax error as "PATH:LINE:COLUMN: message".
std::optional<JsonValue> read_graph_file(const std::string& path, std::string& error);

/// Reads the graph file a command is given into `text`. False with `error` set to the message
/// the commands print ("PATH: cannot open the graph file: no such file", "PATH: not a regular
/// file", "PATH: graph files are at most 16 MiB", ...).
bool read_graph_text(const std::string& path, std::string& text, std::string& error);

}  // namespace texgraph
