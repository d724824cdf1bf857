#include "raster/envmap.hpp"

#include <cmath>

namespace texgraph {

const char* cube_face_name(CubeFace f) {
    static const char* names[6] = {"px", "nx", "py", "ny", "pz", "nz"};
    return names[static_cast<int>(f)];
}

CubeFace cube_face(glm::vec3 r, glm::vec2& uv) {
    const float ax = std::abs(r.x), ay = std::abs(r.y), az = std::abs(r.z);
    CubeFace face;
    float sc, tc, ma;
    if (ax >= ay && ax >= az) {
        face = r.x >= 0 ? CubeFace::PosX : CubeFace::NegX;
        sc = r.x >= 0 ? -r.z : r.z;
        tc = -r.y;
        ma = ax;
    } else if (ay >= az) {
        face = r.y >= 0 ? CubeFace::PosY : CubeFace::NegY;
        sc = r.x;
        tc = r.y >= 0 ? r.z : -r.z;
        ma = ay;
    } else {
        face = r.z >= 0 ? CubeFace::PosZ : CubeFace::NegZ;
        sc = r.z >= 0 ? r.x : -r.x;
        tc = -r.y;
        ma = az;
    }
    if (!(ma > 0.0f)) {
        uv = glm::vec2(0.5f);
        return CubeFace::PosX;
    }
    uv = glm::vec2((sc / ma + 1.0f) * 0.5f, (tc / ma + 1.0f) * 0.5f);
    return face;
}

glm::vec2 sphere_map_uv(glm::vec3 r) {
    const float m = 2.0f * std::sqrt(r.x * r.x + r.y * r.y + (r.z + 1.0f) * (r.z + 1.0f));
    if (!(m > 0.0f)) return glm::vec2(0.5f);
    // t up in OpenGL; image rows run down.
    return glm::vec2(r.x / m + 0.5f, 1.0f - (r.y / m + 0.5f));
}

glm::vec3 EnvironmentMap::lookup(glm::vec3 r) const {
    switch (kind) {
        case Kind::Cube: {
            glm::vec2 uv;
            const CubeFace f = cube_face(r, uv);
            return glm::vec3(faces[static_cast<int>(f)].bilinear(0, uv));
        }
        case Kind::Sphere:
            return glm::vec3(sphere.bilinear(0, sphere_map_uv(glm::vec3(world_to_eye * glm::dvec3(r)))));
        case Kind::None:
            break;
    }
    return glm::vec3(0.0f);
}

}  // namespace texgraph
