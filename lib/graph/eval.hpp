#pragma once
// Block evaluation: values and coordinates in structure-of-arrays form.
//
// A Block is up to kMaxBlock points (x[], y[], z[]); its length is always a multiple of
// noise::kBlockGranule so that vector kernels never need a scalar tail (the bake pads a
// short block by repeating its last point). A Value is one result over a block: one plane
// of floats for a float, three planes (r, g, b) for a colour.
//
// Each thread owns one EvalContext. Nodes pull their inputs through it; the result of a
// node at a given block is computed once and shared by all its consumers in that block.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace texgraph {

inline constexpr size_t kMaxBlock = 1024;

enum class ValueType { Float, Color };
inline int channel_count(ValueType t) { return t == ValueType::Color ? 3 : 1; }
const char* value_type_name(ValueType t);  // "float", "color"

class EvalContext;
class Program;
class StageSet;  // graph/stage.hpp

/// A handle on one block-sized result. Copies share the buffer (reference counted within
/// its EvalContext); a value made from a constant points at read-only program memory.
class Value {
public:
    Value() = default;
    Value(const Value& o);
    Value& operator=(const Value& o);
    Value(Value&& o) noexcept;
    Value& operator=(Value&& o) noexcept;
    ~Value();

    int channels() const { return m_channels; }
    /// Plane c; a float value returns its one plane for every c, which is how a float
    /// input broadcasts into colour arithmetic.
    const float* plane(int c) const { return m_planes[c < m_channels ? c : 0]; }
    /// Writable plane: only for values obtained from EvalContext::alloc.
    float* mutable_plane(int c) const { return const_cast<float*>(plane(c)); }
    bool valid() const { return m_channels > 0; }

private:
    friend class EvalContext;
    void release();
    EvalContext* m_ctx = nullptr;
    int m_buffer = -1;
    int m_channels = 0;
    std::array<const float*, 3> m_planes{};
};

/// The tiling period of the domain, per axis, in a block's own coordinates: (1, 1, 1) for
/// a bake of the unit square or box; an fBm octave at lacunarity^i sees lacunarity^i.
using Period = std::array<double, 3>;

/// Whether two periods are the same (within a relative 1e-6 per axis: periods are products
/// of the same factors, computed in different orders).
bool same_period(const Period& a, const Period& b);

/// Points to evaluate. `id` identifies the coordinate set for result sharing; `z_const`
/// says every z equals z_value (true for 2D bakes), which lets noise take its 2D path.
/// `period` is the domain's tiling period in these coordinates (used by tileable graphs:
/// a lattice noise makes its lattice repeat with it).
struct Block {
    const float* x = nullptr;
    const float* y = nullptr;
    const float* z = nullptr;
    size_t n = 0;
    uint64_t id = 0;
    bool z_const = false;
    float z_value = 0.0f;
    Period period{1.0, 1.0, 1.0};
    /// The distance between neighbouring samples in these coordinates (the largest over the
    /// axes), for band-limited bakes (mip re-bakes): fractal nodes fade out the octaves
    /// that the spacing cannot carry. 0 (ordinary bakes): nothing is faded.
    float spacing = 0.0f;
    /// The distance between neighbouring pixels of the bake in these coordinates (the largest
    /// over the axes; in a 3D bake, over x and y), band-limited or not: the default step of
    /// nodes that take finite differences (normal_from_height, curvature). 0: the block is
    /// not a bake's (tests, single points), and such nodes use their own default.
    float texel = 0.0f;
    Value storage;  // keeps derived coordinates alive
};

/// Where a node input comes from: another node's result or a folded constant.
struct InputRef {
    int node = -1;  // index into Program::nodes, or -1 for a constant
    ValueType type = ValueType::Float;
    std::array<float, 3> constant{};
    const float* constant_planes = nullptr;  // 3 * kMaxBlock floats filled with `constant`
    bool is_constant() const { return node < 0; }
};

class EvalContext {
public:
    explicit EvalContext(const Program& program);
    EvalContext(const EvalContext&) = delete;
    EvalContext& operator=(const EvalContext&) = delete;

    const Program& program() const { return m_program; }

    /// The result of node `index` at `block`, computed once per block.
    Value eval(int index, const Block& block);
    /// An input's value at `block` (a constant costs nothing).
    Value input(const InputRef& in, const Block& block);
    /// Evaluates a one-channel node input at `block` straight into dst (block.n floats,
    /// caller-owned and alive until the next block), when it is not yet computed for this
    /// block; later consumers in the block share that result as usual. False, with nothing
    /// done, for a constant, a colour or a result already computed: use input().
    bool eval_into(const InputRef& in, const Block& block, float* dst);
    /// An input's value at scale * the block's coordinates (domain period `period`), not
    /// shared: see NodeImpl::eval_scaled.
    Value input_scaled(const InputRef& in, const Block& block, float scale, const Period& period);
    /// A writable scratch value of 1 or 3 planes of kMaxBlock floats.
    Value alloc(int channels);

    /// A new block of base.n points whose coordinates the caller writes into the returned
    /// block's x, y, z (via Block::storage.mutable_plane 0, 1, 2), with the given period.
    /// `stretch` is how much the new coordinates stretch distances (a scale of 4 makes
    /// neighbouring samples 4 times further apart): it scales the block's spacing and texel.
    Block derive(const Block& base, bool z_const, float z_value, const Period& period, float stretch = 1.0f);
    /// A block over caller-owned coordinates, with a fresh id (z not constant, unit period).
    Block block(const float* x, const float* y, const float* z, size_t n);
    /// A fresh block id for coordinates the caller owns.
    uint64_t new_block_id() { return ++m_last_id; }
    /// The raster stages' buffers that the program's raster nodes sample (graph/stage.hpp),
    /// prepared by the bake for its domain; null: none bound (raster nodes then sample the
    /// program's default stages over the unit square).
    const StageSet* stages() const { return m_stages; }
    void set_stages(const StageSet* stages) { m_stages = stages; }

private:
    friend class Value;
    void retain(int buffer) { ++m_refs[buffer]; }
    void release(int buffer);

    struct Slot {
        uint64_t block_id = 0;
        Value value;
    };
    const Program& m_program;
    std::vector<std::unique_ptr<float[]>> m_buffers;
    std::vector<int> m_refs;
    std::vector<int> m_free;
    std::vector<Slot> m_slots;
    uint64_t m_last_id = 0;
    const StageSet* m_stages = nullptr;
};

}  // namespace texgraph
