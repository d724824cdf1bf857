#include "noise/cellular.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace texgraph::noise {

FeaturePoint cellular_feature_point(const CellularParams& params, int64_t X, int64_t Y, int64_t Z) {
    const LatticeParams& lat = params.lattice;
    const uint32_t h = lattice_hash(seed_key(lat.seed), wrap_index(X, lat.period[0]),
                                    wrap_index(Y, lat.period[1]), wrap_index(Z, lat.period[2]));
    // The offsets in float, as the block kernels compute them.
    const float j = params.jitter;
    const float half = 0.5f - 0.5f * j;
    auto at = [&](int64_t c, uint32_t bits) {
        return static_cast<double>(c) +
               static_cast<double>(half + j * static_cast<float>(unit_from_hash(bits)));
    };
    FeaturePoint p;
    p.position = {at(X, h), at(Y, h * kDrawY), at(Z, h * kDrawZ)};
    p.value = unit_from_hash(h * kDrawW);
    return p;
}

double cellular_distance(CellularMetric metric, double dx, double dy, double dz) {
    dx = std::fabs(dx);
    dy = std::fabs(dy);
    dz = std::fabs(dz);
    switch (metric) {
        case CellularMetric::Euclidean:
            return std::sqrt(dx * dx + dy * dy + dz * dz);
        case CellularMetric::Manhattan:
            return dx + dy + dz;
        case CellularMetric::Chebyshev:
            return std::max({dx, dy, dz});
    }
    return 0.0;
}

namespace {

// The search of the block kernels (see cellular_simd.cpp) in `dims` dimensions.
CellularSample search(const CellularParams& params, int dims, double x, double y, double z) {
    const double p[3] = {sanitize_lattice(x), sanitize_lattice(y), dims == 3 ? sanitize_lattice(z) : 0.0};
    int64_t c[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
        c[a] = static_cast<int64_t>(std::floor(p[a]));
        f[a] = p[a] - std::floor(p[a]);
    }
    CellularSample s;
    s.f1 = s.f2 = std::numeric_limits<double>::infinity();
    auto visit = [&](int kx, int ky, int kz) {
        const FeaturePoint fp = cellular_feature_point(params, c[0] + kx, c[1] + ky, c[2] + kz);
        const double d = cellular_distance(params.metric, fp.position[0] - p[0], fp.position[1] - p[1],
                                           dims == 3 ? fp.position[2] - p[2] : 0.0);
        if (d < s.f1) {
            s.f2 = s.f1;
            s.f1 = d;
            s.value = fp.value;
        } else {
            s.f2 = std::min(s.f2, d);
        }
    };
    // The 3x3x3 (3x3) block, then shells of growing radius R while some cell of the shell
    // may be nearer than F2.
    const int layer = dims == 3 ? 1 : 0;
    for (int kz = -layer; kz <= layer; ++kz)
        for (int ky = -1; ky <= 1; ++ky)
            for (int kx = -1; kx <= 1; ++kx) visit(kx, ky, kz);
    for (int R = 2; R <= 5; ++R) {
        bool need[3][2] = {};
        bool any = false;
        for (int a = 0; a < dims; ++a) {
            need[a][0] = s.f2 > R - 1 + f[a];  // the slab k_a = -R
            need[a][1] = s.f2 > R - f[a];      // the slab k_a = +R
            any = any || need[a][0] || need[a][1];
        }
        if (!any) break;
        const int rz = dims == 3 ? R : 0;
        for (int kz = -rz; kz <= rz; ++kz)
            for (int ky = -R; ky <= R; ++ky)
                for (int kx = -R; kx <= R; ++kx) {
                    const int k[3] = {kx, ky, kz};
                    bool on_shell = false, skip = false;
                    for (int a = 0; a < dims; ++a) {
                        if (k[a] == -R || k[a] == R) {
                            on_shell = true;
                            skip = skip || !need[a][k[a] == R ? 1 : 0];
                        }
                    }
                    if (on_shell && !skip) visit(kx, ky, kz);
                }
    }
    return s;
}

}  // namespace

CellularSample cellular_reference(const CellularParams& params, double x, double y, double z) {
    return search(params, 3, x, y, z);
}

CellularSample cellular2_reference(const CellularParams& params, double x, double y) {
    return search(params, 2, x, y, 0.0);
}

}  // namespace texgraph::noise
