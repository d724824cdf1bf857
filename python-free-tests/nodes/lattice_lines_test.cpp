// Lattice noises under fractal nodes draw no lines: the tile border's rows and columns, and
// the base octave's lattice lines, are statistically like every other row and column.
//
// Octaves of lacunarity 2 all have a lattice line at p = 0 (the tile border) and at the base
// octave's lines; unshifted, every octave vanishes there together (Perlin) or peaks there
// together (value noise), and turbulence draws a dark line along the border. Statistics are
// per image (line means and standard deviations along each row and column of a 256^2 bake),
// then over seeds. Simplex (whose octaves, unshifted, left a low-contrast column 15 under
// turbulence: 0.87x the median over 64 seeds) and cellular (not shifted: its feature points
// draw no lines) are held to the same bounds.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bake/bake.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

constexpr int kSize = 256;
constexpr int kSeeds = 24;

/// One image's lines: the mean and the standard deviation (its contrast) along every row
/// (lines 0..N-1) and every column (lines N..2N-1).
struct Lines {
    std::vector<double> mean, contrast;
};

Lines line_stats(const Image& img) {
    const int n = img.width();
    Lines l;
    for (int dir = 0; dir < 2; ++dir)
        for (int line = 0; line < n; ++line) {
            double s = 0, s2 = 0;
            for (int t = 0; t < n; ++t) {
                const double v = dir == 0 ? img.data()[static_cast<size_t>(line) * n + t]
                                          : img.data()[static_cast<size_t>(t) * n + line];
                s += v;
                s2 += v * v;
            }
            const double m = s / n;
            l.mean.push_back(m);
            l.contrast.push_back(std::sqrt(std::max(0.0, s2 / n - m * m)));
        }
    return l;
}

/// The z-score of line i's mean among the lines of its direction.
double mean_z(const Lines& l, int i) {
    const int n = static_cast<int>(l.mean.size()) / 2, first = i < n ? 0 : n;
    double s = 0, s2 = 0;
    for (int k = first; k < first + n; ++k) {
        s += l.mean[k];
        s2 += l.mean[k] * l.mean[k];
    }
    const double m = s / n, sd = std::sqrt(std::max(1e-30, s2 / n - m * m));
    return (l.mean[i] - m) / sd;
}

double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

Image bake_first_float(const std::string& text) {
    auto program = test::compile_ok(text);
    if (!program) return Image();
    BakeOptions o;
    o.width = o.height = kSize;
    for (const ProgramOutput& out : program->outputs())
        if (channel_count(out.type) == 1) o.outputs = {out.name};
    auto images = bake_2d(*program, o);
    return std::move(images.at(0).image);
}

/// What a set of seeds says about the lines `watched` (indices into Lines: rows, then
/// columns N + c): their mean z-score averaged over the seeds, and the range over all lines
/// of a line's contrast relative to the median line's, averaged over the seeds (one image's
/// line spans only a few base cells, so one seed's contrasts vary by a factor of 2).
struct Verdict {
    std::vector<double> watched_z;              // per watched line, averaged over seeds
    double contrast_lo = 1e9, contrast_hi = 0;  // over the lines
    int lowest = 0, highest = 0;                // which lines (rows, then N + column)
};

template <class GraphOf>
Verdict judge(GraphOf graph_of, const std::vector<int>& watched) {
    Verdict v;
    v.watched_z.assign(watched.size(), 0.0);
    std::vector<double> relative(2 * kSize, 0.0);
    for (int seed = 0; seed < kSeeds; ++seed) {
        const Image img = bake_first_float(graph_of(seed));
        if (img.width() != kSize) {
            ADD_FAILURE() << "no image for seed " << seed;
            return v;
        }
        const Lines l = line_stats(img);
        for (size_t w = 0; w < watched.size(); ++w) v.watched_z[w] += mean_z(l, watched[w]) / kSeeds;
        for (int dir = 0; dir < 2; ++dir) {
            const std::vector<double> c(l.contrast.begin() + dir * kSize,
                                        l.contrast.begin() + (dir + 1) * kSize);
            const double med = median(c);
            for (int i = 0; i < kSize; ++i) relative[dir * kSize + i] += c[i] / med / kSeeds;
        }
    }
    for (int i = 0; i < 2 * kSize; ++i) {
        if (relative[i] < v.contrast_lo) v.contrast_lo = relative[i], v.lowest = i;
        if (relative[i] > v.contrast_hi) v.contrast_hi = relative[i], v.highest = i;
    }
    return v;
}

