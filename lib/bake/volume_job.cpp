// 3D bake jobs (texgraph bake GRAPH.json --size 128x128x128 -o cloud.vdb): bake_job.hpp.
//
// The volume is baked in slabs of z slices (VolumeBakeOptions::z_begin/z_end, which give
// the same voxels as a one-piece bake), and each slab goes straight into its destination:
// sparse VDB grids, the tiles of an atlas, or the files of a stack. A VDB bake therefore
// never holds the dense volume. Every file is written under a temporary name and renamed
// into place only when all of them are complete.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "bake/bake.hpp"
#include "bake/bake_checks.hpp"
#include "bake/bake_plan.hpp"
#include "bake/size_text.hpp"
#include "bake/volume_job.hpp"
#include "file/read_file.hpp"
#include "graph/stage.hpp"
#include "graph/subgraph.hpp"
#include "image/image_io.hpp"
#include "mip/mip_io.hpp"
#include "mip/mip_pyramid.hpp"
#include "noise/hash.hpp"
#include "volume/atlas.hpp"
#include "volume/vdb.hpp"

namespace texgraph {

namespace {

namespace fs = std::filesystem;

/// A grid's memory for the summary: "12 KiB" below 1 MiB (whole KiB, rounded up: a grid is
/// never "0"), "3.4 MiB" below 10 MiB, then whole MiB.
std::string memory_text(size_t bytes) {
    if (bytes < (size_t{1} << 20)) return std::to_string((bytes + 1023) / 1024) + " KiB";
    char text[32];
    const double mib = static_cast<double>(bytes) / static_cast<double>(size_t{1} << 20);
    std::snprintf(text, sizeof text, mib < 10 ? "%.1f MiB" : "%.0f MiB", mib);
    return text;
}

/// Memory for one slab of all outputs, when --slab-depth is not given.
constexpr size_t kSlabBytes = size_t{64} << 20;

enum class VolumeFormat { Vdb, Atlas, Stack, Dds };
const char* format_name(VolumeFormat f) {
    switch (f) {
        case VolumeFormat::Vdb:
            return "vdb";
        case VolumeFormat::Atlas:
            return "atlas";
        case VolumeFormat::Stack:
            return "stack";
        case VolumeFormat::Dds:
            return "dds";
    }
    return "?";
}

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> parts;
    size_t start = 0;
    for (size_t p = s.find(sep); p != std::string::npos; p = s.find(sep, start)) {
        parts.push_back(s.substr(start, p - start));
        start = p + 1;
    }
    parts.push_back(s.substr(start));
    return parts;
}

bool parse_number(const std::string& t, double& v) {
    if (t.empty() || std::isspace(static_cast<unsigned char>(t[0]))) return false;
    char* end = nullptr;
    v = std::strtod(t.c_str(), &end);
    return end == t.c_str() + t.size() && std::isfinite(v);
}

bool parse_bounds(const std::string& s, std::array<double, 6>& b) {
    const auto parts = split(s, ',');
    if (parts.size() != 6) return false;
    for (int i = 0; i < 6; ++i)
        if (!parse_number(parts[i], b[i])) return false;
    return b[0] < b[3] && b[1] < b[4] && b[2] < b[5];
}

std::string lower_extension(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

/// FNV-1a, 64-bit: identifies the graph file's exact bytes in the output's metadata.
std::string fnv1a64(const std::string& bytes) {
    const uint64_t h = noise::hash_string(bytes.data(), bytes.size());
    char buf[32];
    std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
    return buf;
}

std::string join_numbers(const std::array<double, 6>& v) {
    std::ostringstream s;
    s.precision(17);
    for (size_t i = 0; i < v.size(); ++i) s << (i ? "," : "") << v[i];
    return s.str();
}

/// One file (VDB) or one set of files (atlas + sidecar, stack) to write.
struct FileJob {
    std::string path;
    std::vector<const ProgramOutput*> outputs;  // VDB: one grid each; atlas, stack: exactly one
    WriteOptions write;                         // atlas, stack
};

}  // namespace

JobResult bake_volume_job(const BakeSettings& a, const std::vector<ParameterOverride>& overrides,
                          const ProgramSource& source, JobLog& log, ReportJson& report) {
    std::string error;
    int n[3] = {0, 0, 0};
    {
        const std::vector<int> sides = parse_sides(a.size);
        if (sides.size() == 3) std::copy(sides.begin(), sides.end(), n);
        if (sides.size() != 3) {
            return refused(log, "--size: expected WxHxD with sides in [1, " + std::to_string(kMaxSide) +
                                    "] for a 3D bake (e.g. 128x128x128), got '" + a.size + "'");
        }
    }
    const int W = n[0], H = n[1], D = n[2];
    std::array<double, 6> bounds{0, 0, 0, 1, 1, 1};
    if (!a.bounds.empty() && !parse_bounds(a.bounds, bounds)) {
        return refused(
            log,
            "--bounds: expected x0,y0,z0,x1,y1,z1 (six finite numbers with x0 < x1, y0 < y1 and z0 < z1), "
            "got '" +
                a.bounds + "'");
    }

    // The format: --volume-format, else the extension (.vdb: VDB; an image: atlas).
    const std::string ext = lower_extension(a.output_path);
    VolumeFormat format = ext == ".vdb"   ? VolumeFormat::Vdb
                          : ext == ".dds" ? VolumeFormat::Dds
                                          : VolumeFormat::Atlas;
    if (a.volume_format == "dds") {
        format = VolumeFormat::Dds;
    } else if (a.volume_format == "vdb") {
        format = VolumeFormat::Vdb;
    } else if (a.volume_format == "atlas") {
        format = VolumeFormat::Atlas;
    } else if (a.volume_format == "stack") {
        format = VolumeFormat::Stack;
    } else if (!a.volume_format.empty()) {
        return refused(log,
                       "--volume-format: expected vdb, atlas, stack or dds, got '" + a.volume_format + "'");
    }
    if (format == VolumeFormat::Vdb && ext != ".vdb") {
        return refused(log, a.output_path + ": --volume-format vdb writes .vdb files (use -o NAME.vdb)");
    }
    if ((format == VolumeFormat::Dds) != (ext == ".dds")) {
        return refused(log,
                       a.output_path + (format == VolumeFormat::Dds
                                            ? ": --volume-format dds writes .dds files (use -o NAME.dds)"
                                            : ": .dds volume textures need --volume-format dds (or none)"));
    }
    // Mip chains: only DDS volume textures hold them.
    std::optional<MipFilter> mip_filter;
    std::optional<WrapMode> wrap;
    std::optional<DdsFormat> dds_format;
    if (!parse_mip_filter_setting("--mip-filter", a.mip_filter, mip_filter, error) ||
        !parse_wrap_setting(a.wrap, wrap, error) ||
        !parse_dds_format_setting(a.dds_format, dds_format, error))
        return refused(log, error);
    if (!mip_filter) mip_filter = MipFilter::Box;
    if (a.mips && format != VolumeFormat::Dds) {
        return refused(log, "--mips: a 3D bake holds mip levels only as a DDS volume texture (-o NAME.dds)");
    }
    if (a.mip_mode != "filter") {
        return refused(log,
                       "--mip-mode " + a.mip_mode + ": 3D bakes filter their mip levels (--mip-mode filter)");
    }
    if (!a.mips && (a.mip_filter != "box" || !a.wrap.empty())) {
        return refused(log, "--mip-filter and --wrap apply to mip pyramids: add --mips");
    }
    if (format != VolumeFormat::Dds && dds_format) {
        return refused(log, "--dds-format: the output " + a.output_path + " is not a .dds file");
    }
    if (format != VolumeFormat::Vdb && format != VolumeFormat::Dds) {
        if (ext == ".vdb") {
            return refused(log, a.output_path + ": --volume-format " + std::string(format_name(format)) +
                                    " writes images (.exr, .png, .tif, ...), not .vdb");
        }
        if (!format_for_path(a.output_path)) {
            return refused(
                log,
                a.output_path +
                    ": unsupported volume format (use .vdb, or an image format for --volume-format atlas "
                    "or stack: .png, .tif, .exr, .jpg, .tga, .hdr)");
        }
        for (const auto& [flag, given] :
             {std::pair<const char*, bool>{"--vdb-tolerance", !a.vdb_tolerance.empty()},
              {"--vdb-compression", !a.vdb_compression.empty()},
              {"--vdb-half", a.vdb_half}})
            if (given) {
                return refused(log, std::string(flag) +
                                        ": applies to .vdb output only, not to --volume-format " +
                                        format_name(format));
            }
    } else if (!a.bit_depth.empty()) {
        return refused(
            log,
            "--bit-depth: applies to atlas and stack output; VDB grids hold floats (halves on disk "
            "with --vdb-half)");
    }
    double tolerance = 0.0;
    if (!a.vdb_tolerance.empty() && (!parse_number(a.vdb_tolerance, tolerance) || tolerance < 0.0)) {
        return refused(log, "--vdb-tolerance: expected a number >= 0, got '" + a.vdb_tolerance + "'");
    }
    VdbCompression compression = VdbCompression::Blosc;
    if (!a.vdb_compression.empty()) {
        const auto c = parse_vdb_compression(a.vdb_compression);
        if (!c) {
            return refused(log,
                           "--vdb-compression: expected none, zip or blosc, got '" + a.vdb_compression + "'");
        }
        compression = *c;
    }
    if (a.slab_depth < 0) {
        return refused(log,
                       "--slab-depth: expected a number of slices >= 1, got " + std::to_string(a.slab_depth));
    }
    std::optional<BitDepth> depth;
    if (!parse_bit_depth_setting(a.bit_depth, depth, error)) return refused(log, error);

    const auto program = source(a.graph, overrides, log);
    if (!program) return refused(JobStatus::BadInput);
    if (!a.report.empty())
        if (std::string e = overwrite_error(a.report, a.graph, *program); !e.empty()) return refused(log, e);

    // Which outputs, into which files: a VDB file takes every output as a grid unless -o
    // has {output}; atlases and stacks take one output each, as 2D bakes do.
    const bool placeholder = a.output_path.find("{output}") != std::string::npos;
    const bool one_file = format == VolumeFormat::Vdb && !placeholder;
    const auto chosen =
        select_outputs(*program, a.outputs, a.output_path, one_file, "out/{output}.exr", error);
    if (!chosen) return refused(log, error);
    if (!chosen->note.empty()) log.note(chosen->note);
    const std::vector<const ProgramOutput*>& selected = chosen->outputs;

    std::vector<FileJob> jobs;
    if (one_file) {
        jobs.push_back({a.output_path, selected, {}});
    } else {
        for (const auto* o : selected)
            jobs.push_back({replace_all(a.output_path, "{output}", o->name), {o}, {}});
    }
    std::set<std::string> paths;
    for (auto& j : jobs) {
        std::vector<std::string> written = {j.path};
        if (format == VolumeFormat::Atlas) written.push_back(atlas_sidecar_path(j.path));
        if (format == VolumeFormat::Stack) written = {stack_slice_path(j.path, 0, D)};
        for (const auto& p : written) {
            const fs::path abs = fs::absolute(p).lexically_normal();
            if (std::string e = overwrite_error(p, a.graph, *program); !e.empty()) return refused(log, e);
            if (!a.report.empty() && same_path(p, a.report)) {
                return refused(log, a.report + ": --report names a file the bake writes");
            }
            if (!paths.insert(abs.string()).second) {
                return refused(log, p + ": two outputs would write the same file");
            }
        }
        if (format == VolumeFormat::Vdb) continue;
        if (format == VolumeFormat::Dds) {
            const bool srgb = j.outputs[0]->color_space == ColorSpace::Srgb;
            j.write.srgb = srgb;
            j.write.depth = depth.value_or(srgb ? BitDepth::U8 : BitDepth::U16);
            const int nc = channel_count(j.outputs[0]->type);
            const DdsFormat f = dds_format.value_or(default_dds_format(nc, srgb, j.write.depth));
            if (dds_single_channel(f) && nc != 1)
                return refused(log, j.path + ": --dds-format " + dds_format_name(f) +
                                        " holds one channel, and output '" + j.outputs[0]->name +
                                        "' is a colour");
            continue;
        }
        const auto f = format_for_path(j.path);
        const bool srgb = j.outputs[0]->color_space == ColorSpace::Srgb;
        j.write.depth = depth.value_or(f->default_depth(srgb));
        j.write.srgb = srgb;
        if (!f->supports(j.write.depth)) {
            return refused(
                log, j.path + ": " + f->name + " cannot store --bit-depth " + bit_depth_name(j.write.depth));
        }
    }

    // Memory: one slab of every output, plus the whole atlas images (and their encoded
    // copies) for atlases. VDB grids grow with their active voxels only.
    size_t channels = 0;
    for (const auto* o : selected) channels += static_cast<size_t>(channel_count(o->type));
    const size_t slice_bytes = static_cast<size_t>(W) * H * channels * sizeof(float);
    int slab = a.slab_depth;
    if (slab == 0)
        slab = std::max<int>(8, static_cast<int>(kSlabBytes / std::max<size_t>(slice_bytes, 1)) / 8 * 8);
    slab = std::min(slab, D);
    const AtlasLayout layout = AtlasLayout::for_volume(W, H, D);
    size_t bytes = slice_bytes * static_cast<size_t>(slab);
    if (format == VolumeFormat::Atlas)
        bytes += static_cast<size_t>(layout.width()) * layout.height() * channels * sizeof(float) * 2;
    if (format == VolumeFormat::Dds)  // the whole volume, its pyramid (8/7) and the file's bytes
        bytes += static_cast<size_t>(W) * H * D * channels * sizeof(float) * 3;
    const auto max_memory = parse_memory_limit(a.max_memory, error);
    if (!max_memory) return refused(log, error);
    const size_t limit = *max_memory;
    if (bytes > limit ||
        (format == VolumeFormat::Atlas && (layout.width() > kMaxSide || layout.height() > kMaxSide))) {
        return refused(log, "a " + a.size + " " + format_name(format) + " bake needs about " +
                                std::to_string(bytes >> 20) + " MiB" +
                                (bytes > limit ? ", " + memory_limit_text(limit)
                                               : ", and its atlas would be wider than " +
                                                     std::to_string(kMaxSide) + " pixels") +
                                (format == VolumeFormat::Atlas ? "; try --volume-format stack or vdb"
                                 : format == VolumeFormat::Dds
                                     ? "; DDS volume textures hold the whole volume, try a smaller size"
                                     : "; try a smaller --slab-depth"));
    }

    // Metadata: the graph file, its hash, and the bake settings.
    // The graph file compiled: a file that no longer reads hashes as empty.
    FileReadFailure failure;
    const std::string graph_bytes = read_file(a.graph, kMaxGraphFileBytes, failure).value_or(std::string());
    std::map<std::string, std::string> metadata = {
        {"texgraph:version", TEXGRAPH_VERSION},
        {"texgraph:graph", a.graph},
        {"texgraph:graph_hash", fnv1a64(graph_bytes)},
        {"texgraph:size", std::to_string(W) + "x" + std::to_string(H) + "x" + std::to_string(D)},
        {"texgraph:bounds", join_numbers(bounds)},
    };
    if (format == VolumeFormat::Vdb) {
        std::ostringstream t;
        t << tolerance;
        metadata["texgraph:vdb_tolerance"] = t.str();
        metadata["texgraph:vdb_half"] = a.vdb_half ? "true" : "false";
        metadata["texgraph:vdb_compression"] = vdb_compression_name(compression);
    }

    std::vector<std::unique_ptr<VdbWriter>> writers;
    std::vector<Image> atlases;
    std::vector<MipPyramid> volumes;  // DDS: the whole volume, in its pyramid's level 0
    for (auto& j : jobs) {
        if (format == VolumeFormat::Vdb) {
            std::vector<VdbGridSpec> grids;
            for (const auto* o : j.outputs) {
                const int nc = channel_count(o->type);
                // A single grid takes the name renderers look for; several keep their outputs' names.
                const std::string name = j.outputs.size() == 1 ? (nc == 3 ? "Cd" : "density") : o->name;
                grids.push_back({name, nc});
            }
            VdbWriteOptions w;
            w.width = W;
            w.height = H;
            w.depth = D;
            w.bounds = bounds;
            w.tolerance = static_cast<float>(tolerance);
            w.half = a.vdb_half;
            w.compression = compression;
            w.threads = a.threads;
            w.metadata = metadata;
            std::string outputs;
            for (const auto* o : j.outputs) outputs += (outputs.empty() ? "" : ",") + o->name;
            w.metadata["texgraph:outputs"] = outputs;
            writers.push_back(std::make_unique<VdbWriter>(std::move(grids), std::move(w)));
        } else {
            j.write.metadata = metadata;
            j.write.metadata["texgraph:output"] = j.outputs[0]->name;
            if (format == VolumeFormat::Atlas)
                atlases.emplace_back(layout.width(), layout.height(), channel_count(j.outputs[0]->type));
            if (format == VolumeFormat::Dds)
                volumes.emplace_back(W, H, D, channel_count(j.outputs[0]->type), a.mips ? 0 : 1);
        }
        if (!create_parent_folder(j.path, error)) return refused(log, error, JobStatus::Failure);
    }

    VolumeBakeOptions opts;
    opts.width = W;
    opts.height = H;
    opts.depth = D;
    opts.bounds = bounds;
    opts.threads = a.threads;
    for (const auto* o : selected) opts.outputs.push_back(o->name);
    opts.z_end = std::min(D, slab);  // raster stages of a slab count too (the first's, a bound)
    if (const auto e =
            stage_memory_error(*program, plan_bake_stages(*program, opts), limit, bytes, a.graph)) {
        log.diagnostic(*e);
        return refused(JobStatus::BadInput);
    }
    int z0 = 0;
    opts.progress = [&](size_t done, size_t) {
        log.progress(static_cast<size_t>(z0) + done, static_cast<size_t>(D));
    };

    WriteTransaction files;
    std::vector<BakedVolume> baked;
    const auto t0 = std::chrono::steady_clock::now();
    for (z0 = 0; z0 < D; z0 += slab) {
        opts.z_begin = z0;
        opts.z_end = std::min(D, z0 + slab);
        bake_3d(*program, opts, baked);
        for (size_t jn = 0; jn < jobs.size(); ++jn) {
            const FileJob& j = jobs[jn];
            for (size_t g = 0; g < j.outputs.size(); ++g) {
                const auto it = std::find_if(baked.begin(), baked.end(),
                                             [&](const BakedVolume& b) { return b.output == j.outputs[g]; });
                const Volume& vol = it->volume;
                if (format == VolumeFormat::Vdb) {
                    writers[jn]->add_slab(g, vol, z0);
                } else if (format == VolumeFormat::Atlas) {
                    place_slices(vol, z0, layout, atlases[jn]);
                } else if (format == VolumeFormat::Dds) {
                    const size_t slice = static_cast<size_t>(W) * H * vol.channels();
                    std::copy_n(vol.data(), vol.size(),
                                volumes[jn].data(0) + static_cast<size_t>(z0) * slice);
                } else {
                    Image slice = Image::uninitialized(W, H, vol.channels());
                    for (int s = 0; s < vol.depth(); ++s) {
                        std::copy_n(vol.voxel(0, 0, s), slice.size(), slice.data());
                        if (!files.write(slice, stack_slice_path(j.path, z0 + s, D), j.write, error)) {
                            return refused(log, error, JobStatus::Failure);
                        }
                    }
                }
            }
        }
    }
    baked.clear();

    JobResult result;
    std::vector<std::string>& summary = result.summary;
    const std::string dims = std::to_string(W) + "x" + std::to_string(H) + "x" + std::to_string(D);
    // The report's record of each file (as a 2D bake's, with the volume's depth).
    ReportJson report_files = ReportJson::array();
    auto record = [&](const std::string& path, const std::string& fmt, const FileJob& j, int width,
                      int height, const std::string& bit_depth, bool srgb) {
        ReportJson f = {{"path", path},
                        {"name", j.outputs.size() == 1 ? j.outputs[0]->name : fs::path(path).stem().string()},
                        {"format", fmt},
                        {"width", width},
                        {"height", height},
                        {"depth", D},
                        {"channels", 0},
                        {"bit_depth", bit_depth},
                        {"color_space", srgb ? "srgb" : "linear"},
                        {"outputs", ReportJson::array()}};
        int channels = 0;
        for (const auto* o : j.outputs) {
            channels += channel_count(o->type);
            f["outputs"].push_back(o->name);
        }
        f["channels"] = channels;
        report_files.push_back(std::move(f));
        return &report_files.back();
    };
    for (size_t jn = 0; jn < jobs.size(); ++jn) {
        const FileJob& j = jobs[jn];
        if (format == VolumeFormat::Vdb) {
            VdbWriter& w = *writers[jn];
            if (!files.write_with(
                    j.path, [&](OutputFile& file, std::string& err) { return w.write(file, j.path, err); },
                    error)) {
                return refused(log, error, JobStatus::Failure);
            }
            std::string grids;
            for (const auto& s : w.stats())
                grids += (grids.empty() ? "" : ", ") +
                         ("'" + s.name + "' " + std::to_string(s.active_voxels) + " active voxels, " +
                          memory_text(s.memory_bytes) + " in memory");
            summary.push_back("wrote " + j.path + " (" + dims + ", " + grids + "; " +
                              (a.vdb_half ? "half" : "float") + ", " + vdb_compression_name(compression) +
                              ")");
            ReportJson* f = record(j.path, "VDB", j, W, H, a.vdb_half ? "half" : "float", false);
            ReportJson list = ReportJson::array();
            for (const auto& st : w.stats())
                list.push_back({{"grid", st.name}, {"active_voxels", st.active_voxels}});
            (*f)["grids"] = list;
            (*f)["vdb_compression"] = vdb_compression_name(compression);
            continue;
        }
        if (format == VolumeFormat::Dds) {
            MipPyramid& p = volumes[jn];
            if (a.mips) {
                MipOptions mo;
                mo.filter = *mip_filter;
                mo.wrap = wrap.value_or(program->tileable() ? WrapMode::Repeat : WrapMode::Clamp);
                mo.threads = a.threads;
                fill_mip_levels(p, mo);
            }
            MipWriteOptions mw;
            mw.file = j.write;
            mw.dds = dds_format;
            std::vector<std::string> written;
            if (!write_mip_pyramid(files, p, j.path, mw, written, error)) {
                return refused(log, error, JobStatus::Failure);
            }
            const DdsFormat f =
                dds_format.value_or(default_dds_format(p.channels(), j.write.srgb, j.write.depth));
            summary.push_back("wrote " + j.path + " (" + dims + " DDS volume texture, " + dds_format_name(f) +
                              ", " + std::to_string(p.levels()) +
                              (p.levels() == 1 ? " level)" : " mip levels)"));
            ReportJson* rec = record(j.path, "DDS", j, W, H,
                                     f == DdsFormat::Rgba16f ? "half"
                                     : f == DdsFormat::R16   ? "16"
                                                             : "8",
                                     dds_srgb(f));
            (*rec)["dds_format"] = dds_format_name(f);
            if (p.levels() > 1) (*rec)["mip_levels"] = p.levels();
            continue;
        }
        const bool integer = j.write.depth == BitDepth::U8 || j.write.depth == BitDepth::U16;
        const std::string encoding = std::string(bit_depth_name(j.write.depth)) + (integer ? "-bit " : " ") +
                                     (j.write.srgb && integer ? "sRGB" : "linear");
        if (format == VolumeFormat::Atlas) {
            AtlasSidecar side;
            side.layout = layout;
            side.image = fs::path(j.path).filename().string();
            side.output = j.outputs[0]->name;
            side.graph = fs::path(a.graph).filename().string();
            side.color_space = j.write.srgb && integer ? "srgb" : "linear";
            side.channels = channel_count(j.outputs[0]->type);
            side.bounds = bounds;
            if (!files.write(atlases[jn], j.path, j.write, error) ||
                !files.write_text(atlas_sidecar_text(side), atlas_sidecar_path(j.path), error)) {
                return refused(log, error, JobStatus::Failure);
            }
            summary.push_back("wrote " + j.path + " (" + dims + " as " + std::to_string(layout.columns) +
                              "x" + std::to_string(layout.rows) + " tiles of " + std::to_string(W) + "x" +
                              std::to_string(H) + ", " + encoding + ") and " + atlas_sidecar_path(j.path));
            const auto ff = format_for_path(j.path);
            ReportJson* rec = record(j.path, ff ? ff->name : "", j, layout.width(), layout.height(),
                                     bit_depth_name(j.write.depth), j.write.srgb && integer);
            (*rec)["atlas"] = {
                {"columns", layout.columns}, {"rows", layout.rows}, {"tile_width", W}, {"tile_height", H}};
            report_files.push_back(
                {{"path", atlas_sidecar_path(j.path)}, {"name", j.outputs[0]->name}, {"format", "JSON"}});
        } else {
            summary.push_back("wrote " + std::to_string(D) + " slices " + stack_slice_path(j.path, 0, D) +
                              " .. " + stack_slice_path(j.path, D - 1, D) + " (" + std::to_string(W) + "x" +
                              std::to_string(H) + ", " + encoding + ")");
            const auto ff = format_for_path(j.path);
            for (int z = 0; z < D; ++z) {
                ReportJson* rec = record(stack_slice_path(j.path, z, D), ff ? ff->name : "", j, W, H,
                                         bit_depth_name(j.write.depth), j.write.srgb && integer);
                rec->erase("depth");
                (*rec)["slice"] = z;
            }
        }
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report["width"] = W;
    report["height"] = H;
    report["depth"] = D;
    if (!files.commit(error)) return refused(log, error, JobStatus::Failure);
    result.seconds = seconds;
    result.status = JobStatus::Ok;
    report["files"] = std::move(report_files);
    return result;
}

}  // namespace texgraph
