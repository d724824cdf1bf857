#include "bake/bake_job.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <filesystem>
#include <optional>
#include <set>

#include "bake/bake.hpp"
#include "bake/bake_checks.hpp"
#include "bake/bake_plan.hpp"
#include "bake/material_docs.hpp"
#include "bake/node_outputs.hpp"
#include "bake/size_text.hpp"
#include "bake/volume_job.hpp"
#include "file/read_file.hpp"
#include "graph/stage.hpp"
#include "graph/subgraph.hpp"
#include "image/image_io.hpp"
#include "mip/mip_io.hpp"
#include "mip/mip_pyramid.hpp"
#include "nodes/nodes.hpp"

namespace texgraph {

namespace {

namespace fs = std::filesystem;

/// The images a bake without a profile writes: the outputs and packed images named by
/// --output, or every output and packed image when -o has {output}, or else the first
/// output (select_outputs' rules). nullopt after logging an error.
std::optional<std::vector<MaterialImage>> select_images(const Program& program, const BakeSettings& a,
                                                        const std::string& pattern, JobLog& log) {
    std::vector<MaterialImage> images;
    const bool placeholder = pattern.find("{output}") != std::string::npos;
    if (program.packs().empty() || (a.outputs.empty() && !placeholder)) {
        std::string error;
        const auto chosen = select_outputs(program, a.outputs, pattern, false, "out/{output}.png", error);
        if (!chosen) {
            log.error(error);
            return std::nullopt;
        }
        if (!chosen->note.empty()) log.note(chosen->note);
        for (const auto* o : chosen->outputs) images.push_back(output_image(program, *o));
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
            log.error("--output: the graph has no output or packed image '" + name + "' (it has: " + all +
                      ")");
            return std::nullopt;
        }
    }
    if (images.size() > 1 && !placeholder) {
        log.error("--output names " + std::to_string(images.size()) +
                  " images but -o has no {output} to tell their files apart (e.g. -o out/{output}.png)");
        return std::nullopt;
    }
    if (!images.empty()) return images;
    for (const auto& o : program.outputs()) images.push_back(output_image(program, o));
    for (const auto& q : program.packs()) images.push_back(pack_image(program, q));
    return images;
}

/// One image file (or a mip pyramid's files) of a 2D job.
struct ImageFile {
    const MaterialImage* image;
    std::string path;
    WriteOptions write;
    bool dds = false;
    DdsFormat dds_format = DdsFormat::Rgba8;  // for DDS files: --dds-format, the profile's or the data's
    std::string format;                       // for the report
};

JobResult bake_flat_job(const BakeSettings& a, const std::vector<ParameterOverride>& overrides,
                        const ProgramSource& source, JobLog& log, ReportJson& report) {
    std::string plan_error;
    const auto plan = plan_flat_bake(a, plan_error);
    if (!plan) return refused(log, plan_error);
    // A region bakes part of the full_w x full_h grid; w x h is the size of its images.
    const int full_w = plan->full_width, full_h = plan->full_height, w = plan->width, h = plan->height;
    const std::array<int, 4> region = plan->region.value_or(std::array<int, 4>{0, 0, full_w, full_h});
    const std::optional<ExportProfile> profile = plan->profile;
    const std::string& name = plan->name;
    const std::string& pattern = plan->pattern;
    report["name"] = name;
    if (profile) report["profile"] = profile_name(*profile);

    const auto program = source(a.graph, overrides, log);
    if (!program) return refused(JobStatus::BadInput);

    std::vector<MaterialImage> images;
    ReportJson notes = ReportJson::array();
    if (profile) {
        ProfilePlan pp = plan_profile(*profile, *program, name);
        for (const auto& e : pp.errors) log.error(e);
        if (!pp.errors.empty()) return refused(JobStatus::BadInput);
        for (const auto& n : pp.notes) {
            log.note(n);
            notes.push_back(n);
        }
        images = std::move(pp.images);
    } else {
        auto chosen = select_images(*program, a, pattern, log);
        if (!chosen) return refused(JobStatus::BadInput);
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
    std::string error;
    if (!parse_bit_depth_setting(a.bit_depth, depth, error) ||
        !parse_mip_filter_setting("--mip-filter", a.mip_filter, mip_filter, error) ||
        !parse_wrap_setting(a.wrap, wrap, error) ||
        !parse_dds_format_setting(a.dds_format, dds_format, error))
        return refused(log, error);
    if (a.mip_mode != "filter" && a.mip_mode != "rebake")
        return refused(log, "--mip-mode: expected filter or rebake, got '" + a.mip_mode + "'");
    if (!wrap) wrap = program->tileable() ? WrapMode::Repeat : WrapMode::Clamp;
    if (!mip_filter) mip_filter = MipFilter::Box;
    const bool explicit_mips =
        a.mip_mode != "filter" || a.mip_filter != "box" || !a.wrap.empty() || a.level_files;
    if (explicit_mips && !a.mips)
        return refused(
            log, "--mip-filter, --mip-mode, --wrap and --level-files apply to mip pyramids: add --mips");

    std::vector<ImageFile> files_to_write;
    std::set<std::string> paths;
    size_t bytes = 0;
    for (const auto& o : program->outputs())
        if (needed[static_cast<size_t>(&o - program->outputs().data())])
            bytes += Image::bytes_for(w, h, channel_count(o.type));
    for (const MaterialImage& img : images) {
        const int nc = static_cast<int>(img.channels.size());
        ImageFile j{&img, replace_all(pattern, "{output}", img.name), {}, false, DdsFormat::Rgba8, ""};
        const bool srgb = img.srgb;
        j.write.srgb = srgb;
        j.write.unassociated_alpha = nc == 4;
        j.dds = is_gpu_texture_path(j.path);  // DDS or KTX2: a DdsFormat
        // Where a depth the user did not give on the command line comes from, for messages.
        const std::string depth_source = depth     ? "--bit-depth"
                                         : profile ? "the profile's or the output's bit depth"
                                                   : "the output's \"bit_depth\"";
        if (j.dds) {
            j.write.depth = depth.value_or(
                img.depth.value_or(img.preferred_depth.value_or(srgb ? BitDepth::U8 : BitDepth::U16)));
            const DdsFormat f = dds_format.value_or(profile ? profile_dds_format(*profile, img, j.write.depth)
                                                            : default_dds_format(nc, srgb, j.write.depth));
            j.dds_format = f;
            if (dds_single_channel(f) && nc != 1)
                return refused(log, j.path + ": --dds-format " + dds_format_name(f) +
                                        " holds one channel, and '" + img.name + "' has " +
                                        std::to_string(nc));
            j.format = is_ktx2_path(j.path) ? "KTX2" : "DDS";
        } else {
            const auto format = format_for_path(j.path);
            if (!format)
                return refused(log, j.path +
                                        ": unsupported image format (use .png, .tif, .exr, .jpg, .tga, "
                                        ".hdr, .dds or .ktx2)");
            j.write.depth = resolve_depth(img, *format, depth);
            if (!format->supports(j.write.depth))
                return refused(log, j.path + ": " + format->name + " cannot store " + depth_source + " " +
                                        bit_depth_name(j.write.depth));
            if (nc == 4 && (format->name == "JPEG" || format->name == "HDR"))
                return refused(log, j.path + ": " + format->name + " cannot store the 4 channels of '" +
                                        img.name + "' (use .png, .tga, .tif or .exr)");
            j.format = format->name;
        }
        if (!paths.insert(fs::absolute(j.path).lexically_normal().string()).second)
            return refused(log, j.path + ": two outputs would write the same file");
        if (std::string e = overwrite_error(j.path, a.graph, *program); !e.empty()) return refused(log, e);
        if (!a.report.empty() && same_path(j.path, a.report))
            return refused(log, a.report + ": --report names a file the bake writes");
        // As given, as 3D bakes and the report record it: the path the graph is found at again
        // from the folder the bake ran in.
        j.write.metadata["texgraph:graph"] = a.graph;
        j.write.metadata["texgraph:output"] = img.name;
        if (!a.region.empty()) {
            // Where this region belongs, for texgraph assemble.
            j.write.metadata["texgraph:size"] = std::to_string(full_w) + "x" + std::to_string(full_h);
            j.write.metadata["texgraph:region"] = region_text(region);
            // The border rule `bake --mips` filters this graph's pyramid with, for
            // `texgraph assemble --mips`.
            j.write.metadata["texgraph:wrap"] = wrap_mode_name(*wrap);
        }
        if (!img.output) j.write.metadata["texgraph:channels"] = channel_text(*program, img);
        if (profile) j.write.metadata["texgraph:profile"] = profile_name(*profile);
        if (img.normal_map)
            j.write.metadata["texgraph:normal_convention"] = normal_convention_name(img.normal_convention);
        bytes += Image::bytes_for(w, h, nc);                   // encoded copy
        if (!img.output) bytes += Image::bytes_for(w, h, nc);  // assembled
        if (a.mips) bytes += MipPyramid::total_floats(w, h, 1, nc) * sizeof(float);
        files_to_write.push_back(std::move(j));
    }
    if (!a.report.empty())
        if (std::string e = overwrite_error(a.report, a.graph, *program); !e.empty()) return refused(log, e);
    // The material documents beside a profile's textures (.gltf, .mtlx, ...), written with them.
    std::vector<std::string> image_paths;
    for (const ImageFile& j : files_to_write) image_paths.push_back(j.path);
    std::vector<std::string> document_notes;
    const auto documents = plan_documents(a, profile, pattern, name, image_paths, document_notes, error);
    if (!documents) return refused(log, error);
    for (const auto& n : document_notes) {
        log.note(n);
        report["notes"].push_back(n);
    }
    const auto limit = parse_memory_limit(a.max_memory, error);
    if (!limit) return refused(log, error);
    if (bytes > *limit)
        return refused(log, "a " + std::to_string(w) + "x" + std::to_string(h) + " bake of " +
                                std::to_string(files_to_write.size()) + " output(s) needs about " +
                                std::to_string(bytes >> 20) + " MiB, " + memory_limit_text(*limit));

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
        log.diagnostic(*e);
        return refused(JobStatus::BadInput);
    }
    opts.progress = [&log](size_t done, size_t total) { log.progress(done, total); };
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
            if (bad->node < 0)
                return refused(
                    log, a.graph + ": output '" + bad->output->name + "' is a constant " + what + where);
            const ProgramNode& n = program->nodes()[static_cast<size_t>(bad->node)];
            // Located like the compiler's diagnostics: file:line:column: error: node ...
            log.diagnostic((n.file.empty() ? a.graph : n.file) + ":" + std::to_string(n.loc.line) + ":" +
                           std::to_string(n.loc.column) + ": error: node '" + n.id + "' (" + n.type->name +
                           "): makes " + what + " from finite inputs" + where);
            return refused(JobStatus::BadInput);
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

    WriteTransaction files;
    JobResult result;
    std::vector<std::string> texture_paths;  // each image's file (level 0's with level files)
    ReportJson report_files = ReportJson::array();
    for (const ImageFile& j : files_to_write) {
        if (!create_parent_folder(j.path, error)) return refused(log, error, JobStatus::Failure);
        const MaterialImage& img = *j.image;
        const int nc = static_cast<int>(img.channels.size());
        const bool integer = j.write.depth == BitDepth::U8 || j.write.depth == BitDepth::U16;
        std::string what = std::to_string(w) + "x" + std::to_string(h) + ", " + std::to_string(nc) +
                           (nc == 1 ? " channel, " : " channels, ");
        bool srgb_file = j.write.srgb && integer;
        std::string depth_name = bit_depth_name(j.write.depth);
        if (j.dds) {
            const DdsFormat f = j.dds_format;
            what += j.format + " " + dds_format_name(f);
            srgb_file = dds_srgb(f);
            depth_name = f == DdsFormat::Rgba16f ? "half" : f == DdsFormat::R16 ? "16" : "8";
        } else {
            what += depth_name + (integer ? "-bit " : " ") + (srgb_file ? "sRGB" : "linear");
        }
        if (!img.output) what += ": " + channel_text(*program, img);
        // The report's record of each file this job writes.
        auto record = [&](const std::string& path, int width, int height, int levels, int level) {
            ReportJson f = {{"path", path},
                            {"name", img.name},
                            {"format", j.format},
                            {"width", width},
                            {"height", height},
                            {"channels", nc},
                            {"bit_depth", depth_name},
                            {"color_space", srgb_file ? "srgb" : "linear"},
                            {"outputs", ReportJson::array()},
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
            mw.dds = j.dds_format;
            mw.level_files = a.level_files;
            std::vector<std::string> written;
            if (!write_mip_pyramid(files, *pyramid, j.path, mw, written, error))
                return refused(log, error, JobStatus::Failure);
            texture_paths.push_back(written[0]);
            if (written.size() == 1) {
                record(written[0], w, h, pyramid->levels(), -1);
            } else {
                for (size_t k = 0; k < written.size(); ++k) {
                    const MipLevel& l = pyramid->level(static_cast<int>(k));
                    record(written[k], l.width, l.height, 1, static_cast<int>(k));
                }
            }
            what += ", " + std::to_string(pyramid->levels()) + " mip levels";
            result.summary.push_back(
                "wrote " + (written.size() == 1 ? written[0] : written[0] + " ... " + written.back()) + " (" +
                what + ")");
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
            mw.dds = j.dds_format;
            std::vector<std::string> written;
            std::copy_n(pixels->data(), pixels->size(), single.data(0));
            ok = write_mip_pyramid(files, single, j.path, mw, written, error);
        } else {
            ok = files.write(*pixels, j.path, j.write, error);
        }
        if (!ok) return refused(log, error, JobStatus::Failure);
        record(j.path, w, h, 1, -1);
        result.summary.push_back("wrote " + j.path + " (" + what + ")");
        texture_paths.push_back(j.path);
    }
    std::vector<const MaterialImage*> written_images;
    for (const ImageFile& j : files_to_write) written_images.push_back(j.image);
    if (!write_documents(files, *documents, *program, name, written_images, texture_paths,
                         *parse_preview_mesh(a.preview_mesh), result.summary, error))
        return refused(log, error, JobStatus::Failure);
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    report["width"] = w;
    report["height"] = h;
    if (!files.commit(error)) return refused(log, error, JobStatus::Failure);
    result.status = JobStatus::Ok;
    report["files"] = report_files;
    for (const DocumentFile& d : *documents)
        report["documents"].push_back({{"path", d.path}, {"format", document_kind_name(d.kind)}});
    return result;
}

}  // namespace

std::optional<std::vector<ParameterOverride>> parse_set_values(const std::vector<std::string>& values,
                                                               std::string& error) {
    std::vector<ParameterOverride> out;
    for (const auto& v : values) {
        const size_t eq = v.find('=');
        if (eq == std::string::npos || eq == 0) {
            error = "--set: expected NAME=VALUE (e.g. --set roughness=0.4), got '" + v + "'";
            return std::nullopt;
        }
        out.push_back({v.substr(0, eq), v.substr(eq + 1)});
    }
    return out;
}

bool is_volume_size(const std::string& size) { return std::count(size.begin(), size.end(), 'x') == 2; }

JobResult bake_job(const BakeSettings& a, const ProgramSource& source, JobLog& log, ReportJson& report) {
    std::string error;
    const auto overrides = parse_set_values(a.sets, error);
    if (!overrides) return refused(log, error);
    if (!a.node.empty() && (!a.outputs.empty() || !a.profile.empty()))
        return refused(log, std::string("--node bakes one node; it takes no ") +
                                (a.outputs.empty() ? "--profile" : "--output"));
    // --node: the graph compiled with the node as its one output (node_outputs.hpp).
    const ProgramSource node_source = a.node.empty() ? ProgramSource() : node_program_source(a.node);
    const ProgramSource& program = a.node.empty() ? source : node_source;
    if (!is_volume_size(a.size)) return bake_flat_job(a, *overrides, program, log, report);
    if (a.level_files)
        return refused(log, "--level-files: a 3D bake's mip levels go into one DDS volume texture");
    if (!a.region.empty())
        return refused(log, "--region: only 2D bakes take it (3D bakes split into slabs by themselves)");
    return bake_volume_job(a, *overrides, program, log, report);
}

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

ReportJson channel_json(const Program& program, const MaterialImage& img) {
    ReportJson channels = ReportJson::array();
    for (size_t c = 0; c < img.channels.size(); ++c) {
        const PackChannel& ch = img.channels[c];
        ReportJson j = {
            {"channel", img.channels.size() == 1 ? "gray" : pack_channel_key(static_cast<int>(c))}};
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

CompileOptions set_flag_compile_options(const std::vector<ParameterOverride>& overrides) {
    CompileOptions options;
    options.overrides = overrides;
    options.overrides_origin = "--set";
    return options;
}

std::unique_ptr<Program> compile_graph_file(const std::string& path,
                                            const std::vector<ParameterOverride>& overrides, bool warnings,
                                            JobLog& log) {
    std::string text, error;
    if (!read_graph_text(path, text, error)) {
        log.error(error);
        return nullptr;
    }
    Diagnostics diags(path);
    auto program = compile_text(text, path, builtin_nodes(), diags, set_flag_compile_options(overrides));
    for (const auto& d : diags.items())
        if (d.severity == Severity::Error || warnings) log.diagnostic(diags.format(d));
    if (!program && !diags.has_errors()) log.error(path + ": the graph did not compile");
    return program;
}

ProgramSource graph_file_source(bool warnings) {
    return [warnings](const std::string& path, const std::vector<ParameterOverride>& overrides,
                      JobLog& log) -> std::shared_ptr<const Program> {
        return compile_graph_file(path, overrides, warnings, log);
    };
}

}  // namespace texgraph
