// vdb.hpp's promises on top of vdb_backend() (vdb_backend.hpp): OpenVDB itself is in vdb.cpp,
// linked in or loaded as the texgraph command's module.

#include <utility>

#include "image/image_io.hpp"
#include "volume/vdb.hpp"
#include "volume/vdb_backend.hpp"

namespace texgraph {

const char* vdb_compression_name(VdbCompression c) {
    switch (c) {
        case VdbCompression::None:
            return "none";
        case VdbCompression::Zip:
            return "zip";
        case VdbCompression::Blosc:
            return "blosc";
    }
    return "?";
}

std::optional<VdbCompression> parse_vdb_compression(const std::string& s) {
    if (s == "none") return VdbCompression::None;
    if (s == "zip") return VdbCompression::Zip;
    if (s == "blosc") return VdbCompression::Blosc;
    return std::nullopt;
}

VdbWriter::VdbWriter(std::vector<VdbGridSpec> grids, VdbWriteOptions options)
    : m_impl(vdb_backend().create_writer(std::move(grids), std::move(options))) {}

VdbWriter::~VdbWriter() { vdb_backend().destroy_writer(m_impl); }

void VdbWriter::add_slab(size_t grid, const Volume& slab, int z0) {
    vdb_backend().add_slab(*m_impl, grid, slab, z0);
}

bool VdbWriter::write(OutputFile& file, const std::string& display_path, std::string& error) {
    return vdb_backend().write(*m_impl, file, display_path, error);
}

bool VdbWriter::write(const std::string& path, const std::string& display_path, std::string& error) {
    WriteTransaction files;
    std::string why;
    const auto into = [&](OutputFile& file, std::string& err) { return write(file, display_path, err); };
    if (files.write_with(path, into, why) && files.commit(why)) return true;
    // Errors of the transaction name `path`; the caller shows `display_path`.
    error = why.rfind(display_path, 0) == 0 ? why : display_path + ": cannot write the VDB file: " + why;
    return false;
}

std::vector<VdbGridStats> VdbWriter::stats() const { return vdb_backend().stats(*m_impl); }

std::optional<SampledVolume> read_vdb(const std::string& path, const std::string& grid, size_t max_bytes,
                                      std::string& error) {
    return vdb_backend().read_vdb(path, grid, max_bytes, error);
}

}  // namespace texgraph
