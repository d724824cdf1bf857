// The bombing kernels (noise/bomb.hpp): on every instruction set, exactly the scalar
// references' results, and the references' geometry checked at known points.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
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

TEST(BombKernel, GridMatchesTheReferenceExactlyOnEveryTarget) {
    const size_t n = 256;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-3.0f, 3.0f);
    std::vector<float> v(n + kBombSlack, 0.25f);
    for (size_t i = 0; i < n; ++i) v[i] = u(rng);
    // Whole and half cells, signed zeros, and the pinned values: huge, infinite, NaN.
    const float special[] = {0.0f,
                             -0.0f,
                             1.0f,
                             -1.0f,
                             0.5f,
                             -0.5f,
                             1e-30f,
                             -1e-30f,
                             3e12f,
                             -3e12f,
                             1.1e12f,
                             1e11f,
                             -1e11f,
                             16777217.0f,
                             std::numeric_limits<float>::infinity(),
                             -std::numeric_limits<float>::infinity(),
                             std::numeric_limits<float>::quiet_NaN()};
    for (size_t k = 0; k < std::size(special); ++k) v[7 * k] = special[k];
    test::for_each_simd_target([&] {
        for (float cells : {1.0f, 7.0f, 16.0f, 0.37f})
            for (size_t m : {size_t{16}, size_t{48}, n}) {
                std::vector<float> wf(m + kBombSlack), wc(m + kBombSlack), gf(m + kBombSlack),
                    gc(m + kBombSlack);
                bomb_grid_reference(cells, v.data(), m, wf.data(), wc.data());
                bomb_grid(cells, v.data(), m, gf.data(), gc.data());
                for (size_t i = 0; i < m; ++i) {
                    ASSERT_EQ(std::memcmp(&gf[i], &wf[i], sizeof(float)), 0) << cells << " " << v[i];
                    ASSERT_EQ(std::memcmp(&gc[i], &wc[i], sizeof(float)), 0) << cells << " " << v[i];
                    ASSERT_TRUE(wf[i] >= 0.0f && wf[i] <= 1.0f) << v[i];
                    ASSERT_EQ(wc[i], std::floor(wc[i]));
                }
            }
    });
    // The references' own promises at known points.
    float f, c;
    const float huge = 2e12f;
    bomb_grid_reference(4.0f, &huge, 1, &f, &c);
    EXPECT_EQ(c, 0.0f);
    const float x = -0.3f;
    bomb_grid_reference(10.0f, &x, 1, &f, &c);
    EXPECT_EQ(c, -3.0f);
    EXPECT_NEAR(f, 0.0f, 1e-6f);
}

