// texgraph mip INPUT -o OUTPUT --filter lanczos3 --wrap repeat: the mip pyramid of any image.

#include <chrono>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "image/image_io.hpp"
#include "mip/mip_io.hpp"
#include "mip/mip_pyramid.hpp"

namespace texgraph::cli {

namespace {

struct MipArgs {
    std::string input;
    std::string output;
    std::string filter = "box";
    std::string wrap = "repeat";
    std::string colorspace = "auto";
    std::string bit_depth;
    std::string dds_format;
    bool normal_map = false;
    bool level_files = false;
    int tile_size = 64;
    std::string compression = "zip";
    std::string max_memory;
    int threads = 0;
    bool quiet = false;
};

int run_mip(const MipArgs& a) {
    std::optional<MipFilter> filter;
    std::optional<WrapMode> wrap;
    std::optional<BitDepth> depth;
    std::optional<DdsFormat> dds;
    if (!parse_mip_filter_flag("--filter", a.filter, filter) || !parse_wrap_flag(a.wrap, wrap) ||
        !parse_bit_depth_flag(a.bit_depth, depth) || !parse_dds_format_flag(a.dds_format, dds))
        return kExitBadInput;
    const auto limit = parse_max_memory(a.max_memory);
    if (!limit) return kExitBadInput;
    if (!filter) filter = MipFilter::Box;
    if (!wrap) wrap = WrapMode::Repeat;
    if (a.colorspace != "auto" && a.colorspace != "srgb" && a.colorspace != "linear") {
        print_error("--colorspace: expected auto, srgb or linear, got '" + a.colorspace + "'");
        return kExitBadInput;
    }
    const bool to_dds = is_dds_path(a.output);
    const auto format = format_for_path(a.output);
    if (!to_dds && !format) {
        print_error(a.output +
                    ": unsupported output format (use .exr, .tif, .dds, .png, .jpg, .tga or .hdr)");
        return kExitBadInput;
    }
    if (dds && !to_dds) {
        print_error("--dds-format: the output " + a.output + " is not a .dds file");
        return kExitBadInput;
    }
    if (same_path(a.input, a.output)) {
        print_error(a.output + ": refusing to overwrite the input image");
        return kExitBadInput;
    }

    std::string error;
    const auto info = read_image_info(a.input, error);
    if (!info) {
        print_error(error);
        return kExitBadInput;
    }
    if (dds && dds_single_channel(*dds) && info->channels != 1) {
        print_error(a.output + ": --dds-format " + dds_format_name(*dds) + " holds one channel, and " +
                    a.input + " has " + std::to_string(info->channels));
        return kExitBadInput;
    }
    const size_t pyramid_bytes =
        MipPyramid::total_floats(info->width, info->height, 1, info->channels) * sizeof(float);
    // The pyramid, and an encoded copy of its largest level while it is written.
    const size_t bytes = pyramid_bytes + Image::bytes_for(info->width, info->height, info->channels);
    if (bytes > *limit) {
        print_error(a.input + ": a " + std::to_string(info->width) + "x" + std::to_string(info->height) +
                    " image's pyramid needs about " + std::to_string(bytes >> 20) + " MiB, " +
                    memory_limit_text(*limit));
        return kExitBadInput;
    }
    const bool srgb = a.colorspace == "auto" ? info->srgb : a.colorspace == "srgb";
    const auto t0 = std::chrono::steady_clock::now();
    // The image is read straight into the pyramid's base level.
    MipPyramid pyramid(info->width, info->height, 1, info->channels);
    if (!read_image_into(a.input, pyramid.data(0), pyramid.level(0).size, error, srgb)) {
        print_error(error);
        return kExitBadInput;
    }

    MipOptions mo;
    mo.filter = *filter;
    mo.wrap = *wrap;
    mo.alpha_channel = info->alpha_channel;
    // Each file's convention (docs/mipmaps.md#alpha): an EXR's colour is filtered as stored,
    // associated; a PNG's or Targa's is premultiplied for filtering and divided again after.
    mo.alpha_associated = info->associated_alpha;
    mo.normal_map = a.normal_map;
    mo.threads = a.threads;
    fill_mip_levels(pyramid, mo);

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
        if (!format->supports(wo.file.depth)) {
            print_error(a.output + ": " + format->name + " cannot store --bit-depth " +
                        bit_depth_name(wo.file.depth));
            return kExitBadInput;
        }
    }
    // An EXR is written with associated alpha, every other format with straight colour.
    const bool out_associated = !to_dds && format->name == "OpenEXR";
    if (info->alpha_channel >= 0 && out_associated != info->associated_alpha)
        set_alpha_association(pyramid, info->alpha_channel, out_associated);
    wo.file.unassociated_alpha = info->alpha_channel >= 0 && !out_associated;
    WriteTransaction files;
    std::vector<std::string> written;
    if (!write_mip_pyramid(files, pyramid, a.output, wo, written, error) || !files.commit(error)) {
        print_error(error);
        return kExitFailure;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!a.quiet) {
        std::cout << "wrote " << (written.size() == 1 ? written[0] : written[0] + " ... " + written.back())
                  << " (" << info->width << "x" << info->height << ", " << pyramid.levels() << " levels, "
                  << mip_filter_name(*filter) << ", " << wrap_mode_name(*wrap) << ")\n"
                  << "made in " << seconds << " s\n";
    }
    return kExitOk;
}

}  // namespace

Run add_mip_command(CLI::App& app) {
    auto args = std::make_shared<MipArgs>();
    auto* cmd = app.add_subcommand("mip", "Make the mip pyramid of an image");
    cmd->add_option("input", args->input, "Input image (any format OpenImageIO reads)")->required();
    cmd->add_option("-o,--output-path", args->output,
                    "Output: .exr or .tif (one tiled mipmapped file), .dds (DDS with its mip chain), or "
                    ".png/.jpg/.tga/.hdr (one file per level: name.mip0.png, name.mip1.png, ...)")
        ->required();
    cmd->add_option("--filter", args->filter, "box, triangle, kaiser or lanczos3 (default box)");
    cmd->add_option("--wrap", args->wrap, "Border rule: repeat, clamp or mirror (default repeat)");
    cmd->add_option("--colorspace", args->colorspace,
                    "How to read the input: auto (from the file), srgb or linear (default auto)");
    cmd->add_option("--bit-depth", args->bit_depth, "8, 16, half or float (default: the input's)");
    cmd->add_option(
        "--dds-format", args->dds_format,
        "rgba8, rgba8_srgb, rgba16f, r16, bc1, bc1_srgb, bc3, bc3_srgb, bc4 or bc5 (default: from the data, "
        "uncompressed)");
    cmd->add_flag("--normal-map", args->normal_map, "The image is a normal map: renormalise each level");
    cmd->add_flag("--level-files", args->level_files, "One file per level, also for .exr and .tif");
    cmd->add_option("--tile-size", args->tile_size, "Tile side of mipmapped files (default 64)")
        ->check(CLI::Range(8, 4096));
    cmd->add_option("--compression", args->compression,
                    "EXR/TIFF compression as OpenImageIO names it: zip (default), zip:1 (faster), piz, rle, "
                    "none, ...");
    cmd->add_option("--threads", args->threads, "Worker threads (default: all cores)")
        ->check(CLI::Range(0, 1024));
    cmd->add_option("--max-memory", args->max_memory,
                    "Refuse inputs whose pyramid needs more memory than this: 512M, 4G, ... (default: half "
                    "of this machine's memory)");
    cmd->add_flag("-q,--quiet", args->quiet, "No summary");
    return [args] { return run_mip(*args); };
}

}  // namespace texgraph::cli
