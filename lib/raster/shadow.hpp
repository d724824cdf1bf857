#pragma once
// Shadow maps for a directional light (the lecture's two passes).
//
// Pass 1 renders the mesh's depth from the light: an orthographic view along the light's
// direction that holds the mesh's bounding sphere, `resolution` x `resolution` texels.
// Pass 2 (per fragment) moves the fragment into the light's NDC (x_l, y_l, z_l) and
// compares z_l - bias with the stored depth D(x_l, y_l): greater means in shadow. The bias
// fights acne: constant + slope-scaled, in world units,
//   bias = texel * (constant_bias + slope_bias * tan(theta)),  tan(theta) <= 10,
// where texel is a shadow-map texel's world size and theta the angle between the normal
// and the direction to the light. Percentage-closer filtering averages the comparison over
// a pcf x pcf block of texels (pcf odd; 1 = hard shadows). Each texel of the block is
// compared at its own centre: z_l there is the receiver's plane (the fragment's triangle)
// extended to it (receiver-plane depth), so the texels around the fragment on a sloped
// surface do not shadow it (acne that grows with the kernel). The plane's slope is capped
// where tan(theta) is, at 10.

#include <vector>

#include <glm/glm.hpp>

#include "mesh/mesh.hpp"

namespace texgraph {

struct RenderScratch;

struct ShadowOptions {
    int resolution = 2048;
    float constant_bias = 1.0f;
    float slope_bias = 1.0f;
    int pcf = 3;
    int threads = 0;
    /// The mesh's closed parts (optional; must outlive the map's constructor and update
    /// calls): their back faces, which the light never reaches first, are not drawn.
    const ClosedParts* closed = nullptr;
};

class ShadowMap {
public:
    /// Renders the depth pass of `mesh` for light travelling along `light_dir`. `scratch`
    /// (optional) lends the vertex stage and binning their memory, as in render().
    ShadowMap(const Mesh& mesh, glm::vec3 light_dir, const ShadowOptions& options,
              RenderScratch* scratch = nullptr);
    /// Renders the depth pass again (the light or the mesh moved), into this map's memory:
    /// with `scratch` kept from the last call, a frame of the same mesh allocates nothing.
    /// The result is the one a new ShadowMap would hold.
    void update(const Mesh& mesh, glm::vec3 light_dir, RenderScratch* scratch = nullptr);
    /// The fraction of light reaching world point p of a surface with unit normal n: 1 lit,
    /// 0 shadowed. n is the surface's geometric normal (its triangle's, either side), whose
    /// plane the depth pass drew, not a shading normal.
    float lit(glm::vec3 p, glm::vec3 n) const;
    int resolution() const { return m_res; }
    /// Depth (light NDC z, +inf where the map saw nothing) of texel (i, j).
    float depth(int i, int j) const { return m_depth[static_cast<size_t>(j) * m_res + i]; }

private:
    glm::dmat4 m_light;    // world to light clip
    glm::mat4 m_to_texel;  // world to (texel x, texel y, light NDC z): the lookup's transform
    // Normals to planes in (texel x, texel y, light NDC z): the inverse transpose of
    // m_to_texel's linear part.
    glm::mat3 m_plane;
    int m_res;
    int m_pcf;
    int m_threads;
    const ClosedParts* m_closed;
    float m_constant, m_slope;
    float m_bias_unit;  // light NDC z of one texel's world size
    std::vector<float> m_depth;
};

}  // namespace texgraph
