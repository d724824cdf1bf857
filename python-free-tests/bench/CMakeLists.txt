# Google Benchmark binary: kernels, whole-graph bakes, and libnoise as a peer when present.
add_executable(texgraph_bench bench_main.cpp noise_bench.cpp bombing_bench.cpp raster_bench.cpp batch_bench.cpp
                              dds_bench.cpp filter_bench.cpp)
target_link_libraries(texgraph_bench PRIVATE texgraph_bake texgraph_nodes texgraph_raster benchmark::benchmark)
target_compile_definitions(texgraph_bench PRIVATE TEXGRAPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

find_path(LIBNOISE_INCLUDE_DIR noise.h PATH_SUFFIXES libnoise)
find_library(LIBNOISE_LIBRARY NAMES noise)
if(LIBNOISE_INCLUDE_DIR AND LIBNOISE_LIBRARY)
  message(STATUS "libnoise found: the benchmarks include it as a peer")
  target_compile_definitions(texgraph_bench PRIVATE TEXGRAPH_HAVE_LIBNOISE=1)
  target_include_directories(texgraph_bench SYSTEM PRIVATE ${LIBNOISE_INCLUDE_DIR})
  target_link_libraries(texgraph_bench PRIVATE ${LIBNOISE_LIBRARY})
else()
  message(STATUS "libnoise not found: its benchmarks are skipped")
endif()

# FastNoise2 as a peer (BM_FastNoise2_*): a checkout given at configure time, never part of
# this repository, built here with its own flags (its default fast mode: -ffast-math, and
# -mfma on its AVX2 and AVX-512 paths). It pulls FastSIMD through CPM: without network, add
# -DCPM_FastSIMD_SOURCE=<a FastSIMD checkout>. python-free-tests/bench/fastnoise2_compare.sh
# configures, builds and runs the comparison.
set(TEXGRAPH_FASTNOISE2_DIR "" CACHE PATH "A FastNoise2 checkout to benchmark against (BM_FastNoise2_*)")
if(TEXGRAPH_FASTNOISE2_DIR)
  if(NOT EXISTS "${TEXGRAPH_FASTNOISE2_DIR}/include/FastNoise/FastNoise.h")
    message(FATAL_ERROR "TEXGRAPH_FASTNOISE2_DIR=${TEXGRAPH_FASTNOISE2_DIR} is not a FastNoise2 checkout "
                        "(no include/FastNoise/FastNoise.h)")
  endif()
  message(STATUS "FastNoise2 at ${TEXGRAPH_FASTNOISE2_DIR}: the benchmarks include it as a peer")
  set(FASTNOISE2_TOOLS OFF CACHE BOOL "" FORCE)
  set(FASTNOISE2_TESTS OFF CACHE BOOL "" FORCE)
  add_subdirectory("${TEXGRAPH_FASTNOISE2_DIR}" "${CMAKE_BINARY_DIR}/fastnoise2" EXCLUDE_FROM_ALL SYSTEM)
  target_sources(texgraph_bench PRIVATE fastnoise2_bench.cpp)
  target_link_libraries(texgraph_bench PRIVATE FastNoise2)
endif()

# Mesa's llvmpipe as a peer of the preview rasterizer (BM_llvmpipe_*, llvmpipe_bench.cpp):
# OpenGL through surfaceless EGL where Debian's libegl-dev, libgl-dev, libegl-mesa0 and
# libgl1-mesa-dri are installed (setup.sh installs them), the way libnoise is optional.
find_package(OpenGL COMPONENTS OpenGL EGL)
if(OpenGL_OpenGL_FOUND AND OpenGL_EGL_FOUND)
  message(STATUS "OpenGL/EGL found: the benchmarks include Mesa's llvmpipe as a peer")
  target_sources(texgraph_bench PRIVATE llvmpipe_bench.cpp)
  target_link_libraries(texgraph_bench PRIVATE OpenGL::OpenGL OpenGL::EGL)
else()
  message(STATUS "OpenGL/EGL not found: the llvmpipe benchmarks are skipped")
endif()
