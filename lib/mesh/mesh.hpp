#pragma once
// Triangle meshes for the preview rasterizer: primitives, OBJ files, tangents, subdivision
// and displacement.
//
// Common principles:
// - A Mesh is indexed: every vertex has a position, a unit normal, a uv and a tangent;
//   `indices` holds three vertex indices per triangle, counter-clockwise seen from the side
//   the normals point to (OpenGL's front faces).
// - uv is in image space, as everywhere in texgraph: u to the right, v downward, (0, 0) the
//   top-left corner of the image. OBJ files (v up) are flipped on load: v = 1 - vt.
// - The tangent is (t, sign): t is the unit direction of increasing u in the surface, and
//   cross(n, t) * sign is the direction of increasing *image-up* v (1 - v), the +Y (green)
//   axis of an OpenGL tangent-space normal map.
// - Functions that read or build meshes throw MeshError with a message that names the file
//   (and line, where the reader tells it) for bad input: indices out of range, coordinates
//   that are not finite, an empty mesh, sizes over the bounds below. They never crash.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace texgraph {

class MeshError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// The most triangles a mesh may have: 8 M, whose raster setup (about 260 bytes a triangle) and
/// vertex data stay within a few GiB.
inline constexpr size_t kMaxMeshTriangles = size_t{1} << 23;
/// The largest OBJ file read (bytes).
inline constexpr size_t kMaxObjBytes = size_t{1} << 30;

struct Mesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::vec2> uvs;
    std::vector<glm::vec4> tangents;
    std::vector<uint32_t> indices;  // 3 per triangle

    size_t vertex_count() const { return positions.size(); }
    size_t triangle_count() const { return indices.size() / 3; }
    /// The centre and radius of a sphere that holds every vertex (the box's centre).
    void bounds(glm::vec3& centre, float& radius) const;
};

/// The 2 x 2 square [-1, 1] in x and z at y = 0, normal +Y, split into n x n quads;
/// u = (x + 1) / 2, v = (z + 1) / 2 (the image's top row at z = -1).
Mesh make_plane(int n = 1);
/// The cube [-1, 1]^3: 6 faces of n x n quads, each face carrying the whole [0, 1]^2 uv square.
Mesh make_cube(int n = 1);
/// The unit sphere of `segments` meridians and `rings` parallels: u = longitude / 2 pi
/// (u = 0 at +Z, increasing towards +X), v = colatitude / pi (v = 0 at the north pole +Y).
/// The seam at u = 0 / 1 has duplicated vertices. 2 * segments * (rings - 1) triangles.
Mesh make_sphere(int segments = 64, int rings = 32);
/// The torus around the Y axis of major radius 1 and minor radius 0.35: u goes around the
/// axis (as the sphere's), v around the tube.
Mesh make_torus(int segments = 64, int sides = 32);

/// "plane", "cube", "sphere" or "torus" at their default resolution; throws MeshError for
/// any other name.
Mesh make_primitive(const std::string& name);

/// Reads a Wavefront OBJ file through tinyobjloader: every face triangulated, every group
/// and object merged, materials ignored. Vertices are shared where the file shares the
/// (position, uv, normal) triple. Missing normals are generated (area-weighted, smooth per
/// position), missing uvs are (0, 0), tangents are computed.
Mesh load_obj(const std::string& path);

/// Smooth vertex normals from the triangles (area weighted); vertices that are on no
/// triangle of positive area get +Y.
void compute_normals(Mesh& mesh);
/// Tangents from the uvs (per-triangle dP/du, accumulated per vertex and orthogonalised
/// against the normal); where the uvs are degenerate an arbitrary unit vector orthogonal to
/// the normal is used.
void compute_tangents(Mesh& mesh);

/// Throws MeshError (prefixed by `what`) when the mesh is empty, has an index out of
/// range, a coordinate that is not finite, or inconsistent attribute arrays.
void validate_mesh(const Mesh& mesh, const std::string& what);

/// Midpoint subdivision: each triangle becomes four, the new vertices at the edge midpoints
/// (attributes averaged, normals renormalised). Shared edges share their midpoint, so the
/// mesh stays watertight where it was. Throws MeshError when the result would exceed
/// kMaxMeshTriangles.
Mesh subdivide_midpoint(const Mesh& mesh);

/// Loop subdivision (Loop 1987): each triangle becomes four; the new vertex on edge (a, b)
/// with opposite vertices c, d is 3/8 (a + b) + 1/8 (c + d), and an old vertex of valence n
/// moves to (1 - n beta) v + beta * (sum of its neighbours), beta = (5/8 - (3/8 + cos(2 pi / n)
/// / 4)^2) / n. Boundary edges take their midpoint and boundary vertices 3/4 v + 1/8 (the two
/// boundary neighbours); a vertex on more or fewer than two boundary (or non-manifold) edges
/// stays put. Connectivity is by position, so uv seams (vertices duplicated at one position)
/// are smoothed across like the rest, and each copy keeps its own uvs (interpolated linearly
/// along the edges). Normals are recomputed smooth (Loop's surface has no creases),
/// tangents from the uvs. Throws MeshError when the result would exceed kMaxMeshTriangles.
Mesh subdivide_loop(const Mesh& mesh);

/// Appends a ground plane: the square of side 2 * half_size centred at `centre`, horizontal
/// (normal +Y, counter-clockwise seen from above), uv [0, 1]^2; two triangles.
void add_ground(Mesh& mesh, glm::vec3 centre, float half_size);

/// The closed parts of a mesh, whose insides no eye outside them can see. A part is a set of
/// faces joined across edges that exactly two faces share, one running each way; it is
/// closed when every edge of it is such an edge. Vertices at one position (bit for bit) are
/// one vertex here, so uv seams and a cube's split corners are no holes. Triangles with two
/// corners at one position are no faces.
struct ClosedParts {
    /// Per triangle: +1 where the triangle is in a closed part and its counter-clockwise
    /// side faces out of the part, -1 where its clockwise side does (the part is inside
    /// out), 0 in an open part (or for a triangle that is no face).
    std::vector<int8_t> side;
    /// A sphere holding every triangle of a closed part (radius < 0: there are none).
    glm::vec3 centre{0.0f};
    float radius = -1.0f;
};
ClosedParts find_closed_parts(const Mesh& mesh);

/// Moves each vertex along its normal by scale * height(uv), then recomputes normals and
/// tangents. `height` is called once per vertex.
template <class HeightFn>
void displace(Mesh& mesh, float scale, HeightFn&& height) {
    for (size_t i = 0; i < mesh.positions.size(); ++i)
        mesh.positions[i] += mesh.normals[i] * (scale * height(mesh.uvs[i]));
    compute_normals(mesh);
    compute_tangents(mesh);
}

}  // namespace texgraph
