// Cellular (Worley) noise: feature points inside their cells, F1 and F2 against a brute
// force over every cell that could matter, analytic values of the regular grid, periods,
// and every SIMD target of the block kernel against the reference.

#include "noise/cellular.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

#include "graph/program.hpp"
#include "noise/perlin.hpp"
#include "test_util.hpp"

namespace texgraph::noise {
namespace {

using test::for_each_simd_target;
using test::Points;
using test::random_points;

constexpr CellularMetric kMetrics[] = {CellularMetric::Euclidean, CellularMetric::Manhattan,
                                       CellularMetric::Chebyshev};
const char* metric_name(CellularMetric m) {
    return m == CellularMetric::Euclidean ? "euclidean"
                                          : (m == CellularMetric::Manhattan ? "manhattan" : "chebyshev");
}

struct Brute {
    double f1, f2, value;
    bool f2_outside_3x3x3;  // the second nearest point lies beyond the 3x3x3 block
};

// F1, F2 and the nearest cell's value over the 11x11x11 cells around p (radius 5: no
// point of a farther cell is within 4 cells in any axis, farther than any F2 can be).
Brute brute_force(const CellularParams& prm, const double p[3]) {
    const int64_t c[3] = {static_cast<int64_t>(std::floor(p[0])), static_cast<int64_t>(std::floor(p[1])),
                          static_cast<int64_t>(std::floor(p[2]))};
    Brute b{INFINITY, INFINITY, 0.0, false};
    bool nearest_outside = false;
    for (int kz = -5; kz <= 5; ++kz)
        for (int ky = -5; ky <= 5; ++ky)
            for (int kx = -5; kx <= 5; ++kx) {
                const FeaturePoint fp = cellular_feature_point(prm, c[0] + kx, c[1] + ky, c[2] + kz);
                const double d = cellular_distance(prm.metric, fp.position[0] - p[0], fp.position[1] - p[1],
                                                   fp.position[2] - p[2]);
                const bool outside = std::max({std::abs(kx), std::abs(ky), std::abs(kz)}) > 1;
                if (d < b.f1) {
                    b.f2 = b.f1;
                    b.f2_outside_3x3x3 = nearest_outside;
                    b.f1 = d;
                    b.value = fp.value;
                    nearest_outside = outside;
                } else if (d < b.f2) {
                    b.f2 = d;
                    b.f2_outside_3x3x3 = outside;
                }
            }
    return b;
}

TEST(CellularFeaturePoint, LiesInItsCellAndRepeatsWithThePeriod) {
    CellularParams prm;
    prm.lattice.seed = 3;
    prm.lattice.period = {4, 5, 0};
    for (float jitter : {0.0f, 0.5f, 1.0f}) {
        prm.jitter = jitter;
        for (int64_t X = -6; X < 6; ++X)
            for (int64_t Y = -6; Y < 6; ++Y) {
                const FeaturePoint a = cellular_feature_point(prm, X, Y, 2);
                EXPECT_GE(a.position[0], X);
                EXPECT_LE(a.position[0], X + 1);
                EXPECT_GE(a.position[1], Y);
                EXPECT_LE(a.position[1], Y + 1);
                EXPECT_GE(a.value, 0.0);
                EXPECT_LT(a.value, 1.0);
                // Jitter j keeps the point within j/2 of the cell centre.
                EXPECT_LE(std::fabs(a.position[2] - 2.5), 0.5 * jitter + 1e-7);
                const FeaturePoint b = cellular_feature_point(prm, X + 4, Y - 5, 2);
                EXPECT_DOUBLE_EQ(b.position[0], a.position[0] + 4);
                EXPECT_DOUBLE_EQ(b.position[1], a.position[1] - 5);
                EXPECT_DOUBLE_EQ(b.position[2], a.position[2]);
                EXPECT_EQ(b.value, a.value);
            }
    }
}

TEST(CellularReference, EqualsBruteForceForEveryMetricAndJitter) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> d(-20.0, 20.0);
    for (CellularMetric metric : kMetrics)
        for (float jitter : {0.0f, 0.3f, 0.7f, 1.0f}) {
            SCOPED_TRACE(std::string(metric_name(metric)) + " jitter " + std::to_string(jitter));
            CellularParams prm;
            prm.metric = metric;
            prm.jitter = jitter;
            prm.lattice.seed = 5;
            prm.lattice.period = jitter == 0.7f ? std::array<int, 3>{3, 4, 2} : std::array<int, 3>{};
            int beyond = 0;
            for (int i = 0; i < 600; ++i) {
                const double p[3] = {d(rng), d(rng), d(rng)};
                const Brute b = brute_force(prm, p);
                const CellularSample s = cellular_reference(prm, p[0], p[1], p[2]);
                ASSERT_NEAR(s.f1, b.f1, 1e-12) << p[0] << " " << p[1] << " " << p[2];
                ASSERT_NEAR(s.f2, b.f2, 1e-12) << p[0] << " " << p[1] << " " << p[2];
                ASSERT_GE(s.f2, s.f1);
                if (b.f2 - b.f1 > 1e-9) {
                    EXPECT_EQ(s.value, b.value);
                }
                beyond += b.f2_outside_3x3x3;
            }
            // With a full jitter the second nearest Manhattan point is sometimes beyond the
            // 3x3x3 block (so the shell search is exercised); never for a regular grid.
            if (jitter == 0.0f) {
                EXPECT_EQ(beyond, 0);
            }
            if (jitter == 1.0f && metric == CellularMetric::Manhattan) {
                EXPECT_GT(beyond, 0);
            }
        }
}

TEST(CellularReference, RegularGridIsTheDistanceToTheCellCentre) {
    CellularParams prm;
    prm.jitter = 0.0f;
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> d(-10.0, 10.0);
    for (CellularMetric metric : kMetrics) {
        prm.metric = metric;
        for (int i = 0; i < 500; ++i) {
            const double x = d(rng), y = d(rng), z = d(rng);
            const double fx = x - std::floor(x) - 0.5, fy = y - std::floor(y) - 0.5,
                         fz = z - std::floor(z) - 0.5;
            EXPECT_NEAR(cellular_reference(prm, x, y, z).f1, cellular_distance(metric, fx, fy, fz), 1e-12);
        }
    }
    // Halfway between two centres F1 = F2.
    prm.metric = CellularMetric::Euclidean;
    const CellularSample s = cellular_reference(prm, 1.0, 0.5, 0.5);
    EXPECT_NEAR(s.f1, 0.5, 1e-12);
    EXPECT_NEAR(s.f2, 0.5, 1e-12);
}

TEST(CellularReference, PeriodicNoiseRepeatsAndSeedsMatter) {
    CellularParams prm;
    prm.lattice.period = {3, 5, 2};
    prm.lattice.seed = 8;
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> d(-10.0, 10.0);
    int differ = 0;
    for (int i = 0; i < 300; ++i) {
        const double x = d(rng), y = d(rng), z = d(rng);
        const CellularSample a = cellular_reference(prm, x, y, z);
        const CellularSample b = cellular_reference(prm, x + 3, y - 5, z + 4);
        EXPECT_NEAR(a.f1, b.f1, 1e-9);
        EXPECT_NEAR(a.f2, b.f2, 1e-9);
        CellularParams other = prm;
        other.lattice.seed = 9;
        differ += cellular_reference(other, x, y, z).f1 != a.f1;
    }
    EXPECT_GT(differ, 290);
}

// Lattice coordinates exact in float (see simplex_test.cpp): frequencies 2, 1, 0.5.
TEST(CellularBlock, EveryTargetMatchesTheReferenceForEveryOutput) {
    const size_t n = 1024;
    const Points pts = random_points(n, -12.0f, 12.0f, 6);
    for (CellularMetric metric : kMetrics)
        for (float jitter : {0.0f, 0.6f, 1.0f}) {
            CellularParams prm;
            prm.metric = metric;
            prm.jitter = jitter;
            prm.lattice.frequency = {2.0f, 1.0f, 0.5f};
            prm.lattice.seed = 13;
            prm.lattice.period = jitter == 0.6f ? std::array<int, 3>{5, 1, 3} : std::array<int, 3>{};
            std::vector<CellularSample> ref(n);
            for (size_t i = 0; i < n; ++i)
                ref[i] = cellular_reference(prm, 2.0 * pts.x[i], pts.y[i], 0.5 * pts.z[i]);
            for_each_simd_target([&] {
                for (CellularOutput output : {CellularOutput::F1, CellularOutput::F2,
                                              CellularOutput::F2MinusF1, CellularOutput::CellValue}) {
                    prm.output = output;
                    std::vector<float> out(n);
                    cellular_block(prm, pts.x.data(), pts.y.data(), pts.z.data(), n, out.data());
                    for (size_t i = 0; i < n; ++i) {
                        const CellularSample& r = ref[i];
                        const double want = output == CellularOutput::F1          ? r.f1
                                            : output == CellularOutput::F2        ? r.f2
                                            : output == CellularOutput::F2MinusF1 ? r.f2 - r.f1
                                                                                  : r.value;
                        // The nearest cell is ambiguous only where F1 and F2 (nearly) tie.
                        if (output == CellularOutput::CellValue && r.f2 - r.f1 < 1e-4) continue;
                        ASSERT_NEAR(out[i], want, 1e-5) << metric_name(metric) << " jitter " << jitter
                                                        << " output " << int(output) << " point " << i;
                    }
                }
            });
        }
}

TEST(CellularBlock, PlanarPathEqualsTheVolumeSliceOnEveryTarget) {
    const size_t n = 1024;
    const Points pts = random_points(n, 0.0f, 1.0f, 5);
    for (float z : {0.0f, 0.61f}) {
        const std::vector<float> zs(n, z);
        CellularParams prm;
        prm.lattice.frequency = {8.0f, 8.0f, 8.0f};
        prm.lattice.period = {8, 8, 8};
        prm.output = CellularOutput::F2MinusF1;
        for_each_simd_target([&] {
            std::vector<float> planar(n), volume(n);
            cellular_block_planar(prm, pts.x.data(), pts.y.data(), z, n, planar.data());
            cellular_block(prm, pts.x.data(), pts.y.data(), zs.data(), n, volume.data());
            EXPECT_EQ(std::memcmp(planar.data(), volume.data(), n * sizeof(float)), 0);
        });
    }
}

TEST(CellularBlock, ResultOfAPointDoesNotDependOnItsNeighboursInTheBlock) {
    // A point's search may visit more cells when a neighbour in its vector needs them; that
    // must not change its value.
    const size_t n = 512;
    const Points pts = random_points(n, -10.0f, 10.0f, 9);
    CellularParams prm;
    prm.output = CellularOutput::F2;
    prm.metric = CellularMetric::Manhattan;
    for_each_simd_target([&] {
        std::vector<float> out(n);
        cellular_block(prm, pts.x.data(), pts.y.data(), pts.z.data(), n, out.data());
        for (size_t i = 0; i < n; i += 37) {
            std::vector<float> x(16, pts.x[i]), y(16, pts.y[i]), z(16, pts.z[i]), one(16);
            cellular_block(prm, x.data(), y.data(), z.data(), 16, one.data());
            EXPECT_EQ(one[0], out[i]) << i;
        }
    });
}

TEST(CellularBlock, AnyInputGivesFiniteValues) {
    const float bad[] = {NAN, INFINITY, -INFINITY, 3e38f, -3e38f, 1e9f, 0.5f, -7.25f};
    std::vector<float> x, y, z;
    for (float a : bad)
        for (float b : bad) {
            x.push_back(a);
            y.push_back(b);
            z.push_back(b);
        }
    CellularParams prm;
    prm.lattice.period = {3, 3, 3};
    prm.output = CellularOutput::F2;
    for_each_simd_target([&] {
        std::vector<float> out(x.size());
        cellular_block(prm, x.data(), y.data(), z.data(), x.size(), out.data());
        for (float v : out) EXPECT_TRUE(std::isfinite(v) && v >= 0.0f) << v;
    });
}

// --- 2D form ---------------------------------------------------------------------------

TEST(Cellular2Reference, EqualsBruteForceOverTheCellsOfThePlane) {
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> d(-20.0, 20.0);
    for (CellularMetric metric : kMetrics)
        for (float jitter : {0.0f, 0.5f, 1.0f}) {
            SCOPED_TRACE(std::string(metric_name(metric)) + " jitter " + std::to_string(jitter));
            CellularParams prm;
            prm.metric = metric;
            prm.jitter = jitter;
            prm.lattice.seed = 6;
            prm.lattice.period = jitter == 0.5f ? std::array<int, 3>{3, 2, 0} : std::array<int, 3>{};
            for (int i = 0; i < 1000; ++i) {
                const double x = d(rng), y = d(rng);
                const auto X = static_cast<int64_t>(std::floor(x)), Y = static_cast<int64_t>(std::floor(y));
                double f1 = INFINITY, f2 = INFINITY;
                for (int ky = -5; ky <= 5; ++ky)
                    for (int kx = -5; kx <= 5; ++kx) {
                        const FeaturePoint fp = cellular_feature_point(prm, X + kx, Y + ky, 0);
                        const double dist =
                            cellular_distance(metric, fp.position[0] - x, fp.position[1] - y, 0.0);
                        if (dist < f1) {
                            f2 = f1;
                            f1 = dist;
                        } else {
                            f2 = std::min(f2, dist);
                        }
                    }
                const CellularSample s = cellular2_reference(prm, x, y);
                ASSERT_NEAR(s.f1, f1, 1e-12);
                ASSERT_NEAR(s.f2, f2, 1e-12);
            }
        }
}

TEST(Cellular2Block, EveryTargetMatchesTheReference) {
    const size_t n = 1024;
    const Points pts = random_points(n, -12.0f, 12.0f, 16);
    for (CellularMetric metric : kMetrics) {
        CellularParams prm;
        prm.metric = metric;
        prm.lattice.frequency = {2.0f, 0.5f, 1.0f};
        prm.lattice.period = {5, 2, 0};
        prm.lattice.seed = 3;
        std::vector<CellularSample> ref(n);
        for (size_t i = 0; i < n; ++i) ref[i] = cellular2_reference(prm, 2.0 * pts.x[i], 0.5 * pts.y[i]);
        for_each_simd_target([&] {
            for (CellularOutput output :
                 {CellularOutput::F1, CellularOutput::F2MinusF1, CellularOutput::CellValue}) {
                prm.output = output;
                std::vector<float> out(n);
                cellular2_block(prm, pts.x.data(), pts.y.data(), n, out.data());
                for (size_t i = 0; i < n; ++i) {
                    const CellularSample& r = ref[i];
                    if (output == CellularOutput::CellValue && r.f2 - r.f1 < 1e-4) continue;
                    const double want = output == CellularOutput::F1          ? r.f1
                                        : output == CellularOutput::F2MinusF1 ? r.f2 - r.f1
                                                                              : r.value;
                    ASSERT_NEAR(out[i], want, 1e-5)
                        << metric_name(metric) << " output " << int(output) << " " << i;
                }
            }
        });
    }
}

// Through the graph: the 2D form ignores z and tiles; the 3D form's plane path is its slice.
TEST(CellularNode, TwoDimensionalFormIgnoresZAndTiles) {
    auto p = test::compile_ok(R"({"texgraph": 1, "nodes": {
        "c": {"type": "cellular", "frequency": [5, 3, 2], "dimensions": "2d", "output": "f2_minus_f1"}},
        "outputs": {"out": "c"}})");
    ASSERT_TRUE(p);
    constexpr size_t n = 64;
    alignas(64) float x[2][n], y[2][n], z[2][n];
    for (size_t i = 0; i < n; ++i) {
        x[0][i] = 0.013f + 0.0151f * i;
        y[0][i] = 0.977f - 0.0149f * i;
        z[0][i] = 0.0f;
        x[1][i] = x[0][i] - 1.0f;
        y[1][i] = y[0][i] + 1.0f;
        z[1][i] = 0.3f + 0.05f * i;
    }
    EvalContext ctx(*p);
    Block b0 = ctx.block(x[0], y[0], z[0], n), b1 = ctx.block(x[1], y[1], z[1], n);
    b0.z_const = true;
    const Value v0 = ctx.input(p->outputs()[0].source, b0), v1 = ctx.input(p->outputs()[0].source, b1);
    for (size_t i = 0; i < n; ++i) EXPECT_NEAR(v0.plane(0)[i], v1.plane(0)[i], 1e-4) << i;
}

}  // namespace
}  // namespace texgraph::noise
