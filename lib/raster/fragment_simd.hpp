#pragma once
// The vector fragment stage of render() (lib/raster/render.cpp): Highway kernels compiled for
// every instruction set and dispatched at run time, as the noise kernels are.
//
// - interpolate(): the perspective-correct attributes of a tile's fragments, each from its
//   triangle's record (make_record), and the uv derivatives of its 2 x 2 quad. A record holds,
//   per attribute A, the screen-space plane N_A of the lecture's numerator
//   sum_k a_k A_k / w_k and the plane D of its denominator sum_k a_k / w_k (without
//   perspective correction: of sum_k a_k A_k and 1), relative to the triangle's corner 0, so
//   A = N_A / D at a pixel is two plane evaluations and one division.
// - shade(): the base colour (the ground's grey, the solid texture's colour, the texture
//   sampled with the isotropic filters of sampler.hpp, or white) and Blinn-Phong in modulate
//   mode, or the base colour alone (unlit, replace), for the scenes without a normal or bump
//   map, shadows, reflections, anisotropy or PBR, which render() shades per fragment.
//
// The arithmetic is single precision and the same operations on every instruction set (this
// file is compiled with -ffp-contract=off), except Highway's logarithms and exponential (the
// level of detail, a specular power that is not a whole number), which use fused
// multiply-adds where the target has them and are within 1 to 4 ulp of libm's. Each
// fragment's result depends on its own inputs only, so frames stay bit-identical for any
// thread count.

#include <cstddef>
#include <cstdint>
#include <memory>

#include <glm/glm.hpp>

#include "raster/raster.hpp"
#include "raster/sampler.hpp"

namespace texgraph::fragment {

/// Interpolated attributes, in this order: position, normal, uv, tangent (xyz and the sign w).
enum Attribute { kPx, kPy, kPz, kNx, kNy, kNz, kU, kV, kTx, kTy, kTz, kTw, kAttributes };
/// Floats of a triangle's record: 4 per attribute (N_A at corner 0 and its slopes per pixel
/// in x and y, then a 0), then D's three and corner 0's x (rx), corner 0's y (ry), the ground
/// flag (1 on the ground) and two 0s: groups of four floats that a lane loads at once.
inline constexpr int kRecordFloats = 4 * kAttributes + 8;
inline constexpr int kRecordD = 4 * kAttributes, kRecordRx = kRecordD + 3, kRecordRy = kRecordD + 4,
                     kRecordGround = kRecordD + 5;

/// Fills `record` (kRecordFloats floats) for the triangle whose planes are `planes` and whose
/// source corners carry these attributes (`positions` and `tangents` may be null: their planes
/// are then left as they were, and interpolate() must not be asked for them).
void make_record(const SourcePlanes& planes, const glm::vec3* positions, const glm::vec3* normals,
                 const glm::vec2* uvs, const glm::vec4* tangents, bool ground, float* record);

/// Arrays of up to `capacity` fragments (structure of arrays), padded for whole vectors.
struct Fragments {
    static constexpr size_t kSlack = 64;
    explicit Fragments(size_t capacity);
    size_t n = 0;
    int32_t *x, *y, *slot;               // pixel and record of each fragment
    float* attr[kAttributes];            // interpolated attributes
    float *dudx, *dvdx, *dudy, *dvdy;    // the quad's uv derivatives
    float *solid_r, *solid_g, *solid_b;  // the solid texture's colour (shade() reads it)
    float *r, *g, *b;                    // shade()'s colour
    float* ground;                       // 1 on the ground, else 0

private:
    std::unique_ptr<float[]> m_floats;
    std::unique_ptr<int32_t[]> m_ints;
};

/// The attributes of fragments [0, f.n) from `records` (kRecordFloats floats per slot): the
/// normal, uv and its derivatives, and the position and tangent when asked for.
void interpolate(const float* records, Fragments& f, bool with_position, bool with_tangent);

/// What shade() needs besides the fragments.
struct ShadeParams {
    // The view ray of pixel (x, y) before normalization: eye_to_world * (ray_x0 + ray_dx x,
    // ray_y0 + ray_dy y, -1), x and y the pixel's integer coordinates.
    float eye_to_world[9];  // column-major, as glm
    float ray_x0, ray_dx, ray_y0, ray_dy;
    glm::vec3 to_light{0.0f, 1.0f, 0.0f};
    float ka = 0, kd = 0, ks = 0, shininess = 1;
    bool phong = false;  // Blinn-Phong (modulate); otherwise the base colour alone
    bool solid = false;  // the base colour is f.solid_*
    const Texture* texture = nullptr;
    TextureFilter filter = TextureFilter::Trilinear;
    float ground_albedo = 0.8f;
};

/// Colours f.r, f.g, f.b of fragments [0, f.n).
void shade(const ShadeParams& params, Fragments& f);

}  // namespace texgraph::fragment
