// VDB export, read back with OpenVDB itself: grid names, class, transform, active voxels and
// values at voxel centres against the graph evaluated there. The only test file that
// includes OpenVDB.

#include "volume/vdb.hpp"

#include <gtest/gtest.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <sys/resource.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "bake/bake.hpp"
#include "test_util.hpp"

namespace texgraph {
namespace {

namespace fs = std::filesystem;

// A float output with zeros (the clamp) and a colour output.
const char* kGraph = R"({"texgraph": 1, "tileable": false, "nodes": {
    "base": {"type": "perlin", "frequency": 3, "seed": 4},
    "fbm": {"type": "fbm", "input": "base", "octaves": 3},
    "density": {"type": "remap", "input": "fbm", "from_min": 0, "from_max": 0.5, "to_min": 0, "to_max": 1,
                "clamp": true},
    "tint": {"type": "ramp", "input": "fbm", "stops": [[0, [0.2, 0.1, 0]], [1, [1, 0.9, 0.7]]]}},
    "outputs": {"density": "density", "tint": {"node": "tint", "color_space": "linear"}}})";

struct Baked {
    std::unique_ptr<Program> program;
    VolumeBakeOptions options;
    std::vector<BakedVolume> volumes;  // the whole bake, in one piece
};

Baked bake_whole(int w, int h, int d, std::array<double, 6> bounds) {
    Baked b;
    b.program = test::compile_ok(kGraph);
    b.options.width = w;
    b.options.height = h;
    b.options.depth = d;
    b.options.bounds = bounds;
    bake_3d(*b.program, b.options, b.volumes);
    return b;
}

/// Writes `b` through a VdbWriter fed in slabs of `slab` slices; returns the file's path.
std::string write_vdb(const Baked& b, int slab, VdbWriteOptions w, const std::string& name = "out.vdb") {
    w.width = b.options.width;
    w.height = b.options.height;
    w.depth = b.options.depth;
    w.bounds = b.options.bounds;
    VdbWriter writer({{"density", 1}, {"Cd", 3}}, w);
    std::vector<BakedVolume> part;
    for (int z0 = 0; z0 < w.depth; z0 += slab) {
        VolumeBakeOptions o = b.options;
        o.z_begin = z0;
        o.z_end = std::min(w.depth, z0 + slab);
        bake_3d(*b.program, o, part);
        for (size_t g = 0; g < 2; ++g) writer.add_slab(g, part[g].volume, z0);
    }
    const std::string path = (fs::path(test::temp_dir()) / name).string();
    std::string error;
    EXPECT_TRUE(writer.write(path, path, error)) << error;
    return path;
}

openvdb::GridPtrVecPtr read_grids(const std::string& path, openvdb::MetaMap::Ptr* meta = nullptr) {
    openvdb::initialize();
    openvdb::io::File file(path);
    file.open();
    auto grids = file.getGrids();
    if (meta) *meta = file.getMetadata();
    file.close();
    return grids;
}

template <class GridT>
typename GridT::Ptr grid_named(const openvdb::GridPtrVecPtr& grids, const std::string& name) {
    for (const auto& g : *grids)
        if (g->getName() == name) return openvdb::gridPtrCast<GridT>(g);
    return nullptr;
}

