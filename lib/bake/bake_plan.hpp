#pragma once
// A 2D bake's preflight: the settings a bake can check before it reads its graph (the image
// size, the region, 3D-only settings, the export profile, the material's name, the output
// path and its format), checked once, in one place, for every program that bakes (the `bake`
// and `batch` commands, and any program linking the library), as ImageBufAlgo's IBAprep checks
// an operation's images before it runs.
//
// A refused plan has one error, worded as `texgraph bake` prints it (after "texgraph: error: ")
// and naming the flag it is about; a caller picks its exit code (texgraph: 2, bad input).
// Nothing here writes a file; it reads the file system only to tell whether -o names a folder.

#include <array>
#include <optional>
#include <string>

#include "bake/bake_fields.hpp"
#include "bake/material.hpp"

namespace texgraph {

/// What a 2D bake's settings say, checked.
struct FlatBakePlan {
    int full_width = 0, full_height = 0;  // of the --size image
    /// Pixels x0, y0, x1, y1 of that image, when the bake is a region of it.
    std::optional<std::array<int, 4>> region;
    int width = 0, height = 0;  // of the images written: the region's, or the whole image's
    std::optional<ExportProfile> profile;
    std::string name;  // {name}: --name, or the graph file's stem
    /// -o with {name} filled in; with a profile and a folder, FOLDER/{output}.EXT.
    std::string pattern;
};

/// The preflight of a 2D bake (a --size of W or WxH). nullopt, with `error` set, when the
/// settings cannot make a bake.
std::optional<FlatBakePlan> plan_flat_bake(const BakeSettings& settings, std::string& error);

/// `s` with every `from` replaced by `to`, left to right: how output patterns' placeholders
/// ({name}, {output}, a batch's {seed}, ...) are filled in.
std::string replace_all(std::string s, const std::string& from, const std::string& to);

/// Whether `name` may be a material's name ({name} in file names): 1 to 128 letters, digits,
/// '_', '-' and '.'.
bool is_material_name(const std::string& name);

/// The extension of the files a profile writes into a folder (-o out/): ".dds" with --mips
/// (and without --level-files) where the engine imports a DDS's mip chain, else ".png".
std::string profile_folder_extension(ExportProfile p, bool mips, bool level_files);

}  // namespace texgraph
