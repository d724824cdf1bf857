#pragma once
// The functions of vdb.hpp that call OpenVDB, as one table (vdb.cpp fills it).
//
// vdb_files.cpp implements vdb.hpp on top of it. A program that links texgraph_volume gets
// vdb.cpp's table from vdb_backend(); the texgraph command defines vdb_backend() itself
// (cli/io_module.cpp) and takes the table from the module it loads on first use, as for
// image_io_backend.hpp.
//
// The entries promise what VdbWriter's members and read_vdb (vdb.hpp) promise.

#include <optional>
#include <string>
#include <vector>

#include "image/output_file.hpp"
#include "image/volume.hpp"
#include "volume/vdb.hpp"
#include "volume/volume_file.hpp"

namespace texgraph {

struct VdbBackend {
    VdbWriter::Impl* (*create_writer)(std::vector<VdbGridSpec> grids, VdbWriteOptions options);
    void (*destroy_writer)(VdbWriter::Impl* writer);
    void (*add_slab)(VdbWriter::Impl& writer, size_t grid, const Volume& slab, int z0);
    bool (*write)(VdbWriter::Impl& writer, OutputFile& file, const std::string& display_path,
                  std::string& error);
    std::vector<VdbGridStats> (*stats)(const VdbWriter::Impl& writer);
    std::optional<SampledVolume> (*read_vdb)(const std::string& path, const std::string& grid,
                                             size_t max_bytes, std::string& error);
};

/// OpenVDB's functions (vdb.cpp).
const VdbBackend& openvdb_volume_io();

/// The table in use. Thread-safe.
const VdbBackend& vdb_backend();

}  // namespace texgraph
