#include "noise/hash.hpp"

namespace texgraph::noise {

uint32_t SplitMix64::below(uint32_t bound) {
    // Lemire, "Fast Random Integer Generation in an Interval" (2019).
    uint64_t m = (next() >> 32) * bound;
    auto low = static_cast<uint32_t>(m);
    if (low < bound) {
        const uint32_t threshold = (0u - bound) % bound;
        while (low < threshold) {
            m = (next() >> 32) * bound;
            low = static_cast<uint32_t>(m);
        }
    }
    return static_cast<uint32_t>(m >> 32);
}

uint64_t hash_string(const char* s, uint64_t len) {
    uint64_t h = 0xcbf29ce484222325ull;
    for (uint64_t i = 0; i < len; ++i) {
        h ^= static_cast<unsigned char>(s[i]);
        h *= 0x100000001b3ull;
    }
    return h;
}

}  // namespace texgraph::noise
