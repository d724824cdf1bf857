#include "mip/mip_io.hpp"

#include "mip/ktx2.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <filesystem>
#include <memory>

#include "image/color_space.hpp"
#include "image/output_file.hpp"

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

namespace {

/// The levels of a streamed pyramid: their sizes, and the first level that is made in memory
/// with every level below it (its pyramid fits in a band of level 0 as floats, or it is too
/// short to reduce by rows).
struct StreamPlan {
    std::vector<std::array<int, 2>> sizes;
    int in_memory = 0;
};

StreamPlan plan_stream(int width, int height, int channels, const StreamedMipOptions& o) {
    StreamPlan p;
    for (int w = width, h = height;;) {
        p.sizes.push_back({w, h});
        if (w == 1 && h == 1) break;
        w = std::max(1, w / 2);
        h = std::max(1, h / 2);
    }
    const size_t threshold = Image::bytes_for(width, std::min(o.band, height), channels);
    p.in_memory = static_cast<int>(p.sizes.size()) - 1;
    for (size_t k = 0; k < p.sizes.size(); ++k) {
        const auto [w, h] = p.sizes[k];
        if (MipPyramid::total_floats(w, h, 1, channels) * sizeof(float) <= threshold ||
            !MipRowReducer::can_stream(w, h, o.mip.filter)) {
            p.in_memory = static_cast<int>(k);
            break;
        }
    }
    return p;
}

/// Whether channel c of nc is alpha (the last of 2 or 4), which the sRGB curve never touches.
bool is_alpha_channel(int c, int nc) { return (nc == 2 || nc == 4) && c == nc - 1; }

void srgb_rows(float* p, size_t floats, int nc, bool decode) {
    for (size_t i = 0; i < floats; ++i)
        if (!is_alpha_channel(static_cast<int>(i % static_cast<size_t>(nc)), nc))
            p[i] = decode ? srgb_decode(p[i]) : srgb_encode(p[i]);
}

}  // namespace

size_t streamed_mip_bytes(int width, int height, int channels, const StreamedMipOptions& options) {
    const StreamPlan p = plan_stream(width, height, channels, options);
    // Level 0's band decoded to linear light (sRGB data only).
    size_t bytes = options.srgb ? Image::bytes_for(width, std::min(options.band, height), channels) : 0;
    for (int k = 0; k < p.in_memory; ++k)
        bytes += MipRowReducer::bytes(p.sizes[static_cast<size_t>(k)][0], p.sizes[static_cast<size_t>(k)][1],
                                      channels, options.band, options.mip.filter);
    const auto [w, h] = p.sizes[static_cast<size_t>(p.in_memory)];
    return bytes + MipPyramid::total_floats(w, h, 1, channels) * sizeof(float);
}

uint64_t streamed_mip_disk_bytes(int width, int height, int channels, const StreamedMipOptions& options) {
    const StreamPlan p = plan_stream(width, height, channels, options);
    uint64_t bytes = 0;
    for (int k = 1; k < p.in_memory; ++k)
        bytes += static_cast<uint64_t>(Image::bytes_for(p.sizes[static_cast<size_t>(k)][0],
                                                        p.sizes[static_cast<size_t>(k)][1], channels));
    return bytes;
}

