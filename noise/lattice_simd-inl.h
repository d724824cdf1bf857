// Per-target helpers of the hash-based block kernels (simplex, value, cellular): the
// lattice hash of noise/lattice_hash.hpp on vectors, cell wrapping and coordinate set-up.
// Included by each kernel file after hwy/foreach_target.h, once per target.

#if defined(TEXGRAPH_NOISE_LATTICE_SIMD_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TEXGRAPH_NOISE_LATTICE_SIMD_INL_H_
#undef TEXGRAPH_NOISE_LATTICE_SIMD_INL_H_
#else
#define TEXGRAPH_NOISE_LATTICE_SIMD_INL_H_
#endif

#include "hwy/highway.h"
#include "noise/lattice_hash.hpp"

HWY_BEFORE_NAMESPACE();
namespace texgraph::noise {
namespace HWY_NAMESPACE {
namespace lattice {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using DU = hn::RebindToUnsigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;
using VU = hn::Vec<DU>;

/// finalize32 on every lane.
HWY_INLINE VU finalize(DU du, VU h) {
    h = hn::Xor(h, hn::ShiftRight<16>(h));
    h = hn::Mul(h, hn::Set(du, 0x7feb352du));
    h = hn::Xor(h, hn::ShiftRight<15>(h));
    h = hn::Mul(h, hn::Set(du, 0x846ca68bu));
    return hn::Xor(h, hn::ShiftRight<16>(h));
}

/// An integer-valued float (|c| < 2^31) as the two's complement bits of that integer.
HWY_INLINE VU int_bits(DF df, VF c) {
    const DI di;
    const DU du;
    (void)df;
    return hn::BitCast(du, hn::ConvertTo(di, c));
}

/// The top 24 bits of h as floats in [0, 1) (exact, as unit_from_hash).
HWY_INLINE VF unit_float(DF df, VU h) {
    const DI di;
    return hn::Mul(hn::ConvertTo(df, hn::BitCast(di, hn::ShiftRight<8>(h))), hn::Set(df, 1.0f / 16777216.0f));
}

/// sanitize_lattice on every lane.
HWY_INLINE VF sanitize(DF df, VF v) {
    v = hn::IfThenZeroElse(hn::IsNaN(v), v);
    return hn::Min(hn::Max(v, hn::Set(df, -kLatticeLimit)), hn::Set(df, kLatticeLimit));
}

/// An integer-valued float c (|c| < 2^24) modulo `period` (> 0), in [0, period). The
/// quotient may be off by one when rounded; the two fix-ups correct that.
HWY_INLINE VF wrap(DF df, VF c, VF period, VF inv_period) {
    VF w = hn::NegMulAdd(hn::Floor(hn::Mul(c, inv_period)), period, c);
    w = hn::IfThenElse(hn::Ge(w, period), hn::Sub(w, period), w);
    return hn::IfThenElse(hn::Lt(w, hn::Zero(df)), hn::Add(w, period), w);
}

/// One axis of the lattice set-up: the lattice coordinate frequency * scale * p + offset,
/// sanitised. (Highway's MulAdd is an FMA where the target has one: references compute the
/// coordinate in double from the same float inputs, and every noise here is continuous in
/// it except at cell boundaries.)
HWY_INLINE VF lattice_coord(DF df, VF p, VF freq, VF offset) {
    return sanitize(df, hn::MulAdd(p, freq, offset));
}

}  // namespace lattice
}  // namespace HWY_NAMESPACE
}  // namespace texgraph::noise
HWY_AFTER_NAMESPACE();

#endif  // include guard
