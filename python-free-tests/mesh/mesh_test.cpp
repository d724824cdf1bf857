// Meshes: primitives' attributes, OBJ loading and its errors, subdivision.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>

#include "mesh/mesh.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

std::string write_obj(const std::string& text) {
    const std::string path = test::temp_dir() + "/m.obj";
    std::ofstream(path) << text;
    return path;
}

void expect_well_formed(const Mesh& m) {
    validate_mesh(m, "mesh");
    for (size_t i = 0; i < m.vertex_count(); ++i) {
        EXPECT_NEAR(glm::length(m.normals[i]), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::length(glm::vec3(m.tangents[i])), 1.0f, 1e-5f);
        EXPECT_NEAR(glm::dot(m.normals[i], glm::vec3(m.tangents[i])), 0.0f, 1e-4f);
        EXPECT_GE(m.uvs[i].x, 0.0f);
        EXPECT_LE(m.uvs[i].x, 1.0f);
        EXPECT_GE(m.uvs[i].y, 0.0f);
        EXPECT_LE(m.uvs[i].y, 1.0f);
    }
    // Counter-clockwise seen from where the normals point.
    for (size_t t = 0; t < m.indices.size(); t += 3) {
        const uint32_t a = m.indices[t], b = m.indices[t + 1], c = m.indices[t + 2];
        const glm::vec3 fn = glm::cross(m.positions[b] - m.positions[a], m.positions[c] - m.positions[a]);
        EXPECT_GT(glm::dot(fn, m.normals[a] + m.normals[b] + m.normals[c]), 0.0f) << "triangle " << t / 3;
    }
}

TEST(Mesh, PrimitivesHaveUnitNormalsTangentsAndImageSpaceUvs) {
    for (const char* name : {"plane", "cube", "sphere", "torus"}) {
        SCOPED_TRACE(name);
        expect_well_formed(make_primitive(name));
    }
    EXPECT_THROW(make_primitive("teapot"), MeshError);
}

TEST(Mesh, SphereNormalsArePositionsAndTangentsFollowU) {
    const Mesh m = make_sphere(32, 16);
    EXPECT_EQ(m.triangle_count(), 2u * 32 * 15);
    for (size_t i = 0; i < m.vertex_count(); ++i) {
        EXPECT_NEAR(glm::length(m.positions[i]), 1.0f, 1e-5f);
        EXPECT_LT(glm::length(m.normals[i] - m.positions[i]), 1e-4f);
        // v = colatitude / pi: the image's top row is the north pole.
        EXPECT_NEAR(m.positions[i].y, std::cos(3.14159265f * m.uvs[i].y), 1e-5f);
    }
    // At u = 0.25 (longitude 90 degrees, +X) on the equator, increasing u heads to -Z.
    for (size_t i = 0; i < m.vertex_count(); ++i)
        if (std::abs(m.uvs[i].x - 0.25f) < 1e-6f && std::abs(m.uvs[i].y - 0.5f) < 1e-6f) {
            EXPECT_LT(glm::length(glm::vec3(m.tangents[i]) - glm::vec3(0, 0, -1)), 1e-3f);
            // Image-up v (towards the north pole) is +Y: cross(n, t) * sign.
            const glm::vec3 b = glm::cross(m.normals[i], glm::vec3(m.tangents[i])) * m.tangents[i].w;
            EXPECT_GT(b.y, 0.99f);
        }
}

TEST(MeshObj, FlipsVAndGeneratesNormals) {
    const std::string path =
        write_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n");
    const Mesh m = load_obj(path);
    ASSERT_EQ(m.triangle_count(), 2u);  // the quad, triangulated
    ASSERT_EQ(m.vertex_count(), 4u);
    for (size_t i = 0; i < 4; ++i) {
        EXPECT_LT(glm::length(m.normals[i] - glm::vec3(0, 0, 1)), 1e-6f);
        // vt (0, 0) is the bottom-left: image-space v = 1 at y = 0.
        EXPECT_FLOAT_EQ(m.uvs[i].y, 1.0f - m.positions[i].y);
        EXPECT_FLOAT_EQ(m.uvs[i].x, m.positions[i].x);
    }
    expect_well_formed(m);
}

// Skin weights (vw) and tags (t) are ignored, also after a lone "\r": tinyobjloader's
// reading of a vw line with a joint id beyond int is undefined behaviour (UBSan reports it).
TEST(MeshObj, IgnoresSkinWeightsAndTagsOnEveryKindOfLine) {
    for (const char* eol : {"\n", "\r\n", "\r"}) {
        SCOPED_TRACE(testing::PrintToString(std::string(eol)));
        std::string text;
        for (const char* line :
             {"v 0 0 0", "v 1 0 0", "vw 0 1e17 0.5", "v 0 1 0", "t crease 1/0 0 1", "f 1 2 3"})
            text += std::string(line) + eol;
        const Mesh m = load_obj(write_obj(text));
        EXPECT_EQ(m.triangle_count(), 1u);
        EXPECT_EQ(m.vertex_count(), 3u);
    }
}

