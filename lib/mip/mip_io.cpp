#include "mip/mip_io.hpp"

#include "mip/ktx2.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace texgraph {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

}  // namespace

bool is_dds_path(const std::string& path) { return lower_extension(path) == ".dds"; }

bool is_ktx2_path(const std::string& path) { return lower_extension(path) == ".ktx2"; }

bool is_gpu_texture_path(const std::string& path) { return is_dds_path(path) || is_ktx2_path(path); }

MipContainer mip_container(const std::string& path, bool level_files) {
    if (is_dds_path(path)) return MipContainer::Dds;
    if (is_ktx2_path(path)) return MipContainer::Ktx2;
    if (!level_files && mipmapped_format(path)) return MipContainer::Mipmapped;
    return MipContainer::LevelFiles;
}

std::string level_file_name(const std::string& path, int level) {
    const fs::path p(path);
    fs::path name = p.stem();
    name += ".mip" + std::to_string(level);
    name += p.extension();
    return (p.parent_path() / name).string();
}

DdsFormat default_dds_format(int channels, bool srgb, BitDepth depth) {
    if (channels == 1 && !srgb) return DdsFormat::R16;
    if (srgb) return DdsFormat::Rgba8Srgb;
    if (depth == BitDepth::Half || depth == BitDepth::Float) return DdsFormat::Rgba16f;
    return DdsFormat::Rgba8;
}

namespace {

const char* oiio_wrap_name(WrapMode w) {
    switch (w) {
        case WrapMode::Repeat:
            return "periodic";
        case WrapMode::Clamp:
            return "clamp";
        case WrapMode::Mirror:
            return "mirror";
    }
    return "black";
}

}  // namespace

bool write_mip_pyramid(WriteTransaction& files, const MipPyramid& pyramid, const std::string& path,
                       const MipWriteOptions& options, std::vector<std::string>& written,
                       std::string& error) {
    const MipContainer container = mip_container(path, options.level_files);
    if (pyramid.is_3d() && container != MipContainer::Dds) {
        error = path + ": a volume's mip pyramid can only be written as DDS (.dds)";
        return false;
    }
    switch (container) {
        case MipContainer::Dds:
        case MipContainer::Ktx2: {
            const DdsFormat f = options.dds.value_or(
                default_dds_format(pyramid.channels(), options.file.srgb, options.file.depth));
            if (dds_single_channel(f) && pyramid.channels() != 1) {
                error = path + ": the DDS format " + dds_format_name(f) +
                        " holds one channel, and this texture has " + std::to_string(pyramid.channels());
                return false;
            }
            const std::vector<uint8_t> bytes =
                container == MipContainer::Dds ? encode_dds(pyramid, f) : encode_ktx2(pyramid, f);
            if (!files.write_bytes(bytes.data(), bytes.size(), path, error)) return false;
            written.push_back(path);
            return true;
        }
        case MipContainer::Mipmapped: {
            std::vector<ImageView> levels;
            for (int k = 0; k < pyramid.levels(); ++k)
                levels.push_back(
                    {pyramid.data(k), pyramid.level(k).width, pyramid.level(k).height, pyramid.channels()});
            WriteOptions o = options.file;
            o.wrap = oiio_wrap_name(options.wrap);
            if (!files.write_mipmapped(levels, path, o, error)) return false;
            written.push_back(path);
            return true;
        }
        case MipContainer::LevelFiles:
            for (int k = 0; k < pyramid.levels(); ++k) {
                const std::string name = level_file_name(path, k);
                const ImageView level{pyramid.data(k), pyramid.level(k).width, pyramid.level(k).height,
                                      pyramid.channels()};
                if (!files.write(level, name, options.file, error)) return false;
                written.push_back(name);
            }
            return true;
    }
    return false;
}

}  // namespace texgraph
