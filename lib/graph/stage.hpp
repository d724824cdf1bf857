#pragma once
// Raster stages: nodes that need their inputs as a buffer over the bake's domain.
//
// Common principles:
// - A raster node (a NodeImpl derived from RasterNode) runs a whole-buffer operation (a blur,
//   a distance transform, a reduction) on its inputs. The compiler cuts the graph at raster
//   nodes (compile_stages.cpp): the point-wise sub-graph under a raster node is baked into a
//   buffer over the domain's grid with the block evaluator, the operation runs over it, and
//   its result is a source that point-wise nodes downstream sample bilinearly (trilinearly in
//   3D), wrapping in a tileable graph and clamped to the edge otherwise.
// - A StageGrid is the grid of texels a stage runs at: the bake's pixels (2D) or voxels (3D),
//   texel (i, j, k) at the bake's point for it. A node's `resolution` field may give it a
//   coarser grid over the same domain.
// - Buffers hold boxes of texels given by absolute indices. In a wrapping grid index i stands
//   for texel i mod n, so a box may reach below 0 or past n; a box as wide as the grid is the
//   whole axis. A stage that a region (or slab) bake needs is computed over that region grown
//   by what its consumers read (their halos, recursively through chained stages; the whole
//   domain for global operations and behind nodes that move coordinates), and every texel of
//   it is a function of the texels it depends on alone, computed in a fixed order: region,
//   slab, thread count, tile size and block size never change a bit.
// - prepare_stages() computes the stages a bake needs into a StageSet, which the bake binds to
//   each EvalContext. An EvalContext with none bound (tests, previews, find_non_finite's
//   probes outside bakes) samples the program's default stages: the unit square at
//   kDefaultStageSize^2 (CompileOptions::unbound_stage_size), computed once on first use.
// - Memory: each stage's result stays alive for the whole bake; its inputs and scratch live
//   while it runs. stage_memory() bounds what a bake's stages hold at once.

#include <array>
#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "graph/program.hpp"
#include "parallel/uninit.hpp"

namespace texgraph {

/// The side of the default stages' grid (unbound contexts), unless
/// CompileOptions::unbound_stage_size says otherwise.
inline constexpr int kDefaultStageSize = 1024;

/// The grid of texels a stage runs at.
struct StageGrid {
    int dims = 2;  // 2: an image (size[2] == 1), 3: a volume
    std::array<int, 3> size{1, 1, 1};
    /// The box the grid covers: x0, y0, z0, x1, y1, z1 (2D: the unit square; z unused).
    std::array<double, 6> bounds{0, 0, 0, 1, 1, 1};
    bool wrap = false;     // indices wrap (tileable graphs); else they clamp to the edge
    float spacing = 0.0f;  // Block::spacing of the points the inputs are baked at
    bool operator==(const StageGrid& o) const {
        return dims == o.dims && size == o.size && bounds == o.bounds && wrap == o.wrap &&
               spacing == o.spacing;
    }
    /// The size of a texel along axis a, in domain units.
    double texel_size(int a) const { return (bounds[a + 3] - bounds[a]) / size[a]; }
    /// Block::texel of the points the inputs are baked at (as the bakes set it).
    float block_texel() const;
    /// The point texel (i, j, k) is baked at (i, j, k within [0, size)), as bake_2d and
    /// bake_3d compute it.
    float coordinate(int axis, int i) const;
};

/// Texels [lo[a], hi[a]) along each axis a, absolute indices.
struct TexelBox {
    std::array<int, 3> lo{0, 0, 0}, hi{0, 0, 0};
    bool empty() const { return hi[0] <= lo[0] || hi[1] <= lo[1] || hi[2] <= lo[2]; }
    size_t count() const {
        return empty() ? 0 : static_cast<size_t>(hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]);
    }
    bool operator==(const TexelBox& o) const { return lo == o.lo && hi == o.hi; }
    static TexelBox whole(const StageGrid& g) { return {{0, 0, 0}, g.size}; }
};

