# A program that links texgraph as a library (docs/library.md):
#   cmake --install build --prefix /opt/texgraph
#   cmake -S samples/embed -B embed-build -DCMAKE_PREFIX_PATH=/opt/texgraph && cmake --build embed-build
#   embed-build/embed samples/marble.json out.png
cmake_minimum_required(VERSION 3.22)
project(texgraph_embed LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(texgraph 0.1 CONFIG REQUIRED)
add_executable(embed main.cpp)
target_link_libraries(embed PRIVATE texgraph::texgraph)
