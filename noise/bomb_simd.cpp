// Block kernels of texture bombing (noise/bomb.hpp), compiled once per instruction set by
// Google Highway and dispatched at run time, with their scalar references. This file is
// compiled with -ffp-contract=off so that no target fuses a multiply and an add: every
// target gives the references' results bit for bit.

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "noise/bomb_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

#include <algorithm>
#include <cmath>

#include "hwy/highway.h"
#include "noise/bomb.hpp"

HWY_BEFORE_NAMESPACE();
namespace texgraph::noise {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;

void Grid(float cells, const float* HWY_RESTRICT v, size_t n, float* HWY_RESTRICT frac,
          float* HWY_RESTRICT cell) {
    const DF df;
    const size_t N = hn::Lanes(df);
    const VF c = hn::Set(df, cells), limit = hn::Set(df, 1099511627776.0f), zero = hn::Zero(df);
    for (size_t i = 0; i < n; i += N) {
        VF g = hn::Mul(hn::LoadU(df, v + i), c);
        g = hn::IfThenElseZero(hn::Lt(hn::Abs(g), limit), hn::Add(g, zero));
        const VF f = hn::Floor(g);
        hn::StoreU(hn::Sub(g, f), df, frac + i);
        hn::StoreU(f, df, cell + i);
    }
}

size_t Runs(const float* HWY_RESTRICT gx, const float* HWY_RESTRICT gy, const float* HWY_RESTRICT gz,
            size_t n, uint32_t* HWY_RESTRICT starts) {
    if (n == 0) return 0;
    const DF df;
    const hn::RebindToUnsigned<DF> du;
    const size_t N = hn::Lanes(df);
    starts[0] = 0;
    size_t m = 1;
    // Lane k of the vector at i compares point i + k + 1 with point i + k.
    auto index = hn::Iota(du, 1);
    const auto step = hn::Set(du, static_cast<uint32_t>(N));
    for (size_t i = 0; i + 1 < n; i += N) {
        auto change = hn::Or(hn::Ne(hn::LoadU(df, gx + i + 1), hn::LoadU(df, gx + i)),
                             hn::Or(hn::Ne(hn::LoadU(df, gy + i + 1), hn::LoadU(df, gy + i)),
                                    hn::Ne(hn::LoadU(df, gz + i + 1), hn::LoadU(df, gz + i))));
        if (i + 1 + N > n) change = hn::And(change, hn::FirstN(df, n - 1 - i));
        if (!hn::AllFalse(df, change))
            m += hn::CompressStore(index, hn::RebindMask(du, change), du, starts + m);
        index = hn::Add(index, step);
    }
    return m;
}

void Range(const float* HWY_RESTRICT v, size_t n, float& lo, float& hi) {
    const DF df;
    const size_t N = hn::Lanes(df);
    const VF first = hn::Set(df, v[0]);
    VF vlo = first, vhi = first;
    for (size_t i = 0; i < n; i += N) {
        VF x = hn::LoadU(df, v + i);
        if (i + N > n) x = hn::IfThenElse(hn::FirstN(df, n - i), x, first);
        vlo = hn::Min(vlo, x);
        vhi = hn::Max(vhi, x);
    }
    lo = hn::GetLane(hn::MinOfLanes(df, vlo));
    hi = hn::GetLane(hn::MaxOfLanes(df, vhi));
}

size_t Cover(const BombFrame& b, const float* HWY_RESTRICT fx, const float* HWY_RESTRICT fy,
             const float* HWY_RESTRICT fz, size_t n, int32_t first, float* HWY_RESTRICT lx,
             float* HWY_RESTRICT ly, float* HWY_RESTRICT lz, int32_t* HWY_RESTRICT sel) {
    const DF df;
    const DI di;
    const size_t N = hn::Lanes(df);
    const VF bx = hn::Set(df, b.bx), by = hn::Set(df, b.by), bz = hn::Set(df, b.bz);
    const VF m00 = hn::Set(df, b.m00), m01 = hn::Set(df, b.m01), m10 = hn::Set(df, b.m10),
             m11 = hn::Set(df, b.m11), inv = hn::Set(df, b.inv_scale);
    const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f), half = hn::Set(df, 0.5f);
    auto index = hn::Add(hn::Iota(di, 0), hn::Set(di, first));
    const auto step = hn::Set(di, static_cast<int32_t>(N));
    size_t m = 0;
    for (size_t i = 0; i < n; i += N) {
        const VF ox = hn::Sub(hn::LoadU(df, fx + i), bx);
        const VF oy = hn::Sub(hn::LoadU(df, fy + i), by);
        const VF x = hn::Add(hn::Add(hn::Mul(m00, ox), hn::Mul(m01, oy)), half);
        const VF y = hn::Add(hn::Add(hn::Mul(m10, ox), hn::Mul(m11, oy)), half);
        auto inside =
            hn::And(hn::And(hn::Ge(x, zero), hn::Le(x, one)), hn::And(hn::Ge(y, zero), hn::Le(y, one)));
        VF z = half;
        if (b.volume) {
            z = hn::Add(hn::Mul(hn::Sub(hn::LoadU(df, fz + i), bz), inv), half);
            inside = hn::And(inside, hn::And(hn::Ge(z, zero), hn::Le(z, one)));
        }
        if (i + N > n) inside = hn::And(inside, hn::FirstN(df, n - i));
        hn::CompressStore(x, inside, df, lx + m);
        hn::CompressStore(y, inside, df, ly + m);
        if (b.volume) hn::CompressStore(z, inside, df, lz + m);
        m += hn::CompressStore(index, hn::RebindMask(di, inside), di, sel + m);
        index = hn::Add(index, step);
    }
    return m;
}

