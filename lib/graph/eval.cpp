#include "graph/eval.hpp"

#include <cmath>

#include "graph/node_type.hpp"
#include "graph/program.hpp"

namespace texgraph {

bool same_period(const Period& a, const Period& b) {
    for (int k = 0; k < 3; ++k)
        if (std::fabs(a[k] - b[k]) > 1e-6 * std::fabs(a[k])) return false;
    return true;
}

Block EvalContext::block(const float* x, const float* y, const float* z, size_t n) {
    Block b;
    b.x = x;
    b.y = y;
    b.z = z;
    b.n = n;
    b.id = new_block_id();
    return b;
}

Value::Value(const Value& o)
    : m_ctx(o.m_ctx), m_buffer(o.m_buffer), m_channels(o.m_channels), m_planes(o.m_planes) {
    if (m_ctx && m_buffer >= 0) m_ctx->retain(m_buffer);
}

Value& Value::operator=(const Value& o) {
    if (this != &o) {
        if (o.m_ctx && o.m_buffer >= 0) o.m_ctx->retain(o.m_buffer);
        release();
        m_ctx = o.m_ctx;
        m_buffer = o.m_buffer;
        m_channels = o.m_channels;
        m_planes = o.m_planes;
    }
    return *this;
}

Value::Value(Value&& o) noexcept
    : m_ctx(o.m_ctx), m_buffer(o.m_buffer), m_channels(o.m_channels), m_planes(o.m_planes) {
    o.m_ctx = nullptr;
    o.m_buffer = -1;
    o.m_channels = 0;
}

Value& Value::operator=(Value&& o) noexcept {
    if (this != &o) {
        release();
        m_ctx = o.m_ctx;
        m_buffer = o.m_buffer;
        m_channels = o.m_channels;
        m_planes = o.m_planes;
        o.m_ctx = nullptr;
        o.m_buffer = -1;
        o.m_channels = 0;
    }
    return *this;
}

Value::~Value() { release(); }

void Value::release() {
    if (m_ctx && m_buffer >= 0) m_ctx->release(m_buffer);
    m_ctx = nullptr;
    m_buffer = -1;
}

EvalContext::EvalContext(const Program& program) : m_program(program), m_slots(program.nodes().size()) {}

void EvalContext::release(int buffer) {
    if (--m_refs[buffer] == 0) m_free.push_back(buffer);
}

Value EvalContext::alloc(int channels) {
    int b;
    if (!m_free.empty()) {
        b = m_free.back();
        m_free.pop_back();
    } else {
        b = static_cast<int>(m_buffers.size());
        m_buffers.push_back(std::make_unique<float[]>(3 * kMaxBlock));
        m_refs.push_back(0);
    }
    Value v;
    v.m_ctx = this;
    v.m_buffer = b;
    v.m_channels = channels;
    float* base = m_buffers[b].get();
    v.m_planes = {base, base + kMaxBlock, base + 2 * kMaxBlock};
    retain(b);
    return v;
}

Value EvalContext::eval(int index, const Block& block) {
    const Slot& slot = m_slots[index];
    if (slot.block_id == block.id && slot.value.valid()) return slot.value;
    const ProgramNode& node = m_program.nodes()[index];
    Value out = alloc(channel_count(node.output));
    node.impl->eval(*this, block, out);
    // Re-index: evaluating inputs does not resize m_slots, but `slot` is re-read for clarity.
    m_slots[index].block_id = block.id;
    m_slots[index].value = out;
    return out;
}

Value EvalContext::input(const InputRef& in, const Block& block) {
    if (!in.is_constant()) return eval(in.node, block);
    Value v;
    v.m_channels = channel_count(in.type);
    v.m_planes = {in.constant_planes, in.constant_planes + kMaxBlock, in.constant_planes + 2 * kMaxBlock};
    return v;
}

bool EvalContext::eval_into(const InputRef& in, const Block& block, float* dst) {
    if (in.is_constant()) return false;
    const Slot& slot = m_slots[in.node];
    if (slot.block_id == block.id && slot.value.valid()) return false;
    const ProgramNode& node = m_program.nodes()[in.node];
    if (channel_count(node.output) != 1) return false;
    Value out;  // not owned by the context: no buffer to release
    out.m_channels = 1;
    out.m_planes = {dst, dst, dst};
    node.impl->eval(*this, block, out);
    m_slots[in.node].block_id = block.id;
    m_slots[in.node].value = out;
    return true;
}

Value EvalContext::input_scaled(const InputRef& in, const Block& block, float scale, const Period& period) {
    if (in.is_constant()) return input(in, block);
    const ProgramNode& node = m_program.nodes()[in.node];
    Value out = alloc(channel_count(node.output));
    node.impl->eval_scaled(*this, block, scale, period, out);
    return out;
}

void NodeImpl::eval_scaled(EvalContext& ctx, const Block& b, float scale, const Period& period,
                           const Value& out) const {
    Block scaled = ctx.derive(b, b.z_const, b.z_value * scale, period, std::fabs(scale));
    float* x = scaled.storage.mutable_plane(0);
    float* y = scaled.storage.mutable_plane(1);
    float* z = scaled.storage.mutable_plane(2);
    for (size_t k = 0; k < b.n; ++k) {
        x[k] = scale * b.x[k];
        y[k] = scale * b.y[k];
        z[k] = scale * b.z[k];
    }
    eval(ctx, scaled, out);
}

Block EvalContext::derive(const Block& base, bool z_const, float z_value, const Period& period,
                          float stretch) {
    Block b;
    b.storage = alloc(3);
    b.x = b.storage.plane(0);
    b.y = b.storage.plane(1);
    b.z = b.storage.plane(2);
    b.n = base.n;
    b.id = new_block_id();
    b.z_const = z_const;
    b.z_value = z_value;
    b.period = period;
    b.spacing = base.spacing * stretch;
    b.texel = base.texel * stretch;
    return b;
}

}  // namespace texgraph
