#include "graph/interface.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "graph/eval.hpp"
#include "graph/stage.hpp"

namespace texgraph {

namespace {

// Whether some output differs, at some of kZSamplePoints points (x, y), between z = 0 and
// another z. The points follow the R2 sequence (Roberts 2018), spread evenly over the square
// without lining up with any lattice; the z are off every lattice plane a frequency up to
// a few hundred puts at the sampled x, y. A graph with raster stages is probed on stages
// baked small (kProbeStageSize^2: their 2D buffers do not vary along z, whatever their size),
// and its stages' inputs are probed too: in a 3D bake those are volumes.
constexpr int kProbeStageSize = 32;

bool sample_varies_along_z(const Program& program) {
    constexpr std::array<float, 4> kZ = {0.0f, 0.3125f, 0.5703125f, 0.8359375f};
    constexpr size_t kN = kZSamplePoints * kZ.size();
    static_assert(kN <= kMaxBlock && kN % 16 == 0);
    std::vector<float> x(kN), y(kN), z(kN);
    for (size_t i = 0; i < kZSamplePoints; ++i) {
        const double n = static_cast<double>(i) + 1.0;
        const float px = static_cast<float>(std::fmod(0.5 + n * 0.7548776662466927, 1.0));
        const float py = static_cast<float>(std::fmod(0.5 + n * 0.5698402909980532, 1.0));
        for (size_t k = 0; k < kZ.size(); ++k) {
            x[k * kZSamplePoints + i] = px;
            y[k * kZSamplePoints + i] = py;
            z[k * kZSamplePoints + i] = kZ[k];
        }
    }
    EvalContext ctx(program);
    std::vector<InputRef> probed;
    StageSet stages;
    if (const StagePlan* plan = program.stage_plan()) {
        stages = plan->stages_at(program, kProbeStageSize);
        ctx.set_stages(&stages);
        for (const StagePlan::Stage& s : plan->stages)
            for (const InputRef& in : s.impl->raster_inputs()) probed.push_back(in);
    }
    for (const ProgramOutput& o : program.outputs()) probed.push_back(o.source);
    const Block block = ctx.block(x.data(), y.data(), z.data(), kN);
    for (const InputRef& in : probed) {
        if (in.is_constant()) continue;
        const Value v = ctx.input(in, block);
        for (int c = 0; c < v.channels(); ++c) {
            const float* p = v.plane(c);
            for (size_t k = 1; k < kZ.size(); ++k)
                for (size_t i = 0; i < kZSamplePoints; ++i) {
                    const float a = p[i], b = p[k * kZSamplePoints + i];
                    // Bits can differ along z where none should (a 2D kernel's rounding);
                    // a texture that changes does so by far more.
                    if (std::fabs(a - b) > 1e-6f * std::max(1.0f, std::fabs(a))) return true;
                }
        }
    }
    return false;
}

}  // namespace

GraphInterface describe_graph(const GraphFile& file, const Program& program, const CompileOptions& options) {
    GraphInterface g;
    const JsonValue& root = file.root;
    g.tileable = program.tileable();
    if (const auto* s = root.find("name"); s && s->value.is_string()) g.name = s->value.string;
    if (const auto* s = root.find("description"); s && s->value.is_string()) g.description = s->value.string;

    if (const auto* params = root.find("parameters"))
        for (ParamDecl& d :
             read_parameter_declarations(params->value, [](SourceLoc, const std::string&) {})) {
            ParameterInfo p{std::move(d), {}, false};
            p.value = p.decl.default_value;
            g.parameters.push_back(std::move(p));
        }
    if (const auto* seed = root.find("seed"); seed && seed->value.is_number())
        g.seed = static_cast<int64_t>(seed->value.number);
    // The compiler accepted every override: each parses as it did there.
    for (const ParameterOverride& o : options.overrides) {
        if (o.name == "seed") {
            JsonError err;
            if (const auto v = parse_json(o.value, err, 1); v && v->is_number()) {
                g.seed = static_cast<int64_t>(v->number);
                g.seed_overridden = true;
            }
            continue;
        }
        for (ParameterInfo& p : g.parameters) {
            if (p.decl.name != o.name) continue;
            std::string error;
            if (auto v = parse_parameter_text(p.decl, o.value, error)) {
                p.value = std::move(*v);
                p.overridden = true;
            }
        }
    }

    // The compiler checked each declaration: an object with "type" "float" or "color", a
    // "default" and an optional string "description".
    if (const auto* inputs = root.find("inputs"); inputs && inputs->value.is_object())
        for (const JsonMember& m : inputs->value.members) {
            GraphInputInfo in;
            in.name = m.key;
            in.loc = m.key_loc;
            if (const auto* t = m.value.find("type"); t && t->value.is_string() && t->value.string == "color")
                in.type = ValueType::Color;
            if (const auto* d = m.value.find("default")) in.default_value = d->value;
            if (const auto* d = m.value.find("description"); d && d->value.is_string())
                in.description = d->value.string;
            g.inputs.push_back(std::move(in));
        }

    g.varies_along_z = sample_varies_along_z(program);
    return g;
}

}  // namespace texgraph
