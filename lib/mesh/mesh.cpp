#include "mesh/mesh.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include <tiny_obj_loader.h>

#include "file/read_file.hpp"

namespace texgraph {

namespace {

constexpr float kPi = 3.14159265358979323846f;

uint32_t add_vertex(Mesh& m, glm::vec3 p, glm::vec3 n, glm::vec2 uv) {
    m.positions.push_back(p);
    m.normals.push_back(n);
    m.uvs.push_back(uv);
    return static_cast<uint32_t>(m.positions.size() - 1);
}

// A grid of (nu + 1) x (nv + 1) vertices from f(s, t) with s, t in [0, 1], split into
// quads of two counter-clockwise triangles (seen from the side the normals point to when
// f's dP/ds x dP/dt points there).
template <class F>
void add_grid(Mesh& m, int nu, int nv, F&& f) {
    const auto base = static_cast<uint32_t>(m.positions.size());
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i) {
            glm::vec3 p, n;
            glm::vec2 uv;
            f(static_cast<float>(i) / nu, static_cast<float>(j) / nv, p, n, uv);
            add_vertex(m, p, n, uv);
        }
    const auto row = static_cast<uint32_t>(nu + 1);
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            const uint32_t a = base + static_cast<uint32_t>(j) * row + static_cast<uint32_t>(i);
            const uint32_t b = a + 1, c = a + row, d = c + 1;
            m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
        }
}

void check_resolution(int n, int lo, const char* what) {
    if (n < lo || n > 4096)
        throw MeshError(std::string(what) + ": resolution must be in [" + std::to_string(lo) +
                        ", 4096], got " + std::to_string(n));
}

// Orients each grid so that its triangles are counter-clockwise seen from outside: the
// grids above are built with a, c, b which is counter-clockwise when dP/ds x dP/dt points
// against the normal; flip the pairs where it does not.
void orient_outward(Mesh& m) {
    for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const glm::vec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]],
                        c = m.positions[m.indices[t + 2]];
        const glm::vec3 n =
            m.normals[m.indices[t]] + m.normals[m.indices[t + 1]] + m.normals[m.indices[t + 2]];
        if (glm::dot(glm::cross(b - a, c - a), n) < 0.0f) std::swap(m.indices[t + 1], m.indices[t + 2]);
    }
}