bool write_streamed_mip_pyramid(WriteTransaction& files, const std::string& path, int width, int height,
                                int channels, const MipWriteOptions& options,
                                const StreamedMipOptions& stream, const RowSource& base, std::string& error) {
    if (stream.mip.alpha_channel >= 0) {
        error = path + ": a streamed pyramid filters colour as given (no alpha channel)";
        return false;
    }
    if (!mipmapped_format(path)) {
        error = path + ": only EXR and TIFF files hold a mip pyramid in one file";
        return false;
    }
    const StreamPlan plan = plan_stream(width, height, channels, stream);
    const int m = plan.in_memory;
    const int nc = channels;
    auto row_floats = [&](int k) {
        return static_cast<size_t>(plan.sizes[static_cast<size_t>(k)][0]) * static_cast<size_t>(nc);
    };
    // Levels 1 .. m-1 wait in temporary files beside the output (removed when written, or
    // when this returns); level m and the ones below it are made in memory.
    std::vector<std::unique_ptr<OutputFile>> spill(static_cast<size_t>(m));
    for (int k = 1; k < m; ++k) {
        auto& f = spill[static_cast<size_t>(k)];
        f = std::make_unique<OutputFile>();
        if (!f->create_for(path)) {
            error = path + ": cannot create a temporary file for mip level " + std::to_string(k) + ": " +
                    f->error();
            return false;
        }
    }
    std::vector<std::unique_ptr<MipRowReducer>> reducers(static_cast<size_t>(m));
    for (int k = 0; k < m; ++k)
        reducers[static_cast<size_t>(k)] = std::make_unique<MipRowReducer>(
            plan.sizes[static_cast<size_t>(k)][0], plan.sizes[static_cast<size_t>(k)][1], nc, stream.mip);
    MipPyramid small(plan.sizes[static_cast<size_t>(m)][0], plan.sizes[static_cast<size_t>(m)][1], 1, nc);
    std::string spill_error;
    // Where reducer k's rows go: level k+1's temporary file, or the small pyramid's base.
    auto sink = [&](int k) -> MipRowReducer::Sink {
        return [&, k](int j0, int j1, const float* rows) {
            const size_t n = static_cast<size_t>(j1 - j0) * row_floats(k + 1);
            if (k + 1 == m) {
                std::copy_n(rows, n, small.data(0) + static_cast<size_t>(j0) * row_floats(k + 1));
                return true;
            }
            OutputFile& f = *spill[static_cast<size_t>(k + 1)];
            if (f.write_at(rows, n * sizeof(float),
                           static_cast<uint64_t>(j0) * row_floats(k + 1) * sizeof(float)))
                return true;
            spill_error = path + ": write failed (a temporary file of mip level " + std::to_string(k + 1) +
                          "): " + f.error();
            return false;
        };
    };
    MipOptions fill = stream.mip;
    std::vector<float> linear;
    const LevelRowSource rows = [&](int k, int y0, int y1, float* dst, std::string& e) {
        const int h = plan.sizes[static_cast<size_t>(k)][1];
        const size_t n = static_cast<size_t>(y1 - y0) * row_floats(k);
        const float* lin = dst;  // the level's rows in linear light
        if (k == 0) {
            if (!base(y0, y1, dst, e)) return false;
            if (stream.srgb) {
                linear.assign(dst, dst + n);
                srgb_rows(linear.data(), n, nc, true);
                lin = linear.data();
            }
        } else if (k < m) {
            OutputFile& f = *spill[static_cast<size_t>(k)];
            const long long got =
                f.read_at(dst, n * sizeof(float), static_cast<uint64_t>(y0) * row_floats(k) * sizeof(float));
            if (got != static_cast<long long>(n * sizeof(float))) {
                e = path + ": cannot read back a temporary file of mip level " + std::to_string(k) + ": " +
                    (f.ok() ? std::string("it is short") : f.error());
                return false;
            }
        } else {
            std::copy_n(small.data(k - m) + static_cast<size_t>(y0) * row_floats(k), n, dst);
        }
        if (k < m) {
            MipRowReducer& r = *reducers[static_cast<size_t>(k)];
            if (!r.push(y0, y1, lin, sink(k)) || (y1 == h && !r.finish(sink(k)))) {
                e = spill_error;
                return false;
            }
            if (y1 == h) {
                reducers[static_cast<size_t>(k)].reset();
                if (k >= 1) spill[static_cast<size_t>(k)].reset();  // written: its temporary file goes
                if (k + 1 == m) fill_mip_levels(small, fill);
            }
        } else if (k == 0 && m == 0) {
            std::copy_n(lin, n, small.data(0) + static_cast<size_t>(y0) * row_floats(0));
            if (y1 == h) fill_mip_levels(small, fill);
        }
        if (stream.srgb && k > 0) srgb_rows(dst, n, nc, false);
        return true;
    };
    WriteOptions o = options.file;
    o.srgb = false;  // level 0 as stored; the coarser levels encoded above
    o.wrap = oiio_wrap_name(options.wrap);
    return files.write_mipmapped_rows(path, width, height, nc, stream.band, o, rows, error);
}

}  // namespace texgraph
