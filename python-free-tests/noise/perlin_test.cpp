// Improved Perlin noise: reference values, permutations, periodicity, and every SIMD
// target of the block kernels against the double-precision reference.

#include "noise/perlin.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "test_util.hpp"

namespace texgraph::noise {
namespace {

using test::for_each_simd_target;
using test::Points;
using test::random_points;

TEST(PerlinPermutation, SeedZeroIsPerlinsTable) {
    const Permutation p = make_permutation(0);
    // The first and last entries of Perlin's published table.
    EXPECT_EQ(p.p[0], 151);
    EXPECT_EQ(p.p[1], 160);
    EXPECT_EQ(p.p[2], 137);
    EXPECT_EQ(p.p[255], 180);
    // Doubled: p[i + 256] == p[i].
    for (int i = 0; i < 256; ++i) EXPECT_EQ(p.p[i], p.p[i + 256]);
}

TEST(PerlinPermutation, EverySeedGivesAPermutation) {
    for (uint32_t seed : {0u, 1u, 2u, 7u, 12345u, 2147483647u}) {
        const Permutation p = make_permutation(seed);
        std::set<int> values(p.p.begin(), p.p.begin() + 256);
        EXPECT_EQ(values.size(), 256u) << "seed " << seed;
    }
}

TEST(PerlinPermutation, SeedsAreReproducibleAndDistinct) {
    EXPECT_EQ(make_permutation(7).p, make_permutation(7).p);
    EXPECT_NE(make_permutation(7).p, make_permutation(8).p);
    EXPECT_NE(make_permutation(1).p, make_permutation(0).p);
}

TEST(PerlinReference, MatchesPerlinsPublishedValue) {
    // From Ken Perlin's reference Java implementation of improved noise.
    EXPECT_DOUBLE_EQ(improved_noise(3.14, 42, 7), 0.13691995878400012);
}

TEST(PerlinReference, IsZeroAtLatticePoints) {
    for (int x = -3; x < 3; ++x)
        for (int y = -3; y < 3; ++y) EXPECT_EQ(improved_noise(x, y, 5), 0.0);
}

TEST(PerlinReference, SeededFormWithFullPeriodEqualsPlainNoise) {
    const Permutation p = make_permutation(0);
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> d(-300.0, 300.0);
    for (int i = 0; i < 1000; ++i) {
        const double x = d(rng), y = d(rng), z = d(rng);
        EXPECT_NEAR(improved_noise(p, x, y, z), improved_noise(x, y, z), 1e-12);
    }
}

TEST(PerlinReference, PeriodicNoiseRepeatsWithItsPeriod) {
    const Permutation p = make_permutation(3);
    const std::array<int, 3> period = {5, 7, 3};
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> d(-20.0, 20.0);
    for (int i = 0; i < 1000; ++i) {
        const double x = d(rng), y = d(rng), z = d(rng);
        const double v = improved_noise(p, x, y, z, period);
        EXPECT_NEAR(improved_noise(p, x + 5, y, z, period), v, 1e-9);
        EXPECT_NEAR(improved_noise(p, x, y - 7, z, period), v, 1e-9);
        EXPECT_NEAR(improved_noise(p, x, y, z + 6, period), v, 1e-9);
    }
    // ... and is not periodic with a shorter shift.
    EXPECT_GT(std::fabs(improved_noise(p, 0.3, 0.4, 0.5, period) - improved_noise(p, 1.3, 0.4, 0.5, period)),
              1e-4);
}

TEST(PerlinReference, StatisticsOfTheDistribution) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> d(0.0, 256.0);
    double sum = 0, sum2 = 0, lo = 0, hi = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
        const double v = improved_noise(d(rng), d(rng), d(rng));
        sum += v;
        sum2 += v * v;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_NEAR(mean, 0.0, 0.005);
    EXPECT_GT(sd, 0.2);
    EXPECT_LT(sd, 0.32);
    EXPECT_GE(lo, -1.0);
    EXPECT_LE(hi, 1.0);
}

TEST(PerlinBlock, EveryTargetMatchesTheReferenceIn3D) {
    const size_t n = 4096;
    const Points pts = random_points(n, -40.0f, 40.0f, 4);
    for (uint32_t seed : {0u, 9u}) {
        for (const std::array<int, 3> period :
             {std::array<int, 3>{256, 256, 256}, std::array<int, 3>{4, 6, 3}}) {
            PerlinParams prm;
            prm.frequency = {1.7f, 0.9f, 1.3f};
            prm.offset = {0.25f, -3.0f, 11.5f};
            prm.period = period;
            const PerlinLattice lat(seed, prm);
            for_each_simd_target([&] {
                std::vector<float> out(n);
                perlin_block(lat, pts.x.data(), pts.y.data(), pts.z.data(), n, out.data());
                double worst = 0;
                for (size_t i = 0; i < n; ++i) {
                    const double ref =
                        improved_noise(lat.permutation(), double(prm.frequency[0] * pts.x[i] + prm.offset[0]),
                                       double(prm.frequency[1] * pts.y[i] + prm.offset[1]),
                                       double(prm.frequency[2] * pts.z[i] + prm.offset[2]), period);
                    worst = std::max(worst, std::fabs(ref - out[i]));
                }
                EXPECT_LT(worst, 1e-5) << "seed " << seed << " period " << period[0];
            });
        }
    }
}

TEST(PerlinBlock, EveryTargetReproducesPerlinsValue) {
    PerlinParams prm;  // frequency 1, offset 0, plain lattice
    const PerlinLattice lat(0, prm);
    for_each_simd_target([&] {
        std::vector<float> x(16, 3.14f), y(16, 42.0f), z(16, 7.0f), out(16);
        perlin_block(lat, x.data(), y.data(), z.data(), 16, out.data());
        for (float v : out) EXPECT_NEAR(v, 0.13691995878400012, 1e-5);
    });
}

TEST(PerlinBlock, PlanarPathEqualsTheVolumeSliceOnEveryTarget) {
    const size_t n = 2048;
    const Points pts = random_points(n, 0.0f, 1.0f, 5);
    const std::vector<float> zero(n, 0.0f);
    for (const std::array<int, 3> period : {std::array<int, 3>{256, 256, 256}, std::array<int, 3>{8, 8, 8}}) {
        PerlinParams prm;
        prm.frequency = {8.0f, 8.0f, 8.0f};
        prm.period = period;
        const PerlinLattice lat(5, prm);
        ASSERT_TRUE(lat.planar_fast_path(0.0f));
        for_each_simd_target([&] {
            std::vector<float> planar(n), volume(n);
            perlin_block_planar(lat, pts.x.data(), pts.y.data(), 0.0f, n, planar.data());
            perlin_block(lat, pts.x.data(), pts.y.data(), zero.data(), n, volume.data());
            for (size_t i = 0; i < n; ++i) ASSERT_NEAR(planar[i], volume[i], 1e-6) << i;
        });
    }
}

TEST(PerlinBlock, PlanarOffTheLatticePlaneUsesBothFaces) {
    PerlinParams prm;
    prm.offset = {0.0f, 0.0f, 0.5f};
    const PerlinLattice lat(0, prm);
    EXPECT_FALSE(lat.planar_fast_path(0.0f));
    std::vector<float> x(32), y(32), out(32);
    for (int i = 0; i < 32; ++i) {
        x[i] = 0.37f * i;
        y[i] = 0.11f * i;
    }
    perlin_block_planar(lat, x.data(), y.data(), 0.0f, 32, out.data());
    for (int i = 0; i < 32; ++i) EXPECT_NEAR(out[i], improved_noise(x[i], y[i], 0.5), 1e-5);
}

TEST(PerlinBlock, ResultOfAPointDoesNotDependOnItsPositionInTheBlock) {
    const size_t n = 256;
    const Points pts = random_points(n, -10.0f, 10.0f, 6);
    PerlinParams prm;
    const PerlinLattice lat(1, prm);
    std::vector<float> out(n), shifted(n + 16);
    perlin_block(lat, pts.x.data(), pts.y.data(), pts.z.data(), n, out.data());
    // The same points, 16 places later in longer arrays.
    std::vector<float> x(16, 0.5f), y(16, 0.5f), z(16, 0.5f);
    x.insert(x.end(), pts.x.begin(), pts.x.end());
    y.insert(y.end(), pts.y.begin(), pts.y.end());
    z.insert(z.end(), pts.z.begin(), pts.z.end());
    perlin_block(lat, x.data(), y.data(), z.data(), n + 16, shifted.data());
    EXPECT_EQ(std::memcmp(out.data(), shifted.data() + 16, n * sizeof(float)), 0);
}

// Rows of a bake (points sharing y and z) take the kernels' row path on every target with
// 4 lanes or more; the same points with every other one moved to another row take the
// per-lane path. Both
// must give the same bits, and the reference's values, at low and high frequencies (few or
// many cells per vector), with and without periods, in 3D and on the 2D lattice plane.
TEST(PerlinBlock, RowsGiveTheBitsOfThePerLanePathOnEveryTarget) {
    const size_t row = 256;
    for (const float freq : {0.02f, 0.3f, 1.7f}) {
        for (const std::array<int, 3> period :
             {std::array<int, 3>{256, 256, 256}, std::array<int, 3>{5, 7, 3}}) {
            PerlinParams prm;
            prm.frequency = {freq, freq, freq};
            prm.offset = {-3.25f, 0.5f, 0.0f};
            prm.period = period;
            const PerlinLattice lat(3, prm);
            for_each_simd_target([&] {
                for (int j = 0; j < 6; ++j) {
                    const float yj = 0.37f + 5.1f * j, zj = 11.3f - 2.9f * j;
                    std::vector<float> x(row), y(row, yj), z(row, zj), rows(row), planar(row);
                    for (size_t i = 0; i < row; ++i) x[i] = -40.0f + 0.31f * static_cast<float>(i);
                    perlin_block(lat, x.data(), y.data(), z.data(), row, rows.data());
                    perlin_block_planar(lat, x.data(), y.data(), 0.0f, row, planar.data());
                    // Interleaved with points of another row: no vector is a row.
                    std::vector<float> xm(2 * row), ym(2 * row), zm(2 * row), mixed(2 * row),
                        mixed2d(2 * row);
                    for (size_t i = 0; i < row; ++i) {
                        xm[2 * i] = xm[2 * i + 1] = x[i];
                        ym[2 * i] = yj;
                        ym[2 * i + 1] = yj + 1.5f;
                        zm[2 * i] = zm[2 * i + 1] = zj;
                    }
                    perlin_block(lat, xm.data(), ym.data(), zm.data(), 2 * row, mixed.data());
                    perlin_block_planar(lat, xm.data(), ym.data(), 0.0f, 2 * row, mixed2d.data());
                    for (size_t i = 0; i < row; ++i) {
                        ASSERT_EQ(std::memcmp(&rows[i], &mixed[2 * i], sizeof(float)), 0)
                            << "3D, frequency " << freq << ", row " << j << ", point " << i;
                        ASSERT_EQ(std::memcmp(&planar[i], &mixed2d[2 * i], sizeof(float)), 0)
                            << "2D, frequency " << freq << ", row " << j << ", point " << i;
                        const double lx = double(freq * x[i] + prm.offset[0]);
                        const double ly = double(freq * yj + prm.offset[1]);
                        ASSERT_NEAR(rows[i],
                                    improved_noise(lat.permutation(), lx, ly, double(freq * zj), period),
                                    1e-5);
                        ASSERT_NEAR(planar[i], improved_noise(lat.permutation(), lx, ly, 0.0, period), 1e-5);
                    }
                }
            });
        }
    }
}

// The rows' edge cases, on every target: rows on lattice planes (y and z fractions exactly
// 0, where a gradient's dot product can be -0), x on cell edges and just below them, x just
// below 0 (where the fraction rounds to 1), NaN among a row's points, vectors spanning most
// of a table's cells, and periods shorter than a table. Each row must give the bits of the
// same points taken per lane (interleaved with another row), and the reference's values.
TEST(PerlinBlock, RowsKeepThePerLaneBitsOnLatticePlanesAndCellEdges) {
    const size_t row = 192;
    std::vector<float> fine(row), coarse(row);
    for (size_t i = 0; i < row; ++i) {
        fine[i] = -2.0f + 0.05f * static_cast<float>(i);
        coarse[i] = -90.0f + 0.95f * static_cast<float>(i);  // 8 samples span 6.65 cells
    }
    fine[40] = -1e-9f;  // fraction 1 after rounding
    fine[41] = -0.0f;
    fine[42] = std::nextafter(0.0f, -1.0f);
    fine[59] = std::nextafter(1.0f, 0.0f);
    fine[60] = 1.0f;
    fine[100] = std::nanf("");
    coarse[9] = std::nextafter(coarse[9], -INFINITY);
    struct Case {
        float y, z;
        int period;
    };
    for (const Case& k : {Case{3.0f, -2.0f, 256}, Case{0.0f, 0.0f, 256}, Case{-0.0f, 5.0f, 4},
                          Case{1.5f, 2.25f, 256}, Case{2.0f, 1.0f, 3}}) {
        PerlinParams prm;
        prm.period = {k.period, k.period, k.period};
        const PerlinLattice lat(11, prm);
        for (const std::vector<float>* xs : {&fine, &coarse}) {
            const std::vector<float>& x = *xs;
            for_each_simd_target([&] {
                std::vector<float> y(row, k.y), z(row, k.z), rows(row), planar(row);
                perlin_block(lat, x.data(), y.data(), z.data(), row, rows.data());
                perlin_block_planar(lat, x.data(), y.data(), 0.0f, row, planar.data());
                std::vector<float> xm(2 * row), ym(2 * row), zm(2 * row, k.z), mixed(2 * row),
                    mixed2d(2 * row);
                for (size_t i = 0; i < row; ++i) {
                    xm[2 * i] = xm[2 * i + 1] = x[i];
                    ym[2 * i] = k.y;
                    ym[2 * i + 1] = k.y + 0.5f;
                }
                perlin_block(lat, xm.data(), ym.data(), zm.data(), 2 * row, mixed.data());
                perlin_block_planar(lat, xm.data(), ym.data(), 0.0f, 2 * row, mixed2d.data());
                for (size_t i = 0; i < row; ++i) {
                    ASSERT_EQ(std::memcmp(&rows[i], &mixed[2 * i], sizeof(float)), 0)
                        << "3D, y " << k.y << ", z " << k.z << ", x " << x[i] << " (point " << i << ")";
                    ASSERT_EQ(std::memcmp(&planar[i], &mixed2d[2 * i], sizeof(float)), 0)
                        << "2D, y " << k.y << ", x " << x[i] << " (point " << i << ")";
                    if (std::isnan(x[i])) continue;
                    ASSERT_NEAR(rows[i], improved_noise(lat.permutation(), x[i], k.y, k.z, prm.period), 1e-5)
                        << i;
                    ASSERT_NEAR(planar[i], improved_noise(lat.permutation(), x[i], k.y, 0.0, prm.period),
                                1e-5)
                        << i;
                }
            });
        }
    }
}

// The points x of one row (y, z) give, in 3D and on the planar 2D path, the bits of the
// same points taken per lane (interleaved with another row, so that no vector is a row),
// and, where x is finite and not huge, the reference's values (at every `every`-th point).
void expect_row_matches_per_lane(const PerlinLattice& lat, const std::vector<float>& x, float y, float z,
                                 const std::string& what, size_t every = 1) {
    const size_t n = x.size();
    const PerlinParams& prm = lat.params();
    std::vector<float> ys(n, y), zs(n, z), rows(n), planar(n);
    perlin_block(lat, x.data(), ys.data(), zs.data(), n, rows.data());
    perlin_block_planar(lat, x.data(), ys.data(), 0.0f, n, planar.data());
    std::vector<float> xm(2 * n), ym(2 * n), zm(2 * n, z), mixed(2 * n), mixed2d(2 * n);
    for (size_t i = 0; i < n; ++i) {
        xm[2 * i] = xm[2 * i + 1] = x[i];
        ym[2 * i] = y;
        ym[2 * i + 1] = y + 0.5f;
    }
    perlin_block(lat, xm.data(), ym.data(), zm.data(), 2 * n, mixed.data());
    perlin_block_planar(lat, xm.data(), ym.data(), 0.0f, 2 * n, mixed2d.data());
    for (size_t i = 0; i < n; ++i) {
        ASSERT_EQ(std::memcmp(&rows[i], &mixed[2 * i], sizeof(float)), 0)
            << "3D, " << what << ", x " << x[i] << " (point " << i << ")";
        ASSERT_EQ(std::memcmp(&planar[i], &mixed2d[2 * i], sizeof(float)), 0)
            << "2D, " << what << ", x " << x[i] << " (point " << i << ")";
        const double lx = double(prm.frequency[0] * x[i] + prm.offset[0]);
        if (i % every != 0 || !(std::abs(lx) < 1e5)) continue;
        const double ly = double(prm.frequency[1] * y + prm.offset[1]);
        const double lz = double(prm.frequency[2] * z + prm.offset[2]);
        ASSERT_NEAR(rows[i], improved_noise(lat.permutation(), lx, ly, lz, prm.period), 1e-5)
            << what << ", " << i;
        ASSERT_NEAR(planar[i], improved_noise(lat.permutation(), lx, ly, 0.0, prm.period), 1e-5)
            << what << ", " << i;
    }
}

// Rows at high frequencies (vectors spanning from a third of their lanes' cells to almost
// one cell per sample: the octaves that a register table does not serve) give the per-lane
// path's bits on every target: long rows (more cells than a point table holds), periods
// shorter than a vector's span, rows on lattice planes (signed zeros), and rows running
// backwards.
TEST(PerlinBlock, RowsAtHighFrequenciesKeepThePerLaneBits) {
    const size_t n = 3008;  // a multiple of kBlockGranule, as every block's length
    for (const float step : {0.33f, 0.64f, 0.9f, 0.999f}) {
        for (const int period : {256, 3, 5, 17}) {
            PerlinParams prm;
            prm.period = {period, period, period};
            prm.offset = {-7.25f, 0.0f, 0.0f};
            const PerlinLattice lat(5, prm);
            std::vector<float> x(n), back(n);
            for (size_t i = 0; i < n; ++i) {
                x[i] = -900.0f + step * static_cast<float>(i);
                back[n - 1 - i] = x[i];
            }
            for_each_simd_target([&] {
                for (const auto& [y, z] : {std::pair{0.37f, 11.3f}, std::pair{0.0f, 0.0f},
                                           std::pair{-0.0f, 5.0f}, std::pair{2.5f, -3.75f}}) {
                    const std::string what = "step " + std::to_string(step) + ", period " +
                                             std::to_string(period) + ", y " + std::to_string(y);
                    expect_row_matches_per_lane(lat, x, y, z, what, 8);
                    if (step == 0.64f) expect_row_matches_per_lane(lat, back, y, z, what + ", backwards", 8);
                }
            });
        }
    }
}

// The edge cases of rows at high frequencies, on every target: x on cell edges and just
// below them (where the fraction rounds to 1), NaN and infinities among a row's points,
// rows around +-2^21 cells (where the point path stops) and beyond, where wrapping is no
// longer exact (6 million cells, fractions 0 and 0.5) or fractions are 0 (huge inputs), rows
// that change their y in the middle of a vector, and short rows of a few vectors.
TEST(PerlinBlock, RowsAtHighFrequenciesKeepThePerLaneBitsAtEdges) {
    const size_t n = 400;
    std::vector<float> edges(n);
    for (size_t i = 0; i < n; ++i)
        edges[i] = -100.0f + 0.5f * static_cast<float>(i);  // every other one an edge
    for (const size_t i : {size_t{33}, size_t{90}, size_t{201}})
        edges[i] = std::nextafter(edges[i], -INFINITY);  // just below an edge
    edges[40] = -1e-9f;                                  // fraction 1 after rounding
    edges[41] = -0.0f;
    edges[120] = std::nanf("");
    edges[250] = INFINITY;
    edges[251] = -INFINITY;
    auto around = [&](float centre) {
        std::vector<float> x(n);
        for (size_t i = 0; i < n; ++i) x[i] = centre + 0.7f * (static_cast<float>(i) - 200.0f);
        return x;
    };
    const std::vector<std::vector<float>> rows = {edges,          around(2097152.0f), around(-2097152.0f),
                                                  around(6.0e6f), around(-6.0e6f),    around(2.5e7f),
                                                  around(1e30f)};
    for (const int period : {256, 4, 3}) {
        PerlinParams prm;
        prm.period = {period, period, period};
        const PerlinLattice lat(9, prm);
        for_each_simd_target([&] {
            for (size_t r = 0; r < rows.size(); ++r)
                expect_row_matches_per_lane(lat, rows[r], 1.5f, 2.25f, "row " + std::to_string(r));
            // On lattice planes, where the points on cell edges are lattice points (noise
            // +-0) and the gradients without x have signed zero dot products.
            for (const auto& [y, z] : {std::pair{0.0f, 0.0f}, std::pair{-0.0f, 0.0f}, std::pair{0.0f, -0.0f},
                                       std::pair{-3.0f, 1.0f}})
                expect_row_matches_per_lane(lat, edges, y, z, "edges, y " + std::to_string(y));
            for (const size_t len : {size_t{16}, size_t{32}, size_t{48}})
                expect_row_matches_per_lane(lat, std::vector<float>(edges.begin(), edges.begin() + len), 3.0f,
                                            -2.0f, "short row " + std::to_string(len));
            // A block of rows of 24 points (not a multiple of a vector): vectors straddle
            // two rows. Each row alone (padded to 32 points by repeating its last one) gives
            // the same bits.
            const size_t m = 384;
            std::vector<float> x(m), y(m), z(m, 0.75f), out(m);
            for (size_t i = 0; i < m; ++i) {
                x[i] = 0.6f * static_cast<float>(i % 24);
                y[i] = 0.25f + static_cast<float>(i / 24);
            }
            perlin_block(lat, x.data(), y.data(), z.data(), m, out.data());
            for (size_t row = 0; row < m; row += 24) {
                std::vector<float> rx(32, x[row + 23]), ry(32, y[row]), rz(32, 0.75f), one(32);
                std::copy_n(x.begin() + static_cast<std::ptrdiff_t>(row), 24, rx.begin());
                perlin_block(lat, rx.data(), ry.data(), rz.data(), 32, one.data());
                ASSERT_EQ(std::memcmp(one.data(), out.data() + row, 24 * sizeof(float)), 0) << row;
            }
        });
    }
}

// A row's values do not depend on where the block starts or on what came before it.
TEST(PerlinBlock, ARowsBitsDoNotDependOnWhereTheBlockStarts) {
    // 0.025 and 0.32 cells per sample: register tables, and point tables.
    for (const float freq : {0.05f, 0.64f}) {
        PerlinParams prm;
        prm.frequency = {freq, freq, freq};
        const PerlinLattice lat(8, prm);
        const size_t n = 512;
        std::vector<float> x(n), y(n, 3.7f), z(n, 1.25f), whole(n);
        for (size_t i = 0; i < n; ++i) x[i] = 0.5f * static_cast<float>(i);
        for_each_simd_target([&] {
            perlin_block(lat, x.data(), y.data(), z.data(), n, whole.data());
            for (const size_t start : {size_t{16}, size_t{48}, size_t{80}, size_t{256}}) {
                std::vector<float> part(n - start);
                perlin_block(lat, x.data() + start, y.data() + start, z.data() + start, n - start,
                             part.data());
                EXPECT_EQ(std::memcmp(part.data(), whole.data() + start, part.size() * sizeof(float)), 0)
                    << "frequency " << freq << ", start " << start;
            }
        });
    }
}

}  // namespace
}  // namespace texgraph::noise