// Welding key for normal generation: vertices at the same position (bit for bit) share a
// normal when their current normals agree, so uv seams do not show while creases stay.
struct PosKey {
    uint32_t x, y, z;
    bool operator==(const PosKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PosKeyHash {
    size_t operator()(const PosKey& k) const {
        return (size_t{k.x} * 73856093u) ^ (size_t{k.y} * 19349663u) ^ (size_t{k.z} * 83492791u);
    }
};
PosKey pos_key(glm::vec3 p) {
    PosKey k;
    p += glm::vec3(0.0f);  // -0 and +0 weld
    std::memcpy(&k.x, &p.x, 4);
    std::memcpy(&k.y, &p.y, 4);
    std::memcpy(&k.z, &p.z, 4);
    return k;
}

// The welded vertex of each vertex: vertices at one position (bit for bit) share one, in
// the order first met; `first(i)` is called for the first vertex i of each.
template <class First>
std::vector<uint32_t> weld_positions(const std::vector<glm::vec3>& positions, First&& first) {
    std::unordered_map<PosKey, uint32_t, PosKeyHash> ids;
    ids.reserve(positions.size());
    std::vector<uint32_t> weld(positions.size());
    for (size_t i = 0; i < positions.size(); ++i) {
        const auto [it, inserted] = ids.try_emplace(pos_key(positions[i]), static_cast<uint32_t>(ids.size()));
        if (inserted) first(static_cast<uint32_t>(i));
        weld[i] = it->second;
    }
    return weld;
}

// v / |v|, or `fallback` when v is zero or not finite. Outside [1e-18, 1e18] v is first
// scaled by its largest component, so that tiny vectors, whose squares are subnormal, and
// huge ones, whose squares overflow, still come out of unit length.
glm::vec3 unit_or(glm::vec3 v, glm::vec3 fallback) {
    const float m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
    if (!(m > 0.0f) || !std::isfinite(m)) return fallback;
    if (m < 1e-18f || m > 1e18f) v /= m;
    return v / glm::length(v);
}

glm::vec3 any_orthogonal(glm::vec3 n) {
    const glm::vec3 a = std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    return glm::normalize(glm::cross(a, n));
}

// tinyobjloader reads a number it cannot parse ("nan", "1e999", "abc") as 0 without a
// word; check every coordinate of the v, vt and vn lines first, with its line. Lines of
// tinyobjloader's extensions that texgraph does not use are made comments (the line
// numbers stay): skin weights (`vw`, whose joint ids it converts from float to int without
// a range check, undefined behaviour that fuzz_obj_file found:
// corpus/obj_file/skin_weight_overflow.obj) and tags (`t`).
void prepare_obj_text(std::string& text, const std::string& path) {
    size_t line_no = 0, pos = 0;
    while (pos < text.size()) {
        // Lines end as tinyobjloader ends them: at "\n", "\r\n" or a lone "\r".
        size_t end = text.find_first_of("\r\n", pos);
        if (end == std::string::npos) end = text.size();
        ++line_no;
        std::string_view line(text.data() + pos, end - pos);
        pos = end + (end + 1 < text.size() && text[end] == '\r' && text[end + 1] == '\n' ? 2 : 1);
        size_t i = line.find_first_not_of(" \t");
        if (i == std::string_view::npos) continue;
        auto keyword = [&](std::string_view k) {
            return line.substr(i, k.size()) == k &&
                   (i + k.size() == line.size() || line[i + k.size()] == ' ' || line[i + k.size()] == '\t');
        };
        if (keyword("vw") || keyword("t")) {
            text[static_cast<size_t>(line.data() - text.data()) + i] = '#';
            continue;
        }
        if (line[i] != 'v') continue;
        size_t j = i + 1;
        if (j < line.size() && (line[j] == 't' || line[j] == 'n')) ++j;
        if (j < line.size() && line[j] != ' ' && line[j] != '\t') continue;  // vp, or another keyword
        std::istringstream tokens{std::string(line.substr(j))};
        std::string tok;
        while (tokens >> tok) {
            if (tok[0] == '#') break;
            char* stop = nullptr;
            const double d = std::strtod(tok.c_str(), &stop);
            if (stop != tok.c_str() + tok.size() || !std::isfinite(d) || std::abs(d) > 1e18)
                throw MeshError(path + ":" + std::to_string(line_no) + ": coordinate '" + tok +
                                "' is not a finite number");
        }
    }
}

}  // namespace

void Mesh::bounds(glm::vec3& centre, float& radius) const {
    glm::vec3 lo(0.0f), hi(0.0f);
    if (!positions.empty()) lo = hi = positions[0];
    for (const auto& p : positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    centre = 0.5f * (lo + hi);
    radius = 0.0f;
    for (const auto& p : positions) radius = std::max(radius, glm::length(p - centre));
}

Mesh make_plane(int n) {
    check_resolution(n, 1, "plane");
    Mesh m;
    add_grid(m, n, n, [](float s, float t, glm::vec3& p, glm::vec3& nn, glm::vec2& uv) {
        p = {2 * s - 1, 0, 2 * t - 1};
        nn = {0, 1, 0};
        uv = {s, t};
    });
    orient_outward(m);
    compute_tangents(m);
    return m;
}

Mesh make_cube(int n) {
    check_resolution(n, 1, "cube");
    Mesh m;
    // Each face: its normal, and the directions of increasing u and (image, downward) v as
    // seen from outside, so every face shows its image upright and unmirrored.
    struct Face {
        glm::vec3 n, u, v;
    };
    const Face faces[6] = {{{1, 0, 0}, {0, 0, -1}, {0, -1, 0}}, {{-1, 0, 0}, {0, 0, 1}, {0, -1, 0}},
                           {{0, 1, 0}, {1, 0, 0}, {0, 0, 1}},   {{0, -1, 0}, {1, 0, 0}, {0, 0, -1}},
                           {{0, 0, 1}, {1, 0, 0}, {0, -1, 0}},  {{0, 0, -1}, {-1, 0, 0}, {0, -1, 0}}};
    for (const Face& f : faces)
        add_grid(m, n, n, [&](float s, float t, glm::vec3& p, glm::vec3& nn, glm::vec2& uv) {
            p = f.n + (2 * s - 1) * f.u + (2 * t - 1) * f.v;
            nn = f.n;
            uv = {s, t};
        });
    orient_outward(m);
    compute_tangents(m);
    return m;
}

Mesh make_sphere(int segments, int rings) {
    check_resolution(segments, 3, "sphere");
    check_resolution(rings, 2, "sphere");
    Mesh m;
    add_grid(m, segments, rings, [](float s, float t, glm::vec3& p, glm::vec3& nn, glm::vec2& uv) {
        const float phi = 2 * kPi * s, theta = kPi * t;
        // Exact poles and seam, so the welded normals there are exact.
        const float st = (t == 0.0f || t == 1.0f) ? 0.0f : std::sin(theta);
        p = {st * std::sin(phi), std::cos(theta), st * std::cos(phi)};
        if (s == 1.0f) p = {0.0f, p.y, st};
        nn = p;
        uv = {s, t};
    });
    // The pole rows make degenerate triangles (two vertices at the pole): drop them.
    std::vector<uint32_t> kept;
    kept.reserve(m.indices.size());
    for (size_t t = 0; t < m.indices.size(); t += 3) {
        const glm::vec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]],
                        c = m.positions[m.indices[t + 2]];
        if (a == b || b == c || a == c) continue;
        kept.insert(kept.end(), m.indices.begin() + static_cast<long>(t),
                    m.indices.begin() + static_cast<long>(t) + 3);
    }
    m.indices = std::move(kept);
    orient_outward(m);
    compute_tangents(m);
    return m;
}

