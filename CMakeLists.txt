cmake_minimum_required(VERSION 3.22)
project(texgraph VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TEXGRAPH_WERROR "Treat compiler warnings as errors" OFF)
option(TEXGRAPH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TEXGRAPH_BUILD_TESTS "Build the tests" ON)
option(TEXGRAPH_BUILD_BENCH "Build the benchmarks" ON)
option(TEXGRAPH_TSAN "Build with ThreadSanitizer (not with TEXGRAPH_SANITIZE)" OFF)
option(TEXGRAPH_FUZZ "Build the libFuzzer targets (clang; implies the sanitizers)" OFF)
option(TEXGRAPH_STD_THREADS "Run texgraph's parallel loops on std::thread, not oneTBB (implied by TEXGRAPH_TSAN)" OFF)
option(TEXGRAPH_IO_MODULE "Build the command's image and volume I/O as a module it loads on first use (not with the sanitizers)" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

include(cmake/dependencies.cmake)

# Warnings and sanitizers apply to texgraph's own targets only.
# Every generator expression below is BUILD_INTERFACE: the installed package
# (cmake/texgraphConfig.cmake.in) gives programs that link texgraph its include folders and
# dependencies, never texgraph's own warning or sanitizer flags.
add_library(texgraph_options INTERFACE)
target_compile_options(texgraph_options INTERFACE $<BUILD_INTERFACE:-Wall -Wextra>)
# GCC 12 at -O3 reports -Wrestrict inside libstdc++'s own string concatenation (a known false
# positive, GCC bug 105329); texgraph code does not overlap buffers, so silence that one.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(texgraph_options INTERFACE $<BUILD_INTERFACE:-Wno-restrict>)
endif()
if(TEXGRAPH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TEXGRAPH_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
  endif()
  set(TEXGRAPH_SANITIZE ON)
  # Coverage instrumentation for libFuzzer in every texgraph target; the fuzz binaries link
  # the fuzzer's main themselves.
  target_compile_options(texgraph_options INTERFACE $<BUILD_INTERFACE:-fsanitize=fuzzer-no-link>)
endif()
if(TEXGRAPH_WERROR)
  target_compile_options(texgraph_options INTERFACE $<BUILD_INTERFACE:-Werror>)
endif()
if(TEXGRAPH_SANITIZE)
  target_compile_options(texgraph_options INTERFACE
    $<BUILD_INTERFACE:-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer>)
  target_link_options(texgraph_options INTERFACE $<BUILD_INTERFACE:-fsanitize=address,undefined>)
  # GCC's flow analysis reports false -Wmaybe-uninitialized inside libstdc++ (std::regex,
  # std::function) once ASan instruments the code; the normal build keeps the warning.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(texgraph_options INTERFACE $<BUILD_INTERFACE:-Wno-maybe-uninitialized>)
  endif()
endif()
if(TEXGRAPH_TSAN)
  if(TEXGRAPH_SANITIZE)
    message(FATAL_ERROR "TEXGRAPH_TSAN and TEXGRAPH_SANITIZE cannot be combined")
  endif()
  target_compile_options(texgraph_options INTERFACE $<BUILD_INTERFACE:-fsanitize=thread -fno-omit-frame-pointer>)
  target_link_options(texgraph_options INTERFACE $<BUILD_INTERFACE:-fsanitize=thread>)
  # ThreadSanitizer cannot see the synchronisation inside Debian's uninstrumented oneTBB.
  set(TEXGRAPH_STD_THREADS ON)
endif()
if(TEXGRAPH_STD_THREADS)
  target_compile_definitions(texgraph_options INTERFACE TEXGRAPH_STD_THREADS)
endif()
# The sanitizer builds keep OpenImageIO and OpenVDB linked into the command: one binary, so
# that the sanitizers' runtimes see every library from the start.
if(TEXGRAPH_SANITIZE OR TEXGRAPH_TSAN)
  set(TEXGRAPH_IO_MODULE OFF)
endif()
# The repository root and lib/ are the include roots: "noise/perlin.hpp", "graph/graph.hpp";
# installed, include/texgraph holds both (and include/ gives <texgraph/texgraph.hpp>).
target_include_directories(texgraph_options INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                           $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/lib> $<INSTALL_INTERFACE:include/texgraph>
                           $<INSTALL_INTERFACE:include>)

add_subdirectory(noise)
add_subdirectory(lib)
if(TEXGRAPH_BUILD_TESTS OR NOT TEXGRAPH_FUZZ)
  add_subdirectory(cli)
endif()

include(cmake/install.cmake)

if(TEXGRAPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(python-free-tests)
elseif(TEXGRAPH_FUZZ)
  add_subdirectory(python-free-tests/fuzz)
endif()
