// An independent decoder of block-compressed textures for the tests: Mesa's OpenGL
// (llvmpipe, surfaceless EGL: no display, no GPU) decompresses the blocks of a DDS file.
// Each level's blocks are uploaded with glCompressedTexImage2D and read back decompressed
// with glGetTexImage, so every texel comes from Mesa's own BCn/BPTC decoders.
//
// Usage: texgraph_gl_decode FILE.dds OUT.bin
// OUT.bin holds, for every level (level 0 first) and every slice of a volume level: the
// width and height (two little-endian uint32), then width * height RGBA floats (as
// glGetTexImage returns them: [0, 1] for the UNORM formats, half-float values for BC6H).
// Exit 0 on success, 1 with a message on stderr otherwise; 77 where no GL context can be had.
//
// The DDS header is parsed here from Microsoft's DDS reference, on its own, so that the file
// texgraph wrote is read by code that shares nothing with the writer.

#include <GL/gl.h>
#include <GL/glext.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "egl_context.hpp"

namespace {

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
    return static_cast<uint32_t>(b[at]) | static_cast<uint32_t>(b[at + 1]) << 8 |
           static_cast<uint32_t>(b[at + 2]) << 16 | static_cast<uint32_t>(b[at + 3]) << 24;
}

int fail(const std::string& message) {
    std::fprintf(stderr, "texgraph_gl_decode: %s\n", message.c_str());
    return 1;
}

struct GlFormat {
    GLenum format;
    int block_bytes;
};

/// The GL compressed format of a DXGI format or FourCC.
bool gl_format(uint32_t dxgi, GlFormat& f) {
    switch (dxgi) {
        case 71:
        case 72:
            f = {GL_COMPRESSED_RGBA_S3TC_DXT1_EXT, 8};
            return true;
        case 77:
        case 78:
            f = {GL_COMPRESSED_RGBA_S3TC_DXT5_EXT, 16};
            return true;
        case 80:
            f = {GL_COMPRESSED_RED_RGTC1, 8};
            return true;
        case 83:
            f = {GL_COMPRESSED_RG_RGTC2, 16};
            return true;
        case 95:
            f = {GL_COMPRESSED_RGB_BPTC_UNSIGNED_FLOAT, 16};
            return true;
        case 98:
        case 99:
            // The sRGB variant's blocks decoded without the sRGB curve: the stored values.
            f = {GL_COMPRESSED_RGBA_BPTC_UNORM, 16};
            return true;
        default:
            return false;
    }
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) return fail("usage: texgraph_gl_decode FILE.dds OUT.bin");
    std::ifstream in(argv[1], std::ios::binary);
    const std::vector<uint8_t> b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (b.size() < 128 || std::memcmp(b.data(), "DDS ", 4) != 0)
        return fail(std::string(argv[1]) + ": not a DDS file");
    const uint32_t height = u32(b, 12), width = u32(b, 16), depth_field = u32(b, 24);
    const uint32_t levels = std::max<uint32_t>(1, u32(b, 28));
    const uint32_t caps2 = u32(b, 112);
    const uint32_t depth = (caps2 & 0x200000) ? std::max<uint32_t>(1, depth_field) : 1;
    size_t at = 128;
    uint32_t dxgi = 0;
    const uint32_t pf_flags = u32(b, 80);
    if (!(pf_flags & 0x4)) return fail("not a block-compressed DDS file");
    const std::string fourcc(reinterpret_cast<const char*>(b.data()) + 84, 4);
    if (fourcc == "DX10") {
        if (b.size() < 148) return fail("truncated DX10 header");
        dxgi = u32(b, 128);
        at = 148;
    } else if (fourcc == "DXT1") {
        dxgi = 71;
    } else if (fourcc == "DXT5") {
        dxgi = 77;
    } else if (fourcc == "ATI1" || fourcc == "BC4U") {
        dxgi = 80;
    } else if (fourcc == "ATI2" || fourcc == "BC5U") {
        dxgi = 83;
    }
    GlFormat f{};
    if (!gl_format(dxgi, f))
        return fail("unsupported format (DXGI " + std::to_string(dxgi) + ", " + fourcc + ")");

    // Mesa's software rasterizer, without a window system.
    const texgraph::gl::EglContext context;
    if (!context.ok()) return std::fprintf(stderr, "texgraph_gl_decode: %s\n", context.error().c_str()), 77;

    std::vector<float> texels;
    std::ofstream out(argv[2], std::ios::binary);
    GLuint texture = 0;
    glGenTextures(1, &texture);
    glBindTexture(GL_TEXTURE_2D, texture);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    for (uint32_t k = 0; k < levels; ++k) {
        const uint32_t w = std::max<uint32_t>(1, width >> k), h = std::max<uint32_t>(1, height >> k);
        const uint32_t d = std::max<uint32_t>(1, depth >> k);
        const size_t slice = static_cast<size_t>((w + 3) / 4) * ((h + 3) / 4) * f.block_bytes;
        for (uint32_t z = 0; z < d; ++z) {
            if (at + slice > b.size()) return fail("truncated at level " + std::to_string(k));
            // Each level decoded as level 0 of its own texture: no mip completeness needed.
            glCompressedTexImage2D(GL_TEXTURE_2D, 0, f.format, static_cast<GLsizei>(w),
                                   static_cast<GLsizei>(h), 0, static_cast<GLsizei>(slice), b.data() + at);
            at += slice;
            texels.assign(static_cast<size_t>(w) * h * 4, 0.0f);
            glGetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_FLOAT, texels.data());
            if (const GLenum e = glGetError(); e != GL_NO_ERROR)
                return fail("OpenGL error " + std::to_string(e) + " at level " + std::to_string(k));
            const uint32_t size[2] = {w, h};
            out.write(reinterpret_cast<const char*>(size), sizeof size);
            out.write(reinterpret_cast<const char*>(texels.data()),
                      static_cast<std::streamsize>(texels.size() * sizeof(float)));
        }
    }
    if (at != b.size()) return fail("trailing bytes after the last level");
    glDeleteTextures(1, &texture);
    out.close();
    return out ? 0 : fail(std::string(argv[2]) + ": could not write");
}
