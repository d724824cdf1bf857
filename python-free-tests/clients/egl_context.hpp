#pragma once
// A desktop OpenGL context on Mesa's software rasterizer (llvmpipe) through surfaceless EGL:
// no display, no window, no GPU. Used by the tests' independent BCn decoder
// (gl_decode.cpp) and by the benchmarks' llvmpipe peer (bench/llvmpipe_bench.cpp).

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdlib>
#include <string>

namespace texgraph::gl {

class EglContext {
public:
    /// Makes a context current on this thread (OpenGL `major.minor` core profile, or the
    /// default compatibility context with major 0). ok() says whether it worked, error() why not.
    explicit EglContext(int major = 0, int minor = 0) {
        setenv("LIBGL_ALWAYS_SOFTWARE", "1", 1);
        auto get_display =
            reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
        if (!get_display) {
            m_error = "no eglGetPlatformDisplayEXT";
            return;
        }
        m_display = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
        EGLint egl_major = 0, egl_minor = 0;
        if (m_display == EGL_NO_DISPLAY || !eglInitialize(m_display, &egl_major, &egl_minor)) {
            m_error = "no surfaceless EGL display";
            m_display = EGL_NO_DISPLAY;
            return;
        }
        eglBindAPI(EGL_OPENGL_API);
        const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
        EGLConfig config = nullptr;
        EGLint configs = 0;
        eglChooseConfig(m_display, config_attribs, &config, 1, &configs);
        const EGLint core_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                       major,
                                       EGL_CONTEXT_MINOR_VERSION,
                                       minor,
                                       EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                       EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                       EGL_NONE};
        m_context = eglCreateContext(m_display, configs ? config : nullptr, EGL_NO_CONTEXT,
                                     major > 0 ? core_attribs : nullptr);
        if (m_context == EGL_NO_CONTEXT ||
            !eglMakeCurrent(m_display, EGL_NO_SURFACE, EGL_NO_SURFACE, m_context))
            m_error = "no OpenGL context";
    }
    ~EglContext() {
        if (m_display == EGL_NO_DISPLAY) return;
        eglMakeCurrent(m_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (m_context != EGL_NO_CONTEXT) eglDestroyContext(m_display, m_context);
        eglTerminate(m_display);
    }
    EglContext(const EglContext&) = delete;
    EglContext& operator=(const EglContext&) = delete;

    bool ok() const { return m_error.empty(); }
    const std::string& error() const { return m_error; }

private:
    EGLDisplay m_display = EGL_NO_DISPLAY;
    EGLContext m_context = EGL_NO_CONTEXT;
    std::string m_error;
};

}  // namespace texgraph::gl