TEST(BombKernel, RunsAndRangesMatchTheReferencesOnEveryTarget) {
    const size_t n = 320;
    std::mt19937 rng(8);
    std::uniform_int_distribution<int> length(1, 40), cell(-2, 2);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> gx(n + kBombSlack, 0.0f), gy(n + kBombSlack, 0.0f), gz(n + kBombSlack, 0.0f),
        f(n + kBombSlack, 0.5f);
    // Runs of random lengths; each new run changes one axis (or none: then it continues).
    for (size_t i = 0; i < n;) {
        const size_t len = static_cast<size_t>(length(rng));
        const float x = static_cast<float>(cell(rng)), y = static_cast<float>(cell(rng)),
                    z = static_cast<float>(cell(rng));
        const int axis = static_cast<int>(rng() % 3);
        for (size_t k = 0; k < len && i < n; ++k, ++i) {
            gx[i] = axis == 0 ? x : (i > 0 ? gx[i - 1] : 0.0f);
            gy[i] = axis == 1 ? y : (i > 0 ? gy[i - 1] : 0.0f);
            gz[i] = axis == 2 ? z : (i > 0 ? gz[i - 1] : 0.0f);
            f[i] = u(rng);
        }
    }
    test::for_each_simd_target([&] {
        size_t runs = 0;
        for (size_t begin : {size_t{0}, size_t{5}})
            for (size_t m : {size_t{0}, size_t{1}, size_t{2}, size_t{16}, size_t{17}, size_t{100}, n - 5}) {
                std::vector<uint32_t> want(m + kBombSlack), got(m + kBombSlack);
                const size_t w = bomb_runs_reference(&gx[begin], &gy[begin], &gz[begin], m, want.data());
                const size_t g = bomb_runs(&gx[begin], &gy[begin], &gz[begin], m, got.data());
                ASSERT_EQ(g, w) << m;
                for (size_t k = 0; k < w; ++k) ASSERT_EQ(got[k], want[k]);
                runs += w;
                if (m == 0) continue;
                float lo, hi, wlo, whi;
                bomb_range(&f[begin], m, lo, hi);
                bomb_range_reference(&f[begin], m, wlo, whi);
                ASSERT_EQ(lo, wlo);
                ASSERT_EQ(hi, whi);
            }
        EXPECT_GT(runs, 40u);
    });
    // The reference at known points: runs start at 0 and where any axis changes.
    const float x[] = {0, 0, 1, 1, 1, 1}, y[] = {0, 0, 0, 2, 2, 2}, z[] = {5, 5, 5, 5, 5, 4};
    std::vector<uint32_t> starts(6 + kBombSlack);
    ASSERT_EQ(bomb_runs_reference(x, y, z, 6, starts.data()), 4u);
    EXPECT_EQ(starts[0], 0u);
    EXPECT_EQ(starts[1], 2u);
    EXPECT_EQ(starts[2], 3u);
    EXPECT_EQ(starts[3], 5u);
}

// Random stacks of overlapping bombs: soft and hard shapes (kBombMaxFragments overflows,
// opaque cut-offs), layers that may not be the front, planes and volumes, 0 to 3 channels.
struct Stack {
    BombStackParams params;
    std::vector<BombLayer> layers;
};

Stack random_stack(std::mt19937& rng, size_t count, bool volume) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Stack s;
    const BombShape shapes[] = {BombShape::Disc, BombShape::Square, BombShape::Ellipse};
    s.params.shape = {shapes[rng() % 3], 0.3f + 0.7f * u(rng), rng() % 3 == 0 ? 0.0f : u(rng), volume};
    s.params.scaled = rng() % 2 == 0;
    s.params.scale = rng() % 2 ? 1.0f : u(rng);
    for (size_t j = 0; j < count; ++j) {
        BombLayer l;
        l.frame = random_frame(rng, volume);
        l.frame.bx = 0.3f + 0.4f * u(rng);  // centred on the points: deep stacks
        l.frame.by = 0.3f + 0.4f * u(rng);
        l.frame.bz = 0.3f + 0.4f * u(rng);
        for (float& c : l.colour) c = 2.0f * u(rng) - 0.5f;
        l.value = u(rng);
        l.id = static_cast<float>(j + 1);
        l.front = rng() % 8 != 0;
        s.layers.push_back(l);
    }
    return s;
}

// One layer's coverage of one point, by the reference (a mask of that layer alone).
float coverage(const BombStackParams& params, const BombLayer& layer, float x, float y, float z) {
    BombLayer solid = layer;
    solid.colour[0] = 1.0f;
    float xs[1 + kBombSlack] = {x}, ys[1 + kBombSlack] = {y}, zs[1 + kBombSlack] = {z};
    float a = 0.0f;
    float* out = &a;
    bomb_topmost_reference(params, &solid, 1, xs, ys, zs, 1, 1, &out, nullptr, nullptr);
    return a;
}

// test::random_points, padded with 0.5 for the kernels' slack.
void padded_points(size_t n, float lo, float hi, uint32_t seed, std::vector<float>& fx,
                   std::vector<float>& fy, std::vector<float>& fz) {
    const test::Points p = test::random_points(n, lo, hi, seed);
    fx = p.x, fy = p.y, fz = p.z;
    for (auto* v : {&fx, &fy, &fz}) v->resize(n + kBombSlack, 0.5f);
}

