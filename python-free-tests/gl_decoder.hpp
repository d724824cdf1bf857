#pragma once
// The tests' independent decoder of block-compressed textures (clients/gl_decode.cpp: Mesa's
// OpenGL through surfaceless EGL), built where CMake finds OpenGL and EGL.

#include <string>

namespace texgraph::test {

/// The texgraph_gl_decode binary, or "" where it was not built (test_util.cpp holds the path).
const std::string& gl_decode_binary();

}  // namespace texgraph::test
