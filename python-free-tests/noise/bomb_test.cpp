// The bombing kernels (noise/bomb.hpp): on every instruction set, exactly the scalar
// references' results, and the references' geometry checked at known points.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "noise/bomb.hpp"
#include "test_util.hpp"

namespace texgraph::noise {
namespace {

struct Buffers {
    std::vector<float> lx, ly, lz;
    std::vector<int32_t> sel;
    explicit Buffers(size_t n)
        : lx(n + kBombSlack), ly(n + kBombSlack), lz(n + kBombSlack), sel(n + kBombSlack) {}
};

BombFrame random_frame(std::mt19937& rng, bool volume) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const double angle = 2.0 * M_PI * u(rng), inv = 1.0 / (0.3 + 1.5 * u(rng));
    BombFrame f;
    f.bx = 2.0f * u(rng) - 0.5f;
    f.by = 2.0f * u(rng) - 0.5f;
    f.bz = 2.0f * u(rng) - 0.5f;
    f.m00 = static_cast<float>(std::cos(angle) * inv);
    f.m01 = static_cast<float>(std::sin(angle) * inv);
    f.m10 = static_cast<float>(-std::sin(angle) * inv);
    f.m11 = static_cast<float>(std::cos(angle) * inv);
    f.inv_scale = static_cast<float>(inv);
    f.volume = volume;
    return f;
}

TEST(BombKernel, CoverMatchesTheReferenceExactlyOnEveryTarget) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-0.5f, 1.5f);
    const size_t kPoints = 300;
    std::vector<float> fx(kPoints + kBombSlack), fy(kPoints + kBombSlack), fz(kPoints + kBombSlack);
    for (size_t i = 0; i < kPoints; ++i) {
        fx[i] = u(rng);
        fy[i] = u(rng);
        fz[i] = u(rng);
    }
    // Points no bomb may cover, whatever its frame.
    fx[7] = std::numeric_limits<float>::quiet_NaN();
    fy[11] = std::numeric_limits<float>::infinity();
    fz[13] = -std::numeric_limits<float>::infinity();
    // Junk in the slack, which the kernels may read but never keep.
    for (size_t i = kPoints; i < fx.size(); ++i) fx[i] = fy[i] = fz[i] = 0.5f;
    std::vector<BombFrame> frames;
    for (int k = 0; k < 40; ++k) frames.push_back(random_frame(rng, k % 2 == 1));
    test::for_each_simd_target([&] {
        size_t covered = 0;
        for (const BombFrame& f : frames)
            for (size_t begin : {size_t{0}, size_t{3}, size_t{17}})
                for (size_t n : {size_t{0}, size_t{1}, size_t{5}, size_t{16}, size_t{31}, size_t{200}}) {
                    Buffers want(n), got(n);
                    const size_t m =
                        bomb_cover_reference(f, &fx[begin], &fy[begin], &fz[begin], n, 100, want.lx.data(),
                                             want.ly.data(), want.lz.data(), want.sel.data());
                    const size_t mk = bomb_cover(f, &fx[begin], &fy[begin], &fz[begin], n, 100, got.lx.data(),
                                                 got.ly.data(), got.lz.data(), got.sel.data());
                    ASSERT_EQ(mk, m) << "n " << n;
                    covered += m;
                    for (size_t k = 0; k < m; ++k) {
                        ASSERT_EQ(got.sel[k], want.sel[k]);
                        ASSERT_EQ(got.lx[k], want.lx[k]);
                        ASSERT_EQ(got.ly[k], want.ly[k]);
                        if (f.volume) {
                            ASSERT_EQ(got.lz[k], want.lz[k]);
                        }
                        const size_t i = static_cast<size_t>(want.sel[k] - 100);
                        ASSERT_TRUE(i < n && std::isfinite(fx[begin + i]) && std::isfinite(fy[begin + i]));
                    }
                }
        EXPECT_GT(covered, 1000u);  // the frames do cover points
    });
}

