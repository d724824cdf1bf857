// Filter family, connected regions: flood_fill labels the connected regions of a mask (the
// pieces of a tile or crack pattern) and gives each its own value: a random value or colour,
// its index, a gradient across its bounding box or the box's size. A global raster node
// (graph/stage.hpp): its mask is baked over the whole domain.
//
// How the regions are found, in parallel and with bits independent of the split:
// 1. The grid is cut into chunks of whole lines along its slowest axis (rows in 2D, slices in
//    3D); each chunk labels its texels with a union-find whose root is always the smallest
//    index, linking only texels of the chunk (and never across the grid's edges).
// 2. The chunks' boundaries are joined serially, then every texel finds its root: the region's
//    first texel in raster order (x fastest), whatever the chunks were. Roots, numbered in
//    raster order, are the *pieces*: the regions of the mask without wrapping. The numbers
//    are written over the parents (one array of 4 bytes a texel for both), which is safe
//    because only the chunks' roots are ever parents: they are numbered last.
// 3. In a tileable graph, pieces that touch across the tile's edges are joined into regions,
//    each piece shifted by whole periods so that the region is contiguous (a breadth-first
//    walk from its first piece); a region that meets itself shifted (a band all around the
//    tile) spans that axis, and its bounding box is the whole axis there.
// Regions are numbered 1, 2, ... in the raster order of their first texel; their random values
// are hashes of (seed, number). Texels outside the mask get 0 in every output.

#include <algorithm>
#include <array>
#include <atomic>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

#include "graph/stage.hpp"
#include "nodes/nodes.hpp"
#include "nodes/raster_common.hpp"
#include "noise/lattice_hash.hpp"
#include "parallel/parallel.hpp"
#include "parallel/uninit.hpp"

