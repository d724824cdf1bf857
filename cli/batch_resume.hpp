#pragma once
// Resuming batches (texgraph batch --skip-existing, --jobs; texgraph report merge): what a
// job's report record must show for its files to be kept, and job lists as "3,5,10-12".
//
// A batch job's record carries what its files were made from: "command" (the equivalent
// `texgraph bake` command line: graph, size, every flag, --set values and seed, output
// pattern), "texgraph_version", and "graph_hash" over the bytes of the graph file and of
// every file it read ("input_files": sub-graphs, images, volumes). A later run keeps the
// job's files when the record says "ok", every file it lists exists with the size it had,
// and the command, version and hash are the same today; anything else is baked again.

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "report.hpp"

namespace texgraph::cli {

/// This build's version, as `texgraph --version` prints it.
inline constexpr const char* kTexgraphVersion = TEXGRAPH_VERSION;

/// "fnv1a64:" and 16 hex digits: FNV-1a over each file in order (its path, its size and its
/// bytes; a file that cannot be read hashes as missing). Reads the files in pieces, so an
/// input image of any size is hashed in bounded memory.
std::string content_hash(const std::vector<std::string>& files);

/// The records of an earlier report at `path`, by job number. A missing file is no records
/// (true); a file that is not a texgraph report is false with `error` set.
bool read_report_records(const std::string& path, std::map<size_t, Json>& records, std::string& error);

/// Why the job whose earlier record is `old` (null: none) must be baked again, given its
/// bake command today; nullopt when its files can be kept.
std::optional<std::string> rebake_reason(const Json* old, const std::string& command);

/// "3,5,10-12" (numbers from 0, ranges inclusive, any order, repeats allowed) into sorted,
/// distinct numbers; nullopt for anything else.
std::optional<std::vector<size_t>> parse_job_list(const std::string& text);

/// Sorted, distinct numbers as parse_job_list reads them, with runs as ranges.
std::string job_list_text(const std::vector<size_t>& jobs);

}  // namespace texgraph::cli
