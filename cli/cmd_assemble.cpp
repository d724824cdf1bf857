// texgraph assemble TILE... -o OUTPUT: joins the regions that `texgraph bake --region` wrote
// into the one image they are parts of.
//
// The whole image is never in memory: it is written band by band (64 rows, or a row of
// tiles of a tiled EXR/TIFF), each band read from the rows of the tiles it crosses, so a
// texture larger than this machine's memory assembles in about four bands' worth of it.
//
// With --mips the output is a tiled, mipmapped EXR or TIFF whose levels are those `bake --mips`
// and `texgraph mip` make: level 0 streamed as above, each coarser level reduced from the one
// above while that one is written (MipRowReducer), held in a temporary file beside the output
// until its turn, and the levels below a band's size made in memory.
//
// Each tile carries where it belongs (`texgraph:region` = "x0,y0,x1,y1" in the pixels of the
// whole image, `texgraph:size` = "WxH"). The tiles must agree on the whole size, channels,
// bit depth, colour space and output, and cover the image exactly once; pixel values are
// copied without conversion, so the result is the bits a one-piece bake writes.

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "bake/size_text.hpp"
#include "commands.hpp"
#include "common.hpp"
#include "image/image_io.hpp"
#include "mip/mip_io.hpp"

namespace texgraph::cli {

namespace {

/// Rows per band (rounded to whole rows of tiles for a tiled output).
constexpr int kBandRows = 64;
/// Memory beyond the bands: the program, the readers' and writer's state.
constexpr size_t kFixedBytes = size_t{24} << 20;

struct AssembleArgs {
    std::vector<std::string> tiles;
    std::string output;
    int tile_size = 64;
    std::string compression = "zip";
    std::string max_memory;
    bool mips = false;
    std::string mip_filter = "box";
    std::string wrap;  // "": the tiles' texgraph:wrap (bake --mips's for the graph), else repeat
    bool quiet = false;
};

struct Tile {
    std::string path;
    ImageFileInfo info;
    std::array<int, 4> region{};
};

std::string attribute(const ImageFileInfo& info, const std::string& name) {
    const auto it = info.texgraph.find(name);
    return it == info.texgraph.end() ? std::string() : it->second;
}

int run_assemble(const AssembleArgs& a) {
    const auto limit = parse_max_memory(a.max_memory);
    if (!limit) return kExitBadInput;
    const auto format = format_for_path(a.output);
    if (!format) {
        print_error(a.output + ": unsupported output format (use .exr, .tif, .png, .jpg, .tga or .hdr)");
        return kExitBadInput;
    }
    std::optional<MipFilter> filter;
    std::optional<WrapMode> wrap;
    std::string setting_error;
    if (!parse_mip_filter_setting("--mip-filter", a.mip_filter, filter, setting_error) ||
        !parse_wrap_setting(a.wrap, wrap, setting_error)) {
        print_error(setting_error);
        return kExitBadInput;
    }
    if (!filter) filter = MipFilter::Box;
    if (!a.mips && (a.mip_filter != "box" || !a.wrap.empty())) {
        print_error("--mip-filter and --wrap apply to mip pyramids: add --mips");
        return kExitBadInput;
    }
    if (a.mips && !mipmapped_format(a.output)) {
        print_error(a.output + ": --mips writes one tiled, mipmapped file: use .exr or .tif");
        return kExitBadInput;
    }
    // Read every tile's header first: the whole job is checked before any pixel is read.
    std::vector<Tile> tiles;
    int W = 0, H = 0;
    for (const auto& path : a.tiles) {
        if (same_path(path, a.output)) {
            print_error(a.output + ": is one of the tiles; write the assembled image elsewhere");
            return kExitBadInput;
        }
        std::string error;
        const auto info = read_image_info(path, error);
        if (!info) {
            print_error(error);
            return kExitBadInput;
        }
        Tile t{path, *info, {}};
        const std::string size = attribute(t.info, "texgraph:size"),
                          region = attribute(t.info, "texgraph:region");
        int w = 0, h = 0;
        if (size.empty() || region.empty()) {
            print_error(path +
                        ": is not a region of a bake (no texgraph:size and texgraph:region metadata; bake it "
                        "with --region)");
            return kExitBadInput;
        }
        const std::vector<int> sides = parse_sides(size);
        if (sides.size() == 2) w = sides[0], h = sides[1];
        if (sides.size() != 2 || !parse_region(region, w, h, t.region)) {
            print_error(path + ": bad region metadata: texgraph:size '" + size + "', texgraph:region '" +
                        region + "'");
            return kExitBadInput;
        }
        if (t.region[2] - t.region[0] != t.info.width || t.region[3] - t.region[1] != t.info.height) {
            print_error(path + ": is " + std::to_string(t.info.width) + "x" + std::to_string(t.info.height) +
                        " but its region " + region + " is not");
            return kExitBadInput;
        }
        if (tiles.empty()) {
            W = w;
            H = h;
        } else {
            const Tile& f = tiles.front();
            auto differs = [&](const std::string& what, const std::string& mine, const std::string& first) {
                print_error(path + ": " + what + " " + mine + " differs from " + f.path + "'s " + first +
                            ": the tiles are not parts of one image");
                return kExitBadInput;
            };
            if (w != W || h != H) return differs("whole size", size, attribute(f.info, "texgraph:size"));
            if (t.info.channels != f.info.channels)
                return differs("channel count", std::to_string(t.info.channels),
                               std::to_string(f.info.channels));
            if (t.info.depth != f.info.depth)
                return differs("bit depth", bit_depth_name(t.info.depth), bit_depth_name(f.info.depth));
            if (t.info.srgb != f.info.srgb)
                return differs("colour space", t.info.srgb ? "sRGB" : "linear",
                               f.info.srgb ? "sRGB" : "linear");
            if (attribute(t.info, "texgraph:output") != attribute(f.info, "texgraph:output"))
                return differs("output", "'" + attribute(t.info, "texgraph:output") + "'",
                               "'" + attribute(f.info, "texgraph:output") + "'");
        }
        tiles.push_back(std::move(t));
    }
    const Tile& first = tiles.front();
    const int nc = first.info.channels;
    if (!format->supports(first.info.depth)) {
        print_error(a.output + ": " + format->name + " cannot store the tiles' bit depth " +
                    bit_depth_name(first.info.depth));
        return kExitBadInput;
    }
    // The pyramid's filter and border rule: bake --mips's for the same graph unless given.
    StreamedMipOptions mips;
    if (a.mips) {
        const std::string tiles_wrap = attribute(first.info, "texgraph:wrap");
        if (!wrap) wrap = parse_wrap_mode(tiles_wrap).value_or(WrapMode::Repeat);
        mips.mip.filter = *filter;
        mips.mip.wrap = *wrap;
        // A baked normal map (3 channels) is renormalised at each level, as bake --mips does.
        mips.mip.normal_map = nc == 3 && !attribute(first.info, "texgraph:normal_convention").empty();
        mips.srgb = first.info.srgb;
    }
    // The image is streamed: a band of rows at a time is read from the tiles it crosses and
    // written (a row of tiles of a tiled file), so memory holds about one band, never the image.
    const bool tiled = mipmapped_format(a.output);
    const int band = tiled ? a.tile_size * std::max(1, kBandRows / a.tile_size) : kBandRows;
    mips.band = band;
    int widest = 0;
    for (const Tile& t : tiles) widest = std::max(widest, t.info.width);
    const size_t band_bytes = Image::bytes_for(W, std::min(band, H), nc);
    // The band, its encoded copy, the writer's copy in the file's type and its compressed
    // tiles, and one tile's rows as read; with --mips, the rows the pyramid's levels keep.
    const size_t bytes = band_bytes * 4 + Image::bytes_for(widest, std::min(band, H), nc) + kFixedBytes +
                         (a.mips ? streamed_mip_bytes(W, H, nc, mips) : 0);
    if (bytes > *limit) {
        print_error("assembling a " + std::to_string(W) + "x" + std::to_string(H) +
                    (a.mips ? " mipmapped" : "") + " image in bands of " + std::to_string(band) +
                    " rows needs about " + std::to_string(bytes >> 20) + " MiB, " +
                    memory_limit_text(*limit) +
                    (tiled && a.tile_size > 16 ? "; try a smaller --tile-size" : ""));
        return kExitBadInput;
    }
    // Every pixel exactly once: overlaps are found pairwise, then the areas must add up.
    uint64_t area = 0;
    for (size_t i = 0; i < tiles.size(); ++i) {
        const auto& r = tiles[i].region;
        area += static_cast<uint64_t>(r[2] - r[0]) * static_cast<uint64_t>(r[3] - r[1]);
        for (size_t j = 0; j < i; ++j) {
            const auto& q = tiles[j].region;
            if (r[0] < q[2] && q[0] < r[2] && r[1] < q[3] && q[1] < r[3]) {
                print_error(tiles[i].path + ": its region overlaps " + tiles[j].path + "'s");
                return kExitBadInput;
            }
        }
    }
    if (area != static_cast<uint64_t>(W) * static_cast<uint64_t>(H)) {
        print_error("the tiles cover " + std::to_string(area) + " of the " +
                    std::to_string(static_cast<uint64_t>(W) * static_cast<uint64_t>(H)) + " pixels of the " +
                    std::to_string(W) + "x" + std::to_string(H) + " image: some are missing");
        return kExitBadInput;
    }

    const auto t0 = std::chrono::steady_clock::now();
    std::vector<float> piece;
    // Rows [y0, y1) of the whole image: each tile that crosses them gives its part.
    const RowSource rows = [&](int y0, int y1, float* dst, std::string& error) {
        for (const Tile& t : tiles) {
            const int r0 = std::max(y0, t.region[1]), r1 = std::min(y1, t.region[3]);
            if (r0 >= r1) continue;
            const size_t row = static_cast<size_t>(t.info.width) * static_cast<size_t>(nc);
            piece.resize(row * static_cast<size_t>(r1 - r0));
            // The stored values, not decoded.
            if (!read_image_rows(t.path, r0 - t.region[1], r1 - t.region[1], piece.data(), piece.size(),
                                 error))
                return false;
            for (int y = r0; y < r1; ++y)
                std::copy_n(piece.data() + static_cast<size_t>(y - r0) * row, row,
                            dst + (static_cast<size_t>(y - y0) * static_cast<size_t>(W) +
                                   static_cast<size_t>(t.region[0])) *
                                      static_cast<size_t>(nc));
        }
        return true;
    };

    WriteOptions w;
    w.depth = first.info.depth;
    w.srgb = false;  // the values are already encoded: copied as they are, tagged as they were
    w.metadata["oiio:ColorSpace"] = first.info.srgb ? "sRGB" : "Linear";
    for (const auto& [k, v] : first.info.texgraph)
        if (k != "texgraph:region" && k != "texgraph:size" && k != "texgraph:wrap") w.metadata[k] = v;
    // A packed map's fourth channel is data, tagged so as the bake tagged it.
    w.unassociated_alpha = nc == 4;
    w.tile = a.tile_size;
    w.compression = a.compression;
    w.tiled = tiled;
    if (!create_parent_folder(a.output)) return kExitFailure;
    WriteTransaction files;
    std::string error;
    bool ok;
    if (a.mips) {
        // The metadata bake --mips writes.
        w.metadata["texgraph:mip_mode"] = "filter";
        w.metadata["texgraph:mip_filter"] = mip_filter_name(*filter);
        MipWriteOptions mw;
        mw.file = w;
        mw.wrap = *wrap;
        ok = write_streamed_mip_pyramid(files, a.output, W, H, nc, mw, mips, rows, error);
    } else {
        ok = files.write_rows(a.output, W, H, nc, band, w, rows, error);
    }
    if (!ok) {
        print_error(error);
        return kExitFailure;
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string levels = a.mips
                                   ? ", " + std::to_string(MipPyramid::level_count(W, H)) + " mip levels, " +
                                         mip_filter_name(*filter) + ", " + wrap_mode_name(*wrap)
                                   : "";
    return commit_and_report(
        files,
        {a.output + " (" + std::to_string(W) + "x" + std::to_string(H) + " from " +
         std::to_string(tiles.size()) + " tiles" + (tiled ? ", tiled" : "") + levels + ")"},
        seconds, a.quiet, "assembled");
}

}  // namespace

Run add_assemble_command(CLI::App& app) {
    auto a = std::make_shared<AssembleArgs>();
    auto* cmd = app.add_subcommand("assemble", "Join the regions baked with --region into one image");
    cmd->add_option("tiles", a->tiles, "Region files written by texgraph bake --region (any order)")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_option("-o,--output-path", a->output,
                    "The whole image: .exr/.tif are written tiled, other formats (.png, ...) as scanlines")
        ->required();
    cmd->add_option("--tile-size", a->tile_size, "Tile side of .exr/.tif outputs (default 64)")
        ->check(CLI::Range(8, 4096));
    cmd->add_option("--compression", a->compression, "EXR/TIFF compression (default zip)");
    cmd->add_option("--max-memory", a->max_memory,
                    "Refuse to assemble when the bands it streams need more memory than this: 256M, 2G, ... "
                    "(default: half of this machine's memory)");
    cmd->add_flag(
        "--mips", a->mips,
        "Write the mip pyramid too (.exr/.tif), as bake --mips does: each level made from the one above "
        "while it is written");
    cmd->add_option("--mip-filter", a->mip_filter, "box, triangle, kaiser or lanczos3 (default box)");
    cmd->add_option("--wrap", a->wrap,
                    "Mip border rule: repeat, clamp or mirror (default: bake --mips's for the tiles' graph, "
                    "repeat for a tileable one)");
    cmd->add_flag("-q,--quiet", a->quiet, "No summary");
    return [a] { return run_assemble(*a); };
}

}  // namespace texgraph::cli
