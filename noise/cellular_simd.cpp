// Block kernel of cellular noise (noise/cellular.hpp), compiled once per instruction set by
// Google Highway and dispatched at run time; noise/cellular.cpp holds the double reference.
//
// Why the search is exact. A point p lies in cell c with fractions f in [0, 1)^3. The
// feature point of cell c + k lies in the closed box [c + k, c + k + 1] (jitter <= 1). In
// every metric used here (Euclidean, Manhattan, Chebyshev) a distance is at least its
// largest single-axis difference, so every point of a cell with k_a = +R is at least
// R - f_a away, and every point of a cell with k_a = -R at least R - 1 + f_a. The kernel
// visits the 3x3x3 block around c, then shells of radius R = 2, 3, ... (the cells with
// max |k_a| = R): the shell's six slabs (k_a = +-R) are skipped when every lane's current
// F2 (F1 when only F1 or the cell value is asked for) is within the slab's bound, and a
// cell is visited unless one of its slabs is skipped. A skipped cell cannot hold a point
// nearer than what the lane has, so F1 and F2 are exact; visiting cells a lane does not
// need changes nothing for it (its distances there are not smaller), so a lane's result
// never depends on its neighbours in the vector. The search ends at the first shell with
// all six slabs skipped, and no later than R = 5: the two cells with the smallest largest
// distance from p (p's own cell and its nearest face neighbour) bound F2 by 3.5 cells in
// Manhattan (less in the other metrics), below that shell's bound of 4. The 2D form is the
// same with two axes (F2 below 2.5 cells, the bound of shell 4 being 3).

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "noise/cellular_simd.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep

#include "hwy/highway.h"
#include "noise/cellular.hpp"
#include "noise/lattice_simd-inl.h"

