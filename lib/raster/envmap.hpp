#pragma once
// Environment maps: a direction to a colour, for reflections and the background.
//
// Cube maps follow OpenGL's table (OpenGL 4.6, table 8.19): the face is the direction's
// major axis (the coordinate of largest magnitude, ties to X, then Y), and the other two
// coordinates give (s, t) = ((sc / |ma| + 1) / 2, (tc / |ma| + 1) / 2):
//   +X: sc = -z, tc = -y    -X: sc = +z, tc = -y
//   +Y: sc = +x, tc = +z    -Y: sc = +x, tc = -z
//   +Z: sc = +x, tc = -y    -Z: sc = -x, tc = -y
// with t = 0 the image's first (top) row, so face files look as seen from the centre.
// Sphere maps follow OpenGL's GL_SPHERE_MAP: for an eye-space direction r,
// m = 2 sqrt(rx^2 + ry^2 + (rz + 1)^2), (s, t) = (rx / m + 1/2, ry / m + 1/2), t up.

#include <array>
#include <memory>

#include <glm/glm.hpp>

#include "raster/sampler.hpp"

namespace texgraph {

enum class CubeFace { PosX, NegX, PosY, NegY, PosZ, NegZ };
/// "px", "nx", "py", "ny", "pz", "nz": the names that replace {face} in --env-cube.
const char* cube_face_name(CubeFace f);

/// The face a direction points into and the image-space uv on it (rows downward).
CubeFace cube_face(glm::vec3 r, glm::vec2& uv);
/// The sphere map's image-space uv for an eye-space direction.
glm::vec2 sphere_map_uv(glm::vec3 r_eye);

struct EnvironmentMap {
    enum class Kind { None, Sphere, Cube };
    Kind kind = Kind::None;
    std::array<Texture, 6> faces;  // cube: in CubeFace order
    Texture sphere;
    glm::dmat3 world_to_eye{1.0};  // sphere maps are indexed in eye space
    /// The colour seen along world direction r (bilinear, level 0).
    glm::vec3 lookup(glm::vec3 r) const;
};

}  // namespace texgraph
