// Solid (volumetric) texture nodes against their formulas.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_util.hpp"

namespace texgraph {
namespace {

using test::Points;

Points random_points(size_t n, uint32_t seed) { return test::random_points(n, -1.0f, 2.0f, seed); }

std::vector<float> eval_node(const std::string& node, const Points& p) {
    auto prog = test::compile_ok(R"({"texgraph": 1, "tileable": false, "nodes": {"n": )" + node +
                                 R"(}, "outputs": {"out": "n"}})");
    if (!prog) return {};
    return test::eval_points(*prog, p.x, p.y, p.z);
}

TEST(Distance, ToPointLineAndPlane) {
    const Points p = random_points(512, 1);
    const auto point = eval_node(R"({"type": "distance", "to": "point", "center": [0.2, 0.3, 0.4]})", p);
    const auto line = eval_node(
        R"({"type": "distance", "to": "line", "center": [0.5, 0.5, 0], "direction": [0, 2, 0]})", p);
    const auto plane =
        eval_node(R"({"type": "distance", "to": "plane", "center": [0, 0, 1], "direction": [3, 0, 4]})", p);
    ASSERT_EQ(point.size(), p.x.size());
    for (size_t i = 0; i < p.x.size(); ++i) {
        const double dx = p.x[i] - 0.2, dy = p.y[i] - 0.3, dz = p.z[i] - 0.4;
        EXPECT_NEAR(point[i], std::sqrt(dx * dx + dy * dy + dz * dz), 1e-5);
        // The line through (0.5, 0.5, 0) along y: distance in the xz plane.
        EXPECT_NEAR(line[i], std::hypot(p.x[i] - 0.5, p.z[i]), 1e-5);
        // The plane 3x + 4(z - 1) = 0.
        EXPECT_NEAR(plane[i], std::fabs(3 * p.x[i] + 4 * (p.z[i] - 1)) / 5, 1e-5);
    }
}

TEST(Distance, RejectsAZeroDirection) {
    const Diagnostics d = test::compile_diags(R"({"texgraph": 1, "tileable": false, "nodes": {
        "n": {"type": "distance", "to": "line", "direction": 0}}, "outputs": {"out": "n"}})");
    EXPECT_TRUE(d.has_errors());
    EXPECT_NE(d.format().find("node 'n' (distance): field 'direction' must not be the zero vector"),
              std::string::npos)
        << d.format();
}

TEST(Rings, ProfilesOfTheDistanceToTheAxis) {
    // Points at known distances from the z axis through (0.5, 0.5): 8 rings per unit.
    Points p;
    for (int i = 0; i < 64; ++i) {
        const float r = i / 64.0f, a = 0.7f * i;
        p.x.push_back(0.5f + r * std::cos(a));
        p.y.push_back(0.5f + r * std::sin(a));
        p.z.push_back(0.1f * i);
    }
    const auto sine = eval_node(R"({"type": "rings", "rings": 8})", p);
    const auto saw = eval_node(R"({"type": "rings", "rings": 8, "profile": "saw", "phase": 0.25})", p);
    const auto tri = eval_node(R"({"type": "rings", "rings": 8, "profile": "triangle"})", p);
    const auto shifted = eval_node(R"({"type": "rings", "rings": 8, "distortion": 0.5, "strength": 0.5})", p);
    for (int i = 0; i < 64; ++i) {
        const double t = 8 * (i / 64.0);
        const double f = t - std::floor(t);
        EXPECT_NEAR(sine[i], 0.5 - 0.5 * std::cos(2 * M_PI * t), 2e-4) << i;
        const double ts = std::fmod(t + 0.25, 1.0);
        if (std::fabs(ts - std::round(ts)) > 1e-3) {
            EXPECT_NEAR(saw[i], ts, 2e-4) << i;
        }
        EXPECT_NEAR(tri[i], 1 - std::fabs(2 * f - 1), 2e-4) << i;
        // A constant distortion of 0.5 at strength 0.5 moves every ring by a quarter.
        EXPECT_NEAR(shifted[i], 0.5 - 0.5 * std::cos(2 * M_PI * (t + 0.25)), 2e-4) << i;
    }
}

TEST(Spherical, CoordinatesOnTheAxes) {
    // From the centre (0.5, 0.5, 0.5), unit steps along +x, +y, -x, -y, +z, -z.
    Points p;
    const float d[6][3] = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int rep = 0; rep < 16; ++rep)
        for (int k = 0; k < 6; ++k) {
            const float r = 0.1f + 0.02f * rep;
            p.x.push_back(0.5f + r * d[k][0]);
            p.y.push_back(0.5f + r * d[k][1]);
            p.z.push_back(0.5f + r * d[k][2]);
        }
    const auto lon = eval_node(R"({"type": "spherical", "output": "longitude"})", p);
    const auto lat = eval_node(R"({"type": "spherical", "output": "latitude"})", p);
    const auto rad = eval_node(R"({"type": "spherical", "output": "radius"})", p);
    const auto grad = eval_node(R"({"type": "spherical", "radius": 0.4})", p);
    const double lon_expect[4] = {0.0, 0.25, 0.5, 0.75};
    for (size_t i = 0; i < p.x.size(); ++i) {
        const int k = static_cast<int>(i % 6);
        const double r = 0.1 + 0.02 * static_cast<double>(i / 6);
        if (k < 4) {
            EXPECT_NEAR(lon[i], lon_expect[k], 1e-5) << i;
            EXPECT_NEAR(lat[i], 0.5, 1e-5) << i;
        } else {
            EXPECT_NEAR(lat[i], k == 4 ? 0.0 : 1.0, 1e-3) << i;
        }
        EXPECT_NEAR(rad[i], r, 1e-5) << i;
        EXPECT_NEAR(grad[i], std::max(0.0, 1 - r / 0.4), 1e-5) << i;
    }
}

TEST(SolidNodes, AreNotTileableAndSayWhy) {
    // Functions of the raw position cannot tile; a tileable graph using them warns.
    for (const char* type : {"distance", "rings", "spherical"}) {
        const Diagnostics d =
            test::compile_diags(std::string(R"({"texgraph": 1, "nodes": {"n": {"type": ")") + type +
                                R"("}}, "outputs": {"out": "n"}})");
        EXPECT_FALSE(d.has_errors()) << d.format();
        EXPECT_NE(d.format().find("warning"), std::string::npos) << type << ": " << d.format();
    }
}

}  // namespace
}  // namespace texgraph