TEST(BombKernel, CoverPutsTheCentreAtHalfAndRotates) {
    // A quarter turn at half scale: offset (0.25, 0) from the centre is local (0.5, 0).
    BombFrame f;
    f.bx = 0.5f;
    f.by = 0.5f;
    f.m00 = 0.0f;
    f.m01 = 2.0f;
    f.m10 = -2.0f;
    f.m11 = 0.0f;
    f.inv_scale = 2.0f;
    const float fx[] = {0.5f, 0.75f, 0.8f, 0.5f};
    const float fy[] = {0.5f, 0.5f, 0.5f, 0.74f};
    std::vector<float> pad(kBombSlack + 4, 0.0f);
    std::vector<float> px(fx, fx + 4), py(fy, fy + 4);
    px.resize(4 + kBombSlack);
    py.resize(4 + kBombSlack);
    Buffers out(4);
    ASSERT_EQ(bomb_cover(f, px.data(), py.data(), pad.data(), 4, 0, out.lx.data(), out.ly.data(),
                         out.lz.data(), out.sel.data()),
              3u);
    EXPECT_EQ(out.sel[0], 0);
    EXPECT_EQ(out.lx[0], 0.5f);
    EXPECT_EQ(out.ly[0], 0.5f);
    EXPECT_EQ(out.sel[1], 1);  // on the edge: inside
    EXPECT_FLOAT_EQ(out.lx[1], 0.5f);
    EXPECT_FLOAT_EQ(out.ly[1], 0.0f);
    EXPECT_EQ(out.sel[2], 3);  // (0.8, 0.5) is past the edge
    EXPECT_NEAR(out.lx[2], 0.98f, 1e-6f);
    EXPECT_NEAR(out.ly[2], 0.5f, 1e-6f);
}

TEST(BombKernel, AlphaMatchesTheReferenceExactlyOnEveryTarget) {
    const test::Points p = test::random_points(257, -0.05f, 1.05f, 9);
    std::vector<float> lx(p.x), ly(p.y), lz(p.z);
    for (auto* v : {&lx, &ly, &lz}) v->resize(v->size() + kBombSlack, 0.5f);
    test::for_each_simd_target([&] {
        for (BombShape shape : {BombShape::Disc, BombShape::Square, BombShape::Ellipse})
            for (float softness : {0.0f, 0.25f, 1.0f})
                for (bool volume : {false, true}) {
                    const BombShapeParams s{shape, 0.4f, softness, volume};
                    for (size_t n : {size_t{1}, size_t{30}, size_t{257}}) {
                        std::vector<float> want(n + kBombSlack), got(n + kBombSlack);
                        bomb_alpha_reference(s, lx.data(), ly.data(), lz.data(), n, want.data());
                        bomb_alpha(s, lx.data(), ly.data(), lz.data(), n, got.data());
                        for (size_t i = 0; i < n; ++i) ASSERT_EQ(got[i], want[i]) << i;
                    }
                }
    });
}

TEST(BombKernel, AlphaOfTheShapesAtKnownPoints) {
    auto alpha = [](BombShape shape, float softness, float x, float y, float aspect = 1.0f) {
        const BombShapeParams s{shape, aspect, softness, false};
        std::vector<float> lx(1 + kBombSlack, x), ly(1 + kBombSlack, y), lz(1 + kBombSlack, 0.5f),
            a(1 + kBombSlack);
        bomb_alpha_reference(s, lx.data(), ly.data(), lz.data(), 1, a.data());
        return a[0];
    };
    EXPECT_EQ(alpha(BombShape::Disc, 0.0f, 0.5f, 0.5f), 1.0f);
    EXPECT_EQ(alpha(BombShape::Disc, 0.0f, 0.9f, 0.9f), 0.0f);           // d = 1.13
    EXPECT_EQ(alpha(BombShape::Square, 0.0f, 0.9f, 0.9f), 1.0f);         // d = 0.8
    EXPECT_EQ(alpha(BombShape::Ellipse, 0.0f, 0.5f, 0.8f, 0.5f), 0.0f);  // uy / aspect = 1.2
    EXPECT_EQ(alpha(BombShape::Ellipse, 0.0f, 0.5f, 0.7f, 0.5f), 1.0f);  // 0.8
    // Soft edge: d = 0.75 with softness 0.5 gives t = 0.5 and smoothstep 0.5.
    EXPECT_FLOAT_EQ(alpha(BombShape::Disc, 0.5f, 0.875f, 0.5f), 0.5f);
    EXPECT_FLOAT_EQ(alpha(BombShape::Disc, 0.5f, 0.75f, 0.5f), 1.0f);  // d = 0.5: inside the soft band's end
}

}  // namespace
}  // namespace texgraph::noise
