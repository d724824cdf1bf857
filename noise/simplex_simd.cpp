// Block kernel of simplex noise (noise/simplex.hpp), compiled once per instruction set by
// Google Highway and dispatched at run time. The EMU128 build of this code is the portable
// path; noise/simplex.cpp holds the brute-force double reference the tests compare against.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "noise/simplex_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

#include <algorithm>

#include "hwy/highway.h"
#include "noise/lattice_simd-inl.h"
#include "noise/simplex.hpp"

HWY_BEFORE_NAMESPACE();
namespace texgraph::noise {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;
using namespace lattice;  // NOLINT: the vector types of this file

// Perlin's gradient number h (0..15) dotted with (x, y, z), without a table: u = h<8 ? x : y;
// v = h<4 ? y : (h==12||h==14 ? x : z); signs from bits 0 and 1.
HWY_INLINE VF grad(DF df, VI h, VF x, VF y, VF z) {
    const DI di;
    const VF u = hn::IfThenElse(hn::RebindMask(df, hn::Lt(h, hn::Set(di, 8))), x, y);
    const auto h_lt4 = hn::RebindMask(df, hn::Lt(h, hn::Set(di, 4)));
    const auto h_x = hn::RebindMask(df, hn::Eq(hn::And(h, hn::Set(di, 13)), hn::Set(di, 12)));
    const VF v = hn::IfThenElse(h_lt4, y, hn::IfThenElse(h_x, x, z));
    const VF su = hn::BitCast(df, hn::ShiftLeft<31>(hn::And(h, hn::Set(di, 1))));
    const VF sv = hn::BitCast(df, hn::ShiftLeft<30>(hn::And(h, hn::Set(di, 2))));
    return hn::Add(hn::Xor(u, su), hn::Xor(v, sv));
}

// How one axis of vertex coordinates wraps: modulo `modulus` (the doubled period for
// doubled coordinates) when periodic.
struct WrapAxis {
    VF modulus, inv_modulus;
    bool periodic;
};

// A vertex coordinate base + delta (base wrapped, delta in {-1, 0, 1, 2}) back in
// [0, modulus): one fix-up each way suffices because the moduli used are at least 2.
HWY_INLINE VF shift_wrapped(DF df, VF base, VF delta, const WrapAxis& w) {
    VF v = hn::Add(base, delta);
    if (!w.periodic) return v;
    v = hn::IfThenElse(hn::Ge(v, w.modulus), hn::Sub(v, w.modulus), v);
    return hn::IfThenElse(hn::Lt(v, hn::Zero(df)), hn::Add(v, w.modulus), v);
}

// The corners' hash terms int_bits(c) * k without a multiply each: products modulo 2^32
// distribute over sums, so the term of c + d is the term of c plus d * k. The bits are those
// of the multiply whenever c + d is exact in float (the sum shift_wrapped rounds) and the
// wrapped c is in [0, modulus): both hold while the unwrapped |c| < 2^23 (term_exact); other
// vectors take the multiplies.
struct TermAxis {
    VU k, wrap_term;  // the hash multiplier and modulus * k
};

// int_bits(shift_wrapped(W, d, w)) * k from t = int_bits(W) * k and dk = d * k.
HWY_INLINE VU shifted_term(DF df, VF W, VF d, VU t, VU dk, const WrapAxis& w, const TermAxis& ta) {
    const DU du;
    t = hn::Add(t, dk);
    if (!w.periodic) return t;
    // One fix-up at most applies (W in [0, modulus), |d| <= modulus), so both test the unwrapped sum.
    const VF v = hn::Add(W, d);
    t = hn::IfThenElse(hn::RebindMask(du, hn::Ge(v, w.modulus)), hn::Sub(t, ta.wrap_term), t);
    return hn::IfThenElse(hn::RebindMask(du, hn::Lt(v, hn::Zero(df))), hn::Add(t, ta.wrap_term), t);
}

// Whether shifted_term gives the multiply's bits for every lane whose unwrapped vertex
// coordinate is c (steps |d| <= 2). (Beyond 2^24 wrap() may leave its result outside
// [0, modulus), where the fix-ups of shift_wrapped and shifted_term would part.)
HWY_INLINE bool term_exact(DF df, VF c) {
    return hn::AllTrue(df, hn::Lt(hn::Abs(c), hn::Set(df, 8388608.0f)));
}

template <bool kPlanar>
void SimplexImpl(const LatticeParams& prm, const float* HWY_RESTRICT xs, const float* HWY_RESTRICT ys,
                 const float* HWY_RESTRICT zs, float z_value, size_t n, float* HWY_RESTRICT out,
                 float scale) {
    const DF df;
    const DU du;
    const DI di;
    const size_t N = hn::Lanes(df);
    const VF fx = hn::Set(df, prm.frequency[0] * scale), fy = hn::Set(df, prm.frequency[1] * scale),
             fz = hn::Set(df, prm.frequency[2] * scale);
    const VF ox = hn::Set(df, prm.offset[0]), oy = hn::Set(df, prm.offset[1]),
             oz = hn::Set(df, prm.offset[2]);
    WrapAxis wa[3];
    for (int k = 0; k < 3; ++k) {
        const int p =
            prm.period[k] > 0 ? (prm.period[k] < kMaxHashPeriod ? prm.period[k] : kMaxHashPeriod) : 0;
        wa[k].periodic = p > 0;
        wa[k].modulus = hn::Set(df, 2.0f * static_cast<float>(p));
        wa[k].inv_modulus = hn::Set(df, p > 0 ? 1.0f / (2.0f * static_cast<float>(p)) : 0.0f);
    }
    const VU key = hn::Set(du, seed_key(prm.seed));
    const VU kx = hn::Set(du, kHashX), ky = hn::Set(du, kHashY), kz = hn::Set(du, kHashZ);
    const VF one = hn::Set(df, 1.0f), half = hn::Set(df, 0.5f), r2 = hn::Set(df, 0.5f);
    TermAxis ta[3];
    for (int k = 0; k < 3; ++k) {
        const uint32_t mul = k == 0 ? kHashX : (k == 1 ? kHashY : kHashZ);
        const int p =
            prm.period[k] > 0 ? (prm.period[k] < kMaxHashPeriod ? prm.period[k] : kMaxHashPeriod) : 0;
        ta[k] = TermAxis{hn::Set(du, mul), hn::Set(du, static_cast<uint32_t>(2 * p) * mul)};
    }
    const VU kx_neg = hn::Set(du, 0u - kHashX), ky_neg = hn::Set(du, 0u - kHashY),
             kz_neg = hn::Set(du, 0u - kHashZ);
    const VU kx2 = hn::Set(du, 2u * kHashX), ky2 = hn::Set(du, 2u * kHashY), kz2 = hn::Set(du, 2u * kHashZ);
    const VF zero = hn::Zero(df);
    const VF planar_z = hn::Set(df, z_value);

    for (size_t i = 0; i < n; i += N) {
        const VF px = lattice_coord(df, hn::LoadU(df, xs + i), fx, ox);
        const VF py = lattice_coord(df, hn::LoadU(df, ys + i), fy, oy);
        const VF pz = lattice_coord(df, kPlanar ? planar_z : hn::LoadU(df, zs + i), fz, oz);
        // Skew to (u, v, w) = M p; the cube cell and the fractions there.
        const VF u = hn::Add(py, pz), v = hn::Add(px, pz), w = hn::Add(px, py);
        const VF iu = hn::Floor(u), iv = hn::Floor(v), iw = hn::Floor(w);
        const VF fu = hn::Sub(u, iu), fv = hn::Sub(v, iv), fw = hn::Sub(w, iw);
        // Kuhn's tetrahedron of the cube: steps along the largest fraction, then the next.
        const auto a = hn::Ge(fu, fv), b = hn::Ge(fv, fw), c = hn::Ge(fu, fw);
        const auto na = hn::Not(a), nb = hn::Not(b), nc = hn::Not(c);
        const VF ou1 = hn::IfThenElseZero(hn::And(a, c), one), ov1 = hn::IfThenElseZero(hn::And(na, b), one),
                 ow1 = hn::IfThenElseZero(hn::And(nc, nb), one);
        const VF ou2 = hn::IfThenElseZero(hn::Or(a, c), one), ov2 = hn::IfThenElseZero(hn::Or(na, b), one),
                 ow2 = hn::IfThenElseZero(hn::Or(nc, nb), one);
        // Doubled xyz coordinates of vertex 0 (2 M^-1 (iu, iv, iw)) and of the steps: a unit
        // step along u is (-1, 1, 1) doubled, along v (1, -1, 1), along w (1, 1, -1).
        const VF X0 = hn::Sub(hn::Add(iv, iw), iu), Y0 = hn::Sub(hn::Add(iu, iw), iv),
                 Z0 = hn::Sub(hn::Add(iu, iv), iw);
        const VF dX1 = hn::Sub(hn::Add(ov1, ow1), ou1), dY1 = hn::Sub(hn::Add(ou1, ow1), ov1),
                 dZ1 = hn::Sub(hn::Add(ou1, ov1), ow1);
        const VF dX2 = hn::Sub(hn::Add(ov2, ow2), ou2), dY2 = hn::Sub(hn::Add(ou2, ow2), ov2),
                 dZ2 = hn::Sub(hn::Add(ou2, ov2), ow2);
        // Position relative to vertex 0.
        const VF rx = hn::NegMulAdd(half, X0, px), ry = hn::NegMulAdd(half, Y0, py),
                 rz = hn::NegMulAdd(half, Z0, pz);
        const VF WX = wa[0].periodic ? wrap(df, X0, wa[0].modulus, wa[0].inv_modulus) : X0;
        const VF WY = wa[1].periodic ? wrap(df, Y0, wa[1].modulus, wa[1].inv_modulus) : Y0;
        const VF WZ = wa[2].periodic ? wrap(df, Z0, wa[2].modulus, wa[2].inv_modulus) : Z0;

        // A corner's falloff t^4 and its gradient's dot product.
        auto corner = [&](VF dX, VF dY, VF dZ, VU h, VF& g) {
            const VF dx = hn::NegMulAdd(half, dX, rx), dy = hn::NegMulAdd(half, dY, ry),
                     dz = hn::NegMulAdd(half, dZ, rz);
            VF t = hn::Sub(r2, hn::MulAdd(dz, dz, hn::MulAdd(dy, dy, hn::Mul(dx, dx))));
            t = hn::Max(t, zero);
            const VF t2 = hn::Mul(t, t);
            g = grad(df, hn::BitCast(di, hn::ShiftRight<28>(finalize(du, h))), dx, dy, dz);
            return hn::Mul(t2, t2);
        };
        VU h0, h1, h2, h3;
        const VU tx = hn::Mul(int_bits(df, WX), kx), ty = hn::Mul(int_bits(df, WY), ky),
                 tz = hn::Mul(int_bits(df, WZ), kz);
        if (term_exact(df, X0) && term_exact(df, Y0) && term_exact(df, Z0)) {
            // The first step goes along exactly one of u, v, w: doubled xyz steps of -1 on
            // that axis and 1 on the others; the second step skips exactly one: 2 on that
            // axis, 0 on the others.
            const auto mu1 = hn::RebindMask(du, hn::And(a, c)), mv1 = hn::RebindMask(du, hn::And(na, b)),
                       mw1 = hn::RebindMask(du, hn::And(nc, nb));
            const auto mu2 = hn::RebindMask(du, hn::Or(a, c)), mv2 = hn::RebindMask(du, hn::Or(na, b)),
                       mw2 = hn::RebindMask(du, hn::Or(nc, nb));
            const VU dkx1 = hn::IfThenElse(mu1, kx_neg, kx), dky1 = hn::IfThenElse(mv1, ky_neg, ky),
                     dkz1 = hn::IfThenElse(mw1, kz_neg, kz);
            const VU dkx2 = hn::IfThenZeroElse(mu2, kx2), dky2 = hn::IfThenZeroElse(mv2, ky2),
                     dkz2 = hn::IfThenZeroElse(mw2, kz2);
            h0 = hn::Add(hn::Add(key, tx), hn::Add(ty, tz));
            h1 = hn::Add(hn::Add(key, shifted_term(df, WX, dX1, tx, dkx1, wa[0], ta[0])),
                         hn::Add(shifted_term(df, WY, dY1, ty, dky1, wa[1], ta[1]),
                                 shifted_term(df, WZ, dZ1, tz, dkz1, wa[2], ta[2])));
            h2 = hn::Add(hn::Add(key, shifted_term(df, WX, dX2, tx, dkx2, wa[0], ta[0])),
                         hn::Add(shifted_term(df, WY, dY2, ty, dky2, wa[1], ta[1]),
                                 shifted_term(df, WZ, dZ2, tz, dkz2, wa[2], ta[2])));
            h3 = hn::Add(hn::Add(key, shifted_term(df, WX, one, tx, kx, wa[0], ta[0])),
                         hn::Add(shifted_term(df, WY, one, ty, ky, wa[1], ta[1]),
                                 shifted_term(df, WZ, one, tz, kz, wa[2], ta[2])));
        } else {
            auto term = [&](VF dX, VF dY, VF dZ) {
                const VU hx = hn::Mul(int_bits(df, shift_wrapped(df, WX, dX, wa[0])), kx);
                const VU hy = hn::Mul(int_bits(df, shift_wrapped(df, WY, dY, wa[1])), ky);
                const VU hz = hn::Mul(int_bits(df, shift_wrapped(df, WZ, dZ, wa[2])), kz);
                return hn::Add(hn::Add(key, hx), hn::Add(hy, hz));
            };
            h0 = term(zero, zero, zero);
            h1 = term(dX1, dY1, dZ1);
            h2 = term(dX2, dY2, dZ2);
            h3 = term(one, one, one);
        }
        VF g0, g1, g2, g3;
        const VF w0 = corner(zero, zero, zero, h0, g0), w1 = corner(dX1, dY1, dZ1, h1, g1),
                 w2 = corner(dX2, dY2, dZ2, h2, g2), w3 = corner(one, one, one, h3, g3);
        // As in Simplex2: the multiply-adds GCC's contraction formed from the plain sum.
        const VF sum = hn::MulAdd(w3, g3, hn::MulAdd(w2, g2, hn::MulAdd(w1, g1, hn::Mul(w0, g0))));
        hn::StoreU(hn::Mul(sum, hn::Set(df, static_cast<float>(kSimplexScale))), df, out + i);
    }
}

void Simplex3(const LatticeParams& prm, const float* HWY_RESTRICT xs, const float* HWY_RESTRICT ys,
              const float* HWY_RESTRICT zs, size_t n, float* HWY_RESTRICT out, float scale) {
    SimplexImpl<false>(prm, xs, ys, zs, 0.0f, n, out, scale);
}

void SimplexPlanar(const LatticeParams& prm, const float* HWY_RESTRICT xs, const float* HWY_RESTRICT ys,
                   float z_value, size_t n, float* HWY_RESTRICT out, float scale) {
    SimplexImpl<true>(prm, xs, ys, nullptr, z_value, n, out, scale);
}

// The 2D gradient number k (0..15) dotted with (x, y), without a table: the unit vector at
// (k + 1/2) 22.5 degrees is the one at (m + 1/2) 22.5 degrees, m = k & 3, turned by
// (k >> 2) quarter turns. Within a quadrant cos and sin are c[m] and c[3 - m].
HWY_INLINE VF grad2(DF df, VI k, VF x, VF y) {
    const DI di;
    auto bit = [&](int b) { return hn::RebindMask(df, hn::Ne(hn::And(k, hn::Set(di, b)), hn::Zero(di))); };
    const float c0 = 0.98078528040323043f, c1 = 0.83146961230254524f, c2 = 0.55557023301960218f,
                c3 = 0.19509032201612825f;
    const auto b0 = bit(1), b1 = bit(2);
    const VF c = hn::IfThenElse(b1, hn::IfThenElse(b0, hn::Set(df, c3), hn::Set(df, c2)),
                                hn::IfThenElse(b0, hn::Set(df, c1), hn::Set(df, c0)));
    const VF s = hn::IfThenElse(b1, hn::IfThenElse(b0, hn::Set(df, c0), hn::Set(df, c1)),
                                hn::IfThenElse(b0, hn::Set(df, c2), hn::Set(df, c3)));
    // A quarter turn maps (c, s) to (-s, c); two turns negate both.
    const auto turn = bit(4);
    const VF gx = hn::IfThenElse(turn, hn::Neg(s), c), gy = hn::IfThenElse(turn, c, s);
    const VF sign = hn::BitCast(df, hn::ShiftLeft<28>(hn::And(k, hn::Set(di, 8))));  // bit 3 -> sign bit
    return hn::Xor(hn::MulAdd(gy, y, hn::Mul(gx, x)), sign);
}

void Simplex2(const LatticeParams& prm, const float* HWY_RESTRICT xs, const float* HWY_RESTRICT ys, size_t n,
              float* HWY_RESTRICT out, float scale) {
    const DF df;
    const DU du;
    const DI di;
    const size_t N = hn::Lanes(df);
    const VF fx = hn::Set(df, prm.frequency[0] * scale), fy = hn::Set(df, prm.frequency[1] * scale);
    const VF ox = hn::Set(df, prm.offset[0]), oy = hn::Set(df, prm.offset[1]);
    // Doubled x wraps modulo 2 Px, rows modulo Py (even, so that one fix-up suffices for the
    // steps of 0 and 1 rows as for the doubled steps of -1, 1 and 2).
    WrapAxis wx, wy;
    const int px = prm.period[0] > 0 ? std::min(prm.period[0], kMaxHashPeriod) : 0;
    const int py = prm.period[1] > 0 ? std::min(prm.period[1], kMaxHashPeriod) : 0;
    wx.periodic = px > 0;
    wx.modulus = hn::Set(df, 2.0f * static_cast<float>(px));
    wx.inv_modulus = hn::Set(df, px > 0 ? 1.0f / (2.0f * static_cast<float>(px)) : 0.0f);
    wy.periodic = py > 0;
    wy.modulus = hn::Set(df, static_cast<float>(py));
    wy.inv_modulus = hn::Set(df, py > 0 ? 1.0f / static_cast<float>(py) : 0.0f);
    const VU key = hn::Set(du, seed_key(prm.seed));
    const VU kx = hn::Set(du, kHashX), ky = hn::Set(du, kHashY);
    const VF one = hn::Set(df, 1.0f), two = hn::Set(df, 2.0f), half = hn::Set(df, 0.5f),
             r2 = hn::Set(df, 0.8f);
    const VF zero = hn::Zero(df), minus_one = hn::Set(df, -1.0f);

    const TermAxis tx_axis{kx, hn::Set(du, static_cast<uint32_t>(2 * px) * kHashX)};
    const TermAxis ty_axis{ky, hn::Set(du, static_cast<uint32_t>(py) * kHashY)};
    const VU kx2 = hn::Set(du, 2u * kHashX), kx_neg = hn::Set(du, 0u - kHashX);

    for (size_t i = 0; i < n; i += N) {
        const VF px_ = lattice_coord(df, hn::LoadU(df, xs + i), fx, ox);
        const VF py_ = lattice_coord(df, hn::LoadU(df, ys + i), fy, oy);
        // Skew to (u, v) = (x + y/2, y); the triangle is the half of the unit square above or
        // below its diagonal.
        const VF u = hn::MulAdd(half, py_, px_);
        const VF iu = hn::Floor(u), iv = hn::Floor(py_);
        const auto lower = hn::Gt(hn::Sub(u, iu), hn::Sub(py_, iv));
        // Vertex 0 at doubled x X0 = 2 iu - iv, row iv; the middle vertex a step (1, 0) in
        // (u, v) (doubled x + 2) or (0, 1) (doubled x - 1, next row); the last (1, 1).
        const VF X0 = hn::MulSub(two, iu, iv);
        const VF dX1 = hn::IfThenElse(lower, two, minus_one), dY1 = hn::IfThenZeroElse(lower, one);
        const VF rx = hn::NegMulAdd(half, X0, px_), ry = hn::Sub(py_, iv);
        const VF WX = wx.periodic ? wrap(df, X0, wx.modulus, wx.inv_modulus) : X0;
        const VF WY = wy.periodic ? wrap(df, iv, wy.modulus, wy.inv_modulus) : iv;

        // A corner's falloff t^4 and its gradient's dot product.
        auto corner = [&](VF dX, VF dY, VU h, VF& grad) {
            const VF dx = hn::NegMulAdd(half, dX, rx), dy = hn::Sub(ry, dY);
            VF t = hn::Sub(r2, hn::MulAdd(dy, dy, hn::Mul(dx, dx)));
            t = hn::Max(t, zero);
            const VF t2 = hn::Mul(t, t);
            grad = grad2(df, hn::BitCast(di, hn::ShiftRight<28>(finalize(du, h))), dx, dy);
            return hn::Mul(t2, t2);
        };
        const VU tx = hn::Mul(int_bits(df, WX), kx), ty = hn::Mul(int_bits(df, WY), ky);
        const auto lower_u = hn::RebindMask(du, lower);
        VU h0, h1, h2;
        if (term_exact(df, X0) && term_exact(df, iv)) {
            const VU dkx1 = hn::IfThenElse(lower_u, kx2, kx_neg), dky1 = hn::IfThenZeroElse(lower_u, ky);
            h0 = hn::Add(key, hn::Add(tx, ty));
            h1 = hn::Add(key, hn::Add(shifted_term(df, WX, dX1, tx, dkx1, wx, tx_axis),
                                      shifted_term(df, WY, dY1, ty, dky1, wy, ty_axis)));
            h2 = hn::Add(key, hn::Add(shifted_term(df, WX, one, tx, kx, wx, tx_axis),
                                      shifted_term(df, WY, one, ty, ky, wy, ty_axis)));
        } else {
            auto term = [&](VF dX, VF dY) {
                const VU hx = hn::Mul(int_bits(df, shift_wrapped(df, WX, dX, wx)), kx);
                const VU hy = hn::Mul(int_bits(df, shift_wrapped(df, WY, dY, wy)), ky);
                return hn::Add(key, hn::Add(hx, hy));
            };
            h0 = term(zero, zero);
            h1 = term(dX1, dY1);
            h2 = term(one, one);
        }
        VF g0, g1, g2;
        const VF w0 = corner(zero, zero, h0, g0), w1 = corner(dX1, dY1, h1, g1),
                 w2 = corner(one, one, h2, g2);
        // This file is compiled with GCC's default contraction (-ffp-contract=fast): the sum
        // is written as the multiply-adds GCC formed from the plain sum of the three products
        // before, so that FMA targets keep their bits (without FMA, MulAdd rounds twice, as
        // the plain sum did).
        const VF sum = hn::MulAdd(w2, g2, hn::MulAdd(w1, g1, hn::Mul(w0, g0)));
        hn::StoreU(hn::Mul(sum, hn::Set(df, static_cast<float>(kSimplex2Scale))), df, out + i);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace texgraph::noise
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texgraph::noise {

HWY_EXPORT(Simplex3);
HWY_EXPORT(SimplexPlanar);
HWY_EXPORT(Simplex2);

void simplex2_block(const LatticeParams& params, const float* x, const float* y, size_t n, float* out,
                    float scale) {
    HWY_DYNAMIC_DISPATCH(Simplex2)(params, x, y, n, out, scale);
}

void simplex_block(const LatticeParams& params, const float* x, const float* y, const float* z, size_t n,
                   float* out, float scale) {
    HWY_DYNAMIC_DISPATCH(Simplex3)(params, x, y, z, n, out, scale);
}

void simplex_block_planar(const LatticeParams& params, const float* x, const float* y, float z_value,
                          size_t n, float* out, float scale) {
    HWY_DYNAMIC_DISPATCH(SimplexPlanar)(params, x, y, z_value, n, out, scale);
}

}  // namespace texgraph::noise
#endif  // HWY_ONCE