/// The box normalised for the grid: clamped into [0, n) per axis, or, wrapping, the whole
/// axis when it is at least n wide.
TexelBox normalise(const StageGrid& g, TexelBox b);
/// The smallest box holding both (an empty box is left out).
TexelBox box_union(const TexelBox& a, const TexelBox& b);
/// b grown by g[a] texels on each side of axis a.
TexelBox grow(const TexelBox& b, const std::array<int, 3>& by);

/// One stage's values: `channels` planes over `box` of `grid`, x fastest.
class StageBuffer {
public:
    StageBuffer() = default;
    StageBuffer(const StageGrid& grid, const TexelBox& box, int channels);

    const StageGrid& grid() const { return m_grid; }
    const TexelBox& box() const { return m_box; }
    int channels() const { return m_channels; }
    size_t count() const { return m_box.count(); }
    std::array<int, 3> extent() const {
        return {m_box.hi[0] - m_box.lo[0], m_box.hi[1] - m_box.lo[1], m_box.hi[2] - m_box.lo[2]};
    }
    float* plane(int c) { return m_data.data() + static_cast<size_t>(c) * count(); }
    const float* plane(int c) const { return m_data.data() + static_cast<size_t>(c) * count(); }
    /// The offset along axis a of absolute index i (wrapped or clamped as the grid says); an
    /// index the box does not hold clamps to its nearest edge (never out of bounds).
    int offset(int a, int i) const;
    /// The value at absolute indices (i, j, k).
    float at(int c, int i, int j, int k) const {
        const auto e = extent();
        return plane(c)[(static_cast<size_t>(offset(2, k)) * e[1] + offset(1, j)) * e[0] + offset(0, i)];
    }
    /// Writes the buffer's bilinear (2D) or trilinear (3D) interpolation at every point of the
    /// block into out (a float buffer broadcasts into colour outputs). A point at a texel's
    /// centre (within 1/64 texel) gets that texel's value exactly.
    void sample(const Block& b, const Value& out) const;

private:
    StageGrid m_grid;
    TexelBox m_box;
    int m_channels = 0;
    UninitVector<float> m_data;  // zeroed by the constructor, on the arena's threads
};

/// A raster node's implementation. Its eval() samples its stage's buffer; the compiler sets
/// its program index and the stage preparation calls the rest.
class RasterNode : public NodeImpl {
public:
    /// `inputs`: the Input fields baked into buffers for run(), in the order run() gets them.
    explicit RasterNode(std::vector<InputRef> inputs) : m_inputs(std::move(inputs)) {}
    const std::vector<InputRef>& raster_inputs() const { return m_inputs; }

    /// A global operation (a reduction) needs its inputs over the whole grid.
    virtual bool global() const { return false; }
    /// The grid the stage runs at, given the bake's (a `resolution` field may coarsen it).
    virtual StageGrid stage_grid(const StageGrid& bake) const { return bake; }
    /// The box of its inputs that run() reads to compute `out` (normalised by the caller);
    /// global operations are not asked.
    virtual TexelBox input_box(const StageGrid& grid, const TexelBox& out) const = 0;
    /// Computes `out` (its box set, channels as the node's output type) from the inputs, each
    /// over at least normalise(input_box(out.box())), in parallel (lib/parallel) with every
    /// texel's bits independent of the split.
    virtual void run(const std::vector<const StageBuffer*>& inputs, StageBuffer& out) const = 0;
    /// Bytes of scratch run() needs for `out` beyond its inputs and result.
    virtual size_t scratch_bytes(const StageGrid& grid, const TexelBox& out, int channels) const;
    /// The planes of its buffer, given its output's channels (a node whose buffer is not its
    /// value, as warp's displacement, says otherwise).
    virtual int buffer_channels(int output_channels) const { return output_channels; }
    /// Inputs that eval() reads point-wise at points it moves anywhere (warp's `input`): a
    /// bake computes the stages under them over the whole grid.
    virtual std::vector<InputRef> point_inputs() const { return {}; }

