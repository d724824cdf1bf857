# Every dependency comes from Debian's packages (see docs/building.md).
# The order and the fix-ups below are the traps recorded in shared/DEPENDENCIES.md.

find_package(TBB CONFIG REQUIRED)            # before OpenVDB, or its export set clashes
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(hwy CONFIG REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(Imath CONFIG REQUIRED)          # half floats for DDS
# libsquish (libsquish-dev: BC1-BC5 block compression for DDS): a static library and a
# pkg-config file whose prefix is empty, so the library and header are found directly.
if(NOT TARGET squish::squish)
  find_library(TEXGRAPH_SQUISH_LIBRARY squish REQUIRED)
  find_path(TEXGRAPH_SQUISH_INCLUDE_DIR squish.h REQUIRED)
  add_library(squish::squish UNKNOWN IMPORTED)
  set_target_properties(squish::squish PROPERTIES IMPORTED_LOCATION "${TEXGRAPH_SQUISH_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${TEXGRAPH_SQUISH_INCLUDE_DIR}")
endif()
# OpenVDB ships only a find module, outside CMake's default search path; it needs Boost's
# iostreams (libboost-iostreams-dev) and must come after TBB.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
find_package(OpenVDB REQUIRED)

# OpenImageIO's imported target names /usr/include/opencv4 even when OpenCV is absent;
# CMake refuses to generate with a missing include directory, so drop the missing ones.
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
  if(dirs)
    set(kept "")
    foreach(dir IN LISTS dirs)
      if(EXISTS "${dir}" OR dir MATCHES "^\\$<")
        list(APPEND kept "${dir}")
      endif()
    endforeach()
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${kept}")
  endif()
endforeach()

if(TEXGRAPH_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
endif()
if(TEXGRAPH_BUILD_BENCH)
  find_package(benchmark CONFIG REQUIRED)
endif()
