// The table of a bake job's settings: what the bake command's flags, a manifest's fields and
// bake_command_line() are built from.

#include "bake/bake_fields.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace texgraph {
namespace {

TEST(BakeFields, NameEachSettingOnceAndItsFieldIsItsFlag) {
    std::set<std::string> keys, flags;
    for (const auto& f : bake_fields()) {
        SCOPED_TRACE(f.flag);
        EXPECT_TRUE(flags.insert(long_flag(f)).second);
        EXPECT_NE(std::string(f.help), "");
        if (!*f.key) continue;
        EXPECT_TRUE(keys.insert(f.key).second);
        EXPECT_EQ(find_bake_field(f.key), &f);
        // A field is its flag without the dashes, '-' -> '_', but for the three whose flags say
        // otherwise: the positional graph, -o (the path) and --output (the outputs, a list).
        std::string expected = long_flag(f).substr(f.kind == BakeFieldKind::Graph ? 0 : 2);
        for (char& c : expected)
            if (c == '-') c = '_';
        if (expected == "output_path")
            expected = "output";
        else if (expected == "output")
            expected = "outputs";
        EXPECT_EQ(f.key, expected);
        if (f.kind == BakeFieldKind::Choice) {
            EXPECT_FALSE(f.choices.empty());
        }
        if (f.kind == BakeFieldKind::Integer) {
            EXPECT_LT(f.min, f.max);
        }
    }
    EXPECT_EQ(find_bake_field("threads"), nullptr);  // how a bake runs: no manifest field
    EXPECT_EQ(find_bake_field("nope"), nullptr);
}

TEST(BakeFields, ACommandLineHasTheGraphTheSizeTheGivenSettingsAndTheOutputLast) {
    BakeSettings s;
    s.graph = "marble.json";
    s.output_path = "out/my marble.png";
    EXPECT_EQ(bake_command_line(s), "texgraph bake marble.json --size 512 -o 'out/my marble.png'");
    s.size = "64x64x8";
    s.sets = {"grain=0.5", "tint=[1,0,0]"};
    s.outputs = {"albedo"};
    s.mips = true;
    s.mip_filter = "kaiser";
    s.tile_size = 32;
    s.vdb_half = true;
    s.slab_depth = 4;
    s.threads = 3;  // how it runs: left out
    s.quiet = true;
    s.report = "r.json";
    EXPECT_EQ(bake_command_line(s),
              "texgraph bake marble.json --size 64x64x8 --set grain=0.5 --set 'tint=[1,0,0]' --output albedo "
              "--mips --mip-filter kaiser --tile-size 32 --vdb-half --slab-depth 4 -o 'out/my marble.png'");
}

TEST(BakeFields, FirstGivenNamesTheFirstSettingOfOneKindOfBake) {
    BakeSettings s;
    EXPECT_EQ(first_given(s, BakeDims::Volume), "");
    s.slab_depth = 8;
    EXPECT_EQ(first_given(s, BakeDims::Volume), "--slab-depth");
    s.vdb_compression = "zip";
    EXPECT_EQ(first_given(s, BakeDims::Volume), "--vdb-compression");
    s.bounds = "0,0,0,2,2,2";
    EXPECT_EQ(first_given(s, BakeDims::Volume), "--bounds");
    EXPECT_EQ(first_given(s, BakeDims::Flat), "");
    s.profile = "unreal";
    EXPECT_EQ(first_given(s, BakeDims::Flat), "--profile");
}

}  // namespace
}  // namespace texgraph
