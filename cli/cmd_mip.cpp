// texgraph mip INPUT -o OUTPUT --filter lanczos3 --wrap repeat: the mip pyramid of any image
// (lib/bake/mip_job.hpp makes it; the command parses, prints and exits).

#include <iostream>
#include <memory>

#include "bake/mip_job.hpp"
#include "commands.hpp"
#include "common.hpp"

namespace texgraph::cli {

namespace {

struct MipArgs : MipSettings {
    bool quiet = false;
};

int run_mip(const MipArgs& a) {
    PrintingLog log(a.quiet);
    const JobResult result = mip_job(a, log);
    if (result.status == JobStatus::Ok && !a.quiet) {
        for (const auto& line : result.summary) std::cout << line << "\n";
        std::cout << "made in " << result.seconds << " s\n";
    }
    return static_cast<int>(result.status);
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
    cmd->add_option("--wrap", args->wrap,
                    "Border rule: repeat, clamp or mirror (default repeat; clamp for --cube faces)");
    cmd->add_option("--colorspace", args->colorspace,
                    "How to read the input: auto (from the file), srgb or linear (default auto)");
    cmd->add_option("--bit-depth", args->bit_depth, "8, 16, half or float (default: the input's)");
    cmd->add_option("--dds-format", args->dds_format,
                    "rgba8, rgba8_srgb, rgba16f, r16, bc1, bc1_srgb, bc3, bc3_srgb, bc4, bc5, bc7 or "
                    "bc7_srgb (default: from "
                    "the data, "
                    "uncompressed)");
    cmd->add_flag("--normal-map", args->normal_map, "The image is a normal map: renormalise each level");
    cmd->add_flag("--level-files", args->level_files, "One file per level, also for .exr and .tif");
    cmd->add_flag("--cube", args->cube,
                  "INPUT names six square faces with {face} (px nx py ny pz nz, as preview --env-cube): "
                  "write them as one DDS cube map, each face with its chain");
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