Mesh make_torus(int segments, int sides) {
    check_resolution(segments, 3, "torus");
    check_resolution(sides, 3, "torus");
    constexpr float R = 1.0f, r = 0.35f;
    Mesh m;
    add_grid(m, segments, sides, [](float s, float t, glm::vec3& p, glm::vec3& nn, glm::vec2& uv) {
        // The seams (s or t = 1) at exactly the positions of s or t = 0, so the surface is
        // closed where its vertices are welded by position.
        const float phi = s == 1.0f ? 0.0f : 2 * kPi * s, theta = t == 1.0f ? 0.0f : 2 * kPi * t;
        const glm::vec3 radial(std::sin(phi), 0.0f, std::cos(phi));
        nn = std::cos(theta) * radial + glm::vec3(0.0f, std::sin(theta), 0.0f);
        p = R * radial + r * nn;
        uv = {s, t};
    });
    orient_outward(m);
    compute_tangents(m);
    return m;
}

Mesh make_primitive(const std::string& name) {
    if (name == "plane") return make_plane(1);
    if (name == "cube") return make_cube(1);
    if (name == "sphere") return make_sphere();
    if (name == "torus") return make_torus();
    throw MeshError("unknown primitive '" + name + "' (expected sphere, cube, plane or torus)");
}

void compute_normals(Mesh& mesh) {
    const size_t nv = mesh.positions.size();
    const bool had = mesh.normals.size() == nv;
    std::vector<glm::vec3> old = had ? mesh.normals : std::vector<glm::vec3>(nv, glm::vec3(0.0f));
    std::vector<glm::vec3> face_sum(nv, glm::vec3(0.0f));
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
        // The cross product's length is twice the area: area weighting for free.
        const glm::vec3 n =
            glm::cross(mesh.positions[i1] - mesh.positions[i0], mesh.positions[i2] - mesh.positions[i0]);
        face_sum[i0] += n;
        face_sum[i1] += n;
        face_sum[i2] += n;
    }
    // Weld: the vertices at one position whose old normals agree add their sums together.
    std::unordered_map<PosKey, std::vector<uint32_t>, PosKeyHash> groups;
    groups.reserve(nv);
    for (uint32_t i = 0; i < nv; ++i) groups[pos_key(mesh.positions[i])].push_back(i);
    mesh.normals.assign(nv, glm::vec3(0.0f, 1.0f, 0.0f));
    for (const auto& [key, members] : groups) {
        for (uint32_t i : members) {
            glm::vec3 s(0.0f);
            for (uint32_t j : members)
                if (!had || glm::dot(old[i], old[j]) > 0.5f) s += face_sum[j];
            mesh.normals[i] = unit_or(s, mesh.normals[i]);
        }
    }
}