TEST(VdbExport, GridsHaveTheirNamesClassesTransformAndTheGraphsValuesAtVoxelCentres) {
    const Baked b = bake_whole(20, 12, 9, {-1, 0, 2, 1, 0.6, 2.9});
    const std::string path = write_vdb(b, 4, {});
    const auto grids = read_grids(path);
    ASSERT_EQ(grids->size(), 2u);
    const auto density = grid_named<openvdb::FloatGrid>(grids, "density");
    const auto cd = grid_named<openvdb::Vec3SGrid>(grids, "Cd");
    ASSERT_TRUE(density && cd);
    for (const openvdb::GridBase* g :
         std::initializer_list<const openvdb::GridBase*>{density.get(), cd.get()}) {
        EXPECT_EQ(g->getGridClass(), openvdb::GRID_FOG_VOLUME);
        // Index (i, j, k) is the centre of voxel (i, j, k) in world space.
        const openvdb::Vec3d p = g->transform().indexToWorld(openvdb::Coord(3, 5, 7));
        EXPECT_NEAR(p.x(), -1 + 3.5 / 20 * 2, 1e-12);
        EXPECT_NEAR(p.y(), 0 + 5.5 / 12 * 0.6, 1e-12);
        EXPECT_NEAR(p.z(), 2 + 7.5 / 9 * 0.9, 1e-12);
    }
    EXPECT_EQ(density->background(), 0.0f);
    EXPECT_EQ(cd->background(), openvdb::Vec3s(0.0f));

    // Every voxel: its value is the graph at the voxel's world position; zeros are inactive.
    EvalContext ctx(*b.program);
    alignas(64) float x[16], y[16], z[16];
    const auto acc = density->getConstAccessor();
    const auto cacc = cd->getConstAccessor();
    uint64_t nonzero = 0;
    for (int k = 0; k < 9; ++k)
        for (int j = 0; j < 12; ++j)
            for (int i = 0; i < 20; ++i) {
                const openvdb::Coord c(i, j, k);
                const openvdb::Vec3d p = density->transform().indexToWorld(c);
                std::fill_n(x, 16, static_cast<float>(p.x()));
                std::fill_n(y, 16, static_cast<float>(p.y()));
                std::fill_n(z, 16, static_cast<float>(p.z()));
                const Block blk = ctx.block(x, y, z, 16);
                const float expect = ctx.input(b.program->outputs()[0].source, blk).plane(0)[0];
                ASSERT_NEAR(acc.getValue(c), expect, 1e-5) << i << " " << j << " " << k;
                EXPECT_EQ(acc.isValueOn(c), expect != 0.0f) << i << " " << j << " " << k;
                nonzero += expect != 0.0f;
                const Value col = ctx.input(b.program->outputs()[1].source, blk);
                for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(cacc.getValue(c)[ch], col.plane(ch)[0], 1e-5);
            }
    EXPECT_EQ(density->activeVoxelCount(), nonzero);
    EXPECT_GT(nonzero, 100u);
    EXPECT_LT(nonzero, 20u * 12 * 9) << "the clamp should leave some zeros";
    EXPECT_EQ(cd->activeVoxelCount(), 20u * 12 * 9);
}

TEST(VdbExport, ToleranceMakesNearBackgroundVoxelsInactive) {
    const Baked b = bake_whole(16, 16, 16, {0, 0, 0, 1, 1, 1});
    VdbWriteOptions w;
    w.tolerance = 0.25f;
    const auto grids = read_grids(write_vdb(b, 8, w));
    const auto density = grid_named<openvdb::FloatGrid>(grids, "density");
    ASSERT_TRUE(density);
    uint64_t above = 0;
    const Volume& v = b.volumes[0].volume;
    for (size_t i = 0; i < v.size(); ++i) above += std::fabs(v.data()[i]) > 0.25f;
    EXPECT_EQ(density->activeVoxelCount(), above);
    for (auto it = density->cbeginValueOff(); it; ++it) ASSERT_EQ(*it, 0.0f) << "inactive voxels hold 0";
    for (auto it = density->cbeginValueOn(); it; ++it) ASSERT_GT(std::fabs(*it), 0.25f);
}

TEST(VdbExport, SlabDepthDoesNotChangeTheGrids) {
    // Slabs of 3 slices split leaf nodes (8 deep) between slabs; the grids stay the same.
    const Baked b = bake_whole(11, 9, 21, {0, 0, 0, 1, 1, 1});
    const auto a = read_grids(write_vdb(b, 3, {}, "a.vdb"));
    const auto c = read_grids(write_vdb(b, 21, {}, "c.vdb"));
    const auto da = grid_named<openvdb::FloatGrid>(a, "density"),
               dc = grid_named<openvdb::FloatGrid>(c, "density");
    ASSERT_TRUE(da && dc);
    EXPECT_EQ(da->activeVoxelCount(), dc->activeVoxelCount());
    const auto acc = dc->getConstAccessor();
    for (auto it = da->cbeginValueOn(); it; ++it) {
        ASSERT_TRUE(acc.isValueOn(it.getCoord()));
        ASSERT_EQ(*it, acc.getValue(it.getCoord()));
    }
}

