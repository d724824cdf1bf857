// Image family: textures stored in files, sampled at the point being evaluated. The files
// are read once, when the graph compiles; a node that cannot read its file is a located
// error, never a crash.

#include <cmath>
#include <filesystem>

#include "nodes/nodes.hpp"
#include "volume/volume_file.hpp"

namespace texgraph {

namespace {

/// The node's `path`, relative paths taken from the graph file's folder.
std::filesystem::path resolved_path(const NodeArgs& a) {
    std::filesystem::path path(a.string("path"));
    if (path.is_relative() && !a.base_dir.empty()) path = std::filesystem::path(a.base_dir) / path;
    return path;
}

/// Trilinear sampling of a dense volume. Voxel centres sit at integer positions of the
/// continuous index f = (p - origin) / step; outside the volume, `repeat` wraps around its
/// box and clamp holds the edge voxels.
class VolumeNode final : public NodeImpl {
public:
    VolumeNode(std::shared_ptr<const SampledVolume> volume, bool repeat)
        : m_volume(std::move(volume)), m_repeat(repeat) {
        for (int a = 0; a < 3; ++a) {
            m_origin[a] = static_cast<float>(m_volume->origin[a]);
            m_inv_step[a] = static_cast<float>(1.0 / m_volume->step[a]);
        }
        m_n[0] = m_volume->voxels.width();
        m_n[1] = m_volume->voxels.height();
        m_n[2] = m_volume->voxels.depth();
    }

    void eval(EvalContext&, const Block& b, const Value& out) const override {
        const Volume& v = m_volume->voxels;
        const int nc = v.channels();
        const float* coords[3] = {b.x, b.y, b.z};
        for (size_t i = 0; i < b.n; ++i) {
            int lo[3], hi[3];
            float t[3];
            for (int a = 0; a < 3; ++a) {
                float f = (coords[a][i] - m_origin[a]) * m_inv_step[a];
                // Keeps the integer conversion defined for NaN and far-away points.
                f = std::isfinite(f) ? std::clamp(f, -1e9f, 1e9f) : 0.0f;
                const float fl = std::floor(f);
                t[a] = f - fl;
                const long long i0 = static_cast<long long>(fl);
                lo[a] = wrap(i0, m_n[a]);
                hi[a] = wrap(i0 + 1, m_n[a]);
            }
            for (int c = 0; c < nc; ++c) {
                auto at = [&](int x, int y, int z) { return v.voxel(x, y, z)[c]; };
                const float c00 = lerp(at(lo[0], lo[1], lo[2]), at(hi[0], lo[1], lo[2]), t[0]);
                const float c10 = lerp(at(lo[0], hi[1], lo[2]), at(hi[0], hi[1], lo[2]), t[0]);
                const float c01 = lerp(at(lo[0], lo[1], hi[2]), at(hi[0], lo[1], hi[2]), t[0]);
                const float c11 = lerp(at(lo[0], hi[1], hi[2]), at(hi[0], hi[1], hi[2]), t[0]);
                out.mutable_plane(c)[i] = lerp(lerp(c00, c10, t[1]), lerp(c01, c11, t[1]), t[2]);
            }
        }
    }

private:
    static float lerp(float a, float b, float t) { return a + (b - a) * t; }
    int wrap(long long i, int n) const {
        if (m_repeat) {
            const long long m = i % n;
            return static_cast<int>(m < 0 ? m + n : m);
        }
        return static_cast<int>(std::clamp<long long>(i, 0, n - 1));
    }

    std::shared_ptr<const SampledVolume> m_volume;
    bool m_repeat;
    float m_origin[3];
    float m_inv_step[3];
    int m_n[3];
};

std::shared_ptr<const SampledVolume> loaded_volume(const NodeArgs& a) {
    return std::static_pointer_cast<const SampledVolume>(a.resource);
}

}  // namespace

void register_image_nodes(NodeRegistry& r) {
    NodeType t;
    t.name = "volume";
    t.group = "image";
    t.description =
        "Samples a baked volume with trilinear filtering: an OpenVDB file (.vdb, a float or vec3s "
        "grid) or a slice atlas image with its .json sidecar, as `texgraph bake` writes them. The "
        "point is in the volume's world space (a texgraph bake over the unit box fills [0, 1]^3). "
        "The file is read when the graph compiles, and may hold at most 256 MiB as dense floats.";
    t.fields = {
        string_field("path",
                     "The volume file, relative to the graph file: a .vdb, or an atlas image (.png, .exr, "
                     "...) with its sidecar beside it (atlas.png.json)."),
        optional_string_field(
            "grid", "",
            "The VDB grid to sample; empty: 'density' if the file has one, else its first grid by name."),
        enum_field("channels", "float", {"float", "color"},
                   "What the volume holds: 'float' (a float grid, a greyscale atlas) or 'color' (a vec3s "
                   "grid, an RGB atlas)."),
        enum_field("wrap", "repeat", {"repeat", "clamp"},
                   "Outside the volume's box: 'repeat' tiles it, 'clamp' holds its edge voxels."),
    };
    t.output_type = [](const NodeArgs& a) {
        return a.choice("channels") == "color" ? ValueType::Color : ValueType::Float;
    };
    t.check = [](const NodeArgs& a, NodeReporter& rep) {
        if (a.tileable && a.choice("wrap") == "clamp")
            rep.warning("wrap", "'clamp' makes the texture stop tiling (use 'repeat')");
    };
    t.input_files = [](const NodeArgs& a) { return std::vector<std::string>{resolved_path(a).string()}; };
    t.load = [](const NodeArgs& a, NodeReporter& rep) -> std::shared_ptr<const void> {
        const std::filesystem::path path = resolved_path(a);
        std::string error;
        auto v = read_volume_file(path.string(), a.string("grid"), kMaxSampledVolumeBytes, error);
        if (!v) {
            rep.error("path", "cannot load " + error);
            return nullptr;
        }
        const bool color = a.choice("channels") == "color";
        if ((v->voxels.channels() == 3) != color) {
            rep.error("channels", std::string("is '") + (color ? "color" : "float") + "' but " +
                                      v->description + " holds " + (color ? "floats" : "colours") +
                                      "; set \"channels\": \"" + (color ? "float" : "color") + "\"");
            return nullptr;
        }
        return std::make_shared<const SampledVolume>(std::move(*v));
    };
    t.memory_bytes = [](const NodeArgs& a) {
        const auto v = loaded_volume(a);
        return v ? v->voxels.size() * sizeof(float) : size_t{0};
    };
    t.create = [](const NodeArgs& a) {
        return std::make_unique<VolumeNode>(loaded_volume(a), a.choice("wrap") == "repeat");
    };
    r.add(std::move(t));
}

}  // namespace texgraph
