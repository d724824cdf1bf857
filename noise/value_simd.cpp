// Block kernel of value noise (noise/value.hpp), compiled once per instruction set by
// Google Highway and dispatched at run time; noise/value.cpp holds the double reference.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "noise/value_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

#include <cmath>

#include "hwy/highway.h"
#include "noise/lattice_simd-inl.h"
#include "noise/value.hpp"

HWY_BEFORE_NAMESPACE();
namespace texgraph::noise {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;
using namespace lattice;  // NOLINT: the vector types of this file

HWY_INLINE VF fade(DF df, VF t) {
    const VF inner = hn::MulAdd(t, hn::MulAdd(t, hn::Set(df, 6.0f), hn::Set(df, -15.0f)), hn::Set(df, 10.0f));
    return hn::Mul(hn::Mul(hn::Mul(t, t), t), inner);
}

HWY_INLINE VF lerp(VF t, VF a, VF b) { return hn::MulAdd(t, hn::Sub(b, a), a); }

// The lattice value in [-1, 1) of a cell hash sum.
HWY_INLINE VF corner_value(DF df, DU du, VU sum) {
    return hn::MulAdd(unit_float(df, finalize(du, sum)), hn::Set(df, 2.0f), hn::Set(df, -1.0f));
}

// kFace: every point lies on one integer lattice plane z (weight 0 for the upper face).
template <bool kPlanar, bool kFace>
void ValueImpl(const LatticeParams& prm, const float* HWY_RESTRICT xs, const float* HWY_RESTRICT ys,
               const float* HWY_RESTRICT zs, float z_value, size_t n, float* HWY_RESTRICT out, float scale) {
    const DF df;
    const DU du;
    const size_t N = hn::Lanes(df);
    VF freq[3], offset[3], period[3], inv_period[3];
    bool periodic[3];
    for (int a = 0; a < 3; ++a) {
        freq[a] = hn::Set(df, prm.frequency[a] * scale);
        offset[a] = hn::Set(df, prm.offset[a]);
        const int p =
            prm.period[a] > 0 ? (prm.period[a] < kMaxHashPeriod ? prm.period[a] : kMaxHashPeriod) : 0;
        periodic[a] = p > 0;
        period[a] = hn::Set(df, static_cast<float>(p));
        inv_period[a] = hn::Set(df, p > 0 ? 1.0f / static_cast<float>(p) : 0.0f);
    }
    const VU hash_mul[3] = {hn::Set(du, kHashX), hn::Set(du, kHashY), hn::Set(du, kHashZ)};
    const VU key = hn::Set(du, seed_key(prm.seed));
    const VF one = hn::Set(df, 1.0f);

    for (size_t i = 0; i < n; i += N) {
        const VF p[3] = {
            lattice_coord(df, hn::LoadU(df, xs + i), freq[0], offset[0]),
            lattice_coord(df, hn::LoadU(df, ys + i), freq[1], offset[1]),
            lattice_coord(df, kPlanar ? hn::Set(df, z_value) : hn::LoadU(df, zs + i), freq[2], offset[2])};
        VU h0[3], h1[3];
        VF t[3];
        for (int a = 0; a < 3; ++a) {
            const VF c = hn::Floor(p[a]);
            t[a] = fade(df, hn::Sub(p[a], c));
            VF c0 = c, c1 = hn::Add(c, one);
            if (periodic[a]) {
                c0 = wrap(df, c, period[a], inv_period[a]);
                c1 = hn::Add(c0, one);
                c1 = hn::IfThenElse(hn::Ge(c1, period[a]), hn::Sub(c1, period[a]), c1);
            }
            h0[a] = hn::Mul(int_bits(df, c0), hash_mul[a]);
            h1[a] = hn::Mul(int_bits(df, c1), hash_mul[a]);
        }
        const VU z0 = hn::Add(key, h0[2]);
        const VU y0z0 = hn::Add(z0, h0[1]), y1z0 = hn::Add(z0, h1[1]);
        const VF a0 = lerp(t[0], corner_value(df, du, hn::Add(y0z0, h0[0])),
                           corner_value(df, du, hn::Add(y0z0, h1[0])));
        const VF b0 = lerp(t[0], corner_value(df, du, hn::Add(y1z0, h0[0])),
                           corner_value(df, du, hn::Add(y1z0, h1[0])));
        VF result = lerp(t[1], a0, b0);
        if constexpr (!kFace) {
            const VU z1 = hn::Add(key, h1[2]);
            const VU y0z1 = hn::Add(z1, h0[1]), y1z1 = hn::Add(z1, h1[1]);
            const VF a1 = lerp(t[0], corner_value(df, du, hn::Add(y0z1, h0[0])),
                               corner_value(df, du, hn::Add(y0z1, h1[0])));
            const VF b1 = lerp(t[0], corner_value(df, du, hn::Add(y1z1, h0[0])),
                               corner_value(df, du, hn::Add(y1z1, h1[0])));
            result = lerp(t[2], result, lerp(t[1], a1, b1));
        }
        hn::StoreU(result, df, out + i);
    }
}

void Value3(const LatticeParams& prm, const float* HWY_RESTRICT xs, const float* HWY_RESTRICT ys,
            const float* HWY_RESTRICT zs, size_t n, float* HWY_RESTRICT out, float scale) {
    ValueImpl<false, false>(prm, xs, ys, zs, 0.0f, n, out, scale);
}

void ValuePlanar(const LatticeParams& prm, const float* HWY_RESTRICT xs, const float* HWY_RESTRICT ys,
                 float z_value, size_t n, float* HWY_RESTRICT out, float scale) {
    ValueImpl<true, false>(prm, xs, ys, nullptr, z_value, n, out, scale);
}

void ValueFace(const LatticeParams& prm, const float* HWY_RESTRICT xs, const float* HWY_RESTRICT ys,
               float z_value, size_t n, float* HWY_RESTRICT out, float scale) {
    ValueImpl<true, true>(prm, xs, ys, nullptr, z_value, n, out, scale);
}

void White(const LatticeParams& prm, const float* HWY_RESTRICT xs, const float* HWY_RESTRICT ys,
           const float* HWY_RESTRICT zs, size_t n, float* HWY_RESTRICT out, float scale) {
    const DF df;
    const DU du;
    const size_t N = hn::Lanes(df);
    VF freq[3], offset[3], period[3], inv_period[3];
    bool periodic[3];
    for (int a = 0; a < 3; ++a) {
        freq[a] = hn::Set(df, prm.frequency[a] * scale);
        offset[a] = hn::Set(df, prm.offset[a]);
        const int p =
            prm.period[a] > 0 ? (prm.period[a] < kMaxHashPeriod ? prm.period[a] : kMaxHashPeriod) : 0;
        periodic[a] = p > 0;
        period[a] = hn::Set(df, static_cast<float>(p));
        inv_period[a] = hn::Set(df, p > 0 ? 1.0f / static_cast<float>(p) : 0.0f);
    }
    const VU hash_mul[3] = {hn::Set(du, kHashX), hn::Set(du, kHashY), hn::Set(du, kHashZ)};
    const VU key = hn::Set(du, seed_key(prm.seed));
    const float* HWY_RESTRICT in[3] = {xs, ys, zs};
    for (size_t i = 0; i < n; i += N) {
        VU h = key;
        for (int a = 0; a < 3; ++a) {
            VF c = hn::Floor(lattice_coord(df, hn::LoadU(df, in[a] + i), freq[a], offset[a]));
            if (periodic[a]) c = wrap(df, c, period[a], inv_period[a]);
            h = hn::Add(h, hn::Mul(int_bits(df, c), hash_mul[a]));
        }
        hn::StoreU(unit_float(df, finalize(du, h)), df, out + i);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace texgraph::noise
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texgraph::noise {

HWY_EXPORT(Value3);
HWY_EXPORT(ValuePlanar);
HWY_EXPORT(ValueFace);
HWY_EXPORT(White);

void white_block(const LatticeParams& params, const float* x, const float* y, const float* z, size_t n,
                 float* out, float scale) {
    HWY_DYNAMIC_DISPATCH(White)(params, x, y, z, n, out, scale);
}

void value_block(const LatticeParams& params, const float* x, const float* y, const float* z, size_t n,
                 float* out, float scale) {
    HWY_DYNAMIC_DISPATCH(Value3)(params, x, y, z, n, out, scale);
}

void value_block_planar(const LatticeParams& params, const float* x, const float* y, float z_value, size_t n,
                        float* out, float scale) {
    // The one-face kernel where the kernel's lattice z is certainly the integer offset.z
    // (2D bakes at z = 0), whatever the rounding of its multiply-add: the upper face then
    // has weight fade(0) = 0 and lerp(0, a, b) = a exactly, so both kernels agree bit for bit.
    const float oz = params.offset[2];
    const bool face =
        params.frequency[2] * scale * z_value == 0.0f && std::fabs(oz) < 1e7f && oz == std::floor(oz);
    if (face)
        HWY_DYNAMIC_DISPATCH(ValueFace)(params, x, y, z_value, n, out, scale);
    else
        HWY_DYNAMIC_DISPATCH(ValuePlanar)(params, x, y, z_value, n, out, scale);
}

}  // namespace texgraph::noise
#endif  // HWY_ONCE