void compute_tangents(Mesh& mesh) {
    const size_t nv = mesh.positions.size();
    std::vector<glm::vec3> tan(nv, glm::vec3(0.0f)), bit(nv, glm::vec3(0.0f));
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t i[3] = {mesh.indices[t], mesh.indices[t + 1], mesh.indices[t + 2]};
        const glm::vec3 e1 = mesh.positions[i[1]] - mesh.positions[i[0]];
        const glm::vec3 e2 = mesh.positions[i[2]] - mesh.positions[i[0]];
        const glm::vec2 d1 = mesh.uvs[i[1]] - mesh.uvs[i[0]];
        const glm::vec2 d2 = mesh.uvs[i[2]] - mesh.uvs[i[0]];
        const float det = d1.x * d2.y - d2.x * d1.y;
        if (det == 0.0f || !std::isfinite(det)) continue;
        // dP/du and dP/dv of the triangle's affine map; the sign of det keeps the
        // orientation, the magnitude does not matter after normalisation.
        const float r = 1.0f / det;
        const glm::vec3 dpdu = (e1 * d2.y - e2 * d1.y) * r;
        const glm::vec3 dpdv = (e2 * d1.x - e1 * d2.x) * r;
        for (uint32_t k : i) {
            tan[k] += dpdu;
            bit[k] += dpdv;
        }
    }
    mesh.tangents.resize(nv);
    for (size_t k = 0; k < nv; ++k) {
        const glm::vec3 n = mesh.normals[k];
        glm::vec3 t = tan[k] - n * glm::dot(n, tan[k]);
        t = unit_or(t, any_orthogonal(n));
        // Image-up v is -dP/dv: the green axis of the normal map.
        const float sign = glm::dot(glm::cross(n, t), -bit[k]) < 0.0f ? -1.0f : 1.0f;
        mesh.tangents[k] = glm::vec4(t, sign);
    }
}

void validate_mesh(const Mesh& mesh, const std::string& what) {
    const size_t nv = mesh.positions.size();
    if (mesh.indices.empty() || nv == 0) throw MeshError(what + ": the mesh has no triangles");
    if (mesh.indices.size() % 3 != 0) throw MeshError(what + ": the index count is not a multiple of 3");
    if (mesh.triangle_count() > kMaxMeshTriangles)
        throw MeshError(what + ": " + std::to_string(mesh.triangle_count()) + " triangles, more than the " +
                        std::to_string(kMaxMeshTriangles) + " allowed");
    if (mesh.normals.size() != nv || mesh.uvs.size() != nv || mesh.tangents.size() != nv)
        throw MeshError(what + ": the attribute arrays do not match the positions");
    for (size_t i = 0; i < mesh.indices.size(); ++i)
        if (mesh.indices[i] >= nv)
            throw MeshError(what + ": triangle " + std::to_string(i / 3) + " has vertex index " +
                            std::to_string(mesh.indices[i]) + ", out of range [0, " + std::to_string(nv) +
                            ")");
    for (size_t i = 0; i < nv; ++i) {
        const glm::vec3& p = mesh.positions[i];
        const glm::vec2& uv = mesh.uvs[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(uv.x) ||
            !std::isfinite(uv.y) || !std::isfinite(mesh.normals[i].x) || !std::isfinite(mesh.normals[i].y) ||
            !std::isfinite(mesh.normals[i].z))
            throw MeshError(what + ": vertex " + std::to_string(i) + " has a coordinate that is not finite");
        // Coordinates beyond this overflow the float arithmetic of the camera transform.
        if (std::abs(p.x) > 1e18f || std::abs(p.y) > 1e18f || std::abs(p.z) > 1e18f)
            throw MeshError(what + ": vertex " + std::to_string(i) +
                            " is too far from the origin (|coordinate| > 1e18)");
    }
}

