#include "bake/size_text.hpp"

#include <cstdio>

namespace texgraph {

std::vector<int> parse_sides(const std::string& text) {
    std::vector<int> sides;
    size_t start = 0;
    for (;;) {
        const size_t x = text.find('x', start);
        const std::string t = text.substr(start, x == std::string::npos ? std::string::npos : x - start);
        if (t.empty() || t.size() > 6 || t.find_first_not_of("0123456789") != std::string::npos) return {};
        const int v = std::stoi(t);
        if (v < 1 || v > kMaxSide || sides.size() == 3) return {};
        sides.push_back(v);
        if (x == std::string::npos) return sides;
        start = x + 1;
    }
}

bool parse_region(const std::string& text, int w, int h, std::array<int, 4>& out) {
    char tail = 0;
    if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &out[0], &out[1], &out[2], &out[3], &tail) != 4)
        return false;
    return out[0] >= 0 && out[1] >= 0 && out[0] < out[2] && out[1] < out[3] && out[2] <= w && out[3] <= h;
}

std::string region_text(const std::array<int, 4>& r) {
    return std::to_string(r[0]) + "," + std::to_string(r[1]) + "," + std::to_string(r[2]) + "," +
           std::to_string(r[3]);
}

}  // namespace texgraph
