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

void Alpha(const BombShapeParams& s, const float* HWY_RESTRICT lx, const float* HWY_RESTRICT ly,
           const float* HWY_RESTRICT lz, size_t n, float* HWY_RESTRICT alpha) {
    const DF df;
    const size_t N = hn::Lanes(df);
    const VF one = hn::Set(df, 1.0f), two = hn::Set(df, 2.0f), three = hn::Set(df, 3.0f);
    const VF zero = hn::Zero(df), aspect = hn::Set(df, s.aspect), soft = hn::Set(df, s.softness);
    for (size_t i = 0; i < n; i += N) {
        const VF ux = hn::Sub(hn::Mul(two, hn::LoadU(df, lx + i)), one);
        const VF uy = hn::Sub(hn::Mul(two, hn::LoadU(df, ly + i)), one);
        const VF uz = s.volume ? hn::Sub(hn::Mul(two, hn::LoadU(df, lz + i)), one) : zero;
        VF d;
        switch (s.shape) {
            case BombShape::Disc:
                d = hn::Sqrt(hn::Add(hn::Add(hn::Mul(ux, ux), hn::Mul(uy, uy)), hn::Mul(uz, uz)));
                break;
            case BombShape::Ellipse: {
                const VF ey = hn::Div(uy, aspect);
                d = hn::Sqrt(hn::Add(hn::Add(hn::Mul(ux, ux), hn::Mul(ey, ey)), hn::Mul(uz, uz)));
                break;
            }
            default:
                d = hn::Max(hn::Max(hn::Abs(ux), hn::Abs(uy)), hn::Abs(uz));
                break;
        }
        VF a = one;
        if (s.softness > 0.0f) {
            const VF t = hn::Min(hn::Max(hn::Div(hn::Sub(one, d), soft), zero), one);
            a = hn::Mul(hn::Mul(t, t), hn::Sub(three, hn::Mul(two, t)));
        }
        a = hn::IfThenZeroElse(hn::Gt(d, one), a);
        hn::StoreU(a, df, alpha + i);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace texgraph::noise
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texgraph::noise {

HWY_EXPORT(Cover);
HWY_EXPORT(Alpha);

size_t bomb_cover(const BombFrame& bomb, const float* fx, const float* fy, const float* fz, size_t n,
                  int32_t first, float* lx, float* ly, float* lz, int32_t* sel) {
    return HWY_DYNAMIC_DISPATCH(Cover)(bomb, fx, fy, fz, n, first, lx, ly, lz, sel);
}

void bomb_alpha(const BombShapeParams& shape, const float* lx, const float* ly, const float* lz, size_t n,
                float* alpha) {
    HWY_DYNAMIC_DISPATCH(Alpha)(shape, lx, ly, lz, n, alpha);
}

size_t bomb_cover_reference(const BombFrame& b, const float* fx, const float* fy, const float* fz, size_t n,
                            int32_t first, float* lx, float* ly, float* lz, int32_t* sel) {
    size_t m = 0;
    for (size_t i = 0; i < n; ++i) {
        const float ox = fx[i] - b.bx, oy = fy[i] - b.by;
        const float x = b.m00 * ox + b.m01 * oy + 0.5f;
        const float y = b.m10 * ox + b.m11 * oy + 0.5f;
        const float z = b.volume ? (fz[i] - b.bz) * b.inv_scale + 0.5f : 0.5f;
        if (x >= 0.0f && x <= 1.0f && y >= 0.0f && y <= 1.0f && z >= 0.0f && z <= 1.0f) {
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
    for (size_t i = 0; i < n; ++i) {
        const float ux = 2.0f * lx[i] - 1.0f, uy = 2.0f * ly[i] - 1.0f;
        const float uz = s.volume ? 2.0f * lz[i] - 1.0f : 0.0f;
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
        alpha[i] = d > 1.0f ? 0.0f : a;
    }
}

}  // namespace texgraph::noise
#endif  // HWY_ONCE
