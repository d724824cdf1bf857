// The vector fragment stage (raster/fragment_simd.hpp), compiled once per instruction set by
// Google Highway and dispatched at run time. Compiled with -ffp-contract=off: no target fuses
// a multiply and an add of this file's own arithmetic (Highway's logarithms and exponential
// keep theirs; see the header).

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raster/fragment_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

#include <algorithm>
#include <cmath>

#include "hwy/contrib/math/math-inl.h"
#include "hwy/highway.h"
#include "raster/fragment_simd.hpp"

HWY_BEFORE_NAMESPACE();
namespace texgraph::fragment {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;

// The four floats at base + index of each lane, as four vectors (component k of every lane
// in v[k]). One 128-bit load a lane, transposed four lanes at a time: fewer loads than a
// gather per component.
struct Four {
    VF v[4];
};

#if HWY_TARGET == HWY_SCALAR
HWY_INLINE Four load4(const float* HWY_RESTRICT base, VI index) {
    const DF df;
    const DI di;
    return {{hn::GatherIndex(df, base, index), hn::GatherIndex(df, base, hn::Add(index, hn::Set(di, 1))),
             hn::GatherIndex(df, base, hn::Add(index, hn::Set(di, 2))),
             hn::GatherIndex(df, base, hn::Add(index, hn::Set(di, 3)))}};
}
#else
// The vector whose 128-bit block b is lane 4b + k's four floats.
template <class Load>
HWY_INLINE VF blocks_of(const Load& load, size_t k) {
    const DF df;
    constexpr size_t kLanes = hn::MaxLanes(DF());
    if constexpr (kLanes == 4) {
        return load(k);
    } else if constexpr (kLanes == 8) {
        return hn::Combine(df, load(4 + k), load(k));
    } else {  // 16 lanes
        const hn::Half<DF> d8;
        return hn::Combine(df, hn::Combine(d8, load(12 + k), load(8 + k)),
                           hn::Combine(d8, load(4 + k), load(k)));
    }
}

HWY_INLINE Four load4(const float* HWY_RESTRICT base, VI index) {
    const DF df;
    const DI di;
    HWY_ALIGN int32_t at[hn::MaxLanes(DI())];
    hn::Store(index, di, at);
    const hn::Full128<float> d4;
    const auto load = [&](size_t lane) { return hn::LoadU(d4, base + at[lane]); };
    const VF v0 = blocks_of(load, 0), v1 = blocks_of(load, 1), v2 = blocks_of(load, 2),
             v3 = blocks_of(load, 3);
    // Per 128-bit block: [x0 y0 z0 w0], [x1 ...], [x2 ...], [x3 ...] -> [x0 x1 x2 x3], [y...], [z...],
    // [w...].
    const hn::Repartition<double, DF> dd;
    const auto xy01 = hn::BitCast(dd, hn::InterleaveLower(df, v0, v1));  // x0 x1 y0 y1
    const auto xy23 = hn::BitCast(dd, hn::InterleaveLower(df, v2, v3));  // x2 x3 y2 y3
    const auto zw01 = hn::BitCast(dd, hn::InterleaveUpper(df, v0, v1));  // z0 z1 w0 w1
    const auto zw23 = hn::BitCast(dd, hn::InterleaveUpper(df, v2, v3));  // z2 z3 w2 w3
    return {{hn::BitCast(df, hn::InterleaveLower(dd, xy01, xy23)),
             hn::BitCast(df, hn::InterleaveUpper(dd, xy01, xy23)),
             hn::BitCast(df, hn::InterleaveLower(dd, zw01, zw23)),
             hn::BitCast(df, hn::InterleaveUpper(dd, zw01, zw23))}};
}
#endif

// A plane of each lane's record: c0 + cx dx + cy dy.
struct Plane {
    VF c0, cx, cy;
    HWY_INLINE VF at(VF dx, VF dy) const { return hn::Add(hn::Add(c0, hn::Mul(cx, dx)), hn::Mul(cy, dy)); }
};

HWY_INLINE Plane plane(const Four& c) { return {c.v[0], c.v[1], c.v[2]}; }

HWY_INLINE Plane plane(const float* HWY_RESTRICT rec, VI base, int at) {
    const DI di;
    return plane(load4(rec, hn::Add(base, hn::Set(di, at))));
}

void Interpolate(const float* HWY_RESTRICT rec, Fragments& f, bool with_position, bool with_tangent) {
    const DF df;
    const DI di;
    const size_t N = hn::Lanes(df);
    const VF half = hn::Set(df, 0.5f), one = hn::Set(df, 1.0f);
    const VI even = hn::Set(di, ~1);
    for (size_t i = 0; i < f.n; i += N) {
        // Lanes past the last fragment read record 0 (their results are never used).
        const auto live = hn::FirstN(di, f.n - i);
        const VI base =
            hn::Mul(hn::IfThenElseZero(live, hn::LoadU(di, f.slot + i)), hn::Set(di, kRecordFloats));
        const VI xi = hn::LoadU(di, f.x + i), yi = hn::LoadU(di, f.y + i);
        // D's plane and corner 0 (rx) in one load, ry and the ground flag in another.
        const Four d_rx = load4(rec, hn::Add(base, hn::Set(di, kRecordD)));
        const Four ry_ground = load4(rec, hn::Add(base, hn::Set(di, kRecordRy)));
        const VF rx = d_rx.v[3], ry = ry_ground.v[0];
        hn::StoreU(ry_ground.v[1], df, f.ground + i);
        // The pixel centre relative to corner 0 (exact: both are multiples of 1/256 below 2^15).
        const VF dx = hn::Sub(hn::Add(hn::ConvertTo(df, xi), half), rx);
        const VF dy = hn::Sub(hn::Add(hn::ConvertTo(df, yi), half), ry);
        const Plane d = plane(d_rx);
        const VF inv_d = hn::Div(one, d.at(dx, dy));
        auto put = [&](int a) {
            const Plane p = plane(rec, base, 4 * a);
            hn::StoreU(hn::Mul(p.at(dx, dy), inv_d), df, f.attr[a] + i);
            return p;
        };
        if (with_position)
            for (int a = kPx; a <= kPz; ++a) put(a);
        for (int a = kNx; a <= kNz; ++a) put(a);
        if (with_tangent)
            for (int a = kTx; a <= kTw; ++a) put(a);
        const Plane pu = put(kU), pv = put(kV);
        // The quad's top-left pixel centre and its right and lower neighbours.
        const VF qx = hn::Sub(hn::Add(hn::ConvertTo(df, hn::And(xi, even)), half), rx);
        const VF qy = hn::Sub(hn::Add(hn::ConvertTo(df, hn::And(yi, even)), half), ry);
        const VF qx1 = hn::Add(qx, one), qy1 = hn::Add(qy, one);
        const VF d00 = d.at(qx, qy), d10 = d.at(qx1, qy), d01 = d.at(qx, qy1);
        const VF i00 = hn::Div(one, d00), i10 = hn::Div(one, d10), i01 = hn::Div(one, d01);
        const VF u00 = hn::Mul(pu.at(qx, qy), i00), v00 = hn::Mul(pv.at(qx, qy), i00);
        hn::StoreU(hn::Sub(hn::Mul(pu.at(qx1, qy), i10), u00), df, f.dudx + i);
        hn::StoreU(hn::Sub(hn::Mul(pv.at(qx1, qy), i10), v00), df, f.dvdx + i);
        hn::StoreU(hn::Sub(hn::Mul(pu.at(qx, qy1), i01), u00), df, f.dudy + i);
        hn::StoreU(hn::Sub(hn::Mul(pv.at(qx, qy1), i01), v00), df, f.dvdy + i);
    }
}

// A texture's levels as the lanes look them up: level l is max(1, width >> l) x
// max(1, height >> l) (MipPyramid's layout) and starts at float offset[l].
struct Levels {
    int32_t width = 0, height = 0, offset[32];
    float fwidth = 0, fheight = 0;
    int count = 0;
    const float* data = nullptr;
    WrapMode wrap = WrapMode::Repeat;
    bool pow2 = false;  // every level's sides are powers of two
};

// sampler.cpp's floor_index: floor, with non-finite and huge values held at +-1e9.
HWY_INLINE VI floor_index(VF x) {
    const DF df;
    const DI di;
    const VF lo = hn::Set(df, -1e9f), hi = hn::Set(df, 1e9f);
    x = hn::IfThenElse(hn::Gt(x, lo), x, lo);  // NaN too
    x = hn::IfThenElse(hn::Lt(x, hi), x, hi);
    return hn::ConvertTo(di, hn::Floor(x));
}

// i mod n in [0, n) for |i| < 2^22: the float quotient is off by at most one.
HWY_INLINE VI modulo(VI i, VI n) {
    const DF df;
    const DI di;
    const VI q = hn::ConvertTo(di, hn::Floor(hn::Div(hn::ConvertTo(df, i), hn::ConvertTo(df, n))));
    VI r = hn::Sub(i, hn::Mul(q, n));
    r = hn::IfThenElse(hn::Lt(r, hn::Zero(di)), hn::Add(r, n), r);
    return hn::IfThenElse(hn::Lt(r, n), r, hn::Sub(r, n));
}

// wrap_index (mip_pyramid.hpp) of each lane; `pow2`: every n is a power of two.
HWY_INLINE VI wrap(VI i, VI n, WrapMode mode, bool pow2) {
    const DI di;
    const VI one = hn::Set(di, 1);
    if (mode == WrapMode::Clamp) return hn::Min(hn::Max(i, hn::Zero(di)), hn::Sub(n, one));
    if (!pow2 && !hn::AllTrue(di, hn::Lt(hn::Abs(i), hn::Set(di, 1 << 22)))) {
        // A uv far outside [0, 1]: each lane on its own.
        HWY_ALIGN int32_t is[hn::MaxLanes(di)], ns[hn::MaxLanes(di)];
        hn::Store(i, di, is);
        hn::Store(n, di, ns);
        for (size_t k = 0; k < hn::Lanes(di); ++k) is[k] = wrap_index(is[k], ns[k], mode);
        return hn::Load(di, is);
    }
    // i mod the period (n, or 2n for a mirror), then the mirror's second half reflected. With a
    // power of two, i & (period - 1) is the modulo for any i (two's complement).
    const VI period = mode == WrapMode::Repeat ? n : hn::Add(n, n);
    const VI r = pow2 ? hn::And(i, hn::Sub(period, one)) : modulo(i, period);
    if (mode == WrapMode::Repeat) return r;
    return hn::IfThenElse(hn::Lt(r, n), r, hn::Sub(hn::Sub(period, one), r));
}

HWY_INLINE VF lerp(VF a, VF b, VF t) { return hn::Add(a, hn::Mul(hn::Sub(b, a), t)); }

struct Rgb {
    VF r, g, b;
};

// The RGB of the texels whose red is at float index `at` (a multiple of 4).
HWY_INLINE Rgb texel_at(const Levels& t, VI at) {
    const Four c = load4(t.data, at);
    return {c.v[0], c.v[1], c.v[2]};
}

// Texture::texel's address of (i, j) wrapped in level l: offset + (j w + i) * 4.
HWY_INLINE VI address(VI offset, VI w, VI i, VI j) {
    return hn::Add(offset, hn::ShiftLeft<2>(hn::Add(hn::Mul(j, w), i)));
}

// Texture::nearest at level 0.
HWY_INLINE Rgb nearest(const Levels& t, VF u, VF v) {
    const DF df;
    const DI di;
    const VI w = hn::Set(di, t.width), h = hn::Set(di, t.height);
    const VI i = wrap(floor_index(hn::Mul(u, hn::Set(df, t.fwidth))), w, t.wrap, t.pow2);
    const VI j = wrap(floor_index(hn::Mul(v, hn::Set(df, t.fheight))), h, t.wrap, t.pow2);
    return texel_at(t, address(hn::Zero(di), w, i, j));
}

// Texture::bilinear at each lane's level.
HWY_INLINE Rgb bilinear(const Levels& t, VI level, VF u, VF v) {
    const DF df;
    const DI di;
    const VI one = hn::Set(di, 1);
    const VI w = hn::Max(hn::Shr(hn::Set(di, t.width), level), one);
    const VI h = hn::Max(hn::Shr(hn::Set(di, t.height), level), one);
    const VI offset = hn::GatherIndex(di, t.offset, level);
    const VF half = hn::Set(df, 0.5f);
    const VF x = hn::Sub(hn::Mul(u, hn::ConvertTo(df, w)), half);
    const VF y = hn::Sub(hn::Mul(v, hn::ConvertTo(df, h)), half);
    const VI i = floor_index(x), j = floor_index(y);
    const VF fx = hn::IfThenElseZero(hn::IsFinite(x), hn::Sub(x, hn::Floor(x)));
    const VF fy = hn::IfThenElseZero(hn::IsFinite(y), hn::Sub(y, hn::Floor(y)));
    const VI i0 = wrap(i, w, t.wrap, t.pow2), i1 = wrap(hn::Add(i, one), w, t.wrap, t.pow2);
    const VI j0 = wrap(j, h, t.wrap, t.pow2), j1 = wrap(hn::Add(j, one), h, t.wrap, t.pow2);
    const Rgb a = texel_at(t, address(offset, w, i0, j0)), b = texel_at(t, address(offset, w, i1, j0));
    const Rgb c = texel_at(t, address(offset, w, i0, j1)), d = texel_at(t, address(offset, w, i1, j1));
    return {lerp(lerp(a.r, b.r, fx), lerp(c.r, d.r, fx), fy),
            lerp(lerp(a.g, b.g, fx), lerp(c.g, d.g, fx), fy),
            lerp(lerp(a.b, b.b, fx), lerp(c.b, d.b, fx), fy)};
}

// Texture::sample with max_anisotropy 1.
HWY_INLINE Rgb sample(const Levels& t, TextureFilter filter, VF u, VF v, VF dudx, VF dvdx, VF dudy, VF dvdy) {
    const DF df;
    const DI di;
    if (filter == TextureFilter::Nearest) return nearest(t, u, v);
    // Texture::lod: log2 of the longer derivative in texels of level 0.
    const VF sw = hn::Set(df, t.fwidth), sh = hn::Set(df, t.fheight);
    const VF ax = hn::Mul(dudx, sw), ay = hn::Mul(dvdx, sh), bx = hn::Mul(dudy, sw), by = hn::Mul(dvdy, sh);
    const VF rho = hn::Max(hn::Sqrt(hn::Add(hn::Mul(ax, ax), hn::Mul(ay, ay))),
                           hn::Sqrt(hn::Add(hn::Mul(bx, bx), hn::Mul(by, by))));
    const VF top = hn::Set(df, static_cast<float>(t.count - 1));
    // log2 is taken of finite positive rho only; 0 and NaN magnify, +inf is the top level.
    const auto positive = hn::Gt(rho, hn::Zero(df));
    const auto finite = hn::IsFinite(rho);
    VF lambda = hn::Log2(df, hn::IfThenElse(hn::And(positive, finite), rho, hn::Set(df, 1.0f)));
    lambda = hn::IfThenElse(finite, lambda, top);
    const auto minify = hn::And(positive, hn::Gt(lambda, hn::Zero(df)));
    lambda = hn::Min(lambda, top);
    if (filter == TextureFilter::Bilinear) {
        const VI level = hn::IfThenElseZero(hn::RebindMask(di, minify),
                                            hn::ConvertTo(di, hn::Floor(hn::Add(lambda, hn::Set(df, 0.5f)))));
        return bilinear(t, level, u, v);
    }
    const VF l0f = hn::Floor(lambda);
    const auto below_top = hn::And(minify, hn::Lt(l0f, top));
    const VF frac = hn::IfThenElseZero(below_top, hn::Sub(lambda, l0f));
    const VI l0 = hn::IfThenElseZero(hn::RebindMask(di, minify), hn::ConvertTo(di, l0f));
    const Rgb a = bilinear(t, l0, u, v);
    if (hn::AllFalse(df, below_top)) return a;
    const VI l1 = hn::Min(hn::Add(l0, hn::Set(di, 1)), hn::Set(di, t.count - 1));
    const Rgb b = bilinear(t, l1, u, v);
    return {hn::IfThenElse(below_top, lerp(a.r, b.r, frac), a.r),
            hn::IfThenElse(below_top, lerp(a.g, b.g, frac), a.g),
            hn::IfThenElse(below_top, lerp(a.b, b.b, frac), a.b)};
}

struct Vec3 {
    VF x, y, z;
};

HWY_INLINE VF dot(const Vec3& a, const Vec3& b) {
    return hn::Add(hn::Add(hn::Mul(a.x, b.x), hn::Mul(a.y, b.y)), hn::Mul(a.z, b.z));
}

// render.cpp's normalize_or: v / |v|, or the fallback where |v| is 0 or not finite.
HWY_INLINE Vec3 normalize_or(const Vec3& v, const Vec3& fallback) {
    const DF df;
    const VF len = hn::Sqrt(dot(v, v));
    const auto ok = hn::And(hn::Gt(len, hn::Zero(df)), hn::IsFinite(len));
    const VF inv = hn::Div(hn::Set(df, 1.0f), len);
    return {hn::IfThenElse(ok, hn::Mul(v.x, inv), fallback.x),
            hn::IfThenElse(ok, hn::Mul(v.y, inv), fallback.y),
            hn::IfThenElse(ok, hn::Mul(v.z, inv), fallback.z)};
}

// s^e for s >= 0 and e >= 0, as powf: by squaring where e is a whole number up to 1024 (the
// usual shininess), else exp(e log s); 0 at s = 0 for e > 0, 1 for e = 0.
HWY_INLINE VF power(VF s, float e) {
    const DF df;
    const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f);
    if (e == 0.0f) return one;
    if (e == std::floor(e) && e <= 1024.0f) {
        VF result = one, square = s;
        for (unsigned k = static_cast<unsigned>(e);; k >>= 1) {
            if (k & 1u) result = hn::Mul(result, square);
            if (k <= 1u) break;
            square = hn::Mul(square, square);
        }
        return result;
    }
    const auto positive = hn::Gt(s, zero);
    return hn::IfThenElseZero(
        positive, hn::Exp(df, hn::Mul(hn::Set(df, e), hn::Log(df, hn::IfThenElse(positive, s, one)))));
}

