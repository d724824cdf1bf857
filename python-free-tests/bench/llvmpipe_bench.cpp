// Mesa's llvmpipe as a peer of the preview rasterizer (issue 21): the scene of
// BM_Raster_Sphere262k_Trilinear_1024/shadows:0 (raster_scene.hpp) drawn by OpenGL 3.3 core
// through surfaceless EGL into a 1024^2 framebuffer object, with the same camera matrix, the
// same texture pyramid (texgraph's own levels uploaded, trilinear, repeat), back faces of the
// closed sphere culled as texgraph culls them, and the same per-pixel Blinn-Phong as
// lib/raster/render.cpp (modulate, the default Material and light). A frame is glClear,
// glDrawElements and glFinish; the colour stays in the framebuffer object (texgraph's frame
// ends in memory the caller can read, so llvmpipe's is the cheaper ending).
//
// /format:0 draws RGBA8 colour from an RGBA8 texture (what an engine would use), /format:1
// RGBA32F colour from an RGBA32F texture (texgraph's own formats). The depth buffer is
// 32-bit float in both. llvmpipe's threads: LP_NUM_THREADS (Mesa's default: every core),
// read when the context is made. The counter `mean_abs_diff` is the mean absolute difference
// of the RGB values against texgraph's frame (read back once, before the timing): the pictures
// are the same scene, not the same bits (other rasterization and shading arithmetic).
//
// Built where OpenGL and EGL are found (Debian's libegl-dev, libgl-dev, libegl-mesa0,
// libgl1-mesa-dri); the case reports an error and is skipped where no context can be had.

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "../clients/egl_context.hpp"
#include "raster/camera.hpp"
#include "raster_scene.hpp"

namespace texgraph {
namespace {

constexpr int kSize = 1024;

const char* const kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
uniform mat4 to_clip;
out vec3 v_p;
out vec3 v_n;
out vec2 v_uv;
void main() {
    v_p = position;
    v_n = normal;
    v_uv = uv;
    gl_Position = to_clip * vec4(position, 1.0);
}
)";

// render.cpp's Phong branch: n turned to the eye on back faces, Blinn's half vector, no
// light terms where n.l is 0.
const char* const kFragmentShader = R"(#version 330 core
in vec3 v_p;
in vec3 v_n;
in vec2 v_uv;
uniform sampler2D tex;
uniform vec3 eye;
uniform vec3 to_light;
uniform vec4 material;  // ka, kd, ks, shininess
out vec4 color;
void main() {
    vec3 ray = normalize(v_p - eye);
    vec3 view_dir = -ray;
    float len = length(v_n);
    vec3 n = len > 0.0 ? v_n / len : vec3(0.0, 1.0, 0.0);
    if (dot(n, view_dir) < 0.0) n = -n;
    vec3 base = texture(tex, v_uv).rgb;
    float ndl = max(0.0, dot(n, to_light));
    vec3 h = normalize(to_light + view_dir);
    float spec = ndl > 0.0 ? pow(max(0.0, dot(n, h)), material.w) : 0.0;
    color = vec4(material.x * base + (material.y * ndl * base + vec3(material.z * spec)), 1.0);
}
)";

GLuint compile_shader(GLenum kind, const char* source, std::string& error) {
    const GLuint s = glCreateShader(kind);
    glShaderSource(s, 1, &source, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[1024] = {};
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        error = std::string("shader: ") + log;
    }
    return s;
}

/// The GL objects of the scene for one colour format.
struct GlScene {
    GLuint program = 0, vao = 0, buffers[4] = {}, texture = 0, fbo = 0, colour = 0, depth = 0;
    GLsizei index_count = 0;
    std::string error;