// The coverage of the shape at local coordinates (x, y, z); z is read only in a volume.
HWY_INLINE VF ShapeAlpha(const BombShapeParams& s, VF x, VF y, VF z) {
    const DF df;
    const VF one = hn::Set(df, 1.0f), two = hn::Set(df, 2.0f), three = hn::Set(df, 3.0f);
    const VF zero = hn::Zero(df);
    const VF ux = hn::Sub(hn::Mul(two, x), one);
    const VF uy = hn::Sub(hn::Mul(two, y), one);
    const VF uz = s.volume ? hn::Sub(hn::Mul(two, z), one) : zero;
    VF d;
    // In a plane uz * uz is +0, and adding it to a sum of squares changes no bit: it is left out.
    switch (s.shape) {
        case BombShape::Disc: {
            const VF r2 = hn::Add(hn::Mul(ux, ux), hn::Mul(uy, uy));
            d = hn::Sqrt(s.volume ? hn::Add(r2, hn::Mul(uz, uz)) : r2);
            break;
        }
        case BombShape::Ellipse: {
            const VF ey = hn::Div(uy, hn::Set(df, s.aspect));
            const VF r2 = hn::Add(hn::Mul(ux, ux), hn::Mul(ey, ey));
            d = hn::Sqrt(s.volume ? hn::Add(r2, hn::Mul(uz, uz)) : r2);
            break;
        }
        default:
            d = hn::Max(hn::Max(hn::Abs(ux), hn::Abs(uy)), hn::Abs(uz));
            break;
    }
    VF a = one;
    if (s.softness > 0.0f) {
        const VF t = hn::Min(hn::Max(hn::Div(hn::Sub(one, d), hn::Set(df, s.softness)), zero), one);
        a = hn::Mul(hn::Mul(t, t), hn::Sub(three, hn::Mul(two, t)));
    }
    return hn::IfThenZeroElse(hn::Gt(d, one), a);
}

void Alpha(const BombShapeParams& s, const float* HWY_RESTRICT lx, const float* HWY_RESTRICT ly,
           const float* HWY_RESTRICT lz, size_t n, float* HWY_RESTRICT alpha) {
    const DF df;
    const size_t N = hn::Lanes(df);
    const VF zero = hn::Zero(df);
    for (size_t i = 0; i < n; i += N) {
        const VF z = s.volume ? hn::LoadU(df, lz + i) : zero;
        hn::StoreU(ShapeAlpha(s, hn::LoadU(df, lx + i), hn::LoadU(df, ly + i), z), df, alpha + i);
    }
}