Mesh load_obj(const std::string& path) {
    using Kind = FileReadFailure::Kind;
    FileReadFailure failure;
    std::optional<std::string> bytes = read_file(path, kMaxObjBytes, failure);
    if (!bytes) {
        switch (failure.kind) {
            case Kind::Missing:
            case Kind::NotRegular:
            case Kind::SizeUnknown:
                throw MeshError(path + ": cannot read the file (" + failure.error.message() + ")");
            case Kind::TooLarge:
                throw MeshError(path + ": the file is " + std::to_string(failure.size >> 20) +
                                " MiB, more than the " + std::to_string(kMaxObjBytes >> 20) +
                                " MiB an OBJ file may have");
            case Kind::CannotOpen:
                throw MeshError(path + ": cannot open the file" +
                                (failure.open_errno == EACCES ? ": permission denied" : ""));
            case Kind::CannotRead:
                break;
        }
        throw MeshError(path + ": cannot read the file (" +
                        std::make_error_code(std::errc::io_error).message() + ")");
    }
    std::string text = std::move(*bytes);

    prepare_obj_text(text, path);
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    tinyobj::ObjReader reader;
    // Materials are not read: an empty material text keeps tinyobjloader from opening
    // files named by the OBJ.
    if (!reader.ParseFromString(text, std::string(), config)) {
        std::string err = reader.Error();
        while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
        throw MeshError(path + ": not a readable OBJ file" + (err.empty() ? std::string() : ": " + err));
    }
    const tinyobj::attrib_t& attrib = reader.GetAttrib();
    const size_t npos = attrib.vertices.size() / 3, nnor = attrib.normals.size() / 3,
                 nuv = attrib.texcoords.size() / 2;

    Mesh mesh;
    bool missing_normals = false, missing_uvs = false;
    struct Key {
        int v, t, n;
        bool operator==(const Key& o) const { return v == o.v && t == o.t && n == o.n; }
    };
    struct KeyHash {
        size_t operator()(const Key& k) const {
            return (size_t(uint32_t(k.v)) * 73856093u) ^ (size_t(uint32_t(k.t)) * 19349663u) ^
                   (size_t(uint32_t(k.n)) * 83492791u);
        }
    };
    std::unordered_map<Key, uint32_t, KeyHash> shared;
    size_t face_index = 0;
    for (const auto& shape : reader.GetShapes()) {
        const auto& ix = shape.mesh.indices;
        size_t offset = 0;
        for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f, ++face_index) {
            const size_t fv = shape.mesh.num_face_vertices[f];
            if (fv != 3 || offset + 3 > ix.size()) {
                // tinyobjloader leaves faces it could not triangulate (fewer than 3 vertices).
                offset += fv;
                continue;
            }
            if (mesh.triangle_count() + 1 > kMaxMeshTriangles)
                throw MeshError(path + ": more than " + std::to_string(kMaxMeshTriangles) + " triangles");
            for (size_t k = 0; k < 3; ++k) {
                const tinyobj::index_t id = ix[offset + k];
                if (id.vertex_index < 0 || static_cast<size_t>(id.vertex_index) >= npos)
                    throw MeshError(path + ": face " + std::to_string(face_index + 1) + " (shape '" +
                                    shape.name + "') uses vertex " + std::to_string(id.vertex_index + 1) +
                                    ", but the file has " + std::to_string(npos) + " vertices");
                if (id.texcoord_index >= 0 && static_cast<size_t>(id.texcoord_index) >= nuv)
                    throw MeshError(path + ": face " + std::to_string(face_index + 1) +
                                    " uses texture coordinate " + std::to_string(id.texcoord_index + 1) +
                                    ", but the file has " + std::to_string(nuv));
                if (id.normal_index >= 0 && static_cast<size_t>(id.normal_index) >= nnor)
                    throw MeshError(path + ": face " + std::to_string(face_index + 1) + " uses normal " +
                                    std::to_string(id.normal_index + 1) + ", but the file has " +
                                    std::to_string(nnor));
                if (id.texcoord_index < -1 || id.normal_index < -1)
                    throw MeshError(path + ": face " + std::to_string(face_index + 1) +
                                    " has a negative index");
                const Key key{id.vertex_index, id.texcoord_index, id.normal_index};
                auto [it, inserted] = shared.try_emplace(key, static_cast<uint32_t>(mesh.positions.size()));
                if (inserted) {
                    const auto v = static_cast<size_t>(id.vertex_index);
                    mesh.positions.emplace_back(attrib.vertices[3 * v], attrib.vertices[3 * v + 1],
                                                attrib.vertices[3 * v + 2]);
                    if (id.normal_index >= 0) {
                        const auto n = static_cast<size_t>(id.normal_index);
                        glm::vec3 nn(attrib.normals[3 * n], attrib.normals[3 * n + 1],
                                     attrib.normals[3 * n + 2]);
                        mesh.normals.push_back(unit_or(nn, glm::vec3(0.0f)));
                        if (mesh.normals.back() == glm::vec3(0.0f)) missing_normals = true;
                    } else {
                        mesh.normals.emplace_back(0.0f);
                        missing_normals = true;
                    }
                    if (id.texcoord_index >= 0) {
                        const auto t = static_cast<size_t>(id.texcoord_index);
                        mesh.uvs.emplace_back(attrib.texcoords[2 * t], 1.0f - attrib.texcoords[2 * t + 1]);
                    } else {
                        mesh.uvs.emplace_back(0.0f);
                        missing_uvs = true;
                    }
                }
                mesh.indices.push_back(it->second);
            }
            offset += 3;
        }
    }
    (void)missing_uvs;
    if (mesh.indices.empty()) throw MeshError(path + ": the OBJ file has no faces");
    // Check before computing anything from the numbers.
    mesh.tangents.assign(mesh.positions.size(), glm::vec4(1, 0, 0, 1));
    if (missing_normals) mesh.normals.assign(mesh.positions.size(), glm::vec3(0, 1, 0));
    validate_mesh(mesh, path);
    if (missing_normals) {
        mesh.normals.clear();
        compute_normals(mesh);
    }
    compute_tangents(mesh);
    return mesh;
}

