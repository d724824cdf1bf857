#pragma once
// One frame of a textured mesh: the camera pass of the rasterizer plus per-fragment
// shading (texture, solid texture, normal and bump maps, Phong/Blinn-Phong, shadows,
// environment reflections).
//
// - World space is the mesh's own space (the solid texture is evaluated at the fragment's
//   position in it, so marble cuts through the object).
// - Each pixel's attributes come from the triangle seen at its centre (i + 1/2, j + 1/2),
//   interpolated perspective-correctly (see raster.hpp) unless `perspective_correct` is
//   off. The uv derivatives of a pixel are those of its 2 x 2 quad: the differences of its
//   triangle's uv (extrapolated) between the quad's top-left pixel centre and its
//   right and lower neighbours, as a GPU's coarse derivatives.
// - Shading: unlit gives the material colour; phong gives
//     ka * C + lit * (kd * C * max(0, n.l) + ks * max(0, n.h)^shininess)
//   (Blinn's half vector h) where C is the texture colour in `modulate` mode (white
//   without a texture); `replace` gives the texture colour alone, as the lecture's
//   gl_FragColor = texColor. Back faces are shaded with the normal turned to the eye.
//   pbr gives glTF's metallic-roughness model (pbr.hpp): the directional light's
//   pi * light_intensity * lit * f(l, v) (n.l) (so a white Lambert surface facing it reads
//   light_intensity), plus the image-based light (Scene::ibl) times ao, plus emissive.
//   The base colour is the texture (or solid) colour; roughness, metallic, ao and emissive
//   come from their maps where the scene has them, else from RenderOptions. The ground is
//   a rough (1) grey dielectric.
// - The frame is RGBA, linear; alpha is 1 where the mesh (or an environment background)
//   is seen, 0 elsewhere. No tone mapping.
// - Bit-identical for any thread count.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "graph/program.hpp"
#include "image/image.hpp"
#include "mesh/mesh.hpp"
#include "raster/camera.hpp"
#include "raster/envmap.hpp"
#include "raster/pbr.hpp"
#include "raster/raster.hpp"
#include "raster/sampler.hpp"
#include "raster/shadow.hpp"

namespace texgraph {

enum class Shading { Unlit, Phong, Pbr };
enum class TextureMode { Replace, Modulate };

struct Material {
    float ka = 0.15f, kd = 0.85f, ks = 0.25f, shininess = 32.0f;
};

struct RenderOptions {
    int width = 512, height = 512;
    int threads = 0;
    bool perspective_correct = true;
    TextureFilter filter = TextureFilter::Trilinear;
    int max_anisotropy = 1;  // 1: isotropic; up to 16
    Shading shading = Shading::Phong;
    TextureMode texture_mode = TextureMode::Modulate;
    Material material;
    glm::vec3 light_dir{-0.4f, -1.0f, -0.6f};  // the direction the light travels
    float bump = 0.0f;                         // height-map slope scale
    float reflect = 0.0f;                      // blend towards the environment, 0..1
    // Shading::Pbr: the values used where the scene has no map for them.
    float roughness = 0.5f, metallic = 0.0f;
    float light_intensity = 1.0f;  // what a white Lambert surface facing the light reflects
    /// Shade the scenes without a normal or bump map, shadows, reflections, anisotropy or PBR
    /// with the vector kernels (fragment_simd.hpp); off, every fragment goes the per-fragment
    /// way (the tests compare the two).
    bool vector_shading = true;
};

/// A 3D graph output evaluated live at each fragment's position, in blocks.
struct SolidTexture {
    const Program* program = nullptr;
    const ProgramOutput* output = nullptr;
};

struct Scene {
    const Mesh* mesh = nullptr;
    const Texture* texture = nullptr;     // colour, sampled at uv
    SolidTexture solid;                   // colour from the graph (instead of `texture`)
    const Texture* normal_map = nullptr;  // tangent space, OpenGL (+Y) convention
    const Texture* height_map = nullptr;  // bump mapping with RenderOptions::bump
    const ShadowMap* shadows = nullptr;
    const EnvironmentMap* environment = nullptr;
    /// Shading::Pbr's maps (sampled at uv like the texture; red channel for the scalars)
    /// and image-based light (none: no ambient light).
    const Texture* roughness_map = nullptr;
    const Texture* metallic_map = nullptr;
    const Texture* ao_map = nullptr;
    const Texture* emissive_map = nullptr;
    const ImageBasedLight* ibl = nullptr;
    /// Triangles of the mesh from this index on are the ground (see add_ground): shaded with
    /// the grey kGroundAlbedo, without the texture, normal, bump or solid maps.
    size_t ground_first_triangle = SIZE_MAX;
    /// The mesh's closed parts (optional, find_closed_parts): when the eye is outside the
    /// sphere that holds them, and the near plane cannot cut them, their back faces are not
    /// drawn (they are hidden behind their front faces; the frame is the same).
    const ClosedParts* closed = nullptr;
};

inline constexpr float kGroundAlbedo = 0.8f;

/// The buffers of the camera pass (vertex stage, triangles, raster buffer), kept from frame
/// to frame by a caller that draws several (a turntable, a benchmark): a frame of the same
/// size and mesh after another allocates nothing for them. One per concurrent render().
struct RenderScratch {
    std::vector<glm::vec4> clip;
    std::vector<RasterTriangle> triangles;
    SetupScratch setup;
    RasterBuffer raster;
    std::vector<glm::vec3> face_normals;  // per mesh triangle, for the shadow lookup
};

/// Renders the frame. Throws std::invalid_argument for a size outside [1, kMaxRasterSide].
/// `scratch` (optional) is reused and left holding this frame's buffers; the image does not
/// depend on it.
Image render(const Scene& scene, const Camera& camera, const RenderOptions& options,
             RenderScratch* scratch = nullptr);
/// The same into `out` (RGBA): an image of the frame's size is drawn over in place, so a
/// caller drawing many frames (a turntable, a benchmark) reuses one framebuffer; any other
/// is replaced. The pixels are those render() returns.
void render(const Scene& scene, const Camera& camera, const RenderOptions& options, Image& out,
            RenderScratch* scratch = nullptr);

}  // namespace texgraph
