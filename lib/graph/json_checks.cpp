#include "graph/json_checks.hpp"

#include <charconv>

namespace texgraph {

std::string json_number_text(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

bool is_json_integer(const JsonValue& v, double lo, double hi) {
    return v.is_number() && v.integral && v.number >= lo && v.number <= hi;
}

std::string quoted_list(const std::vector<std::string>& words) {
    std::string list;
    for (const auto& c : words) list += (list.empty() ? "" : ", ") + ("\"" + c + "\"");
    return list;
}

}  // namespace texgraph