namespace {

/// Splits every triangle (a, b, c) of `indices` into four through its edges' new vertices,
/// midpoint(a, b) etc. (the scheme decides where they go), appending to `out`.
template <class Midpoint>
void split_triangles(const std::vector<uint32_t>& indices, Midpoint& midpoint, std::vector<uint32_t>& out) {
    out.reserve(indices.size() * 4);
    for (size_t t = 0; t + 2 < indices.size(); t += 3) {
        const uint32_t a = indices[t], b = indices[t + 1], c = indices[t + 2];
        const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
        out.insert(out.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
    }
}

}  // namespace

Mesh subdivide_midpoint(const Mesh& mesh) {
    if (mesh.triangle_count() * 4 > kMaxMeshTriangles)
        throw MeshError("subdivision: " + std::to_string(mesh.triangle_count() * 4) +
                        " triangles, more than the " + std::to_string(kMaxMeshTriangles) + " allowed");
    Mesh out;
    out.positions = mesh.positions;
    out.normals = mesh.normals;
    out.uvs = mesh.uvs;
    std::unordered_map<uint64_t, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
        const uint64_t key = (uint64_t{std::min(a, b)} << 32) | std::max(a, b);
        auto [it, inserted] = mid.try_emplace(key, static_cast<uint32_t>(out.positions.size()));
        if (inserted) {
            add_vertex(out, 0.5f * (out.positions[a] + out.positions[b]),
                       unit_or(out.normals[a] + out.normals[b], out.normals[a]),
                       0.5f * (out.uvs[a] + out.uvs[b]));
        }
        return it->second;
    };
    split_triangles(mesh.indices, midpoint, out.indices);
    compute_tangents(out);
    return out;
}

