// texgraph bake GRAPH.json --size 1024 -o marble.png: evaluate a graph into image files
// (a 3D --size WxHxD bakes a volume instead: bake_volume.cpp).

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>

#include "bake/bake.hpp"
#include "bake_volume.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "image/image_io.hpp"
#include "mip/mip_io.hpp"
#include "mip/mip_pyramid.hpp"

namespace texgraph::cli {

namespace {

namespace fs = std::filesystem;

constexpr int kMaxSide = 65536;

struct BakeArgs {
    std::string graph;
    std::string size = "512";
    std::string output_path;
    std::string bit_depth;
    std::vector<std::string> outputs;
    std::vector<std::string> sets;  // --set NAME=VALUE
    int threads = 0;
    int tile_size = 64;
    bool quiet = false;
    // Mip pyramids
    bool mips = false;
    std::string mip_filter = "box";
    std::string mip_mode = "filter";
    std::string wrap;  // default: repeat for tileable graphs, clamp otherwise
    std::string dds_format;
    bool level_files = false;
    std::string max_memory;  // --max-memory, "" for the default
    VolumeFlags volume;      // 3D bakes only
};

bool parse_size(const std::string& s, int& w, int& h) {
    auto parse_int = [](const std::string& t, int& v) {
        if (t.empty() || t.size() > 6 || t.find_first_not_of("0123456789") != std::string::npos) return false;
        v = std::stoi(t);
        return v >= 1 && v <= kMaxSide;
    };
    const size_t x = s.find('x');
    if (x == std::string::npos) {
        if (!parse_int(s, w)) return false;
        h = w;
        return true;
    }
    return parse_int(s.substr(0, x), w) && parse_int(s.substr(x + 1), h);
}

int run_bake(const BakeArgs& a) {
    const auto overrides = parse_set_flags(a.sets);
    if (!overrides) return kExitBadInput;
    if (is_volume_size(a.size) && a.level_files) {
        print_error("--level-files: a 3D bake's mip levels go into one DDS volume texture");
        return kExitBadInput;
    }
    if (is_volume_size(a.size))
        return run_volume_bake({a.graph, a.size, a.output_path, a.bit_depth, a.outputs, a.threads, a.quiet,
                                a.volume, a.mips, a.mip_filter, a.mip_mode, a.wrap, a.dds_format,
                                a.max_memory, *overrides});
    int w = 0, h = 0;
    if (!parse_size(a.size, w, h)) {
        print_error("--size: expected W, WxH or WxHxD with sides in [1, " + std::to_string(kMaxSide) +
                    "] (e.g. 1024, 2048x1024 or 128x128x128), got '" + a.size + "'");
        return kExitBadInput;
    }
    if (const std::string flag = a.volume.first_given(); !flag.empty()) {
        print_error(flag + ": only 3D bakes take it (give --size WxHxD, e.g. 128x128x128)");
        return kExitBadInput;
    }
    if (fs::path(a.output_path).extension() == ".vdb") {
        print_error(a.output_path + ": a .vdb volume needs a 3D --size WxHxD (e.g. --size 128x128x128)");
        return kExitBadInput;
    }
    const auto program = load_graph(a.graph, true, *overrides);
    if (!program) return kExitBadInput;

    const auto chosen =
        select_outputs(*program, a.outputs, a.output_path, false, a.quiet, "out/{output}.png");
    if (!chosen) return kExitBadInput;
    const std::vector<const ProgramOutput*>& selected = *chosen;
    std::optional<BitDepth> depth;
    std::optional<MipFilter> mip_filter;
    std::optional<WrapMode> wrap;
    std::optional<DdsFormat> dds_format;
    if (!parse_bit_depth_flag(a.bit_depth, depth) ||
        !parse_mip_filter_flag("--mip-filter", a.mip_filter, mip_filter) || !parse_wrap_flag(a.wrap, wrap) ||
        !parse_dds_format_flag(a.dds_format, dds_format))
        return kExitBadInput;
    if (a.mip_mode != "filter" && a.mip_mode != "rebake") {
        print_error("--mip-mode: expected filter or rebake, got '" + a.mip_mode + "'");
        return kExitBadInput;
    }
    if (!wrap) wrap = program->tileable() ? WrapMode::Repeat : WrapMode::Clamp;
    if (!mip_filter) mip_filter = MipFilter::Box;
    const bool explicit_mips =
        a.mip_mode != "filter" || a.mip_filter != "box" || !a.wrap.empty() || a.level_files;
    if (explicit_mips && !a.mips) {
        print_error("--mip-filter, --mip-mode, --wrap and --level-files apply to mip pyramids: add --mips");
        return kExitBadInput;
    }

    struct Job {
        const ProgramOutput* output;
        std::string path;
        WriteOptions write;
        bool dds = false;
    };
    std::vector<Job> jobs;
    std::set<std::string> paths;
    size_t bytes = 0;
    for (const auto* o : selected) {
        Job j{o, replace_all(a.output_path, "{output}", o->name), {}};
        const bool srgb = o->color_space == ColorSpace::Srgb;
        j.write.srgb = srgb;
        j.dds = is_dds_path(j.path);
        if (j.dds) {
            j.write.depth = depth.value_or(srgb ? BitDepth::U8 : BitDepth::U16);
            const DdsFormat f =
                dds_format.value_or(default_dds_format(channel_count(o->type), srgb, j.write.depth));
            if (f == DdsFormat::R16 && channel_count(o->type) != 1) {
                print_error(j.path + ": --dds-format r16 holds one channel, and output '" + o->name +
                            "' is a colour");
                return kExitBadInput;
            }
        } else {
            const auto format = format_for_path(j.path);
            if (!format) {
                print_error(j.path +
                            ": unsupported image format (use .png, .tif, .exr, .jpg, .tga, .hdr or .dds)");
                return kExitBadInput;
            }
            j.write.depth = depth.value_or(format->default_depth(srgb));
            if (!format->supports(j.write.depth)) {
                print_error(j.path + ": " + format->name + " cannot store --bit-depth " +
                            bit_depth_name(j.write.depth));
                return kExitBadInput;
            }
        }
        if (!paths.insert(fs::absolute(j.path).lexically_normal().string()).second) {
            print_error(j.path + ": two outputs would write the same file");
            return kExitBadInput;
        }
        if (!check_not_an_input(j.path, a.graph, *program)) return kExitBadInput;
        j.write.metadata["texgraph:graph"] = fs::path(a.graph).filename().string();
        j.write.metadata["texgraph:output"] = o->name;
        bytes += Image::bytes_for(w, h, channel_count(o->type)) * 2;  // float image + encoded copy
        if (a.mips) bytes += MipPyramid::total_floats(w, h, 1, channel_count(o->type)) * sizeof(float);
        jobs.push_back(std::move(j));
    }
    const auto limit = parse_max_memory(a.max_memory);
    if (!limit) return kExitBadInput;
    if (bytes > *limit) {
        print_error("a " + std::to_string(w) + "x" + std::to_string(h) + " bake of " +
                    std::to_string(jobs.size()) + " output(s) needs about " + std::to_string(bytes >> 20) +
                    " MiB, " + memory_limit_text(*limit));
        return kExitBadInput;
    }

    BakeOptions opts;
    opts.width = w;
    opts.height = h;
    opts.threads = a.threads;
    opts.tile_size = a.tile_size;
    for (const auto* o : selected) opts.outputs.push_back(o->name);
    ProgressBar bar(!a.quiet && isatty(STDERR_FILENO));
    opts.progress = [&bar](size_t done, size_t total) { bar.update(done, total); };
    const auto t0 = std::chrono::steady_clock::now();
    const bool rebake = a.mips && a.mip_mode == "rebake";
    std::vector<BakedImage> images;
    std::vector<BakedPyramid> pyramids;
    if (rebake)
        pyramids = bake_2d_pyramids(*program, opts);
    else
        images = bake_2d(*program, opts);
    // A value that is not finite would go into the files as garbage (or be clamped
    // silently): report the pixel and the node that made it, and write nothing.
    if (!rebake) {
        if (const auto bad = find_non_finite(*program, images)) {
            const char* what = bad->nan ? "NaN" : "infinity";
            const std::string where = " at pixel (" + std::to_string(bad->x) + ", " + std::to_string(bad->y) +
                                      ") of output '" + bad->output->name + "'; nothing was written";
            if (bad->node >= 0) {
                const ProgramNode& n = program->nodes()[static_cast<size_t>(bad->node)];
                // Located like the compiler's diagnostics: file:line:column: error: node ...
                std::cerr << (n.file.empty() ? a.graph : n.file) << ":" << n.loc.line << ":" << n.loc.column
                          << ": error: node '" << n.id << "' (" << n.type->name << "): makes " << what
                          << " from finite inputs" << where << "\n";
            } else {
                print_error(a.graph + ": output '" + bad->output->name + "' is a constant " + what + where);
            }
            return kExitBadInput;
        }
    }
    if (a.mips && !rebake) {
        for (const auto& b : images) {
            MipOptions mo;
            mo.filter = *mip_filter;
            mo.wrap = *wrap;
            mo.threads = a.threads;
            mo.normal_map = b.output->name == "normal" && b.image.channels() == 3;
            pyramids.push_back({b.output, build_mip_pyramid(b.image, mo)});
        }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // Every file is written under a temporary name first; all are renamed into place only
    // when all were written, so a failure leaves no new file and every old one intact.
    WriteTransaction files;
    std::vector<std::string> summary;
    for (const Job& j : jobs) {
        if (!create_parent_folder(j.path)) return kExitFailure;
        std::string error;
        const int nc = channel_count(j.output->type);
        const bool integer = j.write.depth == BitDepth::U8 || j.write.depth == BitDepth::U16;
        std::string what = std::to_string(w) + "x" + std::to_string(h) + ", " + std::to_string(nc) +
                           (nc == 1 ? " channel, " : " channels, ");
        if (j.dds) {
            const DdsFormat f = dds_format.value_or(default_dds_format(nc, j.write.srgb, j.write.depth));
            what += std::string("DDS ") + dds_format_name(f);
        } else {
            what += std::string(bit_depth_name(j.write.depth)) + (integer ? "-bit " : " ") +
                    (j.write.srgb && integer ? "sRGB" : "linear");
        }
        if (a.mips) {
            // The pyramid of this job's output (the bakes keep the graph's order).
            const auto it = std::find_if(pyramids.begin(), pyramids.end(),
                                         [&](const BakedPyramid& p) { return p.output == j.output; });
            MipWriteOptions mw;
            mw.file = j.write;
            mw.file.metadata["texgraph:mip_mode"] = a.mip_mode;
            if (!rebake) mw.file.metadata["texgraph:mip_filter"] = mip_filter_name(*mip_filter);
            mw.wrap = *wrap;
            mw.dds = dds_format;
            mw.level_files = a.level_files;
            std::vector<std::string> written;
            if (!write_mip_pyramid(files, it->pyramid, j.path, mw, written, error)) {
                print_error(error);
                return kExitFailure;
            }
            what += ", " + std::to_string(it->pyramid.levels()) + " mip levels";
            summary.push_back("wrote " +
                              (written.size() == 1 ? written[0] : written[0] + " ... " + written.back()) +
                              " (" + what + ")");
            continue;
        }
        const auto it = std::find_if(images.begin(), images.end(),
                                     [&](const BakedImage& b) { return b.output == j.output; });
        bool ok;
        if (j.dds) {
            // One level: a DDS without mips.
            MipPyramid single(w, h, 1, nc, 1);
            MipWriteOptions mw;
            mw.file = j.write;
            mw.dds = dds_format;
            std::vector<std::string> written;
            std::copy_n(it->image.data(), it->image.size(), single.data(0));
            ok = write_mip_pyramid(files, single, j.path, mw, written, error);
        } else {
            ok = files.write(it->image, j.path, j.write, error);
        }
        if (!ok) {
            print_error(error);
            return kExitFailure;
        }
        summary.push_back("wrote " + j.path + " (" + what + ")");
    }
    return commit_and_report(files, summary, seconds, a.quiet);
}

}  // namespace

Run add_bake_command(CLI::App& app) {
    auto args = std::make_shared<BakeArgs>();
    auto* cmd = app.add_subcommand("bake", "Bake a graph's outputs into image files");
    cmd->add_option("graph", args->graph, "Graph file (JSON)")->required();
    cmd->add_option("--size", args->size, "Image size W or WxH (default 512), or volume size WxHxD");
    cmd->add_option("-o,--output-path", args->output_path,
                    "Output file; {output} is replaced by each output's name. The extension picks the "
                    "format (.png, .tif, .exr, .jpg, .tga, .hdr, .dds; .vdb for volumes)")
        ->required();
    cmd->add_option("--bit-depth", args->bit_depth,
                    "8, 16, half or float (default: 8 for srgb outputs; 16 for linear outputs in PNG/TIFF, "
                    "half in EXR)");
    cmd->add_option("--output", args->outputs, "Bake only this output (repeatable: --output a --output b)")
        ->allow_extra_args(false);
    cmd->add_option("--set", args->sets, kSetFlagHelp)->allow_extra_args(false);
    cmd->add_option("--threads", args->threads, "Worker threads (default: all cores)")
        ->check(CLI::Range(0, 1024));
    cmd->add_option("--tile-size", args->tile_size, "Tile side in pixels (results do not depend on it)")
        ->check(CLI::Range(1, 4096));
    cmd->add_flag("-q,--quiet", args->quiet, "No progress bar and no summary");
    cmd->add_option("--max-memory", args->max_memory,
                    "Refuse bakes that need more memory than this: 512M, 4G, ... (default: half of this "
                    "machine's memory)");
    cmd->add_flag("--mips", args->mips,
                  "Write each output's mip pyramid: one tiled mipmapped file for .exr/.tif, the full "
                  "chain for .dds, one file per level (name.mip0.png, ...) otherwise");
    cmd->add_option("--mip-filter", args->mip_filter, "box, triangle, kaiser or lanczos3 (default box)");
    cmd->add_option("--mip-mode", args->mip_mode,
                    "filter (filter each level from the one above) or rebake (evaluate the graph at each "
                    "level's size with the octaves it can carry) (default filter)");
    cmd->add_option("--wrap", args->wrap,
                    "Mip border rule: repeat, clamp or mirror (default repeat for tileable graphs, clamp "
                    "otherwise)");
    cmd->add_option("--dds-format", args->dds_format,
                    "For .dds outputs: rgba8, rgba8_srgb, rgba16f or r16 (default: from the output's "
                    "channels, colour space and bit depth)");
    cmd->add_flag("--level-files", args->level_files, "With --mips: one file per level, also for .exr/.tif");
    auto& vol = args->volume;
    cmd->add_option("--bounds", vol.bounds,
                    "3D bakes: the box x0,y0,z0,x1,y1,z1 to bake (default 0,0,0,1,1,1)");
    cmd->add_option(
        "--volume-format", vol.format,
        "3D bakes: vdb (OpenVDB grids), atlas (slices tiled in one image, with a .json sidecar) or "
        "stack (one image per slice, NAME.z0000.EXT); default: vdb for .vdb, else atlas");
    cmd->add_option("--vdb-tolerance", vol.tolerance,
                    "VDB: voxels within this of 0 become inactive background (default 0)");
    cmd->add_option("--vdb-compression", vol.compression, "VDB: none, zip or blosc (default blosc)");
    cmd->add_flag("--vdb-half", vol.half, "VDB: store floats as 16-bit halves");
    cmd->add_option("--slab-depth", vol.slab_depth,
                    "3D bakes: z slices baked at a time (default: about 64 MiB of voxels; results do not "
                    "depend on it)")
        ->check(CLI::Range(1, 65536));
    return [args] { return run_bake(*args); };
}

}  // namespace texgraph::cli