namespace texgraph {

namespace {

enum class FloodOutput { Random, RandomColor, Id, Gradient, BboxSize, BboxWidth, BboxHeight };

FloodOutput flood_output(const std::string& s) {
    if (s == "random_color") return FloodOutput::RandomColor;
    if (s == "id") return FloodOutput::Id;
    if (s == "gradient") return FloodOutput::Gradient;
    if (s == "bbox_size") return FloodOutput::BboxSize;
    if (s == "bbox_width") return FloodOutput::BboxWidth;
    if (s == "bbox_height") return FloodOutput::BboxHeight;
    return FloodOutput::Random;
}

bool needs_boxes(FloodOutput o) {
    return o == FloodOutput::Gradient || o == FloodOutput::BboxSize || o == FloodOutput::BboxWidth ||
           o == FloodOutput::BboxHeight;
}

int wrap_index(int i, int n) {
    const int m = i % n;
    return m < 0 ? m + n : m;
}

/// The root of x (path halving). Roots are the smallest index of their set, and every
/// parent is at most its child.
uint32_t find_root(uint32_t* parent, uint32_t x) {
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

void unite(uint32_t* parent, uint32_t a, uint32_t b) {
    a = find_root(parent, a);
    b = find_root(parent, b);
    if (a < b)
        parent[b] = a;
    else if (b < a)
        parent[a] = b;
}

void atomic_min(int& x, int v) {
    std::atomic_ref<int> a(x);
    int cur = a.load(std::memory_order_relaxed);
    while (v < cur && !a.compare_exchange_weak(cur, v, std::memory_order_relaxed)) {}
}

void atomic_max(int& x, int v) {
    std::atomic_ref<int> a(x);
    int cur = a.load(std::memory_order_relaxed);
    while (v > cur && !a.compare_exchange_weak(cur, v, std::memory_order_relaxed)) {}
}

/// A neighbour before a texel in raster order: its offset per axis and in the index.
struct Step {
    std::array<int, 3> d;
    int64_t delta;
};

/// The neighbours before a texel: faces only (4-connected in 2D, 6 in 3D) or faces, edges
/// and corners (8-connected in 2D, 26 in 3D).
std::vector<Step> previous_neighbours(int dims, bool corners, const std::array<int, 3>& n) {
    std::vector<Step> steps;
    const int zr = dims == 3 ? 1 : 0;
    for (int dz = -zr; dz <= zr; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const bool before = dz < 0 || (dz == 0 && (dy < 0 || (dy == 0 && dx < 0)));
                if (!before) continue;
                if (!corners && std::abs(dx) + std::abs(dy) + std::abs(dz) > 1) continue;
                steps.push_back(
                    {{dx, dy, dz}, dx + static_cast<int64_t>(n[0]) * (dy + static_cast<int64_t>(n[1]) * dz)});
            }
    return steps;
}

/// The labelling of a mask over a whole grid.
struct Regions {
    UninitVector<uint32_t> piece;           // per texel: its piece (kOutside outside the mask)
    std::vector<uint32_t> rank;             // per piece: its region's number, from 1
    uint32_t count = 0;                     // regions
    std::vector<int32_t> slot;              // per piece: its index in `shift`, or -1 (not shifted)
    std::vector<std::array<int, 3>> shift;  // periods the piece is moved by in its region
    // Per region (index rank - 1), when boxes were asked for: the bounding box in texels of
    // the region's shifted pieces, [lo, hi] per axis.
    std::vector<std::array<int, 3>> lo, hi;
};

/// A texel's parent or piece where it is outside the mask.
constexpr uint32_t kOutside = UINT32_MAX;

/// Labels the mask (src above threshold) over grid g, whose texels src holds. Piece bounding
/// boxes only when `boxes`.
Regions label(const StageGrid& g, const float* src, float threshold, bool corners, bool boxes) {
    const int dims = g.dims;
    const std::array<int, 3> n{g.size[0], g.size[1], dims == 3 ? g.size[2] : 1};
    const size_t total = static_cast<size_t>(n[0]) * n[1] * n[2];
    if (total >= std::numeric_limits<uint32_t>::max())
        throw std::length_error("flood_fill: more texels than a 32-bit index holds");
    const int slow = dims - 1;
    const size_t line = total / static_cast<size_t>(n[static_cast<size_t>(slow)]);
    const auto steps = previous_neighbours(dims, corners, n);
    // Chunks of whole lines along the slow axis, eight per thread (the bits do not depend on
    // them: only the time of the serial joins does).
    const int nslow = n[static_cast<size_t>(slow)];
    const int lines_per_chunk = std::max(1, nslow / std::max(1, 8 * parallel::max_concurrency()));
    const int chunks = (nslow + lines_per_chunk - 1) / lines_per_chunk;
    auto coords = [&](size_t p) {
        return std::array<int, 3>{static_cast<int>(p % n[0]), static_cast<int>((p / n[0]) % n[1]),
                                  static_cast<int>(p / (static_cast<size_t>(n[0]) * n[1]))};
    };
    auto inside = [&](const std::array<int, 3>& c, const Step& s, int slow_first) {
        for (int a = 0; a < 3; ++a) {
            const int q = c[static_cast<size_t>(a)] + s.d[static_cast<size_t>(a)];
            if (q < 0 || q >= n[static_cast<size_t>(a)]) return false;
        }
        return c[static_cast<size_t>(slow)] + s.d[static_cast<size_t>(slow)] >= slow_first;
    };

    UninitVector<uint32_t> parent(total);  // kOutside outside the mask: it is the mask too
    uint32_t* par = parent.data();
    // 1. Each chunk on its own, then flattened in raster order (parents come first, so each
    //    texel then points straight at its chunk's root): from here on only chunk roots are
    //    ever a texel's parent. Each chunk lists its roots, in raster order.
    std::vector<std::vector<uint32_t>> chunk_roots(static_cast<size_t>(chunks));
    parallel::parallel_for(0, chunks, [&](int c) {
        const int s0 = c * lines_per_chunk, s1 = std::min(nslow, s0 + lines_per_chunk);
        const size_t b = static_cast<size_t>(s0) * line, e = static_cast<size_t>(s1) * line;
        std::array<int, 3> xyz = coords(b);
        for (size_t p = b; p < e; ++p) {
            if (src[p] > threshold) {
                par[p] = static_cast<uint32_t>(p);
                for (const Step& s : steps) {
                    if (!inside(xyz, s, s0)) continue;
                    const size_t q = static_cast<size_t>(static_cast<int64_t>(p) + s.delta);
                    if (par[q] != kOutside) unite(par, static_cast<uint32_t>(p), static_cast<uint32_t>(q));
                }
            } else {
                par[p] = kOutside;
            }
            if (++xyz[0] == n[0]) {
                xyz[0] = 0;
                if (++xyz[1] == n[1]) {
                    xyz[1] = 0;
                    ++xyz[2];
                }
            }
        }
        auto& roots = chunk_roots[static_cast<size_t>(c)];
        for (size_t p = b; p < e; ++p)
            if (par[p] != kOutside) {
                par[p] = par[par[p]];
                if (par[p] == p) roots.push_back(static_cast<uint32_t>(p));
            }
    });
    // 2. The chunks' boundaries, serially: roots are joined to roots (of earlier chunks).
    for (int c = 1; c < chunks; ++c) {
        const size_t b = static_cast<size_t>(c) * lines_per_chunk * line;
        for (size_t p = b; p < b + line; ++p) {
            if (par[p] == kOutside) continue;
            const auto xyz = coords(p);
            for (const Step& s : steps) {
                if (s.d[static_cast<size_t>(slow)] >= 0 || !inside(xyz, s, 0)) continue;
                const size_t q = static_cast<size_t>(static_cast<int64_t>(p) + s.delta);
                if (par[q] != kOutside) unite(par, static_cast<uint32_t>(p), static_cast<uint32_t>(q));
            }
        }
    }
    // The pieces: the chunk roots still roots, numbered in raster order.
    std::vector<uint32_t> piece_roots;
    for (const auto& roots : chunk_roots)
        for (uint32_t x : roots)
            if (par[x] == x) piece_roots.push_back(x);
    const uint32_t pieces = static_cast<uint32_t>(piece_roots.size());
    auto root_of = [par](uint32_t x) {  // read only: other chunks follow the same chains
        while (par[x] != x) x = par[x];
        return x;
    };
    auto number_of = [&](uint32_t root) {
        return static_cast<uint32_t>(std::lower_bound(piece_roots.begin(), piece_roots.end(), root) -
                                     piece_roots.begin());
    };
    // 3. Every texel but the chunk roots gets its piece's number in place (no chain passes
    //    through it); then the chunk roots, from numbers found before any is written.
    parallel::parallel_for(0, chunks, [&](int c) {
        const int s0 = c * lines_per_chunk, s1 = std::min(nslow, s0 + lines_per_chunk);
        const size_t b = static_cast<size_t>(s0) * line, e = static_cast<size_t>(s1) * line;
        const auto& roots = chunk_roots[static_cast<size_t>(c)];
        size_t next_root = 0;
        uint32_t last_parent = UINT32_MAX, last_number = 0;
        for (size_t p = b; p < e; ++p) {
            if (par[p] == kOutside) continue;
            if (next_root < roots.size() && roots[next_root] == p) {
                ++next_root;
                continue;
            }
            const uint32_t x = par[p];
            if (x != last_parent) {
                last_parent = x;
                last_number = number_of(root_of(x));
            }
            par[p] = last_number;
        }
    });
    std::vector<std::vector<uint32_t>> root_numbers(static_cast<size_t>(chunks));
    parallel::parallel_for(0, chunks, [&](int c) {
        for (uint32_t x : chunk_roots[static_cast<size_t>(c)])
            root_numbers[static_cast<size_t>(c)].push_back(number_of(root_of(x)));
    });
    for (size_t c = 0; c < chunk_roots.size(); ++c)
        for (size_t i = 0; i < chunk_roots[c].size(); ++i) par[chunk_roots[c][i]] = root_numbers[c][i];
    Regions r;
    r.piece = std::move(parent);
    const uint32_t* root = r.piece.data();

    // Piece bounding boxes: one update per run of texels of a piece along x.
    std::vector<std::array<int, 3>> plo, phi;
    if (boxes) {
        plo.assign(pieces, {INT_MAX, INT_MAX, INT_MAX});
        phi.assign(pieces, {INT_MIN, INT_MIN, INT_MIN});
        const size_t rows = total / static_cast<size_t>(n[0]);
        parallel::parallel_for_ranges(size_t{0}, rows, 64, [&](size_t rb, size_t re) {
            for (size_t row = rb; row != re; ++row) {
                const int y = static_cast<int>(row % n[1]), z = static_cast<int>(row / n[1]);
                const size_t base = row * n[0];
                for (int x = 0; x < n[0];) {
                    if (root[base + x] == kOutside) {
                        ++x;
                        continue;
                    }
                    const uint32_t pc = root[base + x];
                    int e = x + 1;
                    while (e < n[0] && root[base + e] == pc) ++e;
                    auto& lo = plo[pc];
                    auto& hi = phi[pc];
                    atomic_min(lo[0], x);
                    atomic_max(hi[0], e - 1);
                    atomic_min(lo[1], y);
                    atomic_max(hi[1], y);
                    atomic_min(lo[2], z);
                    atomic_max(hi[2], z);
                    x = e;
                }
            }
        });
    }

    // 3. Across the tile's edges: which pieces join, and by which shift.
    struct Edge {
        uint32_t a, b;
        std::array<int, 3> s;  // b's copy next to a is b moved by s periods
    };
    std::vector<Edge> edges;
    if (g.wrap) {
        auto visit = [&](int x, int y, int z) {
            const size_t p = (static_cast<size_t>(z) * n[1] + y) * n[0] + x;
            if (root[p] == kOutside) return;
            const std::array<int, 3> c{x, y, z};
            for (const Step& s : steps) {
                std::array<int, 3> q{}, sh{0, 0, 0};
                bool out = false;
                for (int a = 0; a < 3; ++a) {
                    const size_t k = static_cast<size_t>(a);
                    q[k] = c[k] + s.d[k];
                    if (q[k] < 0 || q[k] >= n[k]) {
                        out = true;
                        sh[k] = q[k] < 0 ? -1 : 1;
                        q[k] = wrap_index(q[k], n[k]);
                    }
                }
                if (!out) continue;
                const size_t qi = (static_cast<size_t>(q[2]) * n[1] + q[1]) * n[0] + q[0];
                if (root[qi] != kOutside) edges.push_back({root[p], root[qi], sh});
            }
        };
        for (int z = 0; z < n[2]; ++z)
            for (int y = 0; y < n[1]; ++y) {
                const bool face = y == 0 || y == n[1] - 1 || (dims == 3 && (z == 0 || z == n[2] - 1));
                if (face) {
                    for (int x = 0; x < n[0]; ++x) visit(x, y, z);
                } else {
                    visit(0, y, z);
                    if (n[0] > 1) visit(n[0] - 1, y, z);
                }
            }
    }
    // The pieces those edges touch, in order, and their components.
    std::vector<uint32_t> seam;
    for (const Edge& e : edges) {
        seam.push_back(e.a);
        seam.push_back(e.b);
    }
    std::sort(seam.begin(), seam.end());
    seam.erase(std::unique(seam.begin(), seam.end()), seam.end());
    auto local = [&](uint32_t pc) {
        return static_cast<uint32_t>(std::lower_bound(seam.begin(), seam.end(), pc) - seam.begin());
    };
    std::vector<uint32_t> comp(seam.size());
    for (size_t i = 0; i < comp.size(); ++i) comp[i] = static_cast<uint32_t>(i);
    std::vector<std::vector<std::pair<uint32_t, std::array<int, 3>>>> adj(seam.size());
    for (const Edge& e : edges) {
        const uint32_t a = local(e.a), b = local(e.b);
        unite(comp.data(), a, b);
        adj[a].push_back({b, e.s});
        adj[b].push_back({a, {-e.s[0], -e.s[1], -e.s[2]}});
    }
    // Shifts by a walk from each component's first piece (its root: the smallest).
    std::vector<std::array<int, 3>> off(seam.size(), {0, 0, 0});
    std::vector<uint8_t> reached(seam.size(), 0);
    std::vector<std::array<bool, 3>> spans(seam.size(), {false, false, false});  // per root
    for (size_t s = 0; s < seam.size(); ++s) {
        if (find_root(comp.data(), static_cast<uint32_t>(s)) != s) continue;
        std::vector<uint32_t> queue{static_cast<uint32_t>(s)};
        reached[s] = 1;
        for (size_t at = 0; at < queue.size(); ++at) {
            const uint32_t u = queue[at];
            for (const auto& [v, sh] : adj[u]) {
                std::array<int, 3> want{};
                for (int a = 0; a < 3; ++a)
                    want[static_cast<size_t>(a)] =
                        off[u][static_cast<size_t>(a)] + sh[static_cast<size_t>(a)];
                if (!reached[v]) {
                    reached[v] = 1;
                    off[v] = want;
                    queue.push_back(v);
                    continue;
                }
                for (int a = 0; a < 3; ++a)
                    if (off[v][static_cast<size_t>(a)] != want[static_cast<size_t>(a)])
                        spans[s][static_cast<size_t>(a)] = true;
            }
        }
    }
    // Region numbers in raster order of their first piece.
    r.rank.resize(pieces);
    r.slot.assign(boxes ? pieces : 0, -1);
    uint32_t count = 0;
    for (uint32_t pc = 0; pc < pieces; ++pc) {
        const auto it = std::lower_bound(seam.begin(), seam.end(), pc);
        if (it == seam.end() || *it != pc) {
            r.rank[pc] = ++count;
            continue;
        }
        const uint32_t l = static_cast<uint32_t>(it - seam.begin());
        const uint32_t head = find_root(comp.data(), l);
        r.rank[pc] = head == l ? ++count : r.rank[seam[head]];
        if (boxes) {
            std::array<int, 3> sh = off[l];
            for (int a = 0; a < 3; ++a)
                if (spans[head][static_cast<size_t>(a)]) sh[static_cast<size_t>(a)] = 0;
            r.slot[pc] = static_cast<int32_t>(r.shift.size());
            r.shift.push_back(sh);
        }
    }
    r.count = count;
    if (boxes) {
        r.lo.assign(count, {INT_MAX, INT_MAX, INT_MAX});
        r.hi.assign(count, {INT_MIN, INT_MIN, INT_MIN});
        for (uint32_t pc = 0; pc < pieces; ++pc) {
            const uint32_t k = r.rank[pc] - 1;
            const std::array<int, 3> sh =
                r.slot[pc] >= 0 ? r.shift[static_cast<size_t>(r.slot[pc])] : std::array<int, 3>{0, 0, 0};
            for (size_t a = 0; a < 3; ++a) {
                r.lo[k][a] = std::min(r.lo[k][a], plo[pc][a] + sh[a] * n[a]);
                r.hi[k][a] = std::max(r.hi[k][a], phi[pc][a] + sh[a] * n[a]);
            }
        }
        for (size_t s = 0; s < seam.size(); ++s) {
            if (find_root(comp.data(), static_cast<uint32_t>(s)) != s) continue;
            const uint32_t k = r.rank[seam[s]] - 1;
            for (size_t a = 0; a < 3; ++a)
                if (spans[s][a]) {
                    r.lo[k][a] = 0;
                    r.hi[k][a] = n[a] - 1;
                }
        }
    }
    return r;
}

class FloodFillNode final : public RasterNode {
public:
    explicit FloodFillNode(const NodeArgs& a)
        : RasterNode({a.input("input")}),
          m_threshold(static_cast<float>(a.number("threshold"))),
          m_corners(a.integer("connectivity") == 8),
          m_output(flood_output(a.choice("output"))),
          m_key(noise::seed_key(static_cast<uint32_t>(a.integer("seed")))),
          m_angle(a.number("angle") * M_PI / 180.0),
          m_variation(a.number("angle_variation")),
          m_resolution(a.integer("resolution")) {}

    bool global() const override { return true; }
    StageGrid stage_grid(const StageGrid& bake) const override { return coarser_grid(bake, m_resolution); }
    TexelBox input_box(const StageGrid& g, const TexelBox&) const override { return TexelBox::whole(g); }

    size_t scratch_bytes(const StageGrid& g, const TexelBox&, int) const override {
        // Per texel its parent, then its piece (one array); per chunk root (at most a root per
        // two texels: a checkerboard, 4-connected) its index, number, root and rank (and
        // box, slot, shift and region box).
        const size_t texels = TexelBox::whole(g).count();
        const size_t per_piece = 16 + (needs_boxes(m_output) ? 24 + 4 + 12 + 24 : 0);
        return texels * 4 + (texels + 1) / 2 * per_piece;
    }

    void run(const std::vector<const StageBuffer*>& inputs, StageBuffer& out) const override {
        const StageBuffer& in = *inputs[0];
        const StageGrid& g = out.grid();
        const bool boxes = needs_boxes(m_output);
        const Regions r = label(g, in.plane(0), m_threshold, m_corners, boxes);
        const std::array<int, 3> n{g.size[0], g.size[1], g.dims == 3 ? g.size[2] : 1};
        const double ts[3] = {g.texel_size(0), g.texel_size(1), g.dims == 3 ? g.texel_size(2) : 1.0};
        // Per region: its values (random, colour, gradient direction), computed once.
        const size_t R = r.count;
        std::vector<float> value(R * (m_output == FloodOutput::RandomColor ? 3 : 1));
        struct Ramp {
            double cx, cy, dx, dy, inv;
        };
        std::vector<Ramp> ramps(m_output == FloodOutput::Gradient ? R : 0);
        parallel::parallel_for_ranges(size_t{0}, R, 4096, [&](size_t b, size_t e) {
            for (size_t k = b; k != e; ++k) {
                const uint32_t id = static_cast<uint32_t>(k) + 1;
                auto unit = [&](int draw) {
                    return static_cast<float>(noise::unit_from_hash(noise::lattice_hash(m_key, id, draw, 0)));
                };
                auto side = [&](size_t a) { return (r.hi[k][a] - r.lo[k][a] + 1) * ts[a]; };
                switch (m_output) {
                    case FloodOutput::Random:
                        value[k] = unit(0);
                        break;
                    case FloodOutput::RandomColor:
                        for (int c = 0; c < 3; ++c) value[3 * k + static_cast<size_t>(c)] = unit(c);
                        break;
                    case FloodOutput::Id:
                        value[k] = static_cast<float>(id);
                        break;
                    case FloodOutput::BboxWidth:
                        value[k] = static_cast<float>(side(0));
                        break;
                    case FloodOutput::BboxHeight:
                        value[k] = static_cast<float>(side(1));
                        break;
                    case FloodOutput::BboxSize: {
                        double m = std::max(side(0), side(1));
                        if (g.dims == 3) m = std::max(m, side(2));
                        value[k] = static_cast<float>(m);
                        break;
                    }
                    case FloodOutput::Gradient: {
                        const double phi = m_angle + m_variation * (unit(3) - 0.5) * 2.0 * M_PI;
                        const double c = std::cos(phi), s = std::sin(phi);
                        const double w = side(0), h = side(1);
                        const double span = w * std::fabs(c) + h * std::fabs(s);
                        ramps[k] = {0.5 * (r.lo[k][0] + r.hi[k][0] + 1) * ts[0],
                                    0.5 * (r.lo[k][1] + r.hi[k][1] + 1) * ts[1], c, s,
                                    span > 0 ? 1.0 / span : 0.0};
                        break;
                    }
                }
            }
        });
        const bool colour = m_output == FloodOutput::RandomColor;
        const auto e = out.extent();
        const size_t rows = static_cast<size_t>(e[1]) * e[2];
        auto grid_index = [&](int a, int i) {
            return g.wrap ? wrap_index(i, n[static_cast<size_t>(a)])
                          : std::clamp(i, 0, n[static_cast<size_t>(a)] - 1);
        };
        std::vector<int> xs(static_cast<size_t>(e[0]));  // the grid's x of each column of out
        for (int i = 0; i < e[0]; ++i) xs[static_cast<size_t>(i)] = grid_index(0, out.box().lo[0] + i);
        parallel::parallel_for_ranges(size_t{0}, rows, 16, [&](size_t rb, size_t re) {
            for (size_t row = rb; row != re; ++row) {
                const int y = grid_index(1, out.box().lo[1] + static_cast<int>(row % e[1]));
                const int z = g.dims == 3 ? grid_index(2, out.box().lo[2] + static_cast<int>(row / e[1])) : 0;
                const size_t base = (static_cast<size_t>(z) * n[1] + y) * n[0];
                const size_t at0 = row * e[0];
                for (int i = 0; i < e[0]; ++i) {
                    const int x = xs[static_cast<size_t>(i)];
                    const size_t p = base + static_cast<size_t>(x);
                    const size_t at = at0 + static_cast<size_t>(i);
                    if (r.piece[p] == kOutside) {
                        for (int c = 0; c < out.channels(); ++c) out.plane(c)[at] = 0.0f;
                        continue;
                    }
                    const uint32_t pc = r.piece[p];
                    const size_t k = r.rank[pc] - 1;
                    if (m_output == FloodOutput::Gradient) {
                        const Ramp& q = ramps[k];
                        std::array<int, 3> sh{0, 0, 0};
                        if (r.slot[pc] >= 0) sh = r.shift[static_cast<size_t>(r.slot[pc])];
                        const double px = (x + sh[0] * static_cast<double>(n[0]) + 0.5) * ts[0];
                        const double py = (y + sh[1] * static_cast<double>(n[1]) + 0.5) * ts[1];
                        const double t = ((px - q.cx) * q.dx + (py - q.cy) * q.dy) * q.inv + 0.5;
                        out.plane(0)[at] = static_cast<float>(std::clamp(t, 0.0, 1.0));
                        continue;
                    }
                    for (int c = 0; c < out.channels(); ++c)
                        out.plane(c)[at] = colour ? value[3 * k + static_cast<size_t>(c)] : value[k];
                }
            }
        });
    }

private:
    float m_threshold;
    bool m_corners;
    FloodOutput m_output;
    uint32_t m_key;
    double m_angle, m_variation;
    int m_resolution;
};

}  // namespace

void register_raster_flood_nodes(NodeRegistry& r) {
    NodeType t = raster_type(
        "flood_fill",
        "The connected regions of a mask (texels above `threshold`), each given its own value: a random "
        "value or colour, its number, a gradient across its bounding box or the box's size; 0 outside the "
        "mask. Regions connect across the tile's edges in a tileable graph, so a piece cut by the seam is "
        "one region. The per-piece variation of tile, brick and crack patterns. A global node: a region "
        "bake labels the whole domain.",
        {required_input("input", InputType::Float,
                        "The mask: texels above `threshold` belong to regions, the others separate them."),
         number_field("threshold", 0.5, -1e9, 1e9, "Values above it are inside the mask."),
         integer_field("connectivity", 4, 4, 8,
                       "4: texels touching by a side are connected (by a face in 3D bakes); 8: by a corner "
                       "too (edges and corners in 3D)."),
         enum_field("output", "random",
                    {"random", "random_color", "id", "gradient", "bbox_size", "bbox_width", "bbox_height"},
                    "What each region gets: 'random' a value in [0, 1) hashed from the seed and the region's "
                    "number, 'random_color' three of them, 'id' its number (1, 2, ... in the order of the "
                    "regions' first texels, rows from the top, left to right), 'gradient' a ramp from 0 to 1 "
                    "across its bounding box at `angle` (in the xy plane in 3D bakes), 'bbox_size' the "
                    "larger side of its bounding box, "
                    "'bbox_width' and 'bbox_height' its sides (uv units; volume units in 3D bakes)."),
         seed_field(),
         number_field("angle", 0, -360, 360,
                      "The gradient's direction in degrees: 0 from left to right, 90 from top to bottom."),
         number_field("angle_variation", 0, 0, 1,
                      "Per region, the gradient's angle turned by a random angle of up to this fraction of a "
                      "half turn either way.")});
    t.fixed_output = InputType::Float;
    t.output_type = [](const NodeArgs& a) {
        return a.choice("output") == "random_color" ? ValueType::Color : ValueType::Float;
    };
    t.check = [](const NodeArgs& a, NodeReporter& rep) {
        const int c = a.integer("connectivity");
        if (c != 4 && c != 8) rep.error("connectivity", "must be 4 or 8, got " + std::to_string(c));
    };
    t.create = [](const NodeArgs& a) { return std::make_unique<FloodFillNode>(a); };
    r.add(std::move(t));
}

}  // namespace texgraph
