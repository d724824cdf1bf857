#include "mip/bc7.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

namespace texgraph {

namespace {

// Table.P2 of ARB_texture_compression_bptc: the subset of each texel (row-major) for the 64
// two-subset partitions, as 16 bits (bit i set: texel i is in subset 1).
constexpr std::array<uint16_t, 64> kPartition2 = [] {
    constexpr const char* kRows[64] = {
        "0011001100110011", "0001000100010001", "0111011101110111", "0001001100110111", "0000000100010011",
        "0011011101111111", "0001001101111111", "0000000100110111", "0000000000010011", "0011011111111111",
        "0000000101111111", "0000000000010111", "0001011111111111", "0000000011111111", "0000111111111111",
        "0000000000001111", "0000100011101111", "0111000100000000", "0000000010001110", "0111001100010000",
        "0011000100000000", "0000100011001110", "0000000010001100", "0111001100110001", "0011000100010000",
        "0000100010001100", "0110011001100110", "0011011001101100", "0001011111101000", "0000111111110000",
        "0111000110001110", "0011100110011100", "0101010101010101", "0000111100001111", "0101101001011010",
        "0011001111001100", "0011110000111100", "0101010110101010", "0110100101101001", "0101101010100101",
        "0111001111001110", "0001001111001000", "0011001001001100", "0011101111011100", "0110100110010110",
        "0011110011000011", "0110011010011001", "0000011001100000", "0100111001000000", "0010011100100000",
        "0000001001110010", "0000010011100100", "0110110010010011", "0011011011001001", "0110001110011100",
        "0011100111000110", "0110110011001001", "0110001100111001", "0111111010000001", "0001100011100111",
        "0000111100110011", "0011001111110000", "0010001011101110", "0100010001110111"};
    std::array<uint16_t, 64> t{};
    for (int p = 0; p < 64; ++p)
        for (int i = 0; i < 16; ++i)
            if (kRows[p][i] == '1') t[p] = static_cast<uint16_t>(t[p] | (1u << i));
    return t;
}();

// Table.A2: the anchor texel of subset 1 (subset 0's is texel 0).
constexpr uint8_t kAnchor2[64] = {15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15, 15,
                                  15, 2,  8,  2,  2,  8,  8,  15, 2,  8,  2,  2,  8,  8,  2,  2,
                                  15, 15, 6,  8,  2,  8,  15, 15, 2,  8,  2,  2,  2,  15, 15, 6,
                                  6,  2,  6,  8,  15, 15, 2,  2,  15, 15, 15, 15, 15, 2,  2,  15};

// Interpolation factors (of 64) for 2-, 3- and 4-bit indices.
constexpr int kWeights2[4] = {0, 21, 43, 64};
constexpr int kWeights3[8] = {0, 9, 18, 27, 37, 46, 55, 64};
constexpr int kWeights4[16] = {0, 4, 9, 13, 17, 21, 26, 30, 34, 38, 43, 47, 51, 55, 60, 64};

const int* weights(int index_bits) {
    return index_bits == 2 ? kWeights2 : index_bits == 3 ? kWeights3 : kWeights4;
}

/// How a mode stores one set of endpoints: channels [c0, c0 + nch), `bits` a channel, p-bits.
enum class PBits { None, Shared, Unique };
struct EndpointSpec {
    int c0, nch, bits;
    PBits pbits;
    int index_bits;
};
constexpr EndpointSpec kMode6{0, 4, 7, PBits::Unique, 4};
constexpr EndpointSpec kMode1{0, 3, 6, PBits::Shared, 3};
constexpr EndpointSpec kMode3{0, 3, 7, PBits::Unique, 2};
constexpr EndpointSpec kMode5Colour{0, 3, 7, PBits::None, 2};
constexpr EndpointSpec kMode5Alpha{3, 1, 8, PBits::None, 2};

/// An n-bit endpoint code (p-bit included) as the decoder widens it to 8 bits.
int expand(int code, int n) { return n >= 8 ? code : (code << (8 - n)) | (code >> (2 * n - 8)); }

/// For n-bit codes (n = 6 to 8) with lowest bit p (p = 0, 1; 2: any), the code whose widened
/// value is closest to each 8-bit value, and that value.
struct QuantTable {
    uint8_t code[3][3][256];
    uint8_t value[3][3][256];
};
const QuantTable& quant_table() {
    static const QuantTable t = [] {
        QuantTable q{};
        for (int n = 6; n <= 8; ++n)
            for (int p = 0; p < 3; ++p)
                for (int v = 0; v < 256; ++v) {
                    int best = 0, best_d = 1 << 20;
                    for (int c = 0; c < (1 << n); ++c) {
                        if (p < 2 && (c & 1) != p) continue;
                        const int d = std::abs(expand(c, n) - v);
                        if (d < best_d) best_d = d, best = c;
                    }
                    q.code[n - 6][p][v] = static_cast<uint8_t>(best);
                    q.value[n - 6][p][v] = static_cast<uint8_t>(expand(best, n));
                }
        return q;
    }();
    return t;
}

/// v (0 to 255) rounded to the nearest integer, as a table index.
int level(float v) { return static_cast<int>(std::clamp(v, 0.0f, 255.0f) + 0.5f); }

struct Texels {
    float v[16][4];
    uint16_t valid;
};

/// One subset's encoding: endpoint codes (without p-bits), p-bits, the widened 8-bit values
/// and each member texel's index.
struct SubsetCode {
    int code[2][4] = {};
    int p[2] = {};
    int value[2][4] = {};
    uint8_t index[16] = {};
    float error = 0;
};

/// Quantises float endpoints e[2][4] (channels c0..) into `out`'s codes, p-bits and values.
void quantize_endpoints(const float e[2][4], const EndpointSpec& s, SubsetCode& out) {
    const QuantTable& q = quant_table();
    if (s.pbits == PBits::None) {
        for (int k = 0; k < 2; ++k)
            for (int c = 0; c < s.nch; ++c) {
                const int v = level(e[k][c]);
                out.code[k][c] = q.code[s.bits - 6][2][v];
                out.value[k][c] = q.value[s.bits - 6][2][v];
            }
        return;
    }
    const int n = s.bits + 1 - 6;
    // err[k][p]: endpoint k's squared error with p-bit p.
    float err[2][2] = {};
    for (int k = 0; k < 2; ++k)
        for (int p = 0; p < 2; ++p)
            for (int c = 0; c < s.nch; ++c) {
                const float d = static_cast<float>(q.value[n][p][level(e[k][c])]) - e[k][c];
                err[k][p] += d * d;
            }
    int pick[2];
    if (s.pbits == PBits::Unique) {
        for (int k = 0; k < 2; ++k) pick[k] = err[k][1] < err[k][0] ? 1 : 0;
        // An opaque endpoint stays exactly opaque (255 needs p-bit 1): engines test alpha.
        if (s.c0 + s.nch == 4)
            for (int k = 0; k < 2; ++k)
                if (level(e[k][3 - s.c0]) == 255) pick[k] = 1;
    } else {
        pick[0] = pick[1] = err[0][1] + err[1][1] < err[0][0] + err[1][0] ? 1 : 0;
    }
    for (int k = 0; k < 2; ++k) {
        out.p[k] = pick[k];
        for (int c = 0; c < s.nch; ++c) {
            const int v = level(e[k][c]);
            out.code[k][c] = q.code[n][pick[k]][v] >> 1;
            out.value[k][c] = q.value[n][pick[k]][v];
        }
    }
}

/// Picks each member's nearest palette entry; returns the squared error. The entry is
/// searched next to the texel's projection on the endpoints' line (the palette lies on it,
/// nearly evenly spaced), among the three entries around it.
float assign_indices(const Texels& t, uint16_t members, const EndpointSpec& s, SubsetCode& sc) {
    const int count = 1 << s.index_bits;
    const int* w = weights(s.index_bits);
    float pal[16][4];
    for (int k = 0; k < count; ++k)
        for (int c = 0; c < s.nch; ++c)
            pal[k][c] = static_cast<float>(((64 - w[k]) * sc.value[0][c] + w[k] * sc.value[1][c] + 32) >> 6);
    float dir[4] = {}, len2 = 0;
    for (int c = 0; c < s.nch; ++c) {
        dir[c] = pal[count - 1][c] - pal[0][c];
        len2 += dir[c] * dir[c];
    }
    const float scale = len2 > 0 ? static_cast<float>(count - 1) / len2 : 0.0f;
    float total = 0;
    for (int i = 0; i < 16; ++i) {
        if (!(members >> i & 1)) continue;
        const float* x = t.v[i] + s.c0;
        float proj = 0;
        for (int c = 0; c < s.nch; ++c) proj += (x[c] - pal[0][c]) * dir[c];
        const int guess = std::clamp(static_cast<int>(proj * scale + 0.5f), 0, count - 1);
        float best = std::numeric_limits<float>::max();
        int best_k = 0;
        for (int k = std::max(0, guess - 1); k <= std::min(count - 1, guess + 1); ++k) {
            float d2 = 0;
            for (int c = 0; c < s.nch; ++c) {
                const float d = pal[k][c] - x[c];
                d2 += d * d;
            }
            if (d2 < best) {
                best = d2;
                best_k = k;
            }
        }
        sc.index[i] = static_cast<uint8_t>(best_k);
        total += best;
    }
    return total;
}

/// Mean and principal axis of the members' channels [c0, c0 + nch); returns the scatter
/// not explained by the axis (the squared distance of the texels to the best line).
float principal_axis(const Texels& t, uint16_t members, int c0, int nch, float mean[4], float axis[4]) {
    float n = 0;
    for (int c = 0; c < 4; ++c) mean[c] = axis[c] = 0;
    for (int i = 0; i < 16; ++i)
        if (members >> i & 1) {
            n += 1;
            for (int c = 0; c < nch; ++c) mean[c] += t.v[i][c0 + c];
        }
    if (n == 0) return 0;
    for (int c = 0; c < nch; ++c) mean[c] /= n;
    float cov[4][4] = {};
    for (int i = 0; i < 16; ++i)
        if (members >> i & 1) {
            float d[4];
            for (int c = 0; c < nch; ++c) d[c] = t.v[i][c0 + c] - mean[c];
            for (int a = 0; a < nch; ++a)
                for (int b = a; b < nch; ++b) cov[a][b] += d[a] * d[b];
        }
    for (int a = 0; a < nch; ++a)
        for (int b = 0; b < a; ++b) cov[a][b] = cov[b][a];
    float trace = 0;
    int big = 0;
    for (int c = 0; c < nch; ++c) {
        trace += cov[c][c];
        if (cov[c][c] > cov[big][big]) big = c;
    }
    if (trace <= 1e-6f) {
        axis[0] = 1;
        return 0;
    }
    // Power iteration from the row of the largest variance (never orthogonal to the axis).
    float v[4] = {};
    for (int c = 0; c < nch; ++c) v[c] = cov[big][c];
    float lambda = 0;
    for (int it = 0; it < 6; ++it) {
        float nv[4] = {};
        for (int a = 0; a < nch; ++a)
            for (int b = 0; b < nch; ++b) nv[a] += cov[a][b] * v[b];
        float len = 0;
        for (int c = 0; c < nch; ++c) len += nv[c] * nv[c];
        len = std::sqrt(len);
        if (len <= 0) break;
        for (int c = 0; c < nch; ++c) v[c] = nv[c] / len;
        lambda = len;
    }
    for (int c = 0; c < nch; ++c) axis[c] = v[c];
    return std::max(0.0f, trace - lambda);
}

/// The squared distance of each of `n` sets of RGB texels to its best line, from the sets'
/// moments m[k][set] (k: count, sums of r, g, b, of rr, rg, rb, gg, gb, bb): the scatter's
/// trace less its largest eigenvalue, by a few power iterations (rescaled by the largest
/// component, no square roots) and the Rayleigh quotient. Branch-free over the sets, so that
/// the compiler vectorises it.
void line_residuals(const float (*m)[64], int n, float* out) {
    for (int j = 0; j < n; ++j) {
        const float inv = 1.0f / std::max(m[0][j], 1.0f);
        const float mr = m[1][j] * inv, mg = m[2][j] * inv, mb = m[3][j] * inv;
        const float c00 = m[4][j] - m[1][j] * mr, c01 = m[5][j] - m[1][j] * mg, c02 = m[6][j] - m[1][j] * mb;
        const float c11 = m[7][j] - m[2][j] * mg, c12 = m[8][j] - m[2][j] * mb, c22 = m[9][j] - m[3][j] * mb;
        const float trace = c00 + c11 + c22;
        // Start from the row of the largest variance (never orthogonal to the axis).
        const bool r0 = c00 >= c11 && c00 >= c22, r1 = !r0 && c11 >= c22;
        float v0 = r0 ? c00 : r1 ? c01 : c02, v1 = r0 ? c01 : r1 ? c11 : c12, v2 = r0 ? c02 : r1 ? c12 : c22;
        for (int it = 0; it < 3; ++it) {
            const float n0 = c00 * v0 + c01 * v1 + c02 * v2;
            const float n1 = c01 * v0 + c11 * v1 + c12 * v2;
            const float n2 = c02 * v0 + c12 * v1 + c22 * v2;
            const float s =
                1.0f / std::max(std::max(std::fabs(n0), std::fabs(n1)), std::max(std::fabs(n2), 1e-20f));
            v0 = n0 * s, v1 = n1 * s, v2 = n2 * s;
        }
        const float cv0 = c00 * v0 + c01 * v1 + c02 * v2;
        const float cv1 = c01 * v0 + c11 * v1 + c12 * v2;
        const float cv2 = c02 * v0 + c12 * v1 + c22 * v2;
        const float vv = std::max(v0 * v0 + v1 * v1 + v2 * v2, 1e-20f);
        const float lambda = (v0 * cv0 + v1 * cv1 + v2 * cv2) / vv;
        out[j] = std::max(0.0f, trace - lambda);
    }
}

/// 1 where texel i is in subset 1 of partition p, as floats: in_subset1[i][p].
const float (&subset1_weights())[16][64] {
    static const auto table = [] {
        std::array<std::array<float, 64>, 16> w{};
        for (int p = 0; p < 64; ++p)
            for (int i = 0; i < 16; ++i) w[i][p] = kPartition2[p] >> i & 1 ? 1.0f : 0.0f;
        return w;
    }();
    return *reinterpret_cast<const float(*)[16][64]>(table.data());
}

/// Fits one subset's endpoints and indices for spec `s`.
SubsetCode fit_subset(const Texels& t, uint16_t members, const EndpointSpec& s) {
    SubsetCode best;
    float mean[4], axis[4];
    principal_axis(t, members, s.c0, s.nch, mean, axis);
    float tmin = std::numeric_limits<float>::max(), tmax = -tmin;
    for (int i = 0; i < 16; ++i)
        if (members >> i & 1) {
            float proj = 0;
            for (int c = 0; c < s.nch; ++c) proj += (t.v[i][s.c0 + c] - mean[c]) * axis[c];
            tmin = std::min(tmin, proj);
            tmax = std::max(tmax, proj);
        }
    if (tmin > tmax) tmin = tmax = 0;
    float e[2][4] = {};
    for (int c = 0; c < s.nch; ++c) {
        e[0][c] = std::clamp(mean[c] + tmin * axis[c], 0.0f, 255.0f);
        e[1][c] = std::clamp(mean[c] + tmax * axis[c], 0.0f, 255.0f);
    }
    quantize_endpoints(e, s, best);
    best.error = assign_indices(t, members, s, best);
    // Least-squares refinement: the endpoints that best reproduce the texels with the
    // chosen indices, quantised again; kept where the error drops.
    const int* w = weights(s.index_bits);
    for (int round = 0; round < 2 && best.error > 0; ++round) {
        float aa = 0, ab = 0, bb = 0, ax[4] = {}, bx[4] = {};
        for (int i = 0; i < 16; ++i)
            if (members >> i & 1) {
                const float wb = static_cast<float>(w[best.index[i]]) / 64.0f, wa = 1.0f - wb;
                aa += wa * wa;
                ab += wa * wb;
                bb += wb * wb;
                for (int c = 0; c < s.nch; ++c) {
                    ax[c] += wa * t.v[i][s.c0 + c];
                    bx[c] += wb * t.v[i][s.c0 + c];
                }
            }
        const float det = aa * bb - ab * ab;
        if (std::fabs(det) < 1e-6f) break;
        for (int c = 0; c < s.nch; ++c) {
            e[0][c] = std::clamp((ax[c] * bb - bx[c] * ab) / det, 0.0f, 255.0f);
            e[1][c] = std::clamp((bx[c] * aa - ax[c] * ab) / det, 0.0f, 255.0f);
        }
        SubsetCode next;
        quantize_endpoints(e, s, next);
        next.error = assign_indices(t, members, s, next);
        if (next.error >= best.error) break;
        best = next;
    }
    return best;
}

/// Swaps a subset's endpoints where its anchor texel's index has the top bit set (the
/// format drops that bit), inverting the members' indices.
void fix_anchor(SubsetCode& sc, uint16_t members, int anchor, const EndpointSpec& s) {
    const int top = (1 << s.index_bits) - 1;
    if (sc.index[anchor] <= top / 2) return;
    for (int c = 0; c < 4; ++c) {
        std::swap(sc.code[0][c], sc.code[1][c]);
        std::swap(sc.value[0][c], sc.value[1][c]);
    }
    std::swap(sc.p[0], sc.p[1]);
    for (int i = 0; i < 16; ++i)
        if (members >> i & 1) sc.index[i] = static_cast<uint8_t>(top - sc.index[i]);
}

/// The 128 bits of a block, written from bit 0 up.
struct BitWriter {
    uint64_t word[2] = {0, 0};
    int pos = 0;
    void put(uint32_t v, int n) {
        const uint64_t bits = static_cast<uint64_t>(v) & ((uint64_t{1} << n) - 1);
        if (pos < 64) {
            word[0] |= bits << pos;
            if (pos + n > 64) word[1] |= bits >> (64 - pos);
        } else {
            word[1] |= bits << (pos - 64);
        }
        pos += n;
    }
    void store(uint8_t out[16]) const {
        for (int k = 0; k < 16; ++k) out[k] = static_cast<uint8_t>(word[k / 8] >> (8 * (k % 8)));
    }
};

struct Candidate {
    float error = std::numeric_limits<float>::max();
    uint8_t bytes[16] = {};
};

void encode_mode6(const Texels& t, Candidate& best) {
    SubsetCode sc = fit_subset(t, t.valid, kMode6);
    if (sc.error >= best.error) return;
    for (int i = 0; i < 16; ++i)
        if (!(t.valid >> i & 1)) sc.index[i] = 0;
    fix_anchor(sc, t.valid, 0, kMode6);
    BitWriter w;
    w.put(1u << 6, 7);
    for (int c = 0; c < 4; ++c) {
        w.put(static_cast<uint32_t>(sc.code[0][c]), 7);
        w.put(static_cast<uint32_t>(sc.code[1][c]), 7);
    }
    w.put(static_cast<uint32_t>(sc.p[0]), 1);
    w.put(static_cast<uint32_t>(sc.p[1]), 1);
    for (int i = 0; i < 16; ++i) w.put(sc.index[i], i == 0 ? 3 : 4);
    best.error = sc.error;
    w.store(best.bytes);
}

void encode_mode5(const Texels& t, Candidate& best) {
    SubsetCode colour = fit_subset(t, t.valid, kMode5Colour);
    if (colour.error >= best.error) return;
    SubsetCode alpha = fit_subset(t, t.valid, kMode5Alpha);
    const float error = colour.error + alpha.error;
    if (error >= best.error) return;
    for (int i = 0; i < 16; ++i)
        if (!(t.valid >> i & 1)) colour.index[i] = alpha.index[i] = 0;
    fix_anchor(colour, t.valid, 0, kMode5Colour);
    fix_anchor(alpha, t.valid, 0, kMode5Alpha);
    BitWriter w;
    w.put(1u << 5, 6);
    w.put(0, 2);  // no rotation
    for (int c = 0; c < 3; ++c) {
        w.put(static_cast<uint32_t>(colour.code[0][c]), 7);
        w.put(static_cast<uint32_t>(colour.code[1][c]), 7);
    }
    w.put(static_cast<uint32_t>(alpha.code[0][0]), 8);
    w.put(static_cast<uint32_t>(alpha.code[1][0]), 8);
    for (int i = 0; i < 16; ++i) w.put(colour.index[i], i == 0 ? 1 : 2);
    for (int i = 0; i < 16; ++i) w.put(alpha.index[i], i == 0 ? 1 : 2);
    best.error = error;
    w.store(best.bytes);
}

/// Modes 1 and 3 (two subsets, opaque) on partition `part`.
void encode_two_subsets(const Texels& t, int part, int mode, Candidate& best) {
    const EndpointSpec& s = mode == 1 ? kMode1 : kMode3;
    const uint16_t m1 = static_cast<uint16_t>(kPartition2[part] & t.valid);
    const uint16_t m0 = static_cast<uint16_t>(~kPartition2[part] & t.valid);
    SubsetCode sub[2] = {fit_subset(t, m0, s), {}};
    if (sub[0].error >= best.error) return;
    sub[1] = fit_subset(t, m1, s);
    const float error = sub[0].error + sub[1].error;
    if (error >= best.error) return;
    // Anchors: texel 0 for subset 0, Table.A2's for subset 1 (an anchor outside the image
    // keeps index 0).
    fix_anchor(sub[0], m0, 0, s);
    fix_anchor(sub[1], m1, kAnchor2[part], s);
    uint8_t index[16] = {};
    for (int i = 0; i < 16; ++i) {
        if (m0 >> i & 1) index[i] = sub[0].index[i];
        if (m1 >> i & 1) index[i] = sub[1].index[i];
    }
    BitWriter w;
    w.put(1u << mode, mode + 1);
    w.put(static_cast<uint32_t>(part), 6);
    for (int c = 0; c < 3; ++c)
        for (const SubsetCode& sc : sub) {
            w.put(static_cast<uint32_t>(sc.code[0][c]), s.bits);
            w.put(static_cast<uint32_t>(sc.code[1][c]), s.bits);
        }
    if (mode == 1) {
        w.put(static_cast<uint32_t>(sub[0].p[0]), 1);
        w.put(static_cast<uint32_t>(sub[1].p[0]), 1);
    } else {
        for (const SubsetCode& sc : sub) {
            w.put(static_cast<uint32_t>(sc.p[0]), 1);
            w.put(static_cast<uint32_t>(sc.p[1]), 1);
        }
    }
    for (int i = 0; i < 16; ++i)
        w.put(index[i], i == 0 || i == kAnchor2[part] ? s.index_bits - 1 : s.index_bits);
    best.error = error;
    w.store(best.bytes);
}

}  // namespace

void encode_bc7_block(const uint8_t rgba[64], uint16_t valid, uint8_t out[16], const Bc7Options& options) {
    Texels t;
    t.valid = static_cast<uint16_t>(valid | 1u);
    bool opaque = true, flat_alpha = true;
    for (int i = 0; i < 16; ++i) {
        for (int c = 0; c < 4; ++c) t.v[i][c] = rgba[4 * i + c];
        if (t.valid >> i & 1) {
            opaque = opaque && rgba[4 * i + 3] == 255;
            flat_alpha = flat_alpha && rgba[4 * i + 3] == rgba[3];
        }
    }
    Candidate best;
    const unsigned modes = options.modes;
    if (modes & (1u << 6) || !(modes & (1u << 5))) encode_mode6(t, best);
    // A block that mode 6 reproduces exactly needs nothing else.
    if (best.error > 0 && (modes & (1u << 5)) && (!flat_alpha || !(modes & (1u << 6)))) encode_mode5(t, best);
    // The two-subset modes where mode 6 leaves a mean squared error over options.two_subset_mse
    // per channel (they lift blocks of two colours that mode 6's one line cannot hold).
    const bool poor =
        !(modes & (1u << 6)) ||
        best.error > options.two_subset_mse * 4.0f * static_cast<float>(__builtin_popcount(t.valid));
    if (best.error > 0 && poor && opaque && (modes & ((1u << 1) | (1u << 3)))) {
        // Rank the partitions by how far their subsets lie from a line each, from the
        // texels' moments (count, sums, products): a subset's are added up from its texels'.
        float moments[16][10];
        float total[10] = {};
        for (int i = 0; i < 16; ++i) {
            float* m = moments[i];
            const float* x = t.v[i];
            const float on = t.valid >> i & 1 ? 1.0f : 0.0f;
            m[0] = on;
            m[1] = on * x[0], m[2] = on * x[1], m[3] = on * x[2];
            m[4] = m[1] * x[0], m[5] = m[1] * x[1], m[6] = m[1] * x[2];
            m[7] = m[2] * x[1], m[8] = m[2] * x[2], m[9] = m[3] * x[2];
            for (int k = 0; k < 10; ++k) total[k] += m[k];
        }
        const float(&in1)[16][64] = subset1_weights();
        float sub1[10][64] = {}, sub0[10][64];
        for (int i = 0; i < 16; ++i)
            for (int k = 0; k < 10; ++k) {
                const float mk = moments[i][k];
                for (int p = 0; p < 64; ++p) sub1[k][p] += in1[i][p] * mk;
            }
        for (int k = 0; k < 10; ++k)
            for (int p = 0; p < 64; ++p) sub0[k][p] = total[k] - sub1[k][p];
        float res0[64], res1[64];
        line_residuals(sub0, 64, res0);
        line_residuals(sub1, 64, res1);
        struct Ranked {
            float residual;
            int part;
        };
        Ranked ranked[64];
        for (int p = 0; p < 64; ++p) ranked[p] = {res0[p] + res1[p], p};
        const int keep = std::clamp(options.partitions, 1, 64);
        std::partial_sort(ranked, ranked + keep, ranked + 64, [](const Ranked& a, const Ranked& b) {
            return a.residual < b.residual || (a.residual == b.residual && a.part < b.part);
        });
        for (int k = 0; k < keep; ++k) {
            if (modes & (1u << 1)) encode_two_subsets(t, ranked[k].part, 1, best);
            if (modes & (1u << 3)) encode_two_subsets(t, ranked[k].part, 3, best);
        }
    }
    std::memcpy(out, best.bytes, 16);
}

void encode_bc7_strip(const uint8_t* rgba, int width, int rows, uint8_t* out, const Bc7Options& options) {
    uint8_t block[64];
    for (int bx = 0; bx < (width + 3) / 4; ++bx) {
        uint16_t valid = 0;
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 4; ++x) {
                // Texels past the edge repeat the last one (and are marked invalid).
                const int sx = std::min(4 * bx + x, width - 1), sy = std::min(y, rows - 1);
                std::memcpy(block + 4 * (4 * y + x), rgba + (static_cast<size_t>(sy) * width + sx) * 4, 4);
                if (4 * bx + x < width && y < rows)
                    valid = static_cast<uint16_t>(valid | (1u << (4 * y + x)));
            }
        encode_bc7_block(block, valid, out + static_cast<size_t>(bx) * 16, options);
    }
}

int bc7_block_mode(const uint8_t block[16]) {
    for (int m = 0; m < 8; ++m)
        if (block[0] >> m & 1) return m;
    return -1;
}

}  // namespace texgraph