TEST(MeshObj, ReportsBadInput) {
    auto message = [](const std::string& text) {
        try {
            load_obj(write_obj(text));
        } catch (const MeshError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(
        message("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n").find("uses vertex 9, but the file has 3 vertices"),
        std::string::npos);
    EXPECT_NE(message("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/5 3/1\n").find("texture coordinate 5"),
              std::string::npos);
    EXPECT_NE(message("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
                  .find("m.obj:2: coordinate 'nan' is not a finite number"),
              std::string::npos);
    // Lines end at "\n", "\r\n" or a lone "\r", as tinyobjloader reads them.
    EXPECT_NE(message("v 0 0 0\r\nv 0 0 0\rv nan 0 0\nv 0 1 0\nf 1 2 4\n")
                  .find("m.obj:3: coordinate 'nan' is not a finite number"),
              std::string::npos);
    EXPECT_NE(message("# nothing\n").find("no faces"), std::string::npos);
    EXPECT_NE(message("v 0 0 0\n").find("no faces"), std::string::npos);
    try {
        load_obj("/nonexistent/file.obj");
        ADD_FAILURE();
    } catch (const MeshError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/file.obj"), std::string::npos);
    }
}

// Vectors whose squared length is subnormal (below about 1e-19) or overflows (above about
// 1e19) still normalise to unit length and keep their direction. A fuzzed OBJ file with a
// normal near 1e-20 once gave a normal of length 1.04.
TEST(MeshObj, TinyAndHugeVectorsStillGiveUnitNormalsAndTangents) {
    const Mesh given = load_obj(write_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 3e-20 0 4e-20\nf 1//1 2//1 3//1\n"));
    for (const glm::vec3& n : given.normals) EXPECT_LT(glm::length(n - glm::vec3(0.6f, 0.0f, 0.8f)), 1e-6f);
    for (const char* scale : {"1e-20", "1e17"}) {
        SCOPED_TRACE(scale);
        const std::string s = scale;
        const Mesh m = load_obj(write_obj("v 0 0 0\nv " + s + " 0 0\nv 0 " + s +
                                          " 0\nvt 0 0\nvt 1 0\nvt 0 1\n" + "f 1/1 2/2 3/3\n"));
        expect_well_formed(m);
        for (size_t i = 0; i < m.vertex_count(); ++i) {
            EXPECT_LT(glm::length(m.normals[i] - glm::vec3(0, 0, 1)), 1e-6f);
            EXPECT_LT(glm::length(glm::vec3(m.tangents[i]) - glm::vec3(1, 0, 0)), 1e-6f);
        }
        const Mesh sub = subdivide_midpoint(m);
        for (size_t i = 0; i < sub.vertex_count(); ++i)
            EXPECT_LT(glm::length(sub.normals[i] - glm::vec3(0, 0, 1)), 1e-6f);
    }
}

TEST(Mesh, MidpointSubdivisionQuadruplesAndStaysWatertight) {
    const Mesh cube = make_cube(1);
    const Mesh s = subdivide_midpoint(cube);
    EXPECT_EQ(s.triangle_count(), 4 * cube.triangle_count());
    // Each face's 2 triangles share one diagonal edge: 5 edges per face get midpoints.
    EXPECT_EQ(s.vertex_count(), cube.vertex_count() + 6 * 5);
    expect_well_formed(s);
    Mesh d = make_sphere(16, 8);
    displace(d, 0.5f, [](glm::vec2) { return 1.0f; });
    for (const auto& p : d.positions) EXPECT_NEAR(glm::length(p), 1.5f, 1e-5f);
}

// The regular octahedron (vertices on the axes), each face with its own three vertices (as
// a flat-shaded OBJ has them): Loop's connectivity comes from the positions.
Mesh octahedron() {
    Mesh m;
    for (int sx = -1; sx <= 1; sx += 2)
        for (int sy = -1; sy <= 1; sy += 2)
            for (int sz = -1; sz <= 1; sz += 2) {
                glm::vec3 a(sx, 0, 0), b(0, sy, 0), c(0, 0, sz);
                if (sx * sy * sz < 0) std::swap(b, c);  // counter-clockwise seen from outside
                const glm::vec3 n = glm::normalize(glm::vec3(sx, sy, sz));
                const auto base = static_cast<uint32_t>(m.positions.size());
                for (const glm::vec3& p : {a, b, c}) {
                    m.positions.push_back(p);
                    m.normals.push_back(n);
                    m.uvs.emplace_back(0.5f + 0.5f * p.x, 0.5f + 0.5f * p.z);
                }
                m.indices.insert(m.indices.end(), {base, base + 1, base + 2});
            }
    compute_tangents(m);
    return m;
}

size_t distinct_positions(const Mesh& m) {
    std::vector<std::array<float, 3>> p;
    for (const auto& v : m.positions) p.push_back({v.x + 0.0f, v.y + 0.0f, v.z + 0.0f});
    std::sort(p.begin(), p.end());
    return static_cast<size_t>(std::unique(p.begin(), p.end()) - p.begin());
}

TEST(Mesh, LoopSubdivisionFollowsLoopsMasks) {
    const Mesh oct = octahedron();
    const Mesh s = subdivide_loop(oct);
    EXPECT_EQ(s.triangle_count(), 32u);
    // V' = V + E on the welded surface (6 + 12), and it stays closed: V - E + F = 2.
    EXPECT_EQ(distinct_positions(s), 18u);
    expect_well_formed(s);
    // Valence 4: beta = (5/8 - (3/8 + cos(pi/2)/4)^2) / 4 = 31/256. The old vertex at +X has
    // neighbours summing to 0: it moves to (1 - 4 beta) = 132/256 of the way. A new vertex
    // on edge (X, Y) is 3/8 (X + Y) + 1/8 (Z - Z).
    int old_vertices = 0, edge_vertices = 0;
    for (const auto& p : s.positions) {
        const glm::vec3 a = glm::abs(p);
        const float big = std::max({a.x, a.y, a.z});
        const int axes = (a.x > 0) + (a.y > 0) + (a.z > 0);
        if (axes == 1) {
            ++old_vertices;
            EXPECT_FLOAT_EQ(big, 132.0f / 256.0f);
        } else {
            ++edge_vertices;
            ASSERT_EQ(axes, 2) << p.x << " " << p.y << " " << p.z;
            EXPECT_FLOAT_EQ(a.x + a.y + a.z, 0.75f);
            EXPECT_FLOAT_EQ(big, 0.375f);
        }
    }
    EXPECT_EQ(old_vertices, 24);   // 6 positions, a copy for each of the 4 faces on each
    EXPECT_EQ(edge_vertices, 24);  // 12 edges, a copy for each of the 2 faces on each
    // The normals are smooth: every copy at one position has the same normal.
    for (size_t i = 0; i < s.vertex_count(); ++i)
        for (size_t j = 0; j < s.vertex_count(); ++j)
            if (s.positions[i] == s.positions[j]) {
                EXPECT_EQ(s.normals[i], s.normals[j]);
            }
}

TEST(Mesh, LoopSubdivisionApproachesTheLimitPosition) {
    // Loop's limit point of a valence-n vertex: (1 - n chi) v + chi * (sum of neighbours)
    // with chi = 1 / (3 / (8 beta) + n). For the octahedron's +X vertex: 1 - 4 chi.
    const double beta = 31.0 / 256.0, chi = 1.0 / (3.0 / (8.0 * beta) + 4.0);
    const double limit = 1.0 - 4.0 * chi;  // 0.43636...
    Mesh m = octahedron();
    double previous = 1.0;
    for (int level = 1; level <= 6; ++level) {
        m = subdivide_loop(m);
        float x = 0.0f;
        for (const auto& p : m.positions) x = std::max(x, p.x);
        const double error = std::abs(x - limit);
        EXPECT_LT(error, previous * 0.7) << "level " << level;  // converges geometrically
        previous = error;
    }
    EXPECT_LT(previous, 1e-3);
    EXPECT_EQ(m.triangle_count(), 8u << 12);
    // A cube of six 2-triangle faces (24 vertices) rounds off the same way: closed, smooth.
    const Mesh cube = subdivide_loop(subdivide_loop(make_cube(1)));
    EXPECT_EQ(cube.triangle_count(), 12u * 16);
    EXPECT_EQ(distinct_positions(cube), 8u + 18 + 72);  // V + E, then (V + E) + 3 F
    expect_well_formed(cube);
}

TEST(Mesh, LoopSubdivisionUsesTheBoundaryRulesOnOpenMeshes) {
    // One quad of two triangles: corners take 3/4 v + 1/8 (their two boundary neighbours),
    // boundary edges their midpoint, and the inner diagonal 3/8 (a + b) + 1/8 (c + d).
    const Mesh s = subdivide_loop(make_plane(1));
    EXPECT_EQ(s.triangle_count(), 8u);
    for (size_t i = 0; i < 4; ++i) EXPECT_EQ(glm::abs(s.positions[i]), glm::vec3(0.75f, 0.0f, 0.75f));
    int centre = 0, sides = 0;
    for (size_t i = 4; i < s.vertex_count(); ++i) {
        const glm::vec3 p = s.positions[i];
        if (p == glm::vec3(0.0f)) ++centre;
        if (std::abs(p.x) + std::abs(p.z) == 1.0f && p.y == 0.0f) ++sides;
    }
    EXPECT_EQ(centre, 1);
    EXPECT_EQ(sides, 4);
    // 2.2 M triangles (one, repeated) would make 8.8 M, over the bound: refused before any work.
    Mesh big = make_plane(1);
    big.indices.resize(3 * ((kMaxMeshTriangles / 4) + 1), 0);
    EXPECT_THROW((void)subdivide_loop(big), MeshError);
}

TEST(Mesh, GroundIsAnUpFacingSquareUnderTheGivenCentre) {
    Mesh m = make_sphere(16, 8);
    const size_t tris = m.triangle_count(), verts = m.vertex_count();
    add_ground(m, {0.5f, -1.0f, 0.0f}, 2.0f);
    EXPECT_EQ(m.triangle_count(), tris + 2);
    EXPECT_EQ(m.vertex_count(), verts + 4);
    expect_well_formed(m);
    for (size_t i = verts; i < m.vertex_count(); ++i) {
        EXPECT_EQ(m.positions[i].y, -1.0f);
        EXPECT_EQ(std::abs(m.positions[i].x - 0.5f), 2.0f);
        EXPECT_EQ(std::abs(m.positions[i].z), 2.0f);
        EXPECT_EQ(m.normals[i], glm::vec3(0, 1, 0));
    }
}

TEST(Mesh, ClosedPartsOfPrimitivesFaceOut) {
    // The sphere's uv seam and poles and the cube's split corners are welded by position.
    for (const char* name : {"sphere", "cube", "torus"}) {
        SCOPED_TRACE(name);
        const Mesh m = make_primitive(name);
        const ClosedParts c = find_closed_parts(m);
        ASSERT_EQ(c.side.size(), m.triangle_count());
        size_t out = 0, none = 0;
        for (size_t t = 0; t < m.triangle_count(); ++t) {
            out += c.side[t] == 1;
            none += c.side[t] == 0;
            if (c.side[t] == 0) {  // only the sphere's pole triangles, which have no area
                const glm::vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                                d = m.positions[m.indices[3 * t + 2]];
                EXPECT_TRUE(a == b || b == d || d == a) << "triangle " << t;
            }
            EXPECT_NE(c.side[t], -1);
        }
        EXPECT_GT(out, m.triangle_count() / 2);
        glm::vec3 centre;
        float radius;
        m.bounds(centre, radius);
        EXPECT_NEAR(c.radius, radius, 1e-5f);
    }
}

TEST(Mesh, OpenOrInsideOutPartsAreFoundAsSuch) {
    EXPECT_EQ(find_closed_parts(make_plane(3)).radius, -1.0f);
    for (int8_t s : find_closed_parts(make_plane(3)).side) EXPECT_EQ(s, 0);
    // Inside out: every triangle's winding reversed.
    Mesh inv = make_cube(2);
    for (size_t t = 0; t < inv.triangle_count(); ++t)
        std::swap(inv.indices[3 * t + 1], inv.indices[3 * t + 2]);
    for (int8_t s : find_closed_parts(inv).side) EXPECT_EQ(s, -1);
    // One face missing opens the whole part.
    Mesh holed = make_cube(2);
    holed.indices.resize(holed.indices.size() - 3);
    for (int8_t s : find_closed_parts(holed).side) EXPECT_EQ(s, 0);
    // One triangle flipped: its edges run the same way as its neighbours'.
    Mesh flipped = make_cube(2);
    std::swap(flipped.indices[1], flipped.indices[2]);
    for (int8_t s : find_closed_parts(flipped).side) EXPECT_EQ(s, 0);
    // A closed cube and an open ground are two parts.
    Mesh both = make_cube(1);
    const size_t ground = both.triangle_count();
    add_ground(both, {0, -1.5f, 0}, 4.0f);
    const ClosedParts c = find_closed_parts(both);
    for (size_t t = 0; t < c.side.size(); ++t) EXPECT_EQ(c.side[t], t < ground ? 1 : 0) << t;
    EXPECT_NEAR(c.radius, std::sqrt(3.0f), 1e-5f);  // the cube's alone
}

}  // namespace
}  // namespace texgraph