TEST(BombKernel, TopmostMatchesTheReferenceExactlyOnEveryTarget) {
    const size_t kPoints = 200;
    std::mt19937 rng(21);
    std::vector<float> fx, fy, fz;
    padded_points(kPoints, -0.2f, 1.2f, 21, fx, fy, fz);
    fx[3] = std::numeric_limits<float>::quiet_NaN();
    std::vector<Stack> stacks;
    for (int k = 0; k < 24; ++k) stacks.push_back(random_stack(rng, static_cast<size_t>(k * 2), k % 3 == 2));
    test::for_each_simd_target([&] {
        size_t deep = 0, cut = 0;
        for (const Stack& s : stacks)
            for (int channels = 0; channels <= 3; ++channels)
                for (size_t n : {size_t{1}, size_t{15}, size_t{16}, size_t{37}, kPoints}) {
                    std::vector<std::vector<float>> want(5, std::vector<float>(n + kBombSlack, -7.0f));
                    std::vector<std::vector<float>> got(want);
                    float* wp[3] = {want[0].data(), want[1].data(), want[2].data()};
                    float* gp[3] = {got[0].data(), got[1].data(), got[2].data()};
                    bomb_topmost_reference(s.params, s.layers.data(), s.layers.size(), fx.data(), fy.data(),
                                           fz.data(), n, channels, wp, want[3].data(), want[4].data());
                    bomb_topmost(s.params, s.layers.data(), s.layers.size(), fx.data(), fy.data(), fz.data(),
                                 n, channels, gp, got[3].data(), got[4].data());
                    for (size_t c = 0; c < 5; ++c)
                        for (size_t i = 0; i < n + kBombSlack; ++i) {
                            // Channels past `channels`, and everything past n, stay untouched.
                            if ((c < 3 && static_cast<int>(c) >= channels) || i >= n) {
                                ASSERT_EQ(got[c][i], -7.0f) << c << " " << i;
                                continue;
                            }
                            ASSERT_EQ(std::memcmp(&got[c][i], &want[c][i], sizeof(float)), 0)
                                << "output " << c << " point " << i << " layers " << s.layers.size();
                        }
                    if (channels != 1 || n != kPoints) continue;
                    for (size_t i = 0; i < n; ++i) {
                        int fragments = 0;
                        for (const BombLayer& l : s.layers) {
                            const float a = coverage(s.params, l, fx[i], fy[i], fz[i]);
                            fragments += a > 0.0f;
                            cut += a >= 1.0f;
                        }
                        deep += fragments > kBombMaxFragments;
                    }
                }
        EXPECT_GT(deep, 100u);
        EXPECT_GT(cut, 100u);
    });
}

