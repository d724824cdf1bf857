#pragma once
// Integer hashing and a small PRNG for seeding the noise kernels.
//
// All functions are pure and platform-independent: the same inputs give the same bits on
// every machine, which is what makes a seed reproducible across builds.

#include <cstdint>

namespace texgraph::noise {

/// SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix.
constexpr uint64_t mix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

/// A SplitMix64 stream: next() returns mix64(state += golden ratio). Deterministic.
class SplitMix64 {
public:
    explicit constexpr SplitMix64(uint64_t seed) : m_state(seed) {}
    constexpr uint64_t next() {
        const uint64_t out = mix64(m_state);
        m_state += 0x9e3779b97f4a7c15ull;
        return out;
    }
    /// Uniform integer in [0, bound) without modulo bias (Lemire's multiply-shift, with rejection).
    uint32_t below(uint32_t bound);

private:
    uint64_t m_state;
};

/// Hash of a string (FNV-1a 64), used to derive seeds from names.
uint64_t hash_string(const char* s, uint64_t len);

}  // namespace texgraph::noise
