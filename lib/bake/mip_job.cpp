#include "bake/mip_job.hpp"

#include <chrono>
#include <filesystem>
#include <vector>

#include "bake/bake_checks.hpp"
#include "bake/volume_job.hpp"
#include "image/image_io.hpp"
#include "mip/dds.hpp"
#include "mip/mip_io.hpp"
#include "mip/mip_pyramid.hpp"

namespace texgraph {

namespace fs = std::filesystem;

JobResult mip_job(const MipSettings& a, JobLog& log) {
    std::optional<MipFilter> filter;
    std::optional<WrapMode> wrap;
    std::optional<BitDepth> depth;
    std::optional<DdsFormat> dds;
    std::string error;
    if (!parse_mip_filter_setting("--filter", a.filter, filter, error) ||
        !parse_wrap_setting(a.wrap, wrap, error) || !parse_bit_depth_setting(a.bit_depth, depth, error) ||
        !parse_dds_format_setting(a.dds_format, dds, error))
        return refused(log, error);
    const auto limit = parse_memory_limit(a.max_memory, error);
    if (!limit) return refused(log, error);
    if (!filter) filter = MipFilter::Box;
    // A cube map's faces are filtered each on its own, clamped at their edges.
    if (!wrap) wrap = a.cube ? WrapMode::Clamp : WrapMode::Repeat;
    if (a.colorspace != "auto" && a.colorspace != "srgb" && a.colorspace != "linear")
        return refused(log, "--colorspace: expected auto, srgb or linear, got '" + a.colorspace + "'");
    const bool to_dds = is_gpu_texture_path(a.output);
    const auto format = format_for_path(a.output);
    if (!to_dds && !format)
        return refused(
            log,
            a.output + ": unsupported output format (use .exr, .tif, .dds, .ktx2, .png, .jpg, .tga or .hdr)");
    if (dds && !to_dds)
        return refused(log, "--dds-format: the output " + a.output + " is not a .dds or .ktx2 file");
    // --cube: INPUT names the six faces with {face}.
    std::vector<std::string> inputs{a.input};
    if (a.cube) {
        const size_t at = a.input.find("{face}");
        if (at == std::string::npos)
            return refused(log,
                           "--cube: the input must contain {face} (replaced by px nx py ny pz nz), got '" +
                               a.input + "'");
        if (fs::path(a.output).extension() != ".dds")
            return refused(log, "--cube: " + a.output + " is not a .dds file (cube maps are written as DDS)");
        if (a.level_files) return refused(log, "--cube: a cube map's levels go into one DDS file");
        inputs.clear();
        for (const char* face : {"px", "nx", "py", "ny", "pz", "nz"})
            inputs.push_back(std::string(a.input).replace(at, 6, face));
    }
    for (const auto& input : inputs)
        if (same_path(input, a.output))
            return refused(log, a.output + ": refusing to overwrite the input image");

    std::optional<ImageFileInfo> info;
    for (const auto& input : inputs) {
        auto face = read_image_info(input, error);
        if (!face) return refused(log, error);
        if (a.cube && face->width != face->height)
            return refused(log, input + ": a cube map's faces are square, this one is " +
                                    std::to_string(face->width) + "x" + std::to_string(face->height));
        if (info && (face->width != info->width || face->height != info->height ||
                     face->channels != info->channels || face->srgb != info->srgb))
            return refused(log, input +
                                    ": a cube map's faces have one size, channel count and colour space; " +
                                    inputs[0] + " is " + std::to_string(info->width) + "x" +
                                    std::to_string(info->height) + " with " + std::to_string(info->channels) +
                                    " channels, this one " + std::to_string(face->width) + "x" +
                                    std::to_string(face->height) + " with " + std::to_string(face->channels));
        if (!info) info = std::move(face);
    }
    if (dds && dds_single_channel(*dds) && info->channels != 1)
        return refused(log, a.output + ": --dds-format " + dds_format_name(*dds) +
                                " holds one channel, and " + a.input + " has " +
                                std::to_string(info->channels));
    const size_t pyramid_bytes =
        MipPyramid::total_floats(info->width, info->height, 1, info->channels) * sizeof(float);
    // The pyramids, and an encoded copy of a largest level while it is written (of all six
    // faces' levels for a cube map, whose file is encoded whole).
    const size_t bytes = inputs.size() * pyramid_bytes +
                         (a.cube ? inputs.size() * pyramid_bytes / 4
                                 : Image::bytes_for(info->width, info->height, info->channels));
    if (bytes > *limit)
        return refused(log, a.input + ": a " + std::to_string(info->width) + "x" +
                                std::to_string(info->height) + (a.cube ? " cube map" : " image") +
                                "'s pyramid needs about " + std::to_string(bytes >> 20) + " MiB, " +
                                memory_limit_text(*limit));
    const bool srgb = a.colorspace == "auto" ? info->srgb : a.colorspace == "srgb";
    const auto t0 = std::chrono::steady_clock::now();

    MipOptions mo;
    mo.filter = *filter;
    mo.wrap = *wrap;
    mo.alpha_channel = info->alpha_channel;
    // Each file's convention (docs/mipmaps.md#alpha): an EXR's colour is filtered as stored,
    // associated; a PNG's or Targa's is premultiplied for filtering and divided again after.
    mo.alpha_associated = info->associated_alpha;
    mo.normal_map = a.normal_map;
    mo.threads = a.threads;
    std::vector<MipPyramid> pyramids;
    for (const auto& input : inputs) {
        // The image is read straight into the pyramid's base level.
        MipPyramid& pyramid = pyramids.emplace_back(info->width, info->height, 1, info->channels);
        if (!read_image_into(input, pyramid.data(0), pyramid.level(0).size, error, srgb))
            return refused(log, error);
        fill_mip_levels(pyramid, mo);
    }
    MipPyramid& pyramid = pyramids[0];

    MipWriteOptions wo;
    wo.wrap = *wrap;
    wo.dds = dds;
    wo.level_files = a.level_files;
    wo.file.srgb = srgb;
    wo.file.tile = a.tile_size;
    wo.file.compression = a.compression;
    wo.file.metadata["texgraph:mip_filter"] = mip_filter_name(*filter);
    if (to_dds) {
        wo.file.depth = depth.value_or(info->depth);
    } else {
        wo.file.depth =
            depth.value_or(format->supports(info->depth) ? info->depth : format->default_depth(srgb));
        if (!format->supports(wo.file.depth))
            return refused(log, a.output + ": " + format->name + " cannot store --bit-depth " +
                                    bit_depth_name(wo.file.depth));
    }
    // An EXR is written with associated alpha, every other format with straight colour.
    const bool out_associated = !to_dds && format->name == "OpenEXR";
    if (info->alpha_channel >= 0 && out_associated != info->associated_alpha)
        set_alpha_association(pyramid, info->alpha_channel, out_associated);
    wo.file.unassociated_alpha = info->alpha_channel >= 0 && !out_associated;
    WriteTransaction files;
    std::vector<std::string> written;
    if (a.cube) {
        const DdsFormat f = dds.value_or(default_dds_format(info->channels, srgb, wo.file.depth));
        const std::vector<uint8_t> cube = encode_dds_cube(pyramids, f);
        if (!files.write_bytes(cube.data(), cube.size(), a.output, error) || !files.commit(error))
            return refused(log, error, JobStatus::Failure);
        written.push_back(a.output);
    } else if (!write_mip_pyramid(files, pyramid, a.output, wo, written, error) || !files.commit(error)) {
        return refused(log, error, JobStatus::Failure);
    }
    JobResult result;
    result.status = JobStatus::Ok;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    result.summary.push_back(
        "wrote " + (written.size() == 1 ? written[0] : written[0] + " ... " + written.back()) + " (" +
        (a.cube ? "a cube map of six " : "") + std::to_string(info->width) + "x" +
        std::to_string(info->height) + (a.cube ? " faces, " : ", ") + std::to_string(pyramid.levels()) +
        " levels, " + mip_filter_name(*filter) + ", " + wrap_mode_name(*wrap) + ")");
    return result;
}

}  // namespace texgraph
