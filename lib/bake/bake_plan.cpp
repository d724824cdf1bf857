#include "bake/bake_plan.hpp"

#include <filesystem>
#include <system_error>

#include "bake/size_text.hpp"
#include "mip/mip_io.hpp"

namespace texgraph {

namespace {

namespace fs = std::filesystem;

/// With a profile and mips: the error where the pyramid would go into one file per level,
/// which no engine imports (saying what to write instead), or "".
std::string profile_mips_error(ExportProfile p, const std::string& pattern) {
    if (mip_container(pattern, false) != MipContainer::LevelFiles) return "";
    const std::string engine = profile_engine_name(p);
    const std::string what =
        "--profile " + std::string(profile_name(p)) + " --mips: " + fs::path(pattern).extension().string() +
        " files hold one mip level each (NAME.mip0, NAME.mip1, ...), which " + engine + " does not import";
    if (p == ExportProfile::Gltf)
        return what + ": glTF images are PNG or JPEG without levels and viewers make their own; drop --mips";
    if (!profile_imports_mip_chain(p))
        return what + ": " + engine + " makes the levels from the image itself; drop --mips";
    return what +
           ": write DDS files with the whole chain (-o DIR/, or -o DIR/{output}.dds), or drop --mips (" +
           engine + " then makes the levels on import)";
}

}  // namespace

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
    for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size()))
        s.replace(p, from.size(), to);
    return s;
}

bool is_material_name(const std::string& name) {
    return !name.empty() && name.size() <= 128 &&
           name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") ==
               std::string::npos;
}

std::string profile_folder_extension(ExportProfile p, bool mips, bool level_files) {
    return mips && !level_files && profile_imports_mip_chain(p) ? ".dds" : ".png";
}

std::optional<FlatBakePlan> plan_flat_bake(const BakeSettings& s, std::string& error) {
    auto refuse = [&](std::string message) {
        error = std::move(message);
        return std::nullopt;
    };
    FlatBakePlan plan;
    const std::vector<int> sides = parse_sides(s.size);
    if (sides.empty() || sides.size() > 2)
        return refuse("--size: expected W, WxH or WxHxD with sides in [1, " + std::to_string(kMaxSide) +
                      "] (e.g. 1024, 2048x1024 or 128x128x128), got '" + s.size + "'");
    plan.full_width = sides[0];
    plan.full_height = sides.back();
    if (const std::string flag = first_given(s, BakeDims::Volume); !flag.empty())
        return refuse(flag + ": only 3D bakes take it (give --size WxHxD, e.g. 128x128x128)");
    std::array<int, 4> region{0, 0, plan.full_width, plan.full_height};
    if (!s.region.empty()) {
        if (!parse_region(s.region, plan.full_width, plan.full_height, region))
            return refuse(
                "--region: expected x0,y0,x1,y1 with 0 <= x0 < x1 <= " + std::to_string(plan.full_width) +
                " and 0 <= y0 < y1 <= " + std::to_string(plan.full_height) +
                " (pixels of the --size image), got '" + s.region + "'");
        if (s.mips)
            return refuse(
                "--region: a region has no mip pyramid of its own; assemble the regions "
                "(texgraph assemble), then make the pyramid (texgraph mip)");
        if (is_gpu_texture_path(s.output_path))
            return refuse(
                "--region: write regions as .exr, .tif or .png (they carry their place for texgraph "
                "assemble), not .dds or .ktx2");
        plan.region = region;
    }
    plan.width = region[2] - region[0];
    plan.height = region[3] - region[1];
    if (fs::path(s.output_path).extension() == ".vdb")
        return refuse(s.output_path + ": a .vdb volume needs a 3D --size WxHxD (e.g. --size 128x128x128)");
    if (!s.profile.empty()) {
        plan.profile = parse_profile(s.profile);
        if (!plan.profile) {
            std::string all;
            for (ExportProfile p : all_profiles())
                all += (all.empty() ? "" : ", ") + std::string(profile_name(p));
            return refuse("--profile: expected one of " + all + ", got '" + s.profile + "'");
        }
        if (!s.outputs.empty())
            return refuse("--output and --profile do not combine: a profile decides the files it writes");
    }
    plan.name = s.name.empty() ? fs::path(s.graph).stem().string() : s.name;
    if (!is_material_name(plan.name))
        return refuse("--name: use letters, digits, '_', '-' and '.' (at most 128), got '" + plan.name + "'");
    // With a profile, -o is a folder (the profile's file names in it, as PNG) or a pattern
    // whose {output} becomes each file's name.
    plan.pattern = replace_all(s.output_path, "{name}", plan.name);
    if (plan.profile && plan.pattern.find("{output}") == std::string::npos) {
        std::error_code ec;
        if (plan.pattern.empty() || (plan.pattern.back() != '/' && !fs::is_directory(plan.pattern, ec)))
            return refuse(
                "-o: --profile writes several files: give a folder (-o out/) or a pattern with {output} "
                "(-o out/{output}.tga), got '" +
                s.output_path + "'");
        plan.pattern = (fs::path(plan.pattern) /
                        ("{output}" + profile_folder_extension(*plan.profile, s.mips, s.level_files)))
                           .string();
    }
    if (plan.profile && s.mips && !s.level_files) {
        if (std::string e = profile_mips_error(*plan.profile, plan.pattern); !e.empty())
            return refuse(std::move(e));
    }
    return plan;
}

}  // namespace texgraph
