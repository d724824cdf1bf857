// Block kernels of improved noise, compiled once per instruction set by Google Highway and
// dispatched at run time. The scalar (EMU128) build of this same code is the portable path;
// noise/perlin.cpp holds the double-precision reference the tests compare against.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "noise/perlin_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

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

HWY_INLINE Axis split_axis(DF df, VF x, VF period, VF inv_period_down) {
    const VF fl = hn::Floor(x);
    VF cell = hn::NegMulAdd(hn::Floor(hn::Mul(fl, inv_period_down)), period, fl);
    cell = hn::Min(hn::Max(cell, hn::Zero(df)), period);
    return {cell, hn::Sub(x, fl)};
}

// A non-negative integer below 2^23 held in a float, as int32: adding 2^23 puts it in the
// mantissa bits. (Cheaper than ConvertTo, which handles out-of-range values.)
HWY_INLINE VI to_index(DF df, DI di, VF v) {
    const VF magic = hn::Set(df, 8388608.0f);
    return hn::Sub(hn::BitCast(di, hn::Add(v, magic)), hn::BitCast(di, magic));
}

HWY_INLINE VF fade(DF df, VF t) {
    // t^3 (t (6t - 15) + 10)
    const VF inner = hn::MulAdd(t, hn::MulAdd(t, hn::Set(df, 6.0f), hn::Set(df, -15.0f)),
                                hn::Set(df, 10.0f));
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

void Perlin3(const PerlinLattice& lat, const float* HWY_RESTRICT xs,
             const float* HWY_RESTRICT ys, const float* HWY_RESTRICT zs, size_t n,
             float* HWY_RESTRICT out, float scale) {
    const DF df;
    const DI di;
    const size_t N = hn::Lanes(df);
    const Consts c = make_consts(df, lat, scale);
    const auto* quad = reinterpret_cast<const int32_t*>(lat.xy_quad());
    const auto* zpair = reinterpret_cast<const int32_t*>(lat.z_pair());
    const VI m255 = hn::Set(di, 255), m15 = hn::Set(di, 15);
    const VF one = hn::Set(df, 1.0f);
    for (size_t i = 0; i < n; i += N) {
        const Axis ax = split_axis(df, hn::MulAdd(hn::LoadU(df, xs + i), c.fx, c.ox), c.px, c.ipx);
        const Axis ay = split_axis(df, hn::MulAdd(hn::LoadU(df, ys + i), c.fy, c.oy), c.py, c.ipy);
        const Axis az = split_axis(df, hn::MulAdd(hn::LoadU(df, zs + i), c.fz, c.oz), c.pz, c.ipz);
        const VI q = hn::GatherIndex(di, quad, to_index(df, di, hn::MulAdd(ay.cell, c.row, ax.cell)));
        // z_pair[Z * 256 + t] holds the gradient numbers of (.., Z) and (.., Z + 1).
        const VI zrow = hn::ShiftLeft<8>(to_index(df, di, az.cell));
        const VI p00 = hn::GatherIndex(di, zpair, hn::Or(zrow, hn::And(q, m255)));
        const VI p10 = hn::GatherIndex(di, zpair, hn::Or(zrow, hn::And(hn::ShiftRight<8>(q), m255)));
        const VI p01 = hn::GatherIndex(di, zpair, hn::Or(zrow, hn::And(hn::ShiftRight<16>(q), m255)));
        const VI p11 = hn::GatherIndex(di, zpair, hn::Or(zrow, hn::And(hn::ShiftRight<24>(q), m255)));
        const VF x = ax.frac, y = ay.frac, z = az.frac;
        const VF x1 = hn::Sub(x, one), y1 = hn::Sub(y, one), z1 = hn::Sub(z, one);
        const VF u = fade(df, x), v = fade(df, y), w = fade(df, z);
        const VF a0 = lerp(u, grad(df, di, hn::And(p00, m15), x, y, z),
                           grad(df, di, hn::And(p10, m15), x1, y, z));
        const VF b0 = lerp(u, grad(df, di, hn::And(p01, m15), x, y1, z),
                           grad(df, di, hn::And(p11, m15), x1, y1, z));
        const VF a1 = lerp(u, grad(df, di, hn::ShiftRight<4>(p00), x, y, z1),
                           grad(df, di, hn::ShiftRight<4>(p10), x1, y, z1));
        const VF b1 = lerp(u, grad(df, di, hn::ShiftRight<4>(p01), x, y1, z1),
                           grad(df, di, hn::ShiftRight<4>(p11), x1, y1, z1));
        hn::StoreU(lerp(w, lerp(v, a0, b0), lerp(v, a1, b1)), df, out + i);
    }
}

void Perlin2(const PerlinLattice& lat, const float* HWY_RESTRICT xs,
             const float* HWY_RESTRICT ys, size_t n, float* HWY_RESTRICT out, float scale) {
    const DF df;
    const DI di;
    const size_t N = hn::Lanes(df);
    const Consts c = make_consts(df, lat, scale);
    const auto* face = reinterpret_cast<const int32_t*>(lat.face());
    const VI m15 = hn::Set(di, 15);
    const VF one = hn::Set(df, 1.0f);
    for (size_t i = 0; i < n; i += N) {
        const Axis ax = split_axis(df, hn::MulAdd(hn::LoadU(df, xs + i), c.fx, c.ox), c.px, c.ipx);
        const Axis ay = split_axis(df, hn::MulAdd(hn::LoadU(df, ys + i), c.fy, c.oy), c.py, c.ipy);
        const VI q = hn::GatherIndex(di, face, to_index(df, di, hn::MulAdd(ay.cell, c.row, ax.cell)));
        const VF x = ax.frac, y = ay.frac;
        const VF x1 = hn::Sub(x, one), y1 = hn::Sub(y, one);
        const VF u = fade(df, x), v = fade(df, y);
        const VF a = lerp(u, grad_z0(df, di, hn::And(q, m15), x, y),
                          grad_z0(df, di, hn::And(hn::ShiftRight<4>(q), m15), x1, y));
        const VF b = lerp(u, grad_z0(df, di, hn::And(hn::ShiftRight<8>(q), m15), x, y1),
                          grad_z0(df, di, hn::And(hn::ShiftRight<12>(q), m15), x1, y1));
        hn::StoreU(lerp(v, a, b), df, out + i);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace texgraph::noise
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texgraph::noise {

HWY_EXPORT(Perlin3);
HWY_EXPORT(Perlin2);

void perlin_block(const PerlinLattice& lattice, const float* x, const float* y, const float* z,
                  size_t n, float* out, float scale) {
    HWY_DYNAMIC_DISPATCH(Perlin3)(lattice, x, y, z, n, out, scale);
}

void perlin_block_planar(const PerlinLattice& lattice, const float* x, const float* y,
                         float z_value, size_t n, float* out, float scale) {
    if (lattice.planar_fast_path(scale * z_value)) {
        HWY_DYNAMIC_DISPATCH(Perlin2)(lattice, x, y, n, out, scale);
        return;
    }
    // Off the lattice plane both z faces contribute: broadcast z in chunks.
    alignas(64) float zbuf[256];
    for (size_t i = 0; i < 256; ++i) zbuf[i] = z_value;
    for (size_t i = 0; i < n; i += 256) {
        const size_t m = n - i < 256 ? n - i : 256;
        HWY_DYNAMIC_DISPATCH(Perlin3)(lattice, x + i, y + i, zbuf, m, out + i, scale);
    }
}

std::vector<const char*> simd_targets_available() {
    std::vector<const char*> names;
    for (int64_t t : hwy::SupportedAndGeneratedTargets()) names.push_back(hwy::TargetName(t));
    return names;
}

const char* simd_target_active() {
    // The chosen target is the best one still allowed by SetSupportedTargetsForTest.
    const auto targets = hwy::SupportedAndGeneratedTargets();
    return targets.empty() ? "none" : hwy::TargetName(targets.front());
}

void simd_force_target(int index) {
    if (index < 0) {
        hwy::SetSupportedTargetsForTest(0);
        return;
    }
    hwy::SetSupportedTargetsForTest(0);
    const auto targets = hwy::SupportedAndGeneratedTargets();
    if (static_cast<size_t>(index) < targets.size()) hwy::SetSupportedTargetsForTest(targets[index]);
}

}  // namespace texgraph::noise
#endif  // HWY_ONCE