TEST(VdbExport, HalfStorageAndEveryCompressionReadBack) {
    const Baked b = bake_whole(24, 24, 24, {0, 0, 0, 1, 1, 1});
    std::map<std::string, uintmax_t> sizes;
    for (const auto& [name, c, half] : {std::tuple{"none", VdbCompression::None, false},
                                        {"zip", VdbCompression::Zip, false},
                                        {"blosc", VdbCompression::Blosc, false},
                                        {"half", VdbCompression::Blosc, true}}) {
        SCOPED_TRACE(name);
        VdbWriteOptions w;
        w.compression = c;
        w.half = half;
        const std::string path = write_vdb(b, 8, w, std::string(name) + ".vdb");
        sizes[name] = fs::file_size(path);
        const auto density = grid_named<openvdb::FloatGrid>(read_grids(path), "density");
        ASSERT_TRUE(density);
        const auto acc = density->getConstAccessor();
        const Volume& v = b.volumes[0].volume;
        for (int k = 0; k < 24; ++k)
            for (int j = 0; j < 24; ++j)
                for (int i = 0; i < 24; ++i)
                    ASSERT_NEAR(acc.getValue({i, j, k}), v.voxel(i, j, k)[0], half ? 1e-3 : 0.0);
    }
    EXPECT_LT(sizes["zip"], sizes["none"]);
    EXPECT_LT(sizes["blosc"], sizes["none"]);
    EXPECT_LT(sizes["half"], sizes["blosc"]);
}

