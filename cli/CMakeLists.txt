add_executable(texgraph
  main.cpp
  common.cpp
  cmd_bake.cpp
  cmd_batch.cpp
  manifest.cpp
  graph_cache.cpp
  report.cpp
  bake_volume.cpp
  cmd_validate.cpp
  cmd_info.cpp
  cmd_nodes.cpp
  cmd_mip.cpp
  cmd_assemble.cpp
  cmd_preview.cpp
)
target_link_libraries(texgraph PRIVATE texgraph_bake texgraph_nodes texgraph_raster texgraph_file CLI11::CLI11 nlohmann_json::nlohmann_json)
# The binary lands at build/texgraph, as README.md says.
set_target_properties(texgraph PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
