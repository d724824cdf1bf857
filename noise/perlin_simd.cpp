// Block kernels of improved noise, compiled once per instruction set by Google Highway and
// dispatched at run time. The scalar (EMU128) build of this same code is the portable path;
// noise/perlin.cpp holds the double-precision reference the tests compare against.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "noise/perlin_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

#include <algorithm>
#include <bit>
#include <cstdint>
#include <iterator>
#include <type_traits>

#include "hwy/highway.h"
#include "noise/perlin.hpp"

HWY_BEFORE_NAMESPACE();
namespace texgraph::noise {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;

// Splits lattice coordinates into the wrapped integer cell (as a float, exact) and the
// fraction. frac = x - floor(x), as in Perlin's code; the cell is floor(x) mod period.
// The quotient uses 1/period rounded down, so rounding can only give `period` for a
// multiple of it (never -1 or period + 1, for |x| below about 4 million cells): the
// tables have an extra row and column for cell `period`. The clamp keeps any input (NaN,
// huge values) inside the tables.
struct Axis {
    VF cell;
    VF frac;
};

// The wrapped cell of an integer-valued float fl (= floor of a lattice coordinate).
HWY_INLINE VF wrap_cell(DF df, VF fl, VF period, VF inv_period_down) {
    const VF cell = hn::NegMulAdd(hn::Floor(hn::Mul(fl, inv_period_down)), period, fl);
    return hn::Min(hn::Max(cell, hn::Zero(df)), period);
}

HWY_INLINE Axis split_axis(DF df, VF x, VF period, VF inv_period_down) {
    const VF fl = hn::Floor(x);
    return {wrap_cell(df, fl, period, inv_period_down), hn::Sub(x, fl)};
}

// A non-negative integer below 2^23 held in a float, as int32: adding 2^23 puts it in the
// mantissa bits. (Cheaper than ConvertTo, which handles out-of-range values.)
HWY_INLINE VI to_index(DF df, DI di, VF v) {
    const VF magic = hn::Set(df, 8388608.0f);
    return hn::Sub(hn::BitCast(di, hn::Add(v, magic)), hn::BitCast(di, magic));
}

// An index for a gather from a table of `size` entries, never outside it, whatever the
// float was (NaN included: the unsigned minimum catches any bit pattern).
HWY_INLINE VI table_index(DF df, DI di, VF v, uint32_t size) {
    const hn::RebindToUnsigned<DI> du;
    return hn::BitCast(di, hn::Min(hn::BitCast(du, to_index(df, di, v)), hn::Set(du, size - 1)));
}

HWY_INLINE VF fade(DF df, VF t) {
    // t^3 (t (6t - 15) + 10)
    const VF inner = hn::MulAdd(t, hn::MulAdd(t, hn::Set(df, 6.0f), hn::Set(df, -15.0f)), hn::Set(df, 10.0f));
    return hn::Mul(hn::Mul(hn::Mul(t, t), t), inner);
}

HWY_INLINE VF lerp(VF t, VF a, VF b) { return hn::MulAdd(t, hn::Sub(b, a), a); }

// Perlin's gradient vectors: grad(h, x, y, z) = GX[h] x + GY[h] y + GZ[h] z.
alignas(64) constexpr float kGX[16] = {1, -1, 1, -1, 1, -1, 1, -1, 0, 0, 0, 0, 1, 0, -1, 0};
alignas(64) constexpr float kGY[16] = {1, 1, -1, -1, 0, 0, 0, 0, 1, -1, 1, -1, 1, -1, 1, -1};
alignas(64) constexpr float kGZ[16] = {0, 0, 0, 0, 1, 1, -1, -1, 1, 1, -1, -1, 0, 1, 0, -1};

// With 16 lanes a gradient table fits one register: a lane permute looks it up.
constexpr bool kPermuteGradients = hn::MaxLanes(DF()) == 16;

// Perlin's grad() for gradient number h (0..15).
HWY_INLINE VF grad(DF df, DI di, VI h, VF x, VF y, VF z) {
    if constexpr (kPermuteGradients) {
        const auto idx = hn::IndicesFromVec(df, h);
        const VF gx = hn::TableLookupLanes(hn::Load(df, kGX), idx);
        const VF gy = hn::TableLookupLanes(hn::Load(df, kGY), idx);
        const VF gz = hn::TableLookupLanes(hn::Load(df, kGZ), idx);
        return hn::MulAdd(gz, z, hn::MulAdd(gy, y, hn::Mul(gx, x)));
    } else {
        // u = h<8 ? x : y; v = h<4 ? y : (h==12||h==14 ? x : z); signs from bits 0 and 1.
        const VF u = hn::IfThenElse(hn::RebindMask(df, hn::Lt(h, hn::Set(di, 8))), x, y);
        const auto h_lt4 = hn::RebindMask(df, hn::Lt(h, hn::Set(di, 4)));
        // h == 12 or h == 14  <=>  (h & 13) == 12
        const auto h_x = hn::RebindMask(df, hn::Eq(hn::And(h, hn::Set(di, 13)), hn::Set(di, 12)));
        const VF v = hn::IfThenElse(h_lt4, y, hn::IfThenElse(h_x, x, z));
        const VF su = hn::BitCast(df, hn::ShiftLeft<31>(hn::And(h, hn::Set(di, 1))));
        const VF sv = hn::BitCast(df, hn::ShiftLeft<30>(hn::And(h, hn::Set(di, 2))));
        return hn::Add(hn::Xor(u, su), hn::Xor(v, sv));
    }
}

// The same with z = 0.
HWY_INLINE VF grad_z0(DF df, DI di, VI h, VF x, VF y) {
    if constexpr (kPermuteGradients) {
        const auto idx = hn::IndicesFromVec(df, h);
        const VF gx = hn::TableLookupLanes(hn::Load(df, kGX), idx);
        const VF gy = hn::TableLookupLanes(hn::Load(df, kGY), idx);
        return hn::MulAdd(gy, y, hn::Mul(gx, x));
    } else {
        return grad(df, di, h, x, y, hn::Zero(df));
    }
}

// Perlin's blend of the four corner gradients of a cell's face z = 0, given the corners'
// gradient numbers (x0y0, x1y0, x0y1, x1y1) and the fractions.
HWY_INLINE VF face_blend(DF df, DI di, VI h00, VI h10, VI h01, VI h11, VF x, VF y) {
    const VF one = hn::Set(df, 1.0f);
    const VF x1 = hn::Sub(x, one), y1 = hn::Sub(y, one);
    const VF u = fade(df, x), v = fade(df, y);
    const VF a = lerp(u, grad_z0(df, di, h00, x, y), grad_z0(df, di, h10, x1, y));
    const VF b = lerp(u, grad_z0(df, di, h01, x, y1), grad_z0(df, di, h11, x1, y1));
    return lerp(v, a, b);
}

// The same for the eight corners of a cell: h[k] for corner (x_k&1, y_k&2, z_k&4).
HWY_INLINE VF cell_blend(DF df, DI di, const VI (&h)[8], VF x, VF y, VF z) {
    const VF one = hn::Set(df, 1.0f);
    const VF x1 = hn::Sub(x, one), y1 = hn::Sub(y, one), z1 = hn::Sub(z, one);
    const VF u = fade(df, x), v = fade(df, y), w = fade(df, z);
    const VF a0 = lerp(u, grad(df, di, h[0], x, y, z), grad(df, di, h[1], x1, y, z));
    const VF b0 = lerp(u, grad(df, di, h[2], x, y1, z), grad(df, di, h[3], x1, y1, z));
    const VF a1 = lerp(u, grad(df, di, h[4], x, y, z1), grad(df, di, h[5], x1, y, z1));
    const VF b1 = lerp(u, grad(df, di, h[6], x, y1, z1), grad(df, di, h[7], x1, y1, z1));
    return lerp(w, lerp(v, a0, b0), lerp(v, a1, b1));
}

// Byte k of each 32-bit lane, as gradient numbers (low nibble).
HWY_INLINE void nibbles_of_bytes(DI di, VI v, VI* out) {
    const VI m15 = hn::Set(di, 15);
    out[0] = hn::And(v, m15);
    out[1] = hn::And(hn::ShiftRight<8>(v), m15);
    out[2] = hn::And(hn::ShiftRight<16>(v), m15);
    out[3] = hn::And(hn::ShiftRight<24>(v), m15);
}

struct Consts {
    VF fx, fy, fz, ox, oy, oz, px, py, pz, ipx, ipy, ipz, row;
};

HWY_INLINE Consts make_consts(DF df, const PerlinLattice& lat, float scale) {
    const PerlinParams& prm = lat.params();
    // 1/period rounded down (see split_axis).
    auto inv_down = [](int p) { return (1.0f / static_cast<float>(p)) * (1.0f - 1.0f / 4194304.0f); };
    Consts c;
    c.fx = hn::Set(df, prm.frequency[0] * scale);
    c.fy = hn::Set(df, prm.frequency[1] * scale);
    c.fz = hn::Set(df, prm.frequency[2] * scale);
    c.ox = hn::Set(df, prm.offset[0]);
    c.oy = hn::Set(df, prm.offset[1]);
    c.oz = hn::Set(df, prm.offset[2]);
    c.px = hn::Set(df, static_cast<float>(prm.period[0]));
    c.py = hn::Set(df, static_cast<float>(prm.period[1]));
    c.pz = hn::Set(df, static_cast<float>(prm.period[2]));
    c.ipx = hn::Set(df, inv_down(prm.period[0]));
    c.ipy = hn::Set(df, inv_down(prm.period[1]));
    c.ipz = hn::Set(df, inv_down(prm.period[2]));
    c.row = hn::Set(df, static_cast<float>(lat.row()));
    return c;
}

#if HWY_TARGET == HWY_AVX3_DL
// AVX-512 VBMI: Perlin's 256-byte permutation fits in four registers, and vpermi2b looks
// up 64 bytes at once, so the hash p[p[p[X]+Y]+Z] of all corners needs no memory gather.
// (Highway 1.0 has no full-width byte table lookup, hence the two intrinsics below; every
// other target uses the gather path.)
using DU8 = hn::Repartition<uint8_t, DI>;
using VU8 = hn::Vec<DU8>;

struct PermRegs {
    __m512i q0, q1, q2, q3;  // p[0..63], p[64..127], p[128..191], p[192..255]
};

HWY_INLINE PermRegs load_perm(const Permutation& perm) {
    return {_mm512_loadu_si512(perm.p.data()), _mm512_loadu_si512(perm.p.data() + 64),
            _mm512_loadu_si512(perm.p.data() + 128), _mm512_loadu_si512(perm.p.data() + 192)};
}

// p[b] for every byte b of v.
HWY_INLINE VI perm_bytes(const PermRegs& t, VI v) {
    const __m512i idx = v.raw;
    const __m512i low = _mm512_permutex2var_epi8(t.q0, idx, t.q1);   // entries 0..127
    const __m512i high = _mm512_permutex2var_epi8(t.q2, idx, t.q3);  // entries 128..255
    return VI{_mm512_mask_blend_epi8(_mm512_movepi8_mask(idx), low, high)};
}

// Byte shuffles within each 32-bit lane (the same control in every 128-bit block).
alignas(64) constexpr uint8_t kSplat0[64] = {
    0, 0, 0, 0, 4, 4, 4, 4, 8, 8, 8, 8, 12, 12, 12, 12, 0, 0, 0, 0, 4, 4, 4, 4, 8, 8, 8, 8, 12, 12, 12, 12,
    0, 0, 0, 0, 4, 4, 4, 4, 8, 8, 8, 8, 12, 12, 12, 12, 0, 0, 0, 0, 4, 4, 4, 4, 8, 8, 8, 8, 12, 12, 12, 12};
alignas(64) constexpr uint8_t kPairs02[64] = {0, 0, 2, 2, 4, 4, 6, 6, 8, 8, 10, 10, 12, 12, 14, 14,
                                              0, 0, 2, 2, 4, 4, 6, 6, 8, 8, 10, 10, 12, 12, 14, 14,
                                              0, 0, 2, 2, 4, 4, 6, 6, 8, 8, 10, 10, 12, 12, 14, 14,
                                              0, 0, 2, 2, 4, 4, 6, 6, 8, 8, 10, 10, 12, 12, 14, 14};
alignas(64) constexpr uint8_t kRepeat01[64] = {
    0, 1, 0, 1, 4, 5, 4, 5, 8, 9, 8, 9, 12, 13, 12, 13, 0, 1, 0, 1, 4, 5, 4, 5, 8, 9, 8, 9, 12, 13, 12, 13,
    0, 1, 0, 1, 4, 5, 4, 5, 8, 9, 8, 9, 12, 13, 12, 13, 0, 1, 0, 1, 4, 5, 4, 5, 8, 9, 8, 9, 12, 13, 12, 13};

HWY_INLINE VI shuffle(DI di, VI v, const uint8_t* control) {
    const DU8 d8;
    return hn::BitCast(di, hn::TableLookupBytes(hn::BitCast(d8, v), hn::Load(d8, control)));
}

HWY_INLINE VI add_bytes(DI di, VI a, VI b) {
    const DU8 d8;
    return hn::BitCast(di, hn::Add(hn::BitCast(d8, a), hn::BitCast(d8, b)));
}

// The wrapped lattice cells c and c + 1 (mod period) from a cell in [0, period].
HWY_INLINE void cells(DF df, DI di, VF cell, VI period, VI& c0, VI& c1) {
    const hn::RebindToUnsigned<DI> du;
    auto wrap = [&](VI c) {  // c == period -> 0, as unsigned min(c, c - period)
        return hn::BitCast(di, hn::Min(hn::BitCast(du, c), hn::BitCast(du, hn::Sub(c, period))));
    };
    c0 = wrap(to_index(df, di, cell));
    c1 = wrap(hn::Add(c0, hn::Set(di, 1)));
}

// Bytes [t(X0,Y0), t(X1,Y0), t(X0,Y1), t(X1,Y1)] of t = p[p[X] + Y], per lane.
HWY_INLINE VI hash_xy(DI di, const PermRegs& t, VI x0, VI x1, VI y0, VI y1) {
    const VI px = perm_bytes(t, hn::Or(x0, hn::ShiftLeft<8>(x1)));           // [p[X0], p[X1], ., .]
    const VI pxx = shuffle(di, px, kRepeat01);                               // [p[X0], p[X1], p[X0], p[X1]]
    const VI yy = shuffle(di, hn::Or(y0, hn::ShiftLeft<16>(y1)), kPairs02);  // [Y0, Y0, Y1, Y1]
    return perm_bytes(t, add_bytes(di, pxx, yy));
}
#endif

// Perlin's gradient numbers of a cell's eight corners, h[k] for corner (k&1, k&2, k&4),
// from the wrapped cells of the three axes (floats in [0, period]).
struct Hash3 {
#if HWY_TARGET == HWY_AVX3_DL
    explicit Hash3(const PerlinLattice& lat)
        : perm(load_perm(lat.permutation())),
          px(hn::Set(DI(), lat.params().period[0])),
          py(hn::Set(DI(), lat.params().period[1])),
          pz(hn::Set(DI(), lat.params().period[2])) {}
    HWY_INLINE void operator()(DF df, DI di, VF xc, VF yc, VF zc, VI (&h)[8]) const {
        VI x0, x1, y0, y1, z0, z1;
        cells(df, di, xc, px, x0, x1);
        cells(df, di, yc, py, y0, y1);
        cells(df, di, zc, pz, z0, z1);
        const VI txy = hash_xy(di, perm, x0, x1, y0, y1);
        // Byte k of h0 / h1: the hash of xy corner k on the z0 / z1 plane.
        const VI h0 = perm_bytes(perm, add_bytes(di, txy, shuffle(di, z0, kSplat0)));
        const VI h1 = perm_bytes(perm, add_bytes(di, txy, shuffle(di, z1, kSplat0)));
        nibbles_of_bytes(di, h0, h);
        nibbles_of_bytes(di, h1, h + 4);
    }
    PermRegs perm;
    VI px, py, pz;
#else
    explicit Hash3(const PerlinLattice& lat)
        : quad(reinterpret_cast<const int32_t*>(lat.xy_quad())),
          zpair(reinterpret_cast<const int32_t*>(lat.z_pair())),
          quad_size(static_cast<uint32_t>(lat.row() * (lat.params().period[1] + 1))),
          zpair_rows(static_cast<uint32_t>(lat.params().period[2] + 1)),
          row(hn::Set(DF(), static_cast<float>(lat.row()))) {}
    HWY_INLINE void operator()(DF df, DI di, VF xc, VF yc, VF zc, VI (&h)[8]) const {
        const VI m15 = hn::Set(di, 15), m255 = hn::Set(di, 255);
        const VI q = hn::GatherIndex(di, quad, table_index(df, di, hn::MulAdd(yc, row, xc), quad_size));
        // z_pair[Z * 256 + t] holds the gradient numbers of (.., Z) and (.., Z + 1).
        const VI zrow = hn::ShiftLeft<8>(table_index(df, di, zc, zpair_rows));
        const VI p00 = hn::GatherIndex(di, zpair, hn::Or(zrow, hn::And(q, m255)));
        const VI p10 = hn::GatherIndex(di, zpair, hn::Or(zrow, hn::And(hn::ShiftRight<8>(q), m255)));
        const VI p01 = hn::GatherIndex(di, zpair, hn::Or(zrow, hn::And(hn::ShiftRight<16>(q), m255)));
        const VI p11 = hn::GatherIndex(di, zpair, hn::Or(zrow, hn::And(hn::ShiftRight<24>(q), m255)));
        h[0] = hn::And(p00, m15);
        h[1] = hn::And(p10, m15);
        h[2] = hn::And(p01, m15);
        h[3] = hn::And(p11, m15);
        h[4] = hn::ShiftRight<4>(p00);
        h[5] = hn::ShiftRight<4>(p10);
        h[6] = hn::ShiftRight<4>(p01);
        h[7] = hn::ShiftRight<4>(p11);
    }
    const int32_t* quad;
    const int32_t* zpair;
    uint32_t quad_size, zpair_rows;
    VF row;
#endif
};

// The same for the four corners of a cell's face on the lattice plane (2D bakes): h[k] for
// corner (k&1, k&2).
struct Hash2 {
#if HWY_TARGET == HWY_AVX3_DL
    explicit Hash2(const PerlinLattice& lat)
        : perm(load_perm(lat.permutation())),
          px(hn::Set(DI(), lat.params().period[0])),
          py(hn::Set(DI(), lat.params().period[1])),
          zb(hn::Set(DI(), lat.face_cell() * 0x01010101)) {}
    HWY_INLINE void operator()(DF df, DI di, VF xc, VF yc, VI (&h)[4]) const {
        VI x0, x1, y0, y1;
        cells(df, di, xc, px, x0, x1);
        cells(df, di, yc, py, y0, y1);
        nibbles_of_bytes(di, perm_bytes(perm, add_bytes(di, hash_xy(di, perm, x0, x1, y0, y1), zb)), h);
    }
    PermRegs perm;
    VI px, py;
    VI zb;  // the face plane's wrapped cell, in every byte
#else
    explicit Hash2(const PerlinLattice& lat)
        : face(reinterpret_cast<const int32_t*>(lat.face())),
          quad_size(static_cast<uint32_t>(lat.row() * (lat.params().period[1] + 1))),
          row(hn::Set(DF(), static_cast<float>(lat.row()))) {}
    HWY_INLINE void operator()(DF df, DI di, VF xc, VF yc, VI (&h)[4]) const {
        const VI m15 = hn::Set(di, 15);
        const VI q = hn::GatherIndex(di, face, table_index(df, di, hn::MulAdd(yc, row, xc), quad_size));
        // Four nibbles: the gradient numbers of corners x0y0, x1y0, x0y1, x1y1.
        h[0] = hn::And(q, m15);
        h[1] = hn::And(hn::ShiftRight<4>(q), m15);
        h[2] = hn::And(hn::ShiftRight<8>(q), m15);
        h[3] = hn::And(hn::ShiftRight<12>(q), m15);
    }
    const int32_t* face;
    uint32_t quad_size;
    VF row;
#endif
};

// ---------------------------------------------------------------------------------------
// Rows. A bake evaluates rows of samples that share y and z, and along such a row, within
// one lattice cell, noise is a function of the x fraction xf alone:
//   noise = D0 + fade(xf) (D1 - D0),   D0 = a0 xf + b0,   D1 = a1 xf + b1,
// where D0 is the y-z blend of the x0 corners' gradient dot products and D1 that of the x1
// corners' (Perlin's lerps are linear, so this is his formula regrouped). On 16-lane
// targets every sample is computed in this form: a vector of samples whose lattice y and z
// are those of a table of (a0, b0, a1, b1) for 16 consecutive cells looks its coefficients
// up in registers; any other vector computes them per lane with the very same operations,
// so a sample's bits never depend on which way it went (or on the block around it).

// 16 lanes: a gradient table or a row's coefficients fit one register.
constexpr bool kRows = kPermuteGradients;

struct Along {
    VF a0, b0, a1, b1;
};

HWY_INLINE VF along_value(DF df, const Along& k, VF xf) {
    const VF d0 = hn::MulAdd(k.a0, xf, k.b0), d1 = hn::MulAdd(k.a1, xf, k.b1);
    return hn::MulAdd(fade(df, xf), hn::Sub(d1, d0), d0);
}

// One x side of a cell: the y-z blends of its four corners' x gradients (a) and of the
// rest of their dot products (e). Side k0 = 0 is the x0 corners (k = 0, 2, 4, 6 of h), k0 = 1
// the x1 corners; the x1 side of cell X is the x0 side of cell X + 1 (the same gradient
// numbers, the same operations).
struct Side {
    VF a, e;
};

HWY_INLINE Side side_3d(DF df, const VI (&h)[8], int k0, VF y, VF z) {
    const VF one = hn::Set(df, 1.0f);
    const VF y1 = hn::Sub(y, one), z1 = hn::Sub(z, one);
    const VF v = fade(df, y), w = fade(df, z);
    const VF tx = hn::Load(df, kGX), ty = hn::Load(df, kGY), tz = hn::Load(df, kGZ);
    VF gx[4], e[4];  // corner k0 + 2j: gradient x, and the dot product with (0, y-j, z-l)
    for (int j = 0; j < 4; ++j) {
        const int k = k0 + 2 * j;
        const auto idx = hn::IndicesFromVec(df, h[k]);
        gx[j] = hn::TableLookupLanes(tx, idx);
        e[j] = hn::MulAdd(hn::TableLookupLanes(tz, idx), (k & 4) ? z1 : z,
                          hn::Mul(hn::TableLookupLanes(ty, idx), (k & 2) ? y1 : y));
    }
    auto blend = [&](const VF* q) { return lerp(w, lerp(v, q[0], q[1]), lerp(v, q[2], q[3])); };
    return {blend(gx), blend(e)};
}

// The same for a face's corners (k0 and k0 + 2 of h, z = 0).
HWY_INLINE Side side_2d(DF df, const VI (&h)[4], int k0, VF y) {
    const VF y1 = hn::Sub(y, hn::Set(df, 1.0f));
    const VF v = fade(df, y);
    const VF tx = hn::Load(df, kGX), ty = hn::Load(df, kGY);
    const auto i0 = hn::IndicesFromVec(df, h[k0]), i1 = hn::IndicesFromVec(df, h[k0 + 2]);
    return {lerp(v, hn::TableLookupLanes(tx, i0), hn::TableLookupLanes(tx, i1)),
            lerp(v, hn::Mul(hn::TableLookupLanes(ty, i0), y), hn::Mul(hn::TableLookupLanes(ty, i1), y1))};
}

// A cell's coefficients from its two sides: D1 is a1 (xf - 1) + e1.
HWY_INLINE Along along_of_sides(const Side& x0, const Side& x1) {
    return {x0.a, x0.e, x1.a, hn::Sub(x1.e, x1.a)};
}

// From the eight corners' gradient numbers and the y and z fractions.
HWY_INLINE Along along_3d(DF df, const VI (&h)[8], VF y, VF z) {
    return along_of_sides(side_3d(df, h, 0, y, z), side_3d(df, h, 1, y, z));
}

// From a face's four corners' gradient numbers and the y fraction (z = 0).
HWY_INLINE Along along_2d(DF df, const VI (&h)[4], VF y) {
    return along_of_sides(side_2d(df, h, 0, y), side_2d(df, h, 1, y));
}

// Whether every lane of v has the same bits.
HWY_INLINE bool uniform(DI di, VI bits) {
    return hn::AllTrue(di, hn::Eq(bits, hn::Set(di, hn::GetLane(bits))));
}

// The coefficients of 16 consecutive cells (floors base .. base + 15) of one row: the row's
// lattice y and z bits (every lane the same) and the table.
struct RowTable {
    VI ykey, zkey;
    VF base;
    Along k;
    bool valid = false;
};

// A 16-cell table is rebuilt for a vector whose samples span fewer than this many cells
// (vectors spanning more take point tables: at 5 cells they measured no faster).
constexpr float kRowSpan = 8.0f;

// Does the table hold the coefficients of every lane (lattice y, z bits, x floors fl)?
HWY_INLINE bool row_covers(DF df, const RowTable& t, VI yb, VI zb, VF fl) {
    if (!t.valid) return false;
    const auto same = hn::And(hn::Eq(yb, t.ykey), hn::Eq(zb, t.zkey));
    const auto inside = hn::And(hn::Ge(fl, t.base), hn::Lt(fl, hn::Add(t.base, hn::Set(df, 16.0f))));
    return hn::AllTrue(df, hn::And(hn::RebindMask(df, same), inside));  // NaN is never inside
}

// The samples' coefficients from the table (row_covers is true).
HWY_INLINE Along row_lookup(DF df, DI di, const RowTable& t, VF fl) {
    const auto idx = hn::IndicesFromVec(df, to_index(df, di, hn::Sub(fl, t.base)));
    return {hn::TableLookupLanes(t.k.a0, idx), hn::TableLookupLanes(t.k.b0, idx),
            hn::TableLookupLanes(t.k.a1, idx), hn::TableLookupLanes(t.k.b1, idx)};
}

// A row kernel's N points at i: their lattice coordinates (lz 0 without zs), x's cell and
// fraction, and y's and z's bits (a row is uniform in them).
struct RowPoints {
    VF lx, ly, lz, fl, xf;
    VI yb, zb;
};

template <bool kHasZ>
HWY_INLINE RowPoints row_points(DF df, DI di, const Consts& c, const float* HWY_RESTRICT xs,
                                const float* HWY_RESTRICT ys, const float* HWY_RESTRICT zs, size_t i) {
    RowPoints r;
    r.lx = hn::MulAdd(hn::LoadU(df, xs + i), c.fx, c.ox);
    r.ly = hn::MulAdd(hn::LoadU(df, ys + i), c.fy, c.oy);
    r.lz = hn::Zero(df);
    if constexpr (kHasZ) r.lz = hn::MulAdd(hn::LoadU(df, zs + i), c.fz, c.oz);
    r.fl = hn::Floor(r.lx);
    r.xf = hn::Sub(r.lx, r.fl);
    r.yb = hn::BitCast(di, r.ly);
    r.zb = hn::BitCast(di, r.lz);
    return r;
}

// ---------------------------------------------------------------------------------------
// Rows at high frequencies. A register table is rebuilt only for a vector spanning a few
// of its cells (kRowSpan, kLaneRowSpan: a rebuild costs about one per-lane evaluation), so
// vectors spanning more go without one. For those a row keeps its lattice points' terms in memory: the terms
// of each lattice x point of the row (the x0 side of the cell that starts there, which is the x1 side of the
// cell before it) are computed once, a vector of consecutive points at a time with the per-lane path's
// operations, and a vector of samples loads the window of points from its first cell (and from the next
// point, for the x1 sides) and picks its lanes' cells by a lane permute. A point is computed once per row,
// whatever the frequency, instead of both sides of a cell for every vector that has a sample in it.

// Floors within this many cells of 0 only: there fl + 1 is exact and the next point's
// wrapped cell is the next cell of fl's (the x1 corner the per-lane hash takes).
constexpr float kPointRange = 2097152.0f;

template <int kTerms>
struct PointTable {
    static constexpr size_t kCapacity = 4096 / kTerms;  // points from `lo`
    static constexpr size_t kStride = kCapacity + 2 * hn::MaxLanes(DF());
    // Per term, the points lo, lo + 1, ..., lo + filled - 1.
    alignas(64) float terms[kTerms][kStride];
    int32_t ykey = 0, zkey = 0;  // the row's lattice y and z bits
    float lo = 0.0f;             // the floor of the first point
    size_t filled = 0;
    VF v, w;  // fades of the row's y and z fractions (4- and 8-lane targets)
    bool valid = false;
};

// How a vector that the current register table does not cover goes.
enum class Way {
    kPerLane,
    kNarrow,  // one row, spanning fewer than `span` cells from its first lane's
    kPoints,  // one row, spanning fewer cells than there are lanes from its first lane's
};

// lo: the first lane's floor (the vector's lowest, unless kPerLane).
HWY_INLINE Way way_of(DF df, DI di, const RowPoints& r, float span, float& lo) {
    if (!uniform(di, r.yb) || !uniform(di, r.zb)) return Way::kPerLane;
    lo = hn::GetLane(r.fl);
    const VF base = hn::Set(df, lo);
    const VF end = hn::Add(base, hn::Set(df, static_cast<float>(hn::Lanes(df))));
    if (!hn::AllTrue(df, hn::And(hn::Ge(r.fl, base), hn::Lt(r.fl, end)))) return Way::kPerLane;  // NaN too
    if (hn::AllTrue(df, hn::Lt(r.fl, hn::Add(base, hn::Set(df, span))))) return Way::kNarrow;
    return Way::kPoints;
}

// Does the table already hold the points of a vector of one row (kNarrow or kPoints,
// lowest floor lo)? off: the offset of its first cell's point.
template <int kTerms>
HWY_INLINE bool point_ready(const PointTable<kTerms>& t, const RowPoints& r, float lo, size_t& off) {
    if (!t.valid || !(lo >= t.lo) || hn::GetLane(r.yb) != t.ykey || hn::GetLane(r.zb) != t.zkey) return false;
    off = static_cast<size_t>(lo - t.lo);
    return off + hn::Lanes(DF()) + 1 <= t.filled;
}

// For a vector of Way::kPoints (lowest floor lo, within kPointRange), makes sure the table holds the points
// of its cells and of the cells after them, and gives the offset of the first cell's point and every lane's
// cell from it. build(x cells, lattice y, lattice z, terms) computes a vector of consecutive points' terms;
// first(lattice y, lattice z, table) sets up a new row; goes_on() says whether the next vector is likely of
// the same row.
template <int kTerms, class Build, class First, class GoesOn>
HWY_INLINE void point_window(DF df, DI di, PointTable<kTerms>& t, const RowPoints& r, const Consts& c,
                             float lo, const Build& build, const First& first, const GoesOn& goes_on,
                             size_t& off, VI& idx) {
    const size_t N = hn::Lanes(df);
    const int32_t yk = hn::GetLane(r.yb), zk = hn::GetLane(r.zb);
    // The lanes' floors are below lo + N: the vector loads the points lo .. lo + N. Where
    // the row goes on, the table runs a vector of points further, so that the next vector's
    // loads do not wait for the stores of points just computed (stores to loads that
    // straddle them cannot forward).
    const size_t window = N + 1, ahead = 2 * N + 1;
    if (!t.valid || yk != t.ykey || zk != t.zkey || lo < t.lo || lo - t.lo > static_cast<float>(t.filled) ||
        lo - t.lo + static_cast<float>(ahead) > static_cast<float>(PointTable<kTerms>::kCapacity)) {
        t.ykey = yk;
        t.zkey = zk;
        t.lo = lo;
        t.filled = 0;
        t.valid = true;
        first(r.ly, r.lz, t);
    }
    off = static_cast<size_t>(lo - t.lo);
    if (t.filled < off + window || (t.filled < off + ahead && goes_on())) {
        const size_t need = off + (goes_on() ? ahead : window);
        while (t.filled < need) {
            const VF floors = hn::Add(hn::Set(df, t.lo + static_cast<float>(t.filled)), hn::Iota(df, 0.0f));
            VF out[kTerms];
            build(wrap_cell(df, floors, c.px, c.ipx), r.ly, r.lz, out);
            for (int k = 0; k < kTerms; ++k) hn::Store(out[k], df, t.terms[k] + t.filled);
            t.filled += N;
        }
    }
    idx = to_index(df, di, hn::Sub(r.fl, hn::Set(df, lo)));
}

// Whether the vector after the one at i starts with the same y and z (without zs: y).
template <bool kHasZ>
HWY_INLINE bool next_in_row(const float* HWY_RESTRICT ys, const float* HWY_RESTRICT zs, size_t i, size_t N,
                            size_t n) {
    if (i + N >= n) return false;
    if (std::bit_cast<uint32_t>(ys[i + N]) != std::bit_cast<uint32_t>(ys[i])) return false;
    if constexpr (kHasZ) return std::bit_cast<uint32_t>(zs[i + N]) == std::bit_cast<uint32_t>(zs[i]);
    return true;
}

// The row path's loop (16-lane targets), shared by the 3D and the planar 2D kernel.
// coefs(x cells, lattice y, lattice z) gives the per-lane coefficients, side(x cells,
// lattice y, lattice z) the x0 sides of those cells; without zs every lattice z is 0.
template <bool kHasZ, class Coefs, class SideOf>
HWY_INLINE void row_kernel(DF df, DI di, const Consts& c, const float* HWY_RESTRICT xs,
                           const float* HWY_RESTRICT ys, const float* HWY_RESTRICT zs, size_t n,
                           float* HWY_RESTRICT out, const Coefs& coefs, const SideOf& side) {
    const size_t N = hn::Lanes(df);
    RowTable t;
    t.ykey = t.zkey = hn::Zero(di);
    t.base = hn::Zero(df);
    t.k = {t.base, t.base, t.base, t.base};
    PointTable<2> points;  // the x0 sides' a and e
    const auto build = [&](VF xcell, VF ly, VF lz, VF(&o)[2]) HWY_ATTR {
        const Side s = side(xcell, ly, lz);
        o[0] = s.a;
        o[1] = s.e;
    };
    const auto first = [](VF, VF, PointTable<2>&) HWY_ATTR {};
    for (size_t i = 0; i < n; i += N) {
        const RowPoints r = row_points<kHasZ>(df, di, c, xs, ys, zs, i);
        const VF ly = r.ly, lz = r.lz, fl = r.fl, xf = r.xf;
        const VI yb = r.yb, zb = r.zb;
        Along k;
        if (row_covers(df, t, yb, zb, fl)) {
            k = row_lookup(df, di, t, fl);
        } else {
            float lo;
            size_t off;
            VI cell;
            const Way way = way_of(df, di, r, kRowSpan, lo);
            const auto from_points = [&] {
                const auto idx = hn::IndicesFromVec(df, cell);
                const float* pa = points.terms[0] + off;
                const float* pe = points.terms[1] + off;
                const Side x0 = {hn::TableLookupLanes(hn::LoadU(df, pa), idx),
                                 hn::TableLookupLanes(hn::LoadU(df, pe), idx)};
                const Side x1 = {hn::TableLookupLanes(hn::LoadU(df, pa + 1), idx),
                                 hn::TableLookupLanes(hn::LoadU(df, pe + 1), idx)};
                return along_of_sides(x0, x1);
            };
            if (way != Way::kPerLane && point_ready(points, r, lo, off)) {
                cell = to_index(df, di, hn::Sub(fl, hn::Set(df, lo)));
                k = from_points();
            } else if (way == Way::kNarrow) {
                const VF base = hn::Set(df, lo);
                t = {yb, zb, base,
                     coefs(wrap_cell(df, hn::Add(base, hn::Iota(df, 0.0f)), c.px, c.ipx), ly, lz), true};
                k = row_lookup(df, di, t, fl);
            } else if (way == Way::kPoints && lo >= -kPointRange && lo <= kPointRange) {
                point_window(
                    df, di, points, r, c, lo, build, first,
                    [&] { return next_in_row<kHasZ>(ys, zs, i, N, n); }, off, cell);
                k = from_points();
            } else {
                k = coefs(wrap_cell(df, fl, c.px, c.ipx), ly, lz);
            }
        }
        hn::StoreU(along_value(df, k, xf), df, out + i);
    }
}

// ---------------------------------------------------------------------------------------
// Rows on targets with 4 or 8 lanes (AVX2, SSE4, SSSE3). There the per-lane path is
// Perlin's formula as it stands (gradients by selects, lerps in x, y and z), and a row must
// give its bits. Along a row, within one cell, corner k's gradient dot product is
// g_k x_k + c_k with x_k = xf - (k & 1): g_k is +-1 where the gradient uses x (as grad()'s
// u or v) and c_k the rest of grad()'s sum, computed as grad() computes it. g_k x_k is
// exact, so MulAdd(g_k, x_k, c_k) rounds the very sum grad() rounds (with or without a
// fused multiply-add). Where the gradient has no x, g_k is a signed zero chosen so that the
// product is -0 (-0 for the x0 corners, where x_k = xf >= +0; +0 for the x1 corners, where
// x_k = xf - 1 < 0), and -0 + c = c for every c, signed zeros included. xf - 1 < 0 needs
// xf < 1, which rounding breaks for x just below an integer: such vectors go per lane.
// A table holds g and c of every corner for as many consecutive cells as a vector has
// lanes (one register each, looked up by a lane permute); the y and z fades are the row's.

constexpr bool kLaneRows = !kRows && hn::MaxLanes(DF()) >= 4;
// A table is rebuilt for a vector whose samples span fewer than 2 cells, so that it serves
// several vectors: a table serving one vector costs more than the per-lane path, and from
// 2 cells on (the 5th fBm octave at 0.02) a point table costs less (measured on AVX2 with
// a throwaway loop at each octave's frequency, against 4 cells).
constexpr float kLaneRowSpan = 2.0f;

template <int kCorners>
struct LaneRowTable {
    VI ykey, zkey;
    VF base;
    VF g[kCorners], c[kCorners];
    VF v, w;  // the fades of the row's y and z fractions
    bool valid = false;
};

// g and c of a corner with gradient number h, y and z offsets y and z (the fraction, or the
// fraction - 1), on the x0 side (odd false) or the x1 side.
HWY_INLINE void corner_terms(DF df, DI di, VI h, VF y, VF z, bool odd, VF& g, VF& c) {
    // As grad(): u = h<8 ? x : y; v = h<4 ? y : (h==12||h==14 ? x : z); signs su, sv.
    const auto x_is_u = hn::RebindMask(df, hn::Lt(h, hn::Set(di, 8)));
    const auto x_is_v = hn::RebindMask(df, hn::Eq(hn::And(h, hn::Set(di, 13)), hn::Set(di, 12)));
    const auto h_lt4 = hn::RebindMask(df, hn::Lt(h, hn::Set(di, 4)));
    const VF su = hn::BitCast(df, hn::ShiftLeft<31>(hn::And(h, hn::Set(di, 1))));
    const VF sv = hn::BitCast(df, hn::ShiftLeft<30>(hn::And(h, hn::Set(di, 2))));
    const VF one = hn::Set(df, 1.0f);
    const VF yu = hn::Xor(y, su);
    const VF no_x = odd ? hn::Zero(df) : hn::Set(df, -0.0f);
    g = hn::IfThenElse(x_is_u, hn::Xor(one, su), hn::IfThenElse(x_is_v, hn::Xor(one, sv), no_x));
    c = hn::IfThenElse(x_is_u, hn::Xor(hn::IfThenElse(h_lt4, y, z), sv),
                       hn::IfThenElse(x_is_v, yu, hn::Add(yu, hn::Xor(z, sv))));
}

// A table's terms from the cells' gradient numbers (h[k] for corner (k&1, k&2, k&4)) and
// the row's y and z fractions.
template <int kCorners>
HWY_INLINE void lane_row_terms(DF df, DI di, const VI (&h)[kCorners], VF y, VF z, LaneRowTable<kCorners>& t) {
    const VF one = hn::Set(df, 1.0f);
    const VF y1 = hn::Sub(y, one), z1 = hn::Sub(z, one);
    for (int k = 0; k < kCorners; ++k)
        corner_terms(df, di, h[k], (k & 2) ? y1 : y, (k & 4) ? z1 : z, (k & 1) != 0, t.g[k], t.c[k]);
    t.v = fade(df, y);
    t.w = fade(df, z);
}

// The x0 corners' g and c (o[2j], o[2j + 1] for corner k = 2j), as lane_row_terms computes
// them.
template <int kCorners>
HWY_INLINE void x0_corner_terms(DF df, DI di, const VI (&h)[kCorners], VF y, VF z, VF (&o)[kCorners]) {
    const VF one = hn::Set(df, 1.0f);
    const VF y1 = hn::Sub(y, one), z1 = hn::Sub(z, one);
    for (int k = 0; k < kCorners; k += 2)
        corner_terms(df, di, h[k], (k & 2) ? y1 : y, (k & 4) ? z1 : z, false, o[k], o[k + 1]);
}

// Does the table hold every lane's cell, and is every x fraction below 1?
template <int kCorners>
HWY_INLINE bool lane_row_covers(DF df, const LaneRowTable<kCorners>& t, VI yb, VI zb, VF fl, VF xf) {
    if (!t.valid) return false;
    const auto same = hn::And(hn::Eq(yb, t.ykey), hn::Eq(zb, t.zkey));
    const VF end = hn::Add(t.base, hn::Set(df, static_cast<float>(hn::Lanes(df))));
    const auto inside = hn::And(hn::And(hn::Ge(fl, t.base), hn::Lt(fl, end)), hn::Lt(xf, hn::Set(df, 1.0f)));
    return hn::AllTrue(df, hn::And(hn::RebindMask(df, same), inside));  // NaN is never inside
}

// Perlin's lerps of a row's corner terms d (x0 and x1 of each yz corner) by the x fade u and
// the row's y and z fades v and w (w unused in 2D).
template <int kCorners>
HWY_INLINE VF blend_corners(VF u, VF v, VF w, const VF* d) {
    if constexpr (kCorners == 4) {
        (void)w;
        return lerp(v, lerp(u, d[0], d[1]), lerp(u, d[2], d[3]));
    } else {
        const VF a0 = lerp(u, d[0], d[1]), b0 = lerp(u, d[2], d[3]);
        const VF a1 = lerp(u, d[4], d[5]), b1 = lerp(u, d[6], d[7]);
        return lerp(w, lerp(v, a0, b0), lerp(v, a1, b1));
    }
}

// Perlin's blend of the samples' corners, from the table (lane_row_covers is true).
template <int kCorners>
HWY_INLINE VF lane_row_value(DF df, DI di, const LaneRowTable<kCorners>& t, VF fl, VF xf) {
    const auto idx = hn::IndicesFromVec(df, to_index(df, di, hn::Sub(fl, t.base)));
    const VF x1 = hn::Sub(xf, hn::Set(df, 1.0f));
    const VF u = fade(df, xf);
    VF d[kCorners];
    for (int k = 0; k < kCorners; ++k)
        d[k] = hn::MulAdd(hn::TableLookupLanes(t.g[k], idx), (k & 1) ? x1 : xf,
                          hn::TableLookupLanes(t.c[k], idx));
    return blend_corners<kCorners>(u, t.v, t.w, d);
}

// Perlin's blend of the samples' corners from a point table (point_window is true): the x0
// corners' terms at the lanes' cells, the x1 corners' at the next points (where a gradient
// without x has g = -0, which + 0 makes the x1 side's +0).
template <int kCorners>
HWY_INLINE VF point_row_value(DF df, const PointTable<kCorners>& t, size_t off, VI cell, VF xf) {
    const auto idx = hn::IndicesFromVec(df, cell);
    const VF x1 = hn::Sub(xf, hn::Set(df, 1.0f));
    const VF u = fade(df, xf);
    VF d[kCorners];
    for (int k = 0; k < kCorners; ++k) {
        const size_t at = off + static_cast<size_t>(k & 1);
        const int j = k & ~1;  // terms 2j' and 2j' + 1 of yz corner j' = k / 2
        VF g = hn::TableLookupLanes(hn::LoadU(df, t.terms[j] + at), idx);
        if (k & 1) g = hn::Add(g, hn::Zero(df));
        d[k] =
            hn::MulAdd(g, (k & 1) ? x1 : xf, hn::TableLookupLanes(hn::LoadU(df, t.terms[j + 1] + at), idx));
    }
    return blend_corners<kCorners>(u, t.v, t.w, d);
}

// The point path's loop on 4- and 8-lane targets (kHasZ: 3D, else the planar 2D kernel),
// from the vector at i (which it takes) while the vectors are rows that a point table
// serves; returns where it stopped. Out of line, with its own table (see register_run).
template <bool kHasZ, class Hash>
HWY_NOINLINE size_t point_run(const Consts& c, const Hash& hash, const float* HWY_RESTRICT xs,
                              const float* HWY_RESTRICT ys, const float* HWY_RESTRICT zs, size_t i, size_t n,
                              float* HWY_RESTRICT out) {
    constexpr int kCorners = kHasZ ? 8 : 4;
    const DF df;
    const DI di;
    const size_t N = hn::Lanes(df);
    // The x0 corners' g and c at a vector of points (x cells) of the row (ly, lz).
    const auto points = [&](VF xcell, VF ly, VF lz, VF(&o)[kCorners]) HWY_ATTR {
        const Axis ay = split_axis(df, ly, c.py, c.ipy);
        VI h[kCorners];
        if constexpr (kHasZ) {
            const Axis az = split_axis(df, lz, c.pz, c.ipz);
            hash(df, di, xcell, ay.cell, az.cell, h);
            x0_corner_terms(df, di, h, ay.frac, az.frac, o);
        } else {
            hash(df, di, xcell, ay.cell, h);
            x0_corner_terms(df, di, h, ay.frac, hn::Zero(df), o);
        }
    };
    PointTable<kCorners> pt;
    pt.v = pt.w = hn::Zero(df);
    const auto first = [&](VF ly, VF lz, PointTable<kCorners>& p) HWY_ATTR {
        p.v = fade(df, split_axis(df, ly, c.py, c.ipy).frac);
        p.w = kHasZ ? fade(df, split_axis(df, lz, c.pz, c.ipz).frac) : hn::Zero(df);
    };
    const size_t start = i;
    for (; i < n; i += N) {
        const RowPoints r = row_points<kHasZ>(df, di, c, xs, ys, zs, i);
        float lo = 0.0f;
        const Way way = way_of(df, di, r, kLaneRowSpan, lo);
        if (way == Way::kPerLane || !(lo >= -kPointRange && lo <= kPointRange) ||
            !hn::AllTrue(df, hn::Lt(r.xf, hn::Set(df, 1.0f))))
            return i;
        size_t off;
        VI cell;
        if (point_ready(pt, r, lo, off)) {
            cell = to_index(df, di, hn::Sub(r.fl, hn::Set(df, lo)));
        } else if (way == Way::kNarrow && i > start) {
            return i;  // a register table serves it (and the next ones) for less
        } else {
            point_window(
                df, di, pt, r, c, lo, points, first, [&] { return next_in_row<kHasZ>(ys, zs, i, N, n); }, off,
                cell);
        }
        hn::StoreU(point_row_value(df, pt, off, cell, r.xf), df, out + i);
    }
    return i;
}

// The register tables' loop on 4- and 8-lane targets (kHasZ: 3D, else the planar 2D
// kernel), from the vector at i with the table t, until a vector for the point path (or
// the end); returns where it stopped. Out of line and without calls inside, as point_run,
// so that neither loop's registers depend on the other's (a call in a loop clobbers every
// vector register: single octaves, all register tables, were 4-8% slower on AVX2 and SSE4
// with the point path inline, or called from inside this loop).
template <bool kHasZ, class Hash>
HWY_NOINLINE size_t register_run(const Consts& c, const Hash& hash, const float* HWY_RESTRICT xs,
                                 const float* HWY_RESTRICT ys, const float* HWY_RESTRICT zs, size_t i,
                                 size_t n, float* HWY_RESTRICT out, LaneRowTable<kHasZ ? 8 : 4>& table) {
    const DF df;
    const DI di;
    const size_t N = hn::Lanes(df);
    // A table's terms at x cells of the row (ly, lz).
    const auto build = [&](VF xcell, VF ly, VF lz, LaneRowTable<kHasZ ? 8 : 4>& t) HWY_ATTR {
        const Axis ay = split_axis(df, ly, c.py, c.ipy);
        if constexpr (kHasZ) {
            const Axis az = split_axis(df, lz, c.pz, c.ipz);
            VI h[8];
            hash(df, di, xcell, ay.cell, az.cell, h);
            lane_row_terms(df, di, h, ay.frac, az.frac, t);
        } else {
            VI h[4];
            hash(df, di, xcell, ay.cell, h);
            lane_row_terms(df, di, h, ay.frac, hn::Zero(df), t);
        }
    };
    // Perlin's formula per lane, from the lattice coordinates.
    const auto per_lane = [&](VF lx, VF ly, VF lz) HWY_ATTR {
        const Axis ax = split_axis(df, lx, c.px, c.ipx), ay = split_axis(df, ly, c.py, c.ipy);
        if constexpr (kHasZ) {
            const Axis az = split_axis(df, lz, c.pz, c.ipz);
            VI h[8];
            hash(df, di, ax.cell, ay.cell, az.cell, h);
            return cell_blend(df, di, h, ax.frac, ay.frac, az.frac);
        } else {
            VI h[4];
            hash(df, di, ax.cell, ay.cell, h);
            return face_blend(df, di, h[0], h[1], h[2], h[3], ax.frac, ay.frac);
        }
    };
    LaneRowTable<kHasZ ? 8 : 4> t = table;
    for (; i < n; i += N) {
        const RowPoints r = row_points<kHasZ>(df, di, c, xs, ys, zs, i);
        const VF lx = r.lx, ly = r.ly, lz = r.lz, fl = r.fl, xf = r.xf;
        const VI yb = r.yb, zb = r.zb;
        if (!lane_row_covers(df, t, yb, zb, fl, xf)) {
            float lo = 0.0f;
            const Way way = way_of(df, di, r, kLaneRowSpan, lo);
            if (way == Way::kNarrow) {
                t.ykey = yb;
                t.zkey = zb;
                t.base = hn::Set(df, lo);
                build(wrap_cell(df, hn::Add(t.base, hn::Iota(df, 0.0f)), c.px, c.ipx), ly, lz, t);
                t.valid = true;
            }
            if (!lane_row_covers(df, t, yb, zb, fl, xf)) {
                if (way == Way::kPoints && lo >= -kPointRange && lo <= kPointRange &&
                    hn::AllTrue(df, hn::Lt(xf, hn::Set(df, 1.0f))))
                    break;
                hn::StoreU(per_lane(lx, ly, lz), df, out + i);
                continue;
            }
        }
        hn::StoreU(lane_row_value(df, di, t, fl, xf), df, out + i);
    }
    table = t;
    return i;
}

// The row path on 4- and 8-lane targets: register tables, and point tables for the vectors
// that span kLaneRowSpan cells or more (and the vectors after them while they can).
template <bool kHasZ, class Hash>
HWY_INLINE void lane_row_kernel(const Consts& c, const Hash& hash, const float* HWY_RESTRICT xs,
                                const float* HWY_RESTRICT ys, const float* HWY_RESTRICT zs, size_t n,
                                float* HWY_RESTRICT out) {
    const DF df;
    const DI di;
    LaneRowTable<kHasZ ? 8 : 4> t;
    t.ykey = t.zkey = hn::Zero(di);
    t.base = t.v = t.w = hn::Zero(df);
    for (auto& g : t.g) g = t.base;
    for (auto& k : t.c) k = t.base;
    for (size_t i = 0; i < n;) {
        i = register_run<kHasZ>(c, hash, xs, ys, zs, i, n, out, t);
        if (i < n) i = point_run<kHasZ>(c, hash, xs, ys, zs, i, n, out);
    }
}

void Perlin3(const PerlinLattice& lat, const float* HWY_RESTRICT xs, const float* HWY_RESTRICT ys,
             const float* HWY_RESTRICT zs, size_t n, float* HWY_RESTRICT out, float scale) {
    const DF df;
    const DI di;
    const size_t N = hn::Lanes(df);
    const Consts c = make_consts(df, lat, scale);
    const Hash3 hash(lat);
    if constexpr (kRows) {
        row_kernel<true>(
            df, di, c, xs, ys, zs, n, out,
            [&](VF xcell, VF ly, VF lz) HWY_ATTR {
                const Axis ay = split_axis(df, ly, c.py, c.ipy), az = split_axis(df, lz, c.pz, c.ipz);
                VI h[8];
                hash(df, di, xcell, ay.cell, az.cell, h);
                return along_3d(df, h, ay.frac, az.frac);
            },
            [&](VF xcell, VF ly, VF lz) HWY_ATTR {
                const Axis ay = split_axis(df, ly, c.py, c.ipy), az = split_axis(df, lz, c.pz, c.ipz);
                VI h[8];
                hash(df, di, xcell, ay.cell, az.cell, h);
                return side_3d(df, h, 0, ay.frac, az.frac);
            });
        return;
    }
    // Perlin's formula per lane, from the lattice coordinates.
    const auto per_lane = [&](VF lx, VF ly, VF lz) HWY_ATTR {
        const Axis ax = split_axis(df, lx, c.px, c.ipx), ay = split_axis(df, ly, c.py, c.ipy),
                   az = split_axis(df, lz, c.pz, c.ipz);
        VI h[8];
        hash(df, di, ax.cell, ay.cell, az.cell, h);
        return cell_blend(df, di, h, ax.frac, ay.frac, az.frac);
    };
    if constexpr (kLaneRows) {
        lane_row_kernel<true>(c, hash, xs, ys, zs, n, out);
    } else {
        for (size_t i = 0; i < n; i += N)
            hn::StoreU(per_lane(hn::MulAdd(hn::LoadU(df, xs + i), c.fx, c.ox),
                                hn::MulAdd(hn::LoadU(df, ys + i), c.fy, c.oy),
                                hn::MulAdd(hn::LoadU(df, zs + i), c.fz, c.oz)),
                       df, out + i);
    }
}

void Perlin2(const PerlinLattice& lat, const float* HWY_RESTRICT xs, const float* HWY_RESTRICT ys, size_t n,
             float* HWY_RESTRICT out, float scale) {
    const DF df;
    const DI di;
    const size_t N = hn::Lanes(df);
    const Consts c = make_consts(df, lat, scale);
    const Hash2 hash(lat);
    if constexpr (kRows) {
        row_kernel<false>(
            df, di, c, xs, ys, nullptr, n, out,
            [&](VF xcell, VF ly, VF) HWY_ATTR {
                const Axis ay = split_axis(df, ly, c.py, c.ipy);
                VI h[4];
                hash(df, di, xcell, ay.cell, h);
                return along_2d(df, h, ay.frac);
            },
            [&](VF xcell, VF ly, VF) HWY_ATTR {
                const Axis ay = split_axis(df, ly, c.py, c.ipy);
                VI h[4];
                hash(df, di, xcell, ay.cell, h);
                return side_2d(df, h, 0, ay.frac);
            });
        return;
    }
    const auto per_lane = [&](VF lx, VF ly, VF) HWY_ATTR {
        const Axis ax = split_axis(df, lx, c.px, c.ipx), ay = split_axis(df, ly, c.py, c.ipy);
        VI h[4];
        hash(df, di, ax.cell, ay.cell, h);
        return face_blend(df, di, h[0], h[1], h[2], h[3], ax.frac, ay.frac);
    };
    if constexpr (kLaneRows) {
        lane_row_kernel<false>(c, hash, xs, ys, nullptr, n, out);
    } else {
        for (size_t i = 0; i < n; i += N)
            hn::StoreU(per_lane(hn::MulAdd(hn::LoadU(df, xs + i), c.fx, c.ox),
                                hn::MulAdd(hn::LoadU(df, ys + i), c.fy, c.oy), hn::Zero(df)),
                       df, out + i);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace texgraph::noise
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texgraph::noise {

HWY_EXPORT(Perlin3);
HWY_EXPORT(Perlin2);

void perlin_block(const PerlinLattice& lattice, const float* x, const float* y, const float* z, size_t n,
                  float* out, float scale) {
    HWY_DYNAMIC_DISPATCH(Perlin3)(lattice, x, y, z, n, out, scale);
}

void perlin_block_planar(const PerlinLattice& lattice, const float* x, const float* y, float z_value,
                         size_t n, float* out, float scale) {
    if (lattice.planar_fast_path(scale * z_value)) {
        HWY_DYNAMIC_DISPATCH(Perlin2)(lattice, x, y, n, out, scale);
        return;
    }
    // Off the lattice plane both z faces contribute: broadcast z in chunks (long ones, so
    // that rows stay whole for the row path).
    constexpr size_t kChunk = 1024;
    alignas(64) float zbuf[kChunk];
    std::fill_n(zbuf, kChunk, z_value);
    for (size_t i = 0; i < n; i += kChunk) {
        const size_t m = n - i < kChunk ? n - i : kChunk;
        HWY_DYNAMIC_DISPATCH(Perlin3)(lattice, x + i, y + i, zbuf, m, out + i, scale);
    }
}

}  // namespace texgraph::noise
#endif  // HWY_ONCE