Mesh subdivide_loop(const Mesh& mesh) {
    if (mesh.triangle_count() * 4 > kMaxMeshTriangles)
        throw MeshError("subdivision: " + std::to_string(mesh.triangle_count() * 4) +
                        " triangles, more than the " + std::to_string(kMaxMeshTriangles) + " allowed");
    // Connectivity by position: one welded vertex for each distinct position.
    const size_t nv = mesh.positions.size();
    std::vector<glm::dvec3> wpos;
    const std::vector<uint32_t> weld =
        weld_positions(mesh.positions, [&](uint32_t i) { wpos.emplace_back(mesh.positions[i]); });
    // Welded edges in the order first met (so every sum below runs in a fixed order): the
    // faces on each and the sum of their opposite vertices. Triangles with two corners at
    // one position are no faces of the surface.
    struct Edge {
        uint32_t a, b;
        int faces = 0;
        glm::dvec3 opposite{0.0};
    };
    std::vector<Edge> edges;
    std::unordered_map<uint64_t, uint32_t> edge_of;
    edge_of.reserve(mesh.indices.size());
    auto key = [](uint32_t a, uint32_t b) { return (uint64_t{std::min(a, b)} << 32) | std::max(a, b); };
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const uint32_t w[3] = {weld[mesh.indices[t]], weld[mesh.indices[t + 1]], weld[mesh.indices[t + 2]]};
        if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) continue;
        for (int k = 0; k < 3; ++k) {
            const uint32_t a = w[k], b = w[(k + 1) % 3], c = w[(k + 2) % 3];
            const auto [it, inserted] = edge_of.try_emplace(key(a, b), static_cast<uint32_t>(edges.size()));
            if (inserted) edges.push_back({std::min(a, b), std::max(a, b)});
            Edge& e = edges[it->second];
            ++e.faces;
            e.opposite += wpos[c];
        }
    }
    // Even (old) vertices: Loop's vertex mask inside, the boundary mask on a boundary.
    const size_t nw = wpos.size();
    std::vector<glm::dvec3> ring(nw, glm::dvec3(0.0)), border(nw, glm::dvec3(0.0));
    std::vector<int> valence(nw, 0), borders(nw, 0);
    for (const Edge& e : edges) {
        ring[e.a] += wpos[e.b];
        ring[e.b] += wpos[e.a];
        ++valence[e.a];
        ++valence[e.b];
        if (e.faces != 2) {
            border[e.a] += wpos[e.b];
            border[e.b] += wpos[e.a];
            ++borders[e.a];
            ++borders[e.b];
        }
    }
    std::vector<glm::vec3> even(nw);
    for (size_t i = 0; i < nw; ++i) {
        glm::dvec3 p = wpos[i];
        if (borders[i] == 0 && valence[i] > 0) {
            const double n = valence[i];
            const double c = 0.375 + 0.25 * std::cos(2.0 * 3.14159265358979323846 / n);
            const double beta = (0.625 - c * c) / n;
            p = (1.0 - n * beta) * wpos[i] + beta * ring[i];
        } else if (borders[i] == 2) {
            p = 0.75 * wpos[i] + 0.125 * border[i];
        }
        even[i] = glm::vec3(p);
    }
    auto odd = [&](uint32_t wa, uint32_t wb) {
        if (wa == wb) return glm::vec3(wpos[wa]);
        const auto it = edge_of.find(key(wa, wb));
        if (it == edge_of.end() || edges[it->second].faces != 2)
            return glm::vec3(0.5 * (wpos[wa] + wpos[wb]));
        return glm::vec3(0.375 * (wpos[wa] + wpos[wb]) + 0.125 * edges[it->second].opposite);
    };

    // The new mesh: each vertex keeps its uvs, each (unwelded) edge gets one new vertex.
    Mesh out;
    out.positions.resize(nv);
    for (size_t i = 0; i < nv; ++i) out.positions[i] = even[weld[i]];
    out.uvs = mesh.uvs;
    std::unordered_map<uint64_t, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
        const auto [it, inserted] = mid.try_emplace(key(a, b), static_cast<uint32_t>(out.positions.size()));
        if (inserted) {
            out.positions.push_back(odd(weld[a], weld[b]));
            out.uvs.push_back(0.5f * (mesh.uvs[a] + mesh.uvs[b]));
        }
        return it->second;
    };
    split_triangles(mesh.indices, midpoint, out.indices);
    compute_normals(out);  // no normals yet: smooth over every vertex at one position
    compute_tangents(out);
    return out;
}

void add_ground(Mesh& mesh, glm::vec3 centre, float half_size) {
    const auto base = static_cast<uint32_t>(mesh.positions.size());
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            const glm::vec3 p = centre + glm::vec3((2 * i - 1) * half_size, 0.0f, (2 * j - 1) * half_size);
            add_vertex(mesh, p, glm::vec3(0.0f, 1.0f, 0.0f), glm::vec2(i, j));
            // u along +X, image-up v along -Z: cross(+Y, +X) = -Z, so the sign is +1.
            mesh.tangents.emplace_back(1.0f, 0.0f, 0.0f, 1.0f);
        }
    // (-,-), (-,+), (+,-) and (+,-), (-,+), (+,+): counter-clockwise seen from above.
    mesh.indices.insert(mesh.indices.end(), {base, base + 2, base + 1, base + 1, base + 2, base + 3});
}

