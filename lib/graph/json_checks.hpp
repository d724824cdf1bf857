#pragma once
// Checks and message text shared by the readers of JSON files (graph, parameter, scene and
// manifest files), so that each reader words a number or a list of choices the same way.

#include <string>
#include <vector>

#include "graph/json.hpp"

namespace texgraph {

/// The shortest text that reads back as the same double: "0.1", "1e+300", "4096".
std::string json_number_text(double v);
/// Whether `v` is a number written as an integer (no fraction or exponent) in [lo, hi].
bool is_json_integer(const JsonValue& v, double lo, double hi);
/// The words quoted and joined, for messages: "a", "b", "c".
std::string quoted_list(const std::vector<std::string>& words);

}  // namespace texgraph