/// The rows and columns on the lattice lines of a base frequency of `cells` per tile that
/// fall on a pixel's row: the border (0) and, for 4 cells, 64, 128 and 192.
std::vector<int> lattice_lines(int cells) {
    std::vector<int> lines;
    for (int k = 0; k < cells; ++k)
        if ((k * kSize) % cells == 0) {
            lines.push_back(k * kSize / cells);
            lines.push_back(kSize + k * kSize / cells);
        }
    return lines;
}

void expect_no_lines(const Verdict& v, const std::vector<int>& watched) {
    for (size_t w = 0; w < watched.size(); ++w) {
        const int i = watched[w];
        EXPECT_LT(std::fabs(v.watched_z[w]), 1.0)
            << (i < kSize ? "row " : "column ") << i % kSize << ": its mean, as a z-score among the lines, "
            << "averaged over " << kSeeds << " seeds, is " << v.watched_z[w];
    }
    EXPECT_GE(v.contrast_lo, 0.85) << "a line's standard deviation is this fraction of the median line's";
    EXPECT_LE(v.contrast_hi, 1.18) << "a line's standard deviation is this multiple of the median line's";
    auto line = [](int i) { return std::string(i < kSize ? "row " : "column ") + std::to_string(i % kSize); };
    std::printf("    border z %+.2f (row) %+.2f (column); line contrast %.3f (%s) to %.3f (%s) x median\n",
                v.watched_z[0], v.watched_z[1], v.contrast_lo, line(v.lowest).c_str(), v.contrast_hi,
                line(v.highest).c_str());
}

struct Case {
    const char* noise;
    const char* fractal;
};

class LatticeLines : public ::testing::TestWithParam<Case> {};

TEST_P(LatticeLines, BorderAndLatticeLinesAreLikeAnyOtherLine) {
    const Case c = GetParam();
    const std::vector<int> watched = lattice_lines(4);
    const Verdict v = judge(
        [&](int seed) {
            return std::string(R"({"texgraph": 1, "nodes": {"n": {"type": ")") + c.noise + R"(", "seed": )" +
                   std::to_string(seed) + R"(}, "f": {"type": ")" + c.fractal +
                   R"(", "input": "n"}}, "outputs": {"out": "f"}})";
        },
        watched);
    expect_no_lines(v, watched);
}

INSTANTIATE_TEST_SUITE_P(DefaultFields, LatticeLines,
                         ::testing::Values(Case{"perlin", "fbm"}, Case{"perlin", "turbulence"},
                                           Case{"value", "fbm"}, Case{"value", "turbulence"},
                                           Case{"perlin", "billow"}, Case{"perlin", "ridged"},
                                           Case{"simplex", "fbm"}, Case{"simplex", "turbulence"},
                                           Case{"cellular", "fbm"}, Case{"cellular", "turbulence"}),
                         [](const auto& info) {
                             return std::string(info.param.noise) + "_" + info.param.fractal;
                         });

TEST(LatticeLinesSample, MarbleHeightHasNoSeamLine) {
    // The README's marble: its height (turbulence of perlin at frequency 3) over seeds.
    std::ifstream in(test::source_dir() + "/samples/marble.json");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    const std::string key = R"("seed": 7)";
    const size_t at = text.find(key);
    ASSERT_NE(at, std::string::npos) << "samples/marble.json no longer sets the perlin node's seed to 7";
    const std::vector<int> watched = {0, kSize};
    const Verdict v = judge(
        [&](int seed) {
            std::string t = text;
            t.replace(at, key.size(), "\"seed\": " + std::to_string(seed + 7));
            return t;
        },
        watched);
    expect_no_lines(v, watched);
}

}  // namespace
}  // namespace texgraph
