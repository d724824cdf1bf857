#pragma once
// What the block-compression tests (dds_bc_test.cpp, bc7_test.cpp) share: the gallery's
// material textures they compress, baked once per test process, and a file's level as stored.

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>

#include "cli_util.hpp"
#include "image/image_io.hpp"
#include "mip/mip_pyramid.hpp"
#include "test_util.hpp"

namespace texgraph::bc_test {

/// The gallery's material textures at 256^2, baked once: stone_material's outputs and
/// marble's and wood's colour, as PNG (sRGB colour, 8-bit data; the height 16-bit), named
/// SAMPLE_OUTPUT.png; removed when the process exits.
inline const std::filesystem::path& sources() {
    namespace fs = std::filesystem;
    static const fs::path dir = [] {
        const fs::path d = fs::temp_directory_path() / ("texgraph-bc-" + std::to_string(getpid()));
        for (const char* sample : {"stone_material", "marble", "wood"}) {
            std::string log;
            const std::string cmd =
                test::quote(test::texgraph_binary()) + " bake " +
                test::quote(
                    (fs::path(test::source_dir()) / "samples" / (std::string(sample) + ".json")).string()) +
                " --size 256 -q -o " + test::quote((d / (std::string(sample) + "_{output}.png")).string());
            EXPECT_EQ(test::run_command(cmd, &log), 0) << log;
        }
        std::atexit([] {
            std::error_code ec;
            fs::remove_all(sources(), ec);
        });
        return d;
    }();
    return dir;
}

/// A file's level 0 as stored (no decoding).
inline Image stored(const std::filesystem::path& path) {
    std::string error;
    auto img = read_image_level(path.string(), 0, error);
    EXPECT_TRUE(img) << error;
    return img ? std::move(*img) : Image(1, 1, 1);
}

/// The one-level pyramid of `img`.
inline MipPyramid single_level(const Image& img) {
    MipPyramid p(img.width(), img.height(), 1, img.channels(), 1);
    std::copy_n(img.data(), img.size(), p.data(0));
    return p;
}

}  // namespace texgraph::bc_test
