// Meshes: primitives' attributes, OBJ loading and its errors, subdivision.

#include <gtest/gtest.h>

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
    EXPECT_NE(message("# nothing\n").find("no faces"), std::string::npos);
    EXPECT_NE(message("v 0 0 0\n").find("no faces"), std::string::npos);
    try {
        load_obj("/nonexistent/file.obj");
        ADD_FAILURE();
    } catch (const MeshError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/file.obj"), std::string::npos);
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

}  // namespace
}  // namespace texgraph
