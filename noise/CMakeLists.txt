# texgraph::noise — pure kernels, no graph and no I/O.
add_library(texgraph_noise STATIC
  hash.cpp
  simd.cpp
  perlin.cpp
  perlin_simd.cpp
  simplex.cpp
  simplex_simd.cpp
  value.cpp
  value_simd.cpp
  cellular.cpp
  cellular_simd.cpp
  bomb_simd.cpp
)
# Compile every attainable Highway target (scalar included) so that tests can run each one.
target_compile_definitions(texgraph_noise PUBLIC HWY_COMPILE_ALL_ATTAINABLE)
# AVX3_DL (AVX-512 with VBMI, e.g. Ice Lake and Zen 4/5) is opt-in in Highway; its kernels
# look the permutation up in registers instead of gathering from tables.
target_compile_definitions(texgraph_noise PRIVATE HWY_WANT_AVX3_DL)
target_link_libraries(texgraph_noise PUBLIC texgraph_options hwy::hwy glm::glm)
# Bombing's kernels promise their scalar references' results on every target, and Perlin's
# row path promises the bits of its per-lane path: no fused multiply-adds there but the
# explicit ones (MulAdd).
set_source_files_properties(bomb_simd.cpp perlin_simd.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
