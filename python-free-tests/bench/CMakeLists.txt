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
