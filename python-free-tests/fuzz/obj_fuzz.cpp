// Fuzz target for OBJ meshes (obj_file): the input is a whole .obj file, loaded as
// `texgraph preview --mesh FILE.obj` loads it (tinyobjloader, then texgraph's checks of
// indices, numbers and sizes). A mesh that loads is validated, its bounds taken as the
// preview's framing takes them, and, when small, subdivided once and displaced (normals and
// tangents recomputed), as `--displace` does. Only texgraph_mesh is linked, so that the
// fuzz binary builds in seconds; the rasterizer's clipping of hostile coordinates is tested
// by RasterClipping.
// Any crash, sanitizer report, leak, uncaught exception other than MeshError, or allocation
// beyond libFuzzer's limit is a bug.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "mesh/mesh.hpp"
#include "work_dir.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path& work_dir() { return texgraph::fuzz::work_dir("obj"); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    using namespace texgraph;
    const fs::path path = work_dir() / "input.obj";
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    try {
        Mesh mesh = load_obj(path.string());
        validate_mesh(mesh, path.string());
        glm::vec3 centre;
        float radius;
        mesh.bounds(centre, radius);
        if (!std::isfinite(radius) || !std::isfinite(centre.x + centre.y + centre.z)) std::abort();
        if (mesh.triangle_count() <= 4096) {
            mesh = subdivide_midpoint(mesh);
            displace(mesh, 0.1f, [](glm::vec2 uv) { return std::sin(7.0f * uv.x) * std::cos(5.0f * uv.y); });
        }
        for (size_t i = 0; i < mesh.vertex_count(); ++i) {
            const glm::vec3 n = mesh.normals[i];
            const glm::vec4 t = mesh.tangents[i];
            // compute_normals and compute_tangents promise unit vectors (or +Y) everywhere.
            if (!(std::abs(glm::length(n) - 1.0f) < 1e-3f) ||
                !(std::abs(glm::length(glm::vec3(t)) - 1.0f) < 1e-3f))
                std::abort();
        }
    } catch (const MeshError&) {}
    return 0;
}
