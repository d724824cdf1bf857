#include "volume/volume_file.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "volume/atlas.hpp"
#include "volume/vdb.hpp"

namespace texgraph {

std::optional<SampledVolume> read_volume_file(const std::string& path, const std::string& grid,
                                              size_t max_bytes, std::string& error) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext == ".vdb") return read_vdb(path, grid, max_bytes, error);
    if (!grid.empty()) {
        error = path + ": only .vdb files have named grids";
        return std::nullopt;
    }
    return read_atlas(path, max_bytes, error);
}

}  // namespace texgraph