// OpenVDB's random header UUID is replaced by one made from the file's contents: the same
// grids give the same bytes (shards and reruns of a batch compare equal), other grids
// another UUID, and OpenVDB still reads the file.
TEST(VdbExport, TheSameGridsGiveTheSameFileBytes) {
    const Baked b = bake_whole(12, 10, 8, {0, 0, 0, 1, 1, 1});
    auto bytes = [](const std::string& path) {
        std::ifstream in(path, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    };
    const std::string first = write_vdb(b, 3, {}, "same1.vdb");
    const std::string one = bytes(first);
    const std::string two = bytes(write_vdb(b, 8, {}, "same2.vdb"));
    ASSERT_GT(one.size(), 57u);
    EXPECT_TRUE(one == two);
    const std::string uuid = one.substr(21, 36);
    EXPECT_EQ(uuid[8], '-');
    EXPECT_EQ(uuid[14], '8');  // version 8: derived, not random
    const Baked other = bake_whole(12, 10, 9, {0, 0, 0, 1, 1, 1});
    EXPECT_NE(bytes(write_vdb(other, 3, {}, "other.vdb")).substr(21, 36), uuid);
    EXPECT_EQ(read_grids(first)->size(), 2u);
}

TEST(VdbExport, WriteFailureNamesTheFile) {
    const Baked b = bake_whole(8, 8, 8, {0, 0, 0, 1, 1, 1});
    VdbWriteOptions w;
    w.width = w.height = w.depth = 8;
    VdbWriter writer({{"density", 1}}, w);
    writer.add_slab(0, b.volumes[0].volume, 0);
    std::string error;
    EXPECT_FALSE(writer.write("/nonexistent-dir/x.vdb", "shown.vdb", error));
    EXPECT_NE(error.find("shown.vdb: cannot write the VDB file"), std::string::npos) << error;
    EXPECT_THROW(writer.add_slab(0, b.volumes[0].volume, 4), std::invalid_argument);
    EXPECT_THROW(writer.add_slab(0, b.volumes[1].volume, 0), std::invalid_argument) << "3 channels";
}

TEST(VdbRead, DensifiesTheBakeDomainAndPlacesItInWorldSpace) {
    const Baked b = bake_whole(10, 6, 5, {-1, 0, 2, 1, 0.6, 2.5});
    const std::string path = write_vdb(b, 2, {});
    std::string error;
    const auto v = read_vdb(path, "", kMaxSampledVolumeBytes, error);
    ASSERT_TRUE(v) << error;
    EXPECT_EQ(v->voxels.width(), 10) << "the whole bake, although its corners may be inactive";
    EXPECT_EQ(v->voxels.height(), 6);
    EXPECT_EQ(v->voxels.depth(), 5);
    EXPECT_EQ(v->voxels.channels(), 1) << "density is the default grid";
    EXPECT_NEAR(v->origin[0], -1 + 0.5 / 10 * 2, 1e-12);
    EXPECT_NEAR(v->step[1], 0.1, 1e-12);
    EXPECT_NEAR(v->origin[2], 2.05, 1e-12);
    for (size_t i = 0; i < v->voxels.size(); ++i)
        ASSERT_EQ(v->voxels.data()[i], b.volumes[0].volume.data()[i]);
    const auto cd = read_vdb(path, "Cd", kMaxSampledVolumeBytes, error);
    ASSERT_TRUE(cd) << error;
    ASSERT_EQ(cd->voxels.channels(), 3);
    for (size_t i = 0; i < cd->voxels.size(); ++i)
        ASSERT_EQ(cd->voxels.data()[i], b.volumes[1].volume.data()[i]);
}

TEST(VdbRead, ReportsMissingGridsHugeGridsAndBadFilesWithoutCrashing) {
    const Baked b = bake_whole(16, 16, 16, {0, 0, 0, 1, 1, 1});
    const std::string path = write_vdb(b, 16, {});
    std::string error;
    EXPECT_FALSE(read_vdb(path, "smoke", kMaxSampledVolumeBytes, error));
    EXPECT_NE(error.find("has no grid 'smoke' (it has 'Cd', 'density')"), std::string::npos) << error;
    EXPECT_FALSE(read_vdb(path, "density", 1000, error));
    EXPECT_NE(error.find("a volume node may load"), std::string::npos) << error;
    EXPECT_FALSE(read_vdb(path + ".missing", "", kMaxSampledVolumeBytes, error));
    EXPECT_NE(error.find("no such file"), std::string::npos) << error;

    // Garbage, an empty file and truncations of a good file at several lengths. Cd is
    // stored after density, so every truncation cuts it; density may survive the later ones.
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string bad = (fs::path(test::temp_dir()) / "bad.vdb").string();
    for (const std::string& content :
         {std::string("not a vdb file at all"), std::string(), bytes.substr(0, 8), bytes.substr(0, 200),
          bytes.substr(0, bytes.size() / 2), bytes.substr(0, bytes.size() - 10)}) {
        SCOPED_TRACE(content.size());
        std::ofstream(bad, std::ios::binary) << content;
        error.clear();
        EXPECT_FALSE(read_vdb(bad, "Cd", kMaxSampledVolumeBytes, error));
        EXPECT_NE(error.find(bad), std::string::npos) << error;
        if (!read_vdb(bad, "density", kMaxSampledVolumeBytes, error)) {
            EXPECT_NE(error.find(bad), std::string::npos) << error;
        }
    }
}

TEST(VdbRead, ACorruptLengthIsAnErrorNotAHugeAllocation) {
    // Found by fuzz_volume_vdb: one inserted byte makes a string length in the file about
    // 4 GiB, which OpenVDB allocates and fills before reading it (the peak resident memory
    // would jump by 4 GiB). The reader's AllocationGuard refuses the allocation.
    const std::string path =
        test::source_dir() + "/python-free-tests/fuzz/corpus/volume_vdb/huge_string_length.vdb";
    auto peak_kib = [] {
        rusage u{};
        getrusage(RUSAGE_SELF, &u);
        return u.ru_maxrss;
    };
    const long before = peak_kib();
    std::string error;
    EXPECT_FALSE(read_vdb(path, "", kMaxSampledVolumeBytes, error));
    EXPECT_NE(error.find("huge_string_length.vdb: not a readable OpenVDB file"), std::string::npos) << error;
    EXPECT_LT(peak_kib() - before, 1L << 20) << "KiB";
    EXPECT_LT(error.size(), 400u);
}

TEST(VdbCli, BakeWritesNamedGridsWithTheGraphAndSettingsInTheMetadata) {
    // One process, two files: the single-output sample (one grid, 'density') and a graph of
    // two outputs (one grid each, named after them).
    const fs::path dir = test::temp_dir();
    const fs::path sample = fs::path(test::source_dir()) / "samples" / "cloud_volume.json";
    const fs::path two = dir / "two.json";
    std::ofstream(two) << kGraph;
    const std::string bin = test::texgraph_binary();
    std::string output;
    ASSERT_EQ(test::run_command(bin + " bake " + sample.string() + " --size 24x20x16 -q -o " +
                                    (dir / "c.vdb").string() + " && " + bin + " bake " + two.string() +
                                    " --size 16x16x16 --bounds -1,-1,-1,1,1,1 --vdb-tolerance 0.1 --vdb-half "
                                    "--vdb-compression zip -q -o " +
                                    (dir / "t.vdb").string(),
                                &output),
              0)
        << output;

    openvdb::MetaMap::Ptr meta;
    const auto c = read_grids((dir / "c.vdb").string(), &meta);
    ASSERT_EQ(c->size(), 1u);
    const auto density = grid_named<openvdb::FloatGrid>(c, "density");
    ASSERT_TRUE(density);
    EXPECT_EQ(density->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_EQ(meta->metaValue<std::string>("texgraph:graph"), sample.string());
    EXPECT_EQ(meta->metaValue<std::string>("texgraph:size"), "24x20x16");
    EXPECT_EQ(meta->metaValue<std::string>("texgraph:bounds"), "0,0,0,1,1,1");
    EXPECT_EQ(meta->metaValue<std::string>("texgraph:vdb_compression"), "blosc");
    EXPECT_EQ(meta->metaValue<std::string>("texgraph:graph_hash").rfind("fnv1a64:", 0), 0u);
    EXPECT_EQ(meta->metaValue<std::string>("texgraph:graph_hash").size(), 8u + 16u);
    EXPECT_EQ(density->metaValue<std::string>("texgraph:outputs"), "density");
    EXPECT_GT(density->activeVoxelCount(), 100u);
    EXPECT_LT(density->activeVoxelCount(), 24u * 20 * 16) << "the cloud's outside is empty";
    const openvdb::Vec3d p = density->transform().indexToWorld(openvdb::Coord(0, 0, 0));
    EXPECT_NEAR(p.x(), 0.5 / 24, 1e-12);
    EXPECT_NEAR(p.z(), 0.5 / 16, 1e-12);

    const auto t = read_grids((dir / "t.vdb").string(), &meta);
    ASSERT_EQ(t->size(), 2u);
    const auto d2 = grid_named<openvdb::FloatGrid>(t, "density");
    const auto tint = grid_named<openvdb::Vec3SGrid>(t, "tint");
    ASSERT_TRUE(d2 && tint);
    EXPECT_TRUE(d2->saveFloatAsHalf());
    for (auto it = d2->cbeginValueOn(); it; ++it) ASSERT_GT(*it, 0.1f - 1e-3f);
    EXPECT_EQ(meta->metaValue<std::string>("texgraph:vdb_tolerance"), "0.1");
    EXPECT_EQ(meta->metaValue<std::string>("texgraph:vdb_half"), "true");
    EXPECT_EQ(meta->metaValue<std::string>("texgraph:vdb_compression"), "zip");
    EXPECT_EQ(meta->metaValue<std::string>("texgraph:bounds"), "-1,-1,-1,1,1,1");
    EXPECT_NEAR(tint->transform().indexToWorld(openvdb::Coord(15, 15, 15)).y(), 1 - 1.0 / 16, 1e-12);
}

}  // namespace
}  // namespace texgraph
