// The entry point of texgraph-io.so, the texgraph command's image and volume I/O module
// (io_module.hpp): the tables of OpenImageIO's and OpenVDB's functions, built into it from
// lib/image/image_io.cpp and lib/volume/vdb.cpp.

#include "image/image_io_backend.hpp"
#include "io_module.hpp"
#include "volume/vdb_backend.hpp"

extern "C" const texgraph::IoModuleTables* texgraph_io_module() {
    static const texgraph::IoModuleTables tables{texgraph::kIoModuleAbi, &texgraph::oiio_image_io(),
                                                 &texgraph::openvdb_volume_io()};
    return &tables;
}
