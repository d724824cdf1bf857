// texgraph bake GRAPH.json --size 1024 -o marble.png: evaluate a graph into image files
// (a 3D --size WxHxD bakes a volume instead: bake_volume.cpp).

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <set>

#include "bake.hpp"
#include "bake/bake.hpp"
#include "bake/bake_plan.hpp"
#include "bake/material.hpp"
#include "bake/size_text.hpp"
#include "bake_volume.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "graph/stage.hpp"
#include "graph_cache.hpp"
#include "image/image_io.hpp"
#include "mip/mip_io.hpp"
#include "mip/mip_pyramid.hpp"
#include "report.hpp"

namespace texgraph::cli {

namespace {

namespace fs = std::filesystem;

/// The images a bake without a profile writes: the outputs and packed images named by
/// --output, or every output and packed image when -o has {output}, or else the first
/// output (select_outputs' rules). nullopt after printing an error.
std::optional<std::vector<MaterialImage>> select_images(const Program& program, const BakeArgs& a) {
    std::vector<MaterialImage> images;
    const bool placeholder = a.output_path.find("{output}") != std::string::npos;
    if (program.packs().empty() || (a.outputs.empty() && !placeholder)) {
        const auto chosen =
            select_outputs(program, a.outputs, a.output_path, false, a.quiet, "out/{output}.png");
        if (!chosen) return std::nullopt;
        for (const auto* o : *chosen) images.push_back(output_image(program, *o));
        return images;
    }
    std::set<std::string> seen;
    for (const auto& name : a.outputs) {
        if (!seen.insert(name).second) continue;
        if (const ProgramOutput* o = program.output(name)) {
            images.push_back(output_image(program, *o));
        } else if (const PackedImage* p = program.pack(name)) {
            images.push_back(pack_image(program, *p));
        } else {
            std::string all;
            for (const auto& o : program.outputs()) all += (all.empty() ? "" : ", ") + o.name;
            for (const auto& q : program.packs()) all += ", " + q.name;
            print_error("--output: the graph has no output or packed image '" + name + "' (it has: " + all +
                        ")");
            return std::nullopt;
        }
    }
    if (images.size() > 1 && !placeholder) {
        print_error("--output names " + std::to_string(images.size()) +
                    " images but -o has no {output} to tell their files apart (e.g. -o out/{output}.png)");
        return std::nullopt;
    }
    if (!images.empty()) return images;
    for (const auto& o : program.outputs()) images.push_back(output_image(program, o));
    for (const auto& q : program.packs()) images.push_back(pack_image(program, q));
    return images;
}

}  // namespace

std::string channel_text(const Program& program, const MaterialImage& img) {
    std::string s;
    for (size_t c = 0; c < img.channels.size(); ++c) {
        const PackChannel& ch = img.channels[c];
        std::string v;
        if (ch.output < 0) {
            v = format_constant(ch.invert ? 1 - ch.constant : ch.constant);
        } else {
            const ProgramOutput& o = program.outputs()[static_cast<size_t>(ch.output)];
            v = o.name;
            if (o.type == ValueType::Color) v += std::string(".") + pack_channel_key(ch.component);
            if (ch.invert != (img.flip_green && c == 1)) v = "1-" + v;
        }
        s += (s.empty() ? "" : " ") +
             std::string(img.channels.size() == 1 ? "gray" : pack_channel_key(static_cast<int>(c))) + "=" + v;
    }
    return s;
}

Json channel_json(const Program& program, const MaterialImage& img) {
    Json channels = Json::array();
    for (size_t c = 0; c < img.channels.size(); ++c) {
        const PackChannel& ch = img.channels[c];
        Json j = {{"channel", img.channels.size() == 1 ? "gray" : pack_channel_key(static_cast<int>(c))}};
        const bool invert = ch.invert != (img.flip_green && c == 1);
        if (ch.output < 0) {
            j["constant"] = invert ? 1 - ch.constant : ch.constant;
        } else {
            const ProgramOutput& o = program.outputs()[static_cast<size_t>(ch.output)];
            j["output"] = o.name;
            if (o.type == ValueType::Color) j["component"] = pack_channel_key(ch.component);
            j["invert"] = invert;
        }
        channels.push_back(j);
    }
    return channels;
}

namespace {

int run_bake(const BakeArgs& a) {
    if (is_volume_size(a.size) && (!a.profile.empty() || !a.name.empty())) {
        print_error(std::string(!a.profile.empty() ? "--profile" : "--name") +
                    " applies to 2D bakes (give --size W or WxH)");
        return kExitBadInput;
    }
    if (a.report.empty()) {
        Json unused;
        return run_bake_job(a, unused);
    }
    Json job = {{"graph", a.graph}};
    const int code = run_reported_job(a, job);
    std::string error;
    if (!write_report(a.report, Json::array({std::move(job)}), Json::object(), error)) {
        print_error(error);
        return code == kExitOk ? kExitFailure : code;
    }
    return code;
}

}  // namespace

int run_reported_job(const BakeArgs& a, Json& job) {
    // The job's record, whatever the outcome, with what went to stderr.
    job["status"] = "failed";
    job["exit_code"] = kExitFailure;
    job["seconds"] = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    int code;
    std::string captured;
    {
        StderrCapture capture;
        try {
            code = run_bake_job(a, job);
        } catch (const std::bad_alloc&) {
            print_error("out of memory");
            code = kExitFailure;
        } catch (const std::exception& e) {
            print_error(e.what());
            code = kExitFailure;
        }
        captured = capture.text();
    }
    job["status"] = code == kExitOk ? "ok" : "failed";
    job["exit_code"] = code;
    job["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    add_messages(job, captured);
    if (!job.contains("files")) job["files"] = Json::array();
    return code;
}

int run_bake_job(const BakeArgs& a, Json& report) {
    const auto overrides = parse_set_flags(a.sets);
    if (!overrides) return kExitBadInput;
    if (is_volume_size(a.size) && a.level_files) {
        print_error("--level-files: a 3D bake's mip levels go into one DDS volume texture");
        return kExitBadInput;
    }
    if (is_volume_size(a.size) && !a.region.empty()) {
        print_error("--region: only 2D bakes take it (3D bakes split into slabs by themselves)");
        return kExitBadInput;
    }
    if (is_volume_size(a.size))
        return run_volume_bake(
            {a.graph,
             a.size,
             a.output_path,
             a.bit_depth,
             a.outputs,
             a.threads,
             a.quiet,
             {a.bounds, a.volume_format, a.vdb_tolerance, a.vdb_compression, a.vdb_half, a.slab_depth},
             a.mips,
             a.mip_filter,
             a.mip_mode,
             a.wrap,
             a.dds_format,
             a.max_memory,
             *overrides,
             a.report,
             a.graphs},
            report);
    std::string plan_error;
    const auto plan = plan_flat_bake(a, plan_error);
    if (!plan) {
        print_error(plan_error);
        return kExitBadInput;
    }
    // A region bakes part of the full_w x full_h grid; w x h is the size of its images.
    const int full_w = plan->full_width, full_h = plan->full_height, w = plan->width, h = plan->height;
    const std::array<int, 4> region = plan->region.value_or(std::array<int, 4>{0, 0, full_w, full_h});
    const std::optional<ExportProfile> profile = plan->profile;
    const std::string& name = plan->name;
    const std::string& pattern = plan->pattern;
    report["name"] = name;
    if (profile) report["profile"] = profile_name(*profile);

    const auto program = load_graph_shared(a.graphs, a.graph, *overrides);
    if (!program) return kExitBadInput;

    std::vector<MaterialImage> images;
    Json notes = Json::array();
    if (profile) {
        ProfilePlan plan = plan_profile(*profile, *program, name);
        for (const auto& e : plan.errors) print_error(e);
        if (!plan.errors.empty()) return kExitBadInput;
        for (const auto& n : plan.notes) {
            if (!a.quiet) std::cerr << "texgraph: note: " << n << "\n";
            notes.push_back(n);
        }
        images = std::move(plan.images);
    } else {
        BakeArgs b = a;
        b.output_path = pattern;
        auto chosen = select_images(*program, b);
        if (!chosen) return kExitBadInput;
        images = std::move(*chosen);
    }
    report["notes"] = notes;
    // Every output some image reads is baked once.
    std::vector<bool> needed(program->outputs().size(), false);
    for (const auto& img : images)
        for (int o : image_sources(img)) needed[static_cast<size_t>(o)] = true;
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
        const MaterialImage* image;
        std::string path;
        WriteOptions write;
        bool dds = false;
        std::string format;  // for the report
    };
    std::vector<Job> jobs;
    std::set<std::string> paths;
    size_t bytes = 0;
    for (const auto& o : program->outputs())
        if (needed[static_cast<size_t>(&o - program->outputs().data())])
            bytes += Image::bytes_for(w, h, channel_count(o.type));
    for (const MaterialImage& img : images) {
        const int nc = static_cast<int>(img.channels.size());
        Job j{&img, replace_all(pattern, "{output}", img.name), {}, false, ""};
        const bool srgb = img.srgb;
        j.write.srgb = srgb;
        j.write.unassociated_alpha = nc == 4;
        j.dds = is_dds_path(j.path);
        // Where a depth the user did not give on the command line comes from, for messages.
        const std::string depth_source = depth     ? "--bit-depth"
                                         : profile ? "the profile's or the output's bit depth"
                                                   : "the output's \"bit_depth\"";
        if (j.dds) {
            j.write.depth = depth.value_or(
                img.depth.value_or(img.preferred_depth.value_or(srgb ? BitDepth::U8 : BitDepth::U16)));
            const DdsFormat f = dds_format.value_or(default_dds_format(nc, srgb, j.write.depth));
            if (f == DdsFormat::R16 && nc != 1) {
                print_error(j.path + ": --dds-format r16 holds one channel, and '" + img.name + "' has " +
                            std::to_string(nc));
                return kExitBadInput;
            }
            j.format = "DDS";
        } else {
            const auto format = format_for_path(j.path);
            if (!format) {
                print_error(j.path +
                            ": unsupported image format (use .png, .tif, .exr, .jpg, .tga, .hdr or .dds)");
                return kExitBadInput;
            }
            j.write.depth = resolve_depth(img, *format, depth);
            if (!format->supports(j.write.depth)) {
                print_error(j.path + ": " + format->name + " cannot store " + depth_source + " " +
                            bit_depth_name(j.write.depth));
                return kExitBadInput;
            }
            if (nc == 4 && (format->name == "JPEG" || format->name == "HDR")) {
                print_error(j.path + ": " + format->name + " cannot store the 4 channels of '" + img.name +
                            "' (use .png, .tga, .tif or .exr)");
                return kExitBadInput;
            }
            j.format = format->name;
        }
        if (!paths.insert(fs::absolute(j.path).lexically_normal().string()).second) {
            print_error(j.path + ": two outputs would write the same file");
            return kExitBadInput;
        }
        if (!check_not_an_input(j.path, a.graph, *program)) return kExitBadInput;
        if (!a.report.empty() && same_path(j.path, a.report)) {
            print_error(a.report + ": --report names a file the bake writes");
            return kExitBadInput;
        }
        // As given, as 3D bakes and the report record it: the path the graph is found at again
        // from the folder the bake ran in.
        j.write.metadata["texgraph:graph"] = a.graph;
        j.write.metadata["texgraph:output"] = img.name;
        if (!a.region.empty()) {
            // Where this region belongs, for texgraph assemble.
            j.write.metadata["texgraph:size"] = std::to_string(full_w) + "x" + std::to_string(full_h);
            j.write.metadata["texgraph:region"] = region_text(region);
        }
        if (!img.output) j.write.metadata["texgraph:channels"] = channel_text(*program, img);
        if (profile) j.write.metadata["texgraph:profile"] = profile_name(*profile);
        if (img.normal_map)
            j.write.metadata["texgraph:normal_convention"] = normal_convention_name(img.normal_convention);
        bytes += Image::bytes_for(w, h, nc);                   // encoded copy
        if (!img.output) bytes += Image::bytes_for(w, h, nc);  // assembled
        if (a.mips) bytes += MipPyramid::total_floats(w, h, 1, nc) * sizeof(float);
        jobs.push_back(std::move(j));
    }
    if (!a.report.empty() && !check_not_an_input(a.report, a.graph, *program)) return kExitBadInput;
    const auto limit = parse_max_memory(a.max_memory);
    if (!limit) return kExitBadInput;
    if (bytes > *limit) {
        print_error("a " + std::to_string(w) + "x" + std::to_string(h) + " bake of " +
                    std::to_string(jobs.size()) + " output(s) needs about " + std::to_string(bytes >> 20) +
                    " MiB, " + memory_limit_text(*limit));
        return kExitBadInput;
    }

    BakeOptions opts;
    opts.width = full_w;
    opts.height = full_h;
    if (!a.region.empty()) opts.region = region;
    opts.threads = a.threads;
    opts.tile_size = a.tile_size;
    for (const auto& o : program->outputs())
        if (needed[static_cast<size_t>(&o - program->outputs().data())]) opts.outputs.push_back(o.name);
    // Raster stages' buffers count too; the node whose stage goes over the limit is named.
    if (const auto e =
            stage_memory_error(*program, plan_bake_stages(*program, opts), *limit, bytes, a.graph)) {
        std::cerr << *e << "\n";
        return kExitBadInput;
    }
    ProgressBar bar(!a.quiet && isatty(STDERR_FILENO));
    opts.progress = [&bar](size_t done, size_t total) { bar.update(done, total); };
    const auto t0 = std::chrono::steady_clock::now();
    const bool rebake = a.mips && a.mip_mode == "rebake";
    std::vector<BakedImage> baked;
    std::vector<BakedPyramid> pyramids;
    if (rebake)
        pyramids = bake_2d_pyramids(*program, opts);
    else
        baked = bake_2d(*program, opts);
    // A value that is not finite would go into the files as garbage (or be clamped
    // silently): report the pixel and the node that made it, and write nothing.
    if (!rebake) {
        if (const auto bad = find_non_finite(*program, baked, &opts)) {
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
    // The baked outputs by program output index, as views (level k of each for rebakes).
    auto output_views = [&](int level) {
        std::vector<ImageView> views(program->outputs().size());
        for (const auto& b : baked)
            views[static_cast<size_t>(b.output - program->outputs().data())] = b.image.view();
        for (const auto& p : pyramids) {
            const MipLevel& l = p.pyramid.level(level);
            views[static_cast<size_t>(p.output - program->outputs().data())] = {
                p.pyramid.data(level), l.width, l.height, p.pyramid.channels()};
        }
        return views;
    };

    // Every file is written under a temporary name first; all are renamed into place only
    // when all were written, so a failure leaves no new file and every old one intact.
    WriteTransaction files;
    std::vector<std::string> summary;
    Json report_files = Json::array();
    for (const Job& j : jobs) {
        if (!create_parent_folder(j.path)) return kExitFailure;
        const MaterialImage& img = *j.image;
        std::string error;
        const int nc = static_cast<int>(img.channels.size());
        const bool integer = j.write.depth == BitDepth::U8 || j.write.depth == BitDepth::U16;
        std::string what = std::to_string(w) + "x" + std::to_string(h) + ", " + std::to_string(nc) +
                           (nc == 1 ? " channel, " : " channels, ");
        bool srgb_file = j.write.srgb && integer;
        std::string depth_name = bit_depth_name(j.write.depth);
        if (j.dds) {
            const DdsFormat f = dds_format.value_or(default_dds_format(nc, j.write.srgb, j.write.depth));
            what += std::string("DDS ") + dds_format_name(f);
            srgb_file = f == DdsFormat::Rgba8Srgb;
            depth_name = f == DdsFormat::Rgba16f ? "half" : f == DdsFormat::R16 ? "16" : "8";
        } else {
            what += depth_name + (integer ? "-bit " : " ") + (srgb_file ? "sRGB" : "linear");
        }
        if (!img.output) what += ": " + channel_text(*program, img);
        // The report's record of each file this job writes.
        auto record = [&](const std::string& path, int width, int height, int levels, int level) {
            Json f = {{"path", path},
                      {"name", img.name},
                      {"format", j.format},
                      {"width", width},
                      {"height", height},
                      {"channels", nc},
                      {"bit_depth", depth_name},
                      {"color_space", srgb_file ? "srgb" : "linear"},
                      {"outputs", Json::array()},
                      {"channel_map", channel_json(*program, img)}};
            for (int o : image_sources(img))
                f["outputs"].push_back(program->outputs()[static_cast<size_t>(o)].name);
            if (img.normal_map) f["normal_convention"] = normal_convention_name(img.normal_convention);
            if (levels > 1) f["mip_levels"] = levels;
            if (level >= 0) f["mip_level"] = level;
            report_files.push_back(f);
        };
        if (a.mips) {
            // The image's pyramid: the output's own when the image is one output as is,
            // else assembled (rebake: level by level from the outputs' pyramids; filter:
            // from the assembled base image).
            MipPyramid assembled;
            const MipPyramid* pyramid = nullptr;
            if (rebake) {
                const auto it = std::find_if(pyramids.begin(), pyramids.end(),
                                             [&](const BakedPyramid& p) { return p.output == img.output; });
                if (img.output && it != pyramids.end()) {
                    pyramid = &it->pyramid;
                } else {
                    assembled = MipPyramid(w, h, 1, nc);
                    Image level;
                    for (int k = 0; k < assembled.levels(); ++k) {
                        const MipLevel& l = assembled.level(k);
                        assemble_image(img, output_views(k), l.width, l.height, level);
                        std::copy_n(level.data(), level.size(), assembled.data(k));
                    }
                    pyramid = &assembled;
                }
            } else {
                MipOptions mo;
                mo.filter = *mip_filter;
                mo.wrap = *wrap;
                mo.threads = a.threads;
                mo.normal_map = img.normal_map && nc == 3;
                if (img.output) {
                    const auto it = std::find_if(baked.begin(), baked.end(),
                                                 [&](const BakedImage& b) { return b.output == img.output; });
                    assembled = build_mip_pyramid(it->image, mo);
                } else {
                    Image base;
                    assemble_image(img, output_views(0), w, h, base);
                    assembled = build_mip_pyramid(base, mo);
                }
                pyramid = &assembled;
            }
            MipWriteOptions mw;
            mw.file = j.write;
            mw.file.metadata["texgraph:mip_mode"] = a.mip_mode;
            if (!rebake) mw.file.metadata["texgraph:mip_filter"] = mip_filter_name(*mip_filter);
            mw.wrap = *wrap;
            mw.dds = dds_format;
            mw.level_files = a.level_files;
            std::vector<std::string> written;
            if (!write_mip_pyramid(files, *pyramid, j.path, mw, written, error)) {
                print_error(error);
                return kExitFailure;
            }
            if (written.size() == 1) {
                record(written[0], w, h, pyramid->levels(), -1);
            } else {
                for (size_t k = 0; k < written.size(); ++k) {
                    const MipLevel& l = pyramid->level(static_cast<int>(k));
                    record(written[k], l.width, l.height, 1, static_cast<int>(k));
                }
            }
            what += ", " + std::to_string(pyramid->levels()) + " mip levels";
            summary.push_back("wrote " +
                              (written.size() == 1 ? written[0] : written[0] + " ... " + written.back()) +
                              " (" + what + ")");
            continue;
        }
        Image assembled;
        const Image* pixels = nullptr;
        if (img.output) {
            pixels = &std::find_if(baked.begin(), baked.end(), [&](const BakedImage& b) {
                          return b.output == img.output;
                      })->image;
        } else {
            assemble_image(img, output_views(0), w, h, assembled);
            pixels = &assembled;
        }
        bool ok;
        if (j.dds) {
            // One level: a DDS without mips.
            MipPyramid single(w, h, 1, nc, 1);
            MipWriteOptions mw;
            mw.file = j.write;
            mw.dds = dds_format;
            std::vector<std::string> written;
            std::copy_n(pixels->data(), pixels->size(), single.data(0));
            ok = write_mip_pyramid(files, single, j.path, mw, written, error);
        } else {
            ok = files.write(*pixels, j.path, j.write, error);
        }
        if (!ok) {
            print_error(error);
            return kExitFailure;
        }
        record(j.path, w, h, 1, -1);
        summary.push_back("wrote " + j.path + " (" + what + ")");
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report["width"] = w;
    report["height"] = h;
    const int code = commit_and_report(files, summary, seconds, a.quiet);
    if (code == kExitOk) report["files"] = report_files;
    return code;
}

Run add_bake_command(CLI::App& app) {
    auto args = std::make_shared<BakeArgs>();
    auto* cmd = app.add_subcommand("bake", "Bake a graph's outputs into image files");
    BakeSettings& settings = *args;
    for (const BakeField& f : bake_fields()) {
        CLI::Option* opt = nullptr;
        if (const auto* b = std::get_if<bool BakeSettings::*>(&f.member)) {
            opt = cmd->add_flag(f.flag, settings.*(*b), f.help);
        } else if (const auto* i = std::get_if<int BakeSettings::*>(&f.member)) {
            opt = cmd->add_option(f.flag, settings.*(*i), f.help)
                      ->check(CLI::Range(static_cast<int>(f.min), static_cast<int>(f.max)));
        } else if (const auto* l = std::get_if<std::vector<std::string> BakeSettings::*>(&f.member)) {
            opt = cmd->add_option(f.flag, settings.*(*l), f.help)->allow_extra_args(false);
        } else {
            opt = cmd->add_option(f.flag, settings.*std::get<std::string BakeSettings::*>(f.member), f.help);
        }
        if (f.required) opt->required();
    }
    return [args] { return run_bake(*args); };
}

}  // namespace texgraph::cli