    /// Samples its buffer at the block's points (override: nodes whose value is computed
    /// from the buffer at evaluation time).
    void eval(EvalContext& ctx, const Block& b, const Value& out) const override;

    /// The buffer eval() reads: the bound stages', else the program's default stages'; null
    /// when there is none (the value is then 0).
    const StageBuffer* stage_buffer(EvalContext& ctx) const;

    // Set by the compiler.
    void set_program_index(int i) { m_index = i; }
    int program_index() const { return m_index; }

private:
    std::vector<InputRef> m_inputs;
    int m_index = -1;
};

/// The stages one bake computed: a buffer per raster node (null where the bake needs none).
class StageSet {
public:
    const StageBuffer* buffer(int node) const {
        return node >= 0 && static_cast<size_t>(node) < m_buffers.size() ? m_buffers[node].get() : nullptr;
    }
    std::vector<std::unique_ptr<StageBuffer>>& buffers() { return m_buffers; }

private:
    std::vector<std::unique_ptr<StageBuffer>> m_buffers;
};

/// How the compiler cut a program at its raster nodes.
class StagePlan {
public:
    struct Stage {
        int node = -1;  // program node index
        const RasterNode* impl = nullptr;
    };
    /// The raster nodes, producers first.
    std::vector<Stage> stages;
    /// Per program node: whether it evaluates its inputs at its own points (coordinate-free
    /// nodes), so that a region's need passes through it unchanged; other nodes may move
    /// their inputs anywhere (transforms, warps, fractal octaves, finite differences), and a
    /// stage behind one is computed over the whole grid.
    std::vector<bool> same_points;
    /// The side of the default stages' grid (CompileOptions::unbound_stage_size).
    int unbound_size = kDefaultStageSize;

    /// The stages an unbound context samples (the unit square at unbound_size^2, computed
    /// on first use, serially).
    const StageSet& default_stages(const Program& program) const;
    /// Every stage over the unit square at size^2, computed serially (what default_stages
    /// holds at unbound_size; probes take a small one).
    StageSet stages_at(const Program& program, int size) const;

private:
    mutable std::once_flag m_once;
    mutable std::unique_ptr<StageSet> m_default;
};

/// The grid of a 2D bake of width x height (the unit square) or of a 3D bake.
StageGrid image_grid(const Program& program, int width, int height, float spacing = 0.0f);
StageGrid volume_grid(const Program& program, int width, int height, int depth,
                      const std::array<double, 6>& bounds);

/// What one stage of a bake needs, before anything is computed.
struct StageNeed {
    int node = -1;
    StageGrid grid;
    TexelBox out;                  // the result's box (empty: the bake does not need it)
    std::vector<TexelBox> inputs;  // per raster input: the box baked (empty for a constant)
    size_t bytes = 0;              // result + inputs + scratch
};

/// The stages a bake of `grid` evaluating `box` of it (its region or slab) with the given
/// output sources needs, producers first. Empty for a point-wise program.
std::vector<StageNeed> plan_stages(const Program& program, const StageGrid& grid, const TexelBox& box,
                                   const std::vector<InputRef>& sources);

/// The bytes those stages hold at most: the sum of their `bytes` (a stage's inputs and scratch
/// are freed when it has run, so this bounds the peak).
size_t stage_memory(const std::vector<StageNeed>& needs);

/// When the stages would take more than `limit` bytes: the message of the first stage that
/// goes over (located: "FILE:LINE:COLUMN: node 'ID' (TYPE): its raster stage ..."; `graph` is
/// the compiled file's path, for nodes declared in it).
std::optional<std::string> stage_memory_error(const Program& program, const std::vector<StageNeed>& needs,
                                              size_t limit, size_t other_bytes, const std::string& graph);

/// Computes the planned stages, producers first, with up to `threads` threads (<= 0: all).
StageSet prepare_stages(const Program& program, const std::vector<StageNeed>& needs, int threads);

}  // namespace texgraph