HWY_BEFORE_NAMESPACE();
namespace texgraph::noise {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;
using namespace lattice;  // NOLINT: the vector types of this file

constexpr int kMaxShell = 5;

// The distance in the metric; Euclidean distances are squared until the end.
template <CellularMetric kMetric>
HWY_INLINE VF metric_distance(VF dx, VF dy, VF dz) {
    if constexpr (kMetric == CellularMetric::Euclidean) {
        return hn::MulAdd(dz, dz, hn::MulAdd(dy, dy, hn::Mul(dx, dx)));
    } else if constexpr (kMetric == CellularMetric::Manhattan) {
        return hn::Add(hn::Add(hn::Abs(dx), hn::Abs(dy)), hn::Abs(dz));
    } else {
        return hn::Max(hn::Max(hn::Abs(dx), hn::Abs(dy)), hn::Abs(dz));
    }
}

// kDims 3: the volume noise; 2: the plane's own noise, over the cells of the layer Z = 0 with
// z ignored (the same argument with two axes).
template <int kDims, CellularMetric kMetric, CellularOutput kOutput>
void CellularImpl(const CellularParams& prm, const float* HWY_RESTRICT xs, const float* HWY_RESTRICT ys,
                  const float* HWY_RESTRICT zs, bool planar, float z_value, size_t n, float* HWY_RESTRICT out,
                  float scale) {
    const DF df;
    const DU du;
    const size_t N = hn::Lanes(df);
    constexpr bool kNeedF2 = kOutput == CellularOutput::F2 || kOutput == CellularOutput::F2MinusF1;
    constexpr bool kSquared = kMetric == CellularMetric::Euclidean;
    const LatticeParams& lat = prm.lattice;
    VF freq[3], offset[3], period[3], inv_period[3];
    bool periodic[3];
    for (int a = 0; a < 3; ++a) {
        freq[a] = hn::Set(df, lat.frequency[a] * scale);
        offset[a] = hn::Set(df, lat.offset[a]);
        const int p =
            lat.period[a] > 0 ? (lat.period[a] < kMaxHashPeriod ? lat.period[a] : kMaxHashPeriod) : 0;
        periodic[a] = p > 0;
        period[a] = hn::Set(df, static_cast<float>(p));
        inv_period[a] = hn::Set(df, p > 0 ? 1.0f / static_cast<float>(p) : 0.0f);
    }
    const VU hash_mul[3] = {hn::Set(du, kHashX), hn::Set(du, kHashY), hn::Set(du, kHashZ)};
    const VU key = hn::Set(du, seed_key(lat.seed));
    const VU draw_y = hn::Set(du, kDrawY), draw_z = hn::Set(du, kDrawZ), draw_w = hn::Set(du, kDrawW);
    const float jitter = prm.jitter < 0.0f ? 0.0f : (prm.jitter > 1.0f ? 1.0f : prm.jitter);
    const VF jit = hn::Set(df, jitter);
    const float half = 0.5f - 0.5f * jitter;
    const VF inf = hn::Set(df, hwy::HighestValue<float>());

    for (size_t i = 0; i < n; i += N) {
        VF f[3], cell[3];
        const VF p[3] = {
            lattice_coord(df, hn::LoadU(df, xs + i), freq[0], offset[0]),
            lattice_coord(df, hn::LoadU(df, ys + i), freq[1], offset[1]),
            lattice_coord(df, planar ? hn::Set(df, z_value) : hn::LoadU(df, zs + i), freq[2], offset[2])};
        for (int a = 0; a < 3; ++a) {
            const VF c = hn::Floor(p[a]);
            f[a] = hn::Sub(p[a], c);
            cell[a] = periodic[a] ? wrap(df, c, period[a], inv_period[a]) : c;
        }
        // Per axis and offset k in [-R, R]: the cell's hash term and the feature point's
        // position before jitter, relative to p (filled as the search grows).
        VU term[3][2 * kMaxShell + 1];
        VF rel[3][2 * kMaxShell + 1];
        auto fill = [&](int k) {
            for (int a = 0; a < 3; ++a) {
                VF c = hn::Add(cell[a], hn::Set(df, static_cast<float>(k)));
                if (periodic[a]) c = wrap(df, c, period[a], inv_period[a]);
                term[a][k + kMaxShell] = hn::Mul(int_bits(df, c), hash_mul[a]);
                rel[a][k + kMaxShell] = hn::Sub(hn::Set(df, static_cast<float>(k) + half), f[a]);
            }
        };
        VF best1 = inf, best2 = inf, value = hn::Zero(df);
        auto visit = [&](int kx, int ky, int kz) {
            const VU h = finalize(du, hn::Add(hn::Add(key, term[0][kx + kMaxShell]),
                                              hn::Add(term[1][ky + kMaxShell], term[2][kz + kMaxShell])));
            const VF dx = hn::MulAdd(jit, unit_float(df, h), rel[0][kx + kMaxShell]);
            const VF dy = hn::MulAdd(jit, unit_float(df, hn::Mul(h, draw_y)), rel[1][ky + kMaxShell]);
            const VF dz = kDims == 2
                              ? hn::Zero(df)
                              : hn::MulAdd(jit, unit_float(df, hn::Mul(h, draw_z)), rel[2][kz + kMaxShell]);
            const VF d = metric_distance<kMetric>(dx, dy, dz);
            const auto nearer = hn::Lt(d, best1);
            if constexpr (kNeedF2) best2 = hn::IfThenElse(nearer, best1, hn::Min(best2, d));
            if constexpr (kOutput == CellularOutput::CellValue)
                value = hn::IfThenElse(nearer, unit_float(df, hn::Mul(h, draw_w)), value);
            best1 = hn::IfThenElse(nearer, d, best1);
        };
        for (int k = -1; k <= 1; ++k) fill(k);
        constexpr int kLayer = kDims == 3 ? 1 : 0;  // z offsets -kLayer..kLayer
        for (int kz = -kLayer; kz <= kLayer; ++kz)
            for (int ky = -1; ky <= 1; ++ky)
                for (int kx = -1; kx <= 1; ++kx) visit(kx, ky, kz);

        for (int R = 2; R <= kMaxShell; ++R) {
            const VF worst = kNeedF2 ? best2 : best1;
            bool need[3][2] = {};
            bool any = false;
            for (int a = 0; a < kDims; ++a) {
                VF lo = hn::Add(hn::Set(df, static_cast<float>(R - 1)), f[a]);  // slab k_a = -R
                VF hi = hn::Sub(hn::Set(df, static_cast<float>(R)), f[a]);      // slab k_a = +R
                if (kSquared) {
                    lo = hn::Mul(lo, lo);
                    hi = hn::Mul(hi, hi);
                }
                need[a][0] = !hn::AllTrue(df, hn::Le(worst, lo));
                need[a][1] = !hn::AllTrue(df, hn::Le(worst, hi));
                any = any || need[a][0] || need[a][1];
            }
            if (!any) break;
            fill(-R);
            fill(R);
            const int rz = kDims == 3 ? R : 0;
            for (int kz = -rz; kz <= rz; ++kz)
                for (int ky = -R; ky <= R; ++ky)
                    for (int kx = -R; kx <= R; ++kx) {
                        const int k[3] = {kx, ky, kz};
                        bool on_shell = false, skip = false;
                        for (int a = 0; a < kDims; ++a)
                            if (k[a] == -R || k[a] == R) {
                                on_shell = true;
                                skip = skip || !need[a][k[a] == R ? 1 : 0];
                            }
                        if (on_shell && !skip) visit(kx, ky, kz);
                    }
        }

        VF result;
        const VF d1 = kSquared ? hn::Sqrt(best1) : best1;
        if constexpr (kOutput == CellularOutput::F1) {
            result = d1;
        } else if constexpr (kOutput == CellularOutput::CellValue) {
            result = value;
        } else {
            const VF d2 = kSquared ? hn::Sqrt(best2) : best2;
            result = kOutput == CellularOutput::F2 ? d2 : hn::Sub(d2, d1);
        }
        hn::StoreU(result, df, out + i);
    }
}

template <int kDims, CellularMetric kMetric>
void CellularMetricImpl(const CellularParams& prm, const float* xs, const float* ys, const float* zs,
                        bool planar, float z_value, size_t n, float* out, float scale) {
    switch (prm.output) {
        case CellularOutput::F1:
            return CellularImpl<kDims, kMetric, CellularOutput::F1>(prm, xs, ys, zs, planar, z_value, n, out,
                                                                    scale);
        case CellularOutput::F2:
            return CellularImpl<kDims, kMetric, CellularOutput::F2>(prm, xs, ys, zs, planar, z_value, n, out,
                                                                    scale);
        case CellularOutput::F2MinusF1:
            return CellularImpl<kDims, kMetric, CellularOutput::F2MinusF1>(prm, xs, ys, zs, planar, z_value,
                                                                           n, out, scale);
        case CellularOutput::CellValue:
            return CellularImpl<kDims, kMetric, CellularOutput::CellValue>(prm, xs, ys, zs, planar, z_value,
                                                                           n, out, scale);
    }
}

template <int kDims>
void CellularDims(const CellularParams& prm, const float* xs, const float* ys, const float* zs, bool planar,
                  float z_value, size_t n, float* out, float scale) {
    switch (prm.metric) {
        case CellularMetric::Euclidean:
            return CellularMetricImpl<kDims, CellularMetric::Euclidean>(prm, xs, ys, zs, planar, z_value, n,
                                                                        out, scale);
        case CellularMetric::Manhattan:
            return CellularMetricImpl<kDims, CellularMetric::Manhattan>(prm, xs, ys, zs, planar, z_value, n,
                                                                        out, scale);
        case CellularMetric::Chebyshev:
            return CellularMetricImpl<kDims, CellularMetric::Chebyshev>(prm, xs, ys, zs, planar, z_value, n,
                                                                        out, scale);
    }
}

void Cellular(const CellularParams& prm, const float* xs, const float* ys, const float* zs, bool planar,
              float z_value, size_t n, float* out, float scale) {
    CellularDims<3>(prm, xs, ys, zs, planar, z_value, n, out, scale);
}

void Cellular2(const CellularParams& prm, const float* xs, const float* ys, size_t n, float* out,
               float scale) {
    CellularDims<2>(prm, xs, ys, nullptr, true, 0.0f, n, out, scale);
}

}  // namespace HWY_NAMESPACE
}  // namespace texgraph::noise
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texgraph::noise {

HWY_EXPORT(Cellular);
HWY_EXPORT(Cellular2);

void cellular2_block(const CellularParams& params, const float* x, const float* y, size_t n, float* out,
                     float scale) {
    HWY_DYNAMIC_DISPATCH(Cellular2)(params, x, y, n, out, scale);
}

void cellular_block(const CellularParams& params, const float* x, const float* y, const float* z, size_t n,
                    float* out, float scale) {
    HWY_DYNAMIC_DISPATCH(Cellular)(params, x, y, z, false, 0.0f, n, out, scale);
}

void cellular_block_planar(const CellularParams& params, const float* x, const float* y, float z_value,
                           size_t n, float* out, float scale) {
    HWY_DYNAMIC_DISPATCH(Cellular)(params, x, y, nullptr, true, z_value, n, out, scale);
}

}  // namespace texgraph::noise
#endif  // HWY_ONCE