// Stores the first `count` lanes of v (all of them when count >= N).
HWY_INLINE void StoreFirst(VF v, float* HWY_RESTRICT p, size_t count) {
    const DF df;
    if (count >= hn::Lanes(df))
        hn::StoreU(v, df, p);
    else
        hn::BlendedStore(v, hn::FirstN(df, count), df, p);
}

// Per vector of points: one pass front to back finds each lane's kept fragments (lanes that
// are full, or behind an opaque fragment, are closed), keeping the coverage of each layer
// that some lane keeps (0 in the other lanes); a second pass composites those back to front.
// A lane keeps at most kBombMaxFragments fragments, so at most that many layers per lane
// are kept.
void Topmost(const BombStackParams& p, const BombLayer* HWY_RESTRICT layers, size_t count,
             const float* HWY_RESTRICT fx, const float* HWY_RESTRICT fy, const float* HWY_RESTRICT fz,
             size_t n, int channels, float* const* HWY_RESTRICT out, float* HWY_RESTRICT front_value,
             float* HWY_RESTRICT front_id) {
    const DF df;
    const size_t N = hn::Lanes(df);
    constexpr size_t kMaxLanes = HWY_MAX_BYTES / sizeof(float);
    HWY_ALIGN float kept[kBombMaxFragments * kMaxLanes * kMaxLanes];
    uint32_t kept_layer[kBombMaxFragments * kMaxLanes];
    const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f), half = hn::Set(df, 0.5f),
             full = hn::Set(df, static_cast<float>(kBombMaxFragments));
    for (size_t i = 0; i < n; i += N) {
        const VF px = hn::LoadU(df, fx + i), py = hn::LoadU(df, fy + i);
        auto closed = hn::Not(hn::FirstN(df, n - i));
        VF kept_count = zero, value = zero, id = zero;
        size_t k = 0;
        for (size_t j = 0; j < count && !hn::AllTrue(df, closed); ++j) {
            const BombLayer& layer = layers[j];
            const BombFrame& b = layer.frame;
            const VF ox = hn::Sub(px, hn::Set(df, b.bx));
            const VF oy = hn::Sub(py, hn::Set(df, b.by));
            const VF x =
                hn::Add(hn::Add(hn::Mul(hn::Set(df, b.m00), ox), hn::Mul(hn::Set(df, b.m01), oy)), half);
            const VF y =
                hn::Add(hn::Add(hn::Mul(hn::Set(df, b.m10), ox), hn::Mul(hn::Set(df, b.m11), oy)), half);
            auto inside = hn::AndNot(closed, hn::And(hn::And(hn::Ge(x, zero), hn::Le(x, one)),
                                                     hn::And(hn::Ge(y, zero), hn::Le(y, one))));
            VF z = half;
            if (b.volume) {
                z = hn::Add(
                    hn::Mul(hn::Sub(hn::LoadU(df, fz + i), hn::Set(df, b.bz)), hn::Set(df, b.inv_scale)),
                    half);
                inside = hn::And(inside, hn::And(hn::Ge(z, zero), hn::Le(z, one)));
            }
            if (hn::AllFalse(df, inside)) continue;
            VF a = ShapeAlpha(p.shape, x, y, z);
            if (p.scaled) a = hn::Mul(a, hn::Set(df, p.scale));
            const auto keep = hn::And(inside, hn::Gt(a, zero));
            if (hn::AllFalse(df, keep)) continue;
            if (layer.front && (front_value || front_id)) {
                const auto first = hn::And(keep, hn::Eq(kept_count, zero));
                value = hn::IfThenElse(first, hn::Set(df, layer.value), value);
                id = hn::IfThenElse(first, hn::Set(df, layer.id), id);
            }
            kept_count = hn::Add(kept_count, hn::IfThenElseZero(keep, one));
            closed = hn::Or(closed, hn::And(keep, hn::Or(hn::Ge(a, one), hn::Ge(kept_count, full))));
            hn::Store(hn::IfThenElseZero(keep, a), df, kept + k * N);
            kept_layer[k++] = static_cast<uint32_t>(j);
        }
        for (int c = 0; c < channels; ++c) {
            VF acc = zero;
            for (size_t t = k; t-- > 0;) {
                const VF a = hn::Load(df, kept + t * N);
                const VF v = hn::Set(df, layers[kept_layer[t]].colour[c]);
                acc = hn::IfThenElse(hn::Gt(a, zero), hn::Add(hn::Mul(acc, hn::Sub(one, a)), hn::Mul(v, a)),
                                     acc);
            }
            StoreFirst(acc, out[c] + i, n - i);
        }
        if (front_value) StoreFirst(value, front_value + i, n - i);
        if (front_id) StoreFirst(id, front_id + i, n - i);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace texgraph::noise
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texgraph::noise {

HWY_EXPORT(Grid);
HWY_EXPORT(Runs);
HWY_EXPORT(Range);
HWY_EXPORT(Cover);
HWY_EXPORT(Alpha);
HWY_EXPORT(Topmost);

size_t bomb_cover(const BombFrame& bomb, const float* fx, const float* fy, const float* fz, size_t n,
                  int32_t first, float* lx, float* ly, float* lz, int32_t* sel) {
    return HWY_DYNAMIC_DISPATCH(Cover)(bomb, fx, fy, fz, n, first, lx, ly, lz, sel);
}

void bomb_alpha(const BombShapeParams& shape, const float* lx, const float* ly, const float* lz, size_t n,
                float* alpha) {
    HWY_DYNAMIC_DISPATCH(Alpha)(shape, lx, ly, lz, n, alpha);
}

void bomb_grid(float cells, const float* v, size_t n, float* frac, float* cell) {
    HWY_DYNAMIC_DISPATCH(Grid)(cells, v, n, frac, cell);
}

size_t bomb_runs(const float* gx, const float* gy, const float* gz, size_t n, uint32_t* starts) {
    return HWY_DYNAMIC_DISPATCH(Runs)(gx, gy, gz, n, starts);
}

size_t bomb_runs_reference(const float* gx, const float* gy, const float* gz, size_t n, uint32_t* starts) {
    size_t m = 0;
    for (size_t i = 0; i < n; ++i)
        if (i == 0 || gx[i] != gx[i - 1] || gy[i] != gy[i - 1] || gz[i] != gz[i - 1])
            starts[m++] = static_cast<uint32_t>(i);
    return m;
}

void bomb_range(const float* v, size_t n, float& lo, float& hi) { HWY_DYNAMIC_DISPATCH(Range)(v, n, lo, hi); }

void bomb_grid_reference(float cells, const float* v, size_t n, float* frac, float* cell) {
    for (size_t i = 0; i < n; ++i) {
        float g = v[i] * cells;
        g = std::fabs(g) < 1099511627776.0f ? g + 0.0f : 0.0f;  // + 0: no negative zero
        cell[i] = std::floor(g);
        frac[i] = g - cell[i];
    }
}

void bomb_range_reference(const float* v, size_t n, float& lo, float& hi) {
    lo = hi = v[0];
    for (size_t i = 1; i < n; ++i) {
        lo = std::min(lo, v[i]);
        hi = std::max(hi, v[i]);
    }
}

void bomb_topmost(const BombStackParams& params, const BombLayer* layers, size_t count, const float* fx,
                  const float* fy, const float* fz, size_t n, int channels, float* const* out,
                  float* front_value, float* front_id) {
    HWY_DYNAMIC_DISPATCH(Topmost)(params, layers, count, fx, fy, fz, n, channels, out, front_value, front_id);
}

namespace {

// Local coordinates of one point in a bomb's frame (bomb_cover); false outside its unit box.
bool local_point(const BombFrame& b, float fx, float fy, float fz, float& x, float& y, float& z) {
    const float ox = fx - b.bx, oy = fy - b.by;
    x = b.m00 * ox + b.m01 * oy + 0.5f;
    y = b.m10 * ox + b.m11 * oy + 0.5f;
    z = b.volume ? (fz - b.bz) * b.inv_scale + 0.5f : 0.5f;
    return x >= 0.0f && x <= 1.0f && y >= 0.0f && y <= 1.0f && z >= 0.0f && z <= 1.0f;
}

// The coverage of the shape at one point's local coordinates (bomb_alpha).
float shape_alpha(const BombShapeParams& s, float lx, float ly, float lz) {
    const float ux = 2.0f * lx - 1.0f, uy = 2.0f * ly - 1.0f;
    const float uz = s.volume ? 2.0f * lz - 1.0f : 0.0f;
    float d;
    switch (s.shape) {
        case BombShape::Disc:
            d = std::sqrt(ux * ux + uy * uy + uz * uz);
            break;
        case BombShape::Ellipse: {
            const float ey = uy / s.aspect;
            d = std::sqrt(ux * ux + ey * ey + uz * uz);
            break;
        }
        default:
            d = std::max({std::fabs(ux), std::fabs(uy), std::fabs(uz)});
            break;
    }
    float a = 1.0f;
    if (s.softness > 0.0f) {
        const float t = std::min(std::max((1.0f - d) / s.softness, 0.0f), 1.0f);
        a = t * t * (3.0f - 2.0f * t);
    }
    return d > 1.0f ? 0.0f : a;
}

}  // namespace

void bomb_topmost_reference(const BombStackParams& p, const BombLayer* layers, size_t count, const float* fx,
                            const float* fy, const float* fz, size_t n, int channels, float* const* out,
                            float* front_value, float* front_id) {
    for (size_t i = 0; i < n; ++i) {
        float as[kBombMaxFragments];
        size_t js[kBombMaxFragments];
        int kept = 0;
        float value = 0.0f, id = 0.0f;
        for (size_t j = 0; j < count; ++j) {
            float x, y, z;
            if (!local_point(layers[j].frame, fx[i], fy[i], layers[j].frame.volume ? fz[i] : 0.0f, x, y, z))
                continue;
            float a = shape_alpha(p.shape, x, y, z);
            if (p.scaled) a *= p.scale;
            if (!(a > 0.0f)) continue;
            if (kept == 0 && layers[j].front) {
                value = layers[j].value;
                id = layers[j].id;
            }
            as[kept] = a;
            js[kept] = j;
            ++kept;
            if (a >= 1.0f || kept == kBombMaxFragments) break;
        }
        for (int c = 0; c < channels; ++c) {
            float acc = 0.0f;
            for (int k = kept - 1; k >= 0; --k) acc = acc * (1.0f - as[k]) + layers[js[k]].colour[c] * as[k];
            out[c][i] = acc;
        }
        if (front_value) front_value[i] = value;
        if (front_id) front_id[i] = id;
    }
}

size_t bomb_cover_reference(const BombFrame& b, const float* fx, const float* fy, const float* fz, size_t n,
                            int32_t first, float* lx, float* ly, float* lz, int32_t* sel) {
    size_t m = 0;
    for (size_t i = 0; i < n; ++i) {
        float x, y, z;
        if (local_point(b, fx[i], fy[i], b.volume ? fz[i] : 0.0f, x, y, z)) {
            lx[m] = x;
            ly[m] = y;
            if (b.volume) lz[m] = z;
            sel[m] = first + static_cast<int32_t>(i);
            ++m;
        }
    }
    return m;
}

void bomb_alpha_reference(const BombShapeParams& s, const float* lx, const float* ly, const float* lz,
                          size_t n, float* alpha) {
    for (size_t i = 0; i < n; ++i) alpha[i] = shape_alpha(s, lx[i], ly[i], s.volume ? lz[i] : 0.0f);
}

}  // namespace texgraph::noise
#endif  // HWY_ONCE