    explicit GlScene(bool float_formats) {
        const Mesh& mesh = bench::bench_sphere();
        const Texture& tex = bench::bench_texture();
        program = glCreateProgram();
        const GLuint vs = compile_shader(GL_VERTEX_SHADER, kVertexShader, error);
        const GLuint fs = compile_shader(GL_FRAGMENT_SHADER, kFragmentShader, error);
        if (!error.empty()) return;
        glAttachShader(program, vs);
        glAttachShader(program, fs);
        glLinkProgram(program);
        GLint linked = 0;
        glGetProgramiv(program, GL_LINK_STATUS, &linked);
        if (!linked) {
            error = "program did not link";
            return;
        }
        glUseProgram(program);

        // Vertex arrays: positions, normals and uvs as the mesh holds them.
        glGenVertexArrays(1, &vao);
        glBindVertexArray(vao);
        glGenBuffers(4, buffers);
        auto attribute = [&](int k, const void* data, size_t bytes, int components) {
            glBindBuffer(GL_ARRAY_BUFFER, buffers[k]);
            glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), data, GL_STATIC_DRAW);
            glVertexAttribPointer(static_cast<GLuint>(k), components, GL_FLOAT, GL_FALSE, 0, nullptr);
            glEnableVertexAttribArray(static_cast<GLuint>(k));
        };
        attribute(0, mesh.positions.data(), mesh.positions.size() * sizeof(glm::vec3), 3);
        attribute(1, mesh.normals.data(), mesh.normals.size() * sizeof(glm::vec3), 3);
        attribute(2, mesh.uvs.data(), mesh.uvs.size() * sizeof(glm::vec2), 2);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, buffers[3]);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(uint32_t)),
                     mesh.indices.data(), GL_STATIC_DRAW);
        index_count = static_cast<GLsizei>(mesh.indices.size());

        // texgraph's pyramid, level by level. Its v runs down the image and GL's t up the
        // texture: rows are uploaded top first, so t = v samples the same texel.
        glGenTextures(1, &texture);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, texture);
        for (int level = 0; level < tex.levels(); ++level) {
            const MipLevel& l = tex.pyramid().level(level);
            const float* texels = tex.pyramid().data(level);
            if (float_formats) {
                glTexImage2D(GL_TEXTURE_2D, level, GL_RGBA32F, l.width, l.height, 0, GL_RGBA, GL_FLOAT,
                             texels);
            } else {
                std::vector<uint8_t> bytes(static_cast<size_t>(l.width) * l.height * 4);
                for (size_t i = 0; i < bytes.size(); ++i)
                    bytes[i] = static_cast<uint8_t>(std::lround(std::clamp(texels[i], 0.0f, 1.0f) * 255.0f));
                glTexImage2D(GL_TEXTURE_2D, level, GL_RGBA8, l.width, l.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                             bytes.data());
            }
        }
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, tex.levels() - 1);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);

        glGenFramebuffers(1, &fbo);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        glGenRenderbuffers(1, &colour);
        glBindRenderbuffer(GL_RENDERBUFFER, colour);
        glRenderbufferStorage(GL_RENDERBUFFER, float_formats ? GL_RGBA32F : GL_RGBA8, kSize, kSize);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour);
        glGenRenderbuffers(1, &depth);
        glBindRenderbuffer(GL_RENDERBUFFER, depth);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, kSize, kSize);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            error = "framebuffer incomplete";
            return;
        }
        glViewport(0, 0, kSize, kSize);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_LESS);
        // The sphere is closed and wound counter-clockwise seen from outside.
        glEnable(GL_CULL_FACE);
        glCullFace(GL_BACK);
        glClearColor(0.0f, 0.0f, 0.0f, 0.0f);

        // render.cpp's camera (row 0 at the top there, at the bottom here: the frame is read
        // back upside down for the comparison), light and material.
        const Camera cam;
        const RenderOptions o;
        const glm::mat4 to_clip(camera_matrix(cam, 1.0));
        glUniformMatrix4fv(glGetUniformLocation(program, "to_clip"), 1, GL_FALSE, &to_clip[0][0]);
        glUniform3f(glGetUniformLocation(program, "eye"), cam.position.x, cam.position.y, cam.position.z);
        const glm::vec3 to_light = glm::normalize(-o.light_dir);
        glUniform3f(glGetUniformLocation(program, "to_light"), to_light.x, to_light.y, to_light.z);
        glUniform4f(glGetUniformLocation(program, "material"), o.material.ka, o.material.kd, o.material.ks,
                    o.material.shininess);
        glUniform1i(glGetUniformLocation(program, "tex"), 0);
        if (const GLenum e = glGetError(); e != GL_NO_ERROR) error = "OpenGL error " + std::to_string(e);
    }

    ~GlScene() {
        glDeleteFramebuffers(1, &fbo);
        glDeleteRenderbuffers(1, &colour);
        glDeleteRenderbuffers(1, &depth);
        glDeleteTextures(1, &texture);
        glDeleteBuffers(4, buffers);
        glDeleteVertexArrays(1, &vao);
        glDeleteProgram(program);
    }
    GlScene(const GlScene&) = delete;
    GlScene& operator=(const GlScene&) = delete;

    void draw() const {
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        glDrawElements(GL_TRIANGLES, index_count, GL_UNSIGNED_INT, nullptr);
        glFinish();
    }

    /// Mean |difference| of RGB against texgraph's frame of the scene.
    double difference_from_texgraph() const {
        std::vector<float> gl_frame(static_cast<size_t>(kSize) * kSize * 4);
        glReadPixels(0, 0, kSize, kSize, GL_RGBA, GL_FLOAT, gl_frame.data());
        Scene scene;
        scene.mesh = &bench::bench_sphere();
        scene.texture = &bench::bench_texture();
        scene.closed = &bench::bench_closed();
        RenderOptions o;
        o.width = o.height = kSize;
        const Image frame = render(scene, Camera{}, o);
        double sum = 0.0;
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x)
                for (int c = 0; c < 3; ++c)
                    sum += std::fabs(frame.pixel(x, kSize - 1 - y)[c] -
                                     gl_frame[(static_cast<size_t>(y) * kSize + x) * 4 + c]);
        return sum / (3.0 * kSize * kSize);
    }
};

void BM_llvmpipe_Sphere262k_Trilinear_1024(benchmark::State& state) {
    static const gl::EglContext context(3, 3);
    if (!context.ok()) {
        state.SkipWithError(("no llvmpipe context: " + context.error()).c_str());
        return;
    }
    const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const GlScene gl_scene(state.range(0) != 0);
    if (!gl_scene.error.empty()) {
        state.SkipWithError(gl_scene.error.c_str());
        return;
    }
    gl_scene.draw();
    const double diff = gl_scene.difference_from_texgraph();
    for (auto _ : state) gl_scene.draw();
    state.SetItemsProcessed(state.iterations());
    state.SetLabel(renderer ? renderer : "?");
    state.counters["mean_abs_diff"] = diff;
}
BENCHMARK(BM_llvmpipe_Sphere262k_Trilinear_1024)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("format")
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace
}  // namespace texgraph