void Shade(const ShadeParams& p, Fragments& f) {
    const DF df;
    const DI di;
    const size_t N = hn::Lanes(df);
    Levels t;
    if (p.texture) {
        const MipPyramid& pyr = p.texture->pyramid();
        t.count = std::min(pyr.levels(), 32);
        t.data = pyr.data(0);
        t.wrap = p.texture->wrap();
        t.width = pyr.level(0).width;
        t.height = pyr.level(0).height;
        t.fwidth = static_cast<float>(t.width);
        t.fheight = static_cast<float>(t.height);
        auto is_pow2 = [](int v) { return (v & (v - 1)) == 0; };
        t.pow2 = is_pow2(t.width) && is_pow2(t.height);
        for (int l = 0; l < t.count; ++l) t.offset[l] = static_cast<int32_t>(pyr.data(l) - t.data);
    }
    const float* e = p.eye_to_world;
    const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f);
    const Vec3 light{hn::Set(df, p.to_light.x), hn::Set(df, p.to_light.y), hn::Set(df, p.to_light.z)};
    const Vec3 up{zero, one, zero};
    for (size_t i = 0; i < f.n; i += N) {
        // The view ray through the pixel centre, as render() computes it.
        const VF rex = hn::Add(hn::Set(df, p.ray_x0),
                               hn::Mul(hn::Set(df, p.ray_dx), hn::ConvertTo(df, hn::LoadU(di, f.x + i))));
        const VF rey = hn::Add(hn::Set(df, p.ray_y0),
                               hn::Mul(hn::Set(df, p.ray_dy), hn::ConvertTo(df, hn::LoadU(di, f.y + i))));
        auto row = [&](int k) {
            return hn::Sub(hn::Add(hn::Mul(hn::Set(df, e[k]), rex), hn::Mul(hn::Set(df, e[3 + k]), rey)),
                           hn::Set(df, e[6 + k]));
        };
        const Vec3 ray_raw{row(0), row(1), row(2)};
        const VF minus_inv_len = hn::Div(hn::Set(df, -1.0f), hn::Sqrt(dot(ray_raw, ray_raw)));
        const Vec3 view{hn::Mul(ray_raw.x, minus_inv_len), hn::Mul(ray_raw.y, minus_inv_len),
                        hn::Mul(ray_raw.z, minus_inv_len)};
        Vec3 n = normalize_or(
            {hn::LoadU(df, f.attr[kNx] + i), hn::LoadU(df, f.attr[kNy] + i), hn::LoadU(df, f.attr[kNz] + i)},
            up);
        const auto back = hn::Lt(dot(n, view), zero);
        n = {hn::IfThenElse(back, hn::Neg(n.x), n.x), hn::IfThenElse(back, hn::Neg(n.y), n.y),
             hn::IfThenElse(back, hn::Neg(n.z), n.z)};
        const auto ground = hn::Gt(hn::LoadU(df, f.ground + i), zero);
        Rgb base{one, one, one};
        if (p.solid) {
            base = {hn::LoadU(df, f.solid_r + i), hn::LoadU(df, f.solid_g + i), hn::LoadU(df, f.solid_b + i)};
        } else if (p.texture && !hn::AllTrue(df, ground)) {
            base = sample(t, p.filter, hn::LoadU(df, f.attr[kU] + i), hn::LoadU(df, f.attr[kV] + i),
                          hn::LoadU(df, f.dudx + i), hn::LoadU(df, f.dvdx + i), hn::LoadU(df, f.dudy + i),
                          hn::LoadU(df, f.dvdy + i));
        }
        const VF albedo = hn::Set(df, p.ground_albedo);
        base = {hn::IfThenElse(ground, albedo, base.r), hn::IfThenElse(ground, albedo, base.g),
                hn::IfThenElse(ground, albedo, base.b)};
        Rgb c = base;
        if (p.phong) {
            const VF ndl = hn::Max(zero, dot(n, light));
            const Vec3 h = normalize_or(
                {hn::Add(light.x, view.x), hn::Add(light.y, view.y), hn::Add(light.z, view.z)}, n);
            const VF s = hn::Max(zero, dot(n, h));
            const VF spec = hn::IfThenElseZero(hn::Gt(ndl, zero), power(s, p.shininess));
            const VF kdn = hn::Mul(hn::Set(df, p.kd), ndl), ka = hn::Set(df, p.ka);
            const VF ks = hn::Mul(hn::Set(df, p.ks), spec);
            c = {hn::Add(hn::Mul(ka, base.r), hn::Add(hn::Mul(kdn, base.r), ks)),
                 hn::Add(hn::Mul(ka, base.g), hn::Add(hn::Mul(kdn, base.g), ks)),
                 hn::Add(hn::Mul(ka, base.b), hn::Add(hn::Mul(kdn, base.b), ks))};
        }
        hn::StoreU(c.r, df, f.r + i);
        hn::StoreU(c.g, df, f.g + i);
        hn::StoreU(c.b, df, f.b + i);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace texgraph::fragment
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texgraph::fragment {

HWY_EXPORT(Interpolate);
HWY_EXPORT(Shade);

Fragments::Fragments(size_t capacity) {
    const size_t stride = capacity + kSlack;
    constexpr size_t kFloatArrays = kAttributes + 4 + 3 + 3 + 1;
    m_floats = std::make_unique<float[]>(stride * kFloatArrays);
    m_ints = std::make_unique<int32_t[]>(stride * 3);
    float* fp = m_floats.get();
    auto next = [&] {
        float* a = fp;
        fp += stride;
        return a;
    };
    for (auto& a : attr) a = next();
    dudx = next(), dvdx = next(), dudy = next(), dvdy = next();
    solid_r = next(), solid_g = next(), solid_b = next();
    r = next(), g = next(), b = next();
    ground = next();
    x = m_ints.get(), y = x + stride, slot = y + stride;
}

void make_record(const SourcePlanes& planes, const glm::vec3* positions, const glm::vec3* normals,
                 const glm::vec2* uvs, const glm::vec4* tangents, bool ground, float* record) {
    const glm::vec3 n0(planes.n0), nx(planes.nx), ny(planes.ny);
    auto put = [&](int attribute, const glm::vec3& corners) {
        float* r = record + 4 * attribute;
        r[0] = glm::dot(n0, corners);
        r[1] = glm::dot(nx, corners);
        r[2] = glm::dot(ny, corners);
        r[3] = 0.0f;
    };
    for (int c = 0; c < 3; ++c) {
        if (positions) put(kPx + c, {positions[0][c], positions[1][c], positions[2][c]});
        put(kNx + c, {normals[0][c], normals[1][c], normals[2][c]});
    }
    for (int c = 0; c < 2; ++c) put(kU + c, {uvs[0][c], uvs[1][c], uvs[2][c]});
    if (tangents)
        for (int c = 0; c < 4; ++c) put(kTx + c, {tangents[0][c], tangents[1][c], tangents[2][c]});
    record[kRecordD] = static_cast<float>(planes.d0);
    record[kRecordD + 1] = static_cast<float>(planes.ddx);
    record[kRecordD + 2] = static_cast<float>(planes.ddy);
    record[kRecordRx] = static_cast<float>(planes.rx);
    record[kRecordRy] = static_cast<float>(planes.ry);
    record[kRecordGround] = ground ? 1.0f : 0.0f;
    record[kRecordGround + 1] = record[kRecordGround + 2] = 0.0f;
}

void interpolate(const float* records, Fragments& f, bool with_position, bool with_tangent) {
    HWY_DYNAMIC_DISPATCH(Interpolate)(records, f, with_position, with_tangent);
}
void shade(const ShadeParams& params, Fragments& f) { HWY_DYNAMIC_DISPATCH(Shade)(params, f); }

}  // namespace texgraph::fragment
#endif  // HWY_ONCE