ClosedParts find_closed_parts(const Mesh& mesh) {
    const size_t ntri = mesh.triangle_count();
    ClosedParts out;
    out.side.assign(ntri, 0);
    const std::vector<uint32_t> weld = weld_positions(mesh.positions, [](uint32_t) {});
    // Directed edges of the faces (triangles with three distinct welded corners), sorted by
    // their undirected key: a closed edge is met exactly twice, once each way.
    struct Edge {
        uint64_t key;
        uint32_t tri;
        bool forward;  // from the smaller welded vertex to the larger
        bool operator<(const Edge& o) const { return key < o.key || (key == o.key && tri < o.tri); }
    };
    std::vector<Edge> edges;
    edges.reserve(3 * ntri);
    std::vector<uint8_t> face(ntri, 0);
    for (size_t t = 0; t < ntri; ++t) {
        const uint32_t w[3] = {weld[mesh.indices[3 * t]], weld[mesh.indices[3 * t + 1]],
                               weld[mesh.indices[3 * t + 2]]};
        if (w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) continue;
        face[t] = 1;
        for (int k = 0; k < 3; ++k) {
            const uint32_t a = w[k], b = w[(k + 1) % 3];
            edges.push_back(
                {(uint64_t{std::min(a, b)} << 32) | std::max(a, b), static_cast<uint32_t>(t), a < b});
        }
    }
    std::sort(edges.begin(), edges.end());
    // Parts: faces joined across closed edges (union-find). A part with any other edge (met
    // once, or more than twice, or twice the same way) is open.
    std::vector<uint32_t> parent(ntri);
    for (size_t t = 0; t < ntri; ++t) parent[t] = static_cast<uint32_t>(t);
    auto find = [&](uint32_t t) {
        while (parent[t] != t) t = parent[t] = parent[parent[t]];
        return t;
    };
    std::vector<uint8_t> open(ntri, 0);
    for (size_t i = 0; i < edges.size();) {
        size_t j = i + 1;
        while (j < edges.size() && edges[j].key == edges[i].key) ++j;
        if (j - i == 2 && edges[i].forward != edges[i + 1].forward) {
            const uint32_t a = find(edges[i].tri), b = find(edges[i + 1].tri);
            if (a != b) parent[std::max(a, b)] = std::min(a, b);
        } else {
            for (size_t k = i; k < j; ++k) open[edges[k].tri] = 1;
        }
        i = j;
    }
    // Each closed part's signed volume (sum over its faces of p0 . (p1 x p2) / 6) says which
    // way its faces' counter-clockwise sides look: out where it is positive.
    std::vector<double> volume(ntri, 0.0);
    std::vector<uint8_t> part_open(ntri, 0);
    for (size_t t = 0; t < ntri; ++t) {
        if (!face[t]) continue;
        const uint32_t r = find(static_cast<uint32_t>(t));
        if (open[t]) part_open[r] = 1;
        const glm::dvec3 p0(mesh.positions[mesh.indices[3 * t]]), p1(mesh.positions[mesh.indices[3 * t + 1]]),
            p2(mesh.positions[mesh.indices[3 * t + 2]]);
        volume[r] += glm::dot(p0, glm::cross(p1, p2)) / 6.0;
    }
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (size_t t = 0; t < ntri; ++t) {
        if (!face[t]) continue;
        const uint32_t r = find(static_cast<uint32_t>(t));
        if (part_open[r] || volume[r] == 0.0) continue;
        out.side[t] = volume[r] > 0.0 ? 1 : -1;
        for (int k = 0; k < 3; ++k) {
            lo = glm::min(lo, mesh.positions[mesh.indices[3 * t + k]]);
            hi = glm::max(hi, mesh.positions[mesh.indices[3 * t + k]]);
        }
    }
    if (lo.x <= hi.x) {
        out.centre = 0.5f * (lo + hi);
        out.radius = 0.0f;
        for (size_t t = 0; t < ntri; ++t)
            if (out.side[t])
                for (int k = 0; k < 3; ++k)
                    out.radius = std::max(out.radius,
                                          glm::length(mesh.positions[mesh.indices[3 * t + k]] - out.centre));
    }
    return out;
}

}  // namespace texgraph
