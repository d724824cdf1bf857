#include "volume/atlas.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "file/read_file.hpp"
#include "image/image_io.hpp"

namespace texgraph {

namespace fs = std::filesystem;

AtlasLayout AtlasLayout::for_volume(int width, int height, int depth) {
    AtlasLayout l;
    l.tile_width = width;
    l.tile_height = height;
    l.slices = depth;
    l.columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(depth))));
    while (l.columns > 1 && (l.columns - 1) * (l.columns - 1) >= depth) --l.columns;  // sqrt rounding
    l.rows = (depth + l.columns - 1) / l.columns;
    return l;
}

void place_slices(const Volume& slab, int z0, const AtlasLayout& layout, Image& atlas) {
    const int nc = slab.channels();
    const size_t row = static_cast<size_t>(slab.width()) * nc;
    for (int s = 0; s < slab.depth(); ++s) {
        const int k = z0 + s, x0 = layout.tile_x(k), y0 = layout.tile_y(k);
        for (int j = 0; j < slab.height(); ++j)
            std::copy_n(slab.voxel(0, j, s), row, atlas.pixel(x0, y0 + j));
    }
}

std::string atlas_sidecar_text(const AtlasSidecar& s) {
    const nlohmann::ordered_json j = {
        {"texgraph_atlas", 1},
        {"image", s.image},
        {"output", s.output},
        {"graph", s.graph},
        {"tile_width", s.layout.tile_width},
        {"tile_height", s.layout.tile_height},
        {"columns", s.layout.columns},
        {"rows", s.layout.rows},
        {"slices", s.layout.slices},
        {"order", "slices left to right, then top to bottom, from the top-left tile"},
        {"axes",
         {{"x", "tile column, left to right"}, {"y", "tile row, top to bottom"}, {"z", "slice index"}}},
        {"color_space", s.color_space},
        {"channels", s.channels},
        {"bounds", s.bounds},
    };
    return j.dump(2) + "\n";
}

std::string atlas_sidecar_path(const std::string& atlas_path) { return atlas_path + ".json"; }

std::string stack_slice_path(const std::string& path, int k, int depth) {
    int digits = 4;
    for (int d = depth - 1; d >= 10000; d /= 10) ++digits;
    std::string index = std::to_string(k);
    index.insert(0, static_cast<size_t>(std::max(0, digits - static_cast<int>(index.size()))), '0');
    const fs::path p(path);
    fs::path name = p.stem();
    name += ".z" + index;
    name += p.extension();
    return (p.parent_path() / name).string();
}

std::optional<SampledVolume> read_atlas(const std::string& path, size_t max_bytes, std::string& error) {
    const std::string sidecar_path = atlas_sidecar_path(path);
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
        error = path + ": no such file";
        return std::nullopt;
    }
    FileReadFailure failure;
    const std::optional<std::string> sidecar = read_file(sidecar_path, 1u << 20, failure);
    if (!sidecar && failure.kind != FileReadFailure::Kind::CannotOpen &&
        failure.kind != FileReadFailure::Kind::CannotRead) {
        error = path + ": a slice atlas needs its sidecar " + fs::path(sidecar_path).filename().string() +
                " (written beside it by texgraph bake --volume-format atlas)";
        return std::nullopt;
    }
    AtlasLayout l;
    std::string color_space;
    std::array<double, 6> bounds{0, 0, 0, 1, 1, 1};
    try {
        // A sidecar that does not open or read parses as empty: not a valid sidecar.
        const nlohmann::json j = nlohmann::json::parse(sidecar ? *sidecar : std::string());
        auto side = [&](const char* key) {
            // Range-checked as a number first: converting 1e90 to int is undefined.
            const nlohmann::json& v = j.at(key);
            if (!v.is_number_integer() || v.get<double>() < 1 || v.get<double>() > 65536)
                throw std::out_of_range(std::string("\"") + key + "\" must be an integer in [1, 65536]");
            return v.get<int>();
        };
        l.tile_width = side("tile_width");
        l.tile_height = side("tile_height");
        l.columns = side("columns");
        l.rows = side("rows");
        l.slices = side("slices");
        color_space = j.value("color_space", "linear");
        if (j.contains("bounds")) bounds = j.at("bounds").get<std::array<double, 6>>();
    } catch (const std::exception& e) {
        error = sidecar_path + ": not a valid atlas sidecar (" + e.what() + ")";
        return std::nullopt;
    }
    if (l.slices > static_cast<long long>(l.columns) * l.rows) {
        error = sidecar_path + ": " + std::to_string(l.slices) + " slices do not fit in " +
                std::to_string(l.columns) + "x" + std::to_string(l.rows) + " tiles";
        return std::nullopt;
    }
    for (int a = 0; a < 3; ++a)
        if (!(bounds[a + 3] > bounds[a]) || !std::isfinite(bounds[a]) || !std::isfinite(bounds[a + 3])) {
            error =
                sidecar_path + ": \"bounds\" must be [x0, y0, z0, x1, y1, z1] with x0 < x1, y0 < y1, z0 < z1";
            return std::nullopt;
        }
    const double voxels = static_cast<double>(l.tile_width) * l.tile_height * l.slices;
    if (voxels * 3 * sizeof(float) > static_cast<double>(max_bytes) ||
        static_cast<double>(l.width()) * l.height() * 4 * sizeof(float) >
            2.0 * static_cast<double>(max_bytes)) {
        error = path + ": the atlas holds " + std::to_string(l.tile_width) + "x" +
                std::to_string(l.tile_height) + "x" + std::to_string(l.slices) + " voxels, more than the " +
                std::to_string(max_bytes >> 20) + " MiB a volume node may load";
        return std::nullopt;
    }
    std::string read_error;
    const auto img = read_image(path, read_error, color_space == "srgb");
    if (!img) {
        error = read_error;
        return std::nullopt;
    }
    if (img->width() != l.width() || img->height() != l.height()) {
        error = path + ": the image is " + std::to_string(img->width()) + "x" +
                std::to_string(img->height()) + " but its sidecar describes " + std::to_string(l.width()) +
                "x" + std::to_string(l.height());
        return std::nullopt;
    }
    // Greyscale (1 channel, or 2 with alpha) gives a float volume; 3 or more a colour one.
    const int nc = img->channels() >= 3 ? 3 : 1;
    SampledVolume out;
    out.voxels = Volume(l.tile_width, l.tile_height, l.slices, nc);
    for (int k = 0; k < l.slices; ++k)
        for (int j = 0; j < l.tile_height; ++j)
            for (int i = 0; i < l.tile_width; ++i) {
                const float* p = img->pixel(l.tile_x(k) + i, l.tile_y(k) + j);
                std::copy_n(p, nc, out.voxels.voxel(i, j, k));
            }
    const int n[3] = {l.tile_width, l.tile_height, l.slices};
    for (int a = 0; a < 3; ++a) {
        out.step[a] = (bounds[a + 3] - bounds[a]) / n[a];
        out.origin[a] = bounds[a] + 0.5 * out.step[a];
    }
    out.description = "atlas " + path + ", " + std::to_string(n[0]) + "x" + std::to_string(n[1]) + "x" +
                      std::to_string(n[2]);
    return out;
}

}  // namespace texgraph