// The stack is what the bomb node's per-point fragment lists make (lib/nodes/bombing.cpp,
// before the stack kernel): fragments arrive in slot order; each is inserted into a list
// sorted by key, in front of equal keys, dropped behind an opaque fragment or past
// kBombMaxFragments; the list is composited back to front, and the front bomb is the first
// fragment with the largest key above 0. Sorted by key, then the later slot first, the
// layers give those bits. Equal keys are one bomb met through several slots (same value,
// id and colour, another frame); key 0 is never the front.
TEST(BombKernel, TopmostIsThePerPointFragmentListsInStackingOrder) {
    std::mt19937 rng(33);
    const size_t kPoints = 160;
    std::vector<float> fx, fy, fz;
    padded_points(kPoints, -0.1f, 1.1f, 33, fx, fy, fz);
    size_t ties = 0, overflows = 0;
    for (int trial = 0; trial < 30; ++trial) {
        const bool volume = trial % 4 == 3;
        Stack s = random_stack(rng, static_cast<size_t>(4 + trial), volume);
        // Keys from a few values, so that many are equal; slots are the arrival order.
        std::vector<uint64_t> keys;
        for (size_t j = 0; j < s.layers.size(); ++j) {
            const uint64_t key = rng() % 6;
            for (size_t e = 0; e < j; ++e)
                if (keys[e] == key) {  // the same bomb
                    std::copy_n(s.layers[e].colour, 3, s.layers[j].colour);
                    s.layers[j].value = s.layers[e].value;
                    s.layers[j].id = s.layers[e].id;
                }
            s.layers[j].front = key > 0;
            keys.push_back(key);
        }
        const int channels = 3;
        std::vector<float> want(channels * kPoints), want_value(kPoints), want_id(kPoints);
        for (size_t i = 0; i < kPoints; ++i) {
            uint64_t list_key[kBombMaxFragments];
            float list_a[kBombMaxFragments];
            size_t list_layer[kBombMaxFragments];
            int count = 0, fragments = 0;
            uint64_t best = 0;
            for (size_t j = 0; j < s.layers.size(); ++j) {
                const float a = coverage(s.params, s.layers[j], fx[i], fy[i], fz[i]);
                if (!(a > 0.0f)) continue;
                ++fragments;
                if (keys[j] > best) {
                    best = keys[j];
                    want_value[i] = s.layers[j].value;
                    want_id[i] = s.layers[j].id;
                }
                int pos = 0;
                while (pos < count && list_key[pos] > keys[j]) ++pos;
                ties += pos < count && list_key[pos] == keys[j];
                if (pos > 0 && list_a[pos - 1] >= 1.0f) continue;
                if (pos >= kBombMaxFragments) continue;
                const int last = std::min(count, kBombMaxFragments - 1);
                for (int k = last; k > pos; --k) {
                    list_key[k] = list_key[k - 1];
                    list_a[k] = list_a[k - 1];
                    list_layer[k] = list_layer[k - 1];
                }
                list_key[pos] = keys[j];
                list_a[pos] = a;
                list_layer[pos] = j;
                count = a >= 1.0f ? pos + 1 : last + 1;
            }
            overflows += fragments > kBombMaxFragments;
            for (int c = 0; c < channels; ++c) {
                float acc = 0.0f;
                for (int k = count - 1; k >= 0; --k)
                    acc = acc * (1.0f - list_a[k]) + s.layers[list_layer[k]].colour[c] * list_a[k];
                want[static_cast<size_t>(c) * kPoints + i] = acc;
            }
        }
        // Stacking order: key, then the later slot in front.
        std::vector<size_t> order(s.layers.size());
        for (size_t j = 0; j < order.size(); ++j) order[j] = j;
        std::sort(order.begin(), order.end(),
                  [&](size_t a, size_t b) { return keys[a] != keys[b] ? keys[a] > keys[b] : a > b; });
        std::vector<BombLayer> sorted;
        for (size_t j : order) sorted.push_back(s.layers[j]);
        test::for_each_simd_target([&] {
            std::vector<float> got(channels * kPoints), value(kPoints), id(kPoints);
            float* planes[3] = {&got[0], &got[kPoints], &got[2 * kPoints]};
            bomb_topmost(s.params, sorted.data(), sorted.size(), fx.data(), fy.data(), fz.data(), kPoints,
                         channels, planes, value.data(), id.data());
            ASSERT_EQ(std::memcmp(got.data(), want.data(), got.size() * sizeof(float)), 0) << trial;
            ASSERT_EQ(std::memcmp(value.data(), want_value.data(), kPoints * sizeof(float)), 0) << trial;
            ASSERT_EQ(std::memcmp(id.data(), want_id.data(), kPoints * sizeof(float)), 0) << trial;
        });
    }
    EXPECT_GT(ties, 100u);
    EXPECT_GT(overflows, 100u);
}

}  // namespace
}  // namespace texgraph::noise
