// Fuzz targets for the files the volume node reads. Built twice, selected by
// TEXGRAPH_FUZZ_VOLUME_KIND:
// - atlas_sidecar: the input is the JSON sidecar of a fixed 4x4-tile slice atlas (written
//   once, at start-up), read back with read_atlas: layouts, bounds and colour spaces that
//   disagree with the image must be refused with a message;
// - volume_vdb: the input is a whole .vdb file, read back with read_volume_file.
// Any crash, sanitizer report, leak, uncaught exception or allocation beyond the limit is a bug.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "image/image.hpp"
#include "image/image_io.hpp"
#include "volume/atlas.hpp"
#include "volume/volume_file.hpp"
#include "work_dir.hpp"

namespace {

namespace fs = std::filesystem;

const fs::path& work_dir() { return texgraph::fuzz::work_dir("volume"); }

void write_file(const fs::path& path, const uint8_t* data, size_t size) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
}

#if TEXGRAPH_FUZZ_VOLUME_KIND == 1
/// A 16x16 atlas image of 4x4 tiles of 4x4 voxels, written once.
const fs::path& atlas_image() {
    static const fs::path path = [] {
        fs::path p = work_dir() / "atlas.png";
        texgraph::Image img(16, 16, 1);
        for (size_t i = 0; i < img.size(); ++i) img.data()[i] = static_cast<float>(i % 17) / 16.0f;
        texgraph::WriteOptions o;
        std::string error;
        if (!texgraph::write_image(img, p.string(), o, error)) __builtin_trap();
        return p;
    }();
    return path;
}
#endif

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string error;
#if TEXGRAPH_FUZZ_VOLUME_KIND == 1
    const fs::path& image = atlas_image();
    write_file(texgraph::atlas_sidecar_path(image.string()), data, size);
    (void)texgraph::read_atlas(image.string(), size_t{16} << 20, error);
#else
    const fs::path path = work_dir() / "input.vdb";
    write_file(path, data, size);
    (void)texgraph::read_volume_file(path.string(), "", size_t{16} << 20, error);
#endif
    return 0;
}
