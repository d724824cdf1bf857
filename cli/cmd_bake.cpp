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
    int threads = 0;
    int tile_size = 64;
    bool quiet = false;
    VolumeFlags volume;  // 3D bakes only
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
    if (is_volume_size(a.size))
        return run_volume_bake(
            {a.graph, a.size, a.output_path, a.bit_depth, a.outputs, a.threads, a.quiet, a.volume});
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
    const auto program = load_graph(a.graph);
    if (!program) return kExitBadInput;

    std::vector<const ProgramOutput*> selected;
    for (const auto& name : a.outputs) {
        const ProgramOutput* o = program->output(name);
        if (!o) {
            std::string names;
            for (const auto& p : program->outputs()) names += (names.empty() ? "" : ", ") + p.name;
            print_error("--output: the graph has no output '" + name + "' (it has: " + names + ")");
            return kExitBadInput;
        }
        selected.push_back(o);
    }
    const bool placeholder = a.output_path.find("{output}") != std::string::npos;
    if (selected.size() > 1 && !placeholder) {
        print_error("--output names " + std::to_string(selected.size()) +
                    " outputs but -o has no {output} to tell their files apart (e.g. -o out/{output}.png)");
        return kExitBadInput;
    }
    if (selected.empty()) {
        if (placeholder || program->outputs().size() == 1) {
            for (const auto& o : program->outputs()) selected.push_back(&o);
        } else {
            // One file and several outputs: the first output is the graph's main one.
            selected.push_back(&program->outputs().front());
            std::string others;
            for (size_t k = 1; k < program->outputs().size(); ++k)
                others += (others.empty() ? "'" : ", '") + program->outputs()[k].name + "'";
            if (!a.quiet)
                std::cerr << "texgraph: note: baking the first output '" << selected[0]->name
                          << "' only; put {output} in -o "
                          << "(e.g. -o out/{output}.png) to bake " << others << " too\n";
        }
    }
    std::optional<BitDepth> depth;
    if (!a.bit_depth.empty()) {
        depth = parse_bit_depth(a.bit_depth);
        if (!depth) {
            print_error("--bit-depth: expected 8, 16, half or float, got '" + a.bit_depth + "'");
            return kExitBadInput;
        }
    }

    struct Job {
        const ProgramOutput* output;
        std::string path;
        WriteOptions write;
    };
    std::vector<Job> jobs;
    std::set<std::string> paths;
    size_t bytes = 0;
    for (const auto* o : selected) {
        Job j{o, replace_all(a.output_path, "{output}", o->name), {}};
        const auto format = format_for_path(j.path);
        if (!format) {
            print_error(j.path + ": unsupported image format (use .png, .tif, .exr, .jpg, .tga or .hdr)");
            return kExitBadInput;
        }
        const bool srgb = o->color_space == ColorSpace::Srgb;
        j.write.depth = depth.value_or(format->default_depth(srgb));
        j.write.srgb = srgb;
        if (!format->supports(j.write.depth)) {
            print_error(j.path + ": " + format->name + " cannot store --bit-depth " +
                        bit_depth_name(j.write.depth));
            return kExitBadInput;
        }
        if (!paths.insert(fs::absolute(j.path).lexically_normal().string()).second) {
            print_error(j.path + ": two outputs would write the same file");
            return kExitBadInput;
        }
        if (fs::absolute(j.path).lexically_normal() == fs::absolute(a.graph).lexically_normal()) {
            print_error(j.path + ": refusing to overwrite the graph file");
            return kExitBadInput;
        }
        j.write.metadata["texgraph:graph"] = fs::path(a.graph).filename().string();
        j.write.metadata["texgraph:output"] = o->name;
        bytes += Image::bytes_for(w, h, channel_count(o->type)) * 2;  // float image + encoded copy
        jobs.push_back(std::move(j));
    }
    const size_t limit = physical_memory() / 2;
    if (bytes > limit) {
        print_error("a " + std::to_string(w) + "x" + std::to_string(h) + " bake of " +
                    std::to_string(jobs.size()) + " output(s) needs about " + std::to_string(bytes >> 20) +
                    " MiB, more than half of this machine's memory (" + std::to_string(limit >> 20) +
                    " MiB)");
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
    const auto images = bake_2d(*program, opts);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // Every file is written under a temporary name first; all are renamed into place only
    // when all were written, so a failure leaves no new file and every old one intact.
    WriteTransaction files;
    std::vector<std::string> summary;
    for (const Job& j : jobs) {
        // The baked image of this job's output (bake_2d keeps the graph's order).
        const auto it = std::find_if(images.begin(), images.end(),
                                     [&](const BakedImage& b) { return b.output == j.output; });
        const Image& img = it->image;
        const fs::path parent = fs::path(j.path).parent_path();
        std::error_code ec;
        if (!parent.empty()) fs::create_directories(parent, ec);
        if (ec) {
            print_error(parent.string() + ": cannot create the output folder: " + ec.message());
            return kExitFailure;
        }
        std::string error;
        if (!files.write(img, j.path, j.write, error)) {
            print_error(error);
            return kExitFailure;
        }
        const bool integer = j.write.depth == BitDepth::U8 || j.write.depth == BitDepth::U16;
        summary.push_back("wrote " + j.path + " (" + std::to_string(w) + "x" + std::to_string(h) + ", " +
                          std::to_string(img.channels()) +
                          (img.channels() == 1 ? " channel, " : " channels, ") +
                          bit_depth_name(j.write.depth) + (integer ? "-bit " : " ") +
                          (j.write.srgb && integer ? "sRGB" : "linear") + ")");
    }
    std::string error;
    if (!files.commit(error)) {
        print_error(error);
        return kExitFailure;
    }
    if (!a.quiet) {
        for (const auto& line : summary) std::cout << line << "\n";
        std::cout << "baked in " << seconds << " s\n";
    }
    return kExitOk;
}

}  // namespace

Run add_bake_command(CLI::App& app) {
    auto args = std::make_shared<BakeArgs>();
    auto* cmd = app.add_subcommand("bake", "Bake a graph's outputs into image files");
    cmd->add_option("graph", args->graph, "Graph file (JSON)")->required();
    cmd->add_option("--size", args->size, "Image size W or WxH (default 512), or volume size WxHxD");
    cmd->add_option("-o,--output-path", args->output_path,
                    "Output file; {output} is replaced by each output's name. The extension picks the "
                    "format (.png, .tif, .exr, .jpg, .tga, .hdr; .vdb for volumes)")
        ->required();
    cmd->add_option("--bit-depth", args->bit_depth,
                    "8, 16, half or float (default: 8 for srgb outputs; 16 for linear outputs in PNG/TIFF, "
                    "half in EXR)");
    cmd->add_option("--output", args->outputs, "Bake only this output (repeatable: --output a --output b)")
        ->allow_extra_args(false);
    cmd->add_option("--threads", args->threads, "Worker threads (default: all cores)")
        ->check(CLI::Range(0, 1024));
    cmd->add_option("--tile-size", args->tile_size, "Tile side in pixels (results do not depend on it)")
        ->check(CLI::Range(1, 4096));
    cmd->add_flag("-q,--quiet", args->quiet, "No progress bar and no summary");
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
