// The only translation unit of texgraph that includes OpenVDB (see vdb.hpp): the functions of
// vdb_backend.hpp's table. Errors from OpenVDB are caught here and turned into texgraph errors
// that name the file.

#include "volume/vdb.hpp"

#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Prune.h>
#ifdef TEXGRAPH_STD_THREADS
#include <tbb/global_control.h>
#endif

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "image/allocation_guard.hpp"
#include "image/image_io.hpp"
#include "parallel/parallel.hpp"
#include "volume/vdb_backend.hpp"

namespace texgraph {

namespace {

namespace fs = std::filesystem;
using openvdb::Coord;
using openvdb::CoordBBox;

/// OpenVDB's type registry is filled once per process, explicitly, not by static initialisers.
void initialise_openvdb() {
    static std::once_flag once;
    std::call_once(once, [] {
        openvdb::initialize();
        // A file's delayed-load metadata ("__delayedload": blosc-compressed sizes for
        // io::File's lazy reads) is decompressed by blosc from sizes the file gives, and a
        // corrupt one makes blosc read past its buffer (fuzz_volume_vdb:
        // corpus/volume_vdb/delayed_load_blosc.vdb). texgraph reads whole grids through
        // io::Stream and never loads lazily, so the type is unregistered: OpenVDB then reads
        // such metadata as unknown bytes (bounded by the AllocationGuard) and drops it.
        // Files OpenVDB writes are unchanged.
        openvdb::io::DelayedLoadMetadata::unregisterType();
    });
#ifdef TEXGRAPH_STD_THREADS
    // OpenVDB's own algorithms (pruning, I/O) run on oneTBB, whose synchronisation
    // ThreadSanitizer cannot see: keep oneTBB to the calling thread in these builds, so
    // that every thread texgraph starts is one of its own (parallel/parallel.hpp).
    static tbb::global_control serial(tbb::global_control::max_allowed_parallelism, 1);
#endif
}

/// What differs between float and colour grids.
template <class GridT>
struct GridTraits;
template <>
struct GridTraits<openvdb::FloatGrid> {
    static float value(const float* p) { return p[0]; }
    static float magnitude(float v) { return std::fabs(v); }
    static void store(float v, float* dst) { dst[0] = v; }
};
template <>
struct GridTraits<openvdb::Vec3SGrid> {
    static openvdb::Vec3s value(const float* p) { return {p[0], p[1], p[2]}; }
    static float magnitude(const openvdb::Vec3s& v) {
        return std::max({std::fabs(v[0]), std::fabs(v[1]), std::fabs(v[2])});
    }
    static void store(const openvdb::Vec3s& v, float* dst) {
        dst[0] = v[0];
        dst[1] = v[1];
        dst[2] = v[2];
    }
};

/// Index (i, j, k) -> the centre of voxel (i, j, k): lo + (i + 0.5) * step, per axis.
openvdb::math::Transform::Ptr bake_transform(const VdbWriteOptions& o) {
    const int n[3] = {o.width, o.height, o.depth};
    openvdb::Vec3d step, first;
    for (int a = 0; a < 3; ++a) {
        step[a] = (o.bounds[a + 3] - o.bounds[a]) / n[a];
        first[a] = o.bounds[a] + 0.5 * step[a];
    }
    openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
    m.preScale(step);        // OpenVDB maps row vectors: world = index * M, so scale first,
    m.postTranslate(first);  // then translate
    return openvdb::math::Transform::createLinearTransform(m);
}

/// Turns one slab into leaf nodes of `grid`, one layer of leaves (8 slices) at a time so that
/// the new leaves never hold more than a layer beyond the grid: leaves are found or made
/// serially, filled in parallel (each by one task), and the new ones with active voxels
/// added to the tree.
template <class GridT>
void insert_slab(GridT& grid, const Volume& slab, int z0, float tolerance, parallel::Arena& arena) {
    using Traits = GridTraits<GridT>;
    using TreeT = typename GridT::TreeType;
    using LeafT = typename TreeT::LeafNodeType;
    using ValueT = typename GridT::ValueType;
    constexpr int kDim = static_cast<int>(LeafT::DIM);
    const int W = slab.width(), H = slab.height(), z1 = z0 + slab.depth();
    const ValueT zero = openvdb::zeroVal<ValueT>();
    TreeT& tree = grid.tree();

    std::vector<LeafT*> leaves;
    std::vector<std::unique_ptr<LeafT>> fresh;  // owned until handed to the tree
    for (int lz = z0 - ((z0 % kDim) + kDim) % kDim; lz < z1; lz += kDim) {
        leaves.clear();
        fresh.clear();
        for (int ly = 0; ly < H; ly += kDim)
            for (int lx = 0; lx < W; lx += kDim) {
                const Coord origin(lx, ly, lz);
                if (LeafT* leaf = tree.probeLeaf(origin)) {
                    leaves.push_back(leaf);  // a leaf shared with an earlier slab
                } else {
                    fresh.push_back(std::make_unique<LeafT>(origin, zero, false));
                    leaves.push_back(fresh.back().get());
                }
            }
        const int za = std::max(lz, z0), zb = std::min(lz + kDim, z1);
        arena.execute([&] {
            parallel::parallel_for(size_t{0}, leaves.size(), [&](size_t t) {
                LeafT& leaf = *leaves[t];
                const Coord o = leaf.origin();
                for (int z = za; z < zb; ++z)
                    for (int y = o.y(); y < std::min(o.y() + kDim, H); ++y)
                        for (int x = o.x(); x < std::min(o.x() + kDim, W); ++x) {
                            const ValueT v = Traits::value(slab.voxel(x, y, z - z0));
                            const openvdb::Index offset = LeafT::coordToOffset(Coord(x, y, z));
                            // Inactive voxels hold the background exactly, so pruning is lossless.
                            if (Traits::magnitude(v) > tolerance)
                                leaf.setValueOn(offset, v);
                            else
                                leaf.setValueOff(offset, zero);
                        }
            });
        });
        for (auto& leaf : fresh)
            if (!leaf->isEmpty()) tree.addLeaf(leaf.release());
    }
}

/// The grid's domain: the bake's index box when texgraph wrote it, else its active box.
std::optional<CoordBBox> bake_domain(const openvdb::GridBase& g) {
    try {
        const auto meta = g["texgraph:size"];
        if (!meta) return std::nullopt;
        int w = 0, h = 0, d = 0;
        if (std::sscanf(meta->str().c_str(), "%dx%dx%d", &w, &h, &d) != 3 || w <= 0 || h <= 0 || d <= 0)
            return std::nullopt;
        return CoordBBox(Coord(0, 0, 0), Coord(w - 1, h - 1, d - 1));
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

template <class GridT>
void densify(const GridT& grid, const CoordBBox& domain, Volume& dst) {
    using Traits = GridTraits<GridT>;
    const Coord lo = domain.min();
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        CoordBBox box;
        it.getBoundingBox(box);  // one voxel, or a whole tile
        box.intersect(domain);
        if (box.empty()) continue;
        const auto v = *it;
        for (int z = box.min().z(); z <= box.max().z(); ++z)
            for (int y = box.min().y(); y <= box.max().y(); ++y)
                for (int x = box.min().x(); x <= box.max().x(); ++x)
                    Traits::store(v, dst.voxel(x - lo.x(), y - lo.y(), z - lo.z()));
    }
}

}  // namespace

struct VdbWriter::Impl {
    VdbWriteOptions options;
    std::vector<VdbGridSpec> specs;
    std::vector<openvdb::GridBase::Ptr> grids;
    std::unique_ptr<parallel::Arena> arena;
};

namespace {

VdbWriter::Impl* create_writer(std::vector<VdbGridSpec> grids, VdbWriteOptions options) {
    initialise_openvdb();
    auto w = std::make_unique<VdbWriter::Impl>();
    w->options = std::move(options);
    w->specs = std::move(grids);
    w->arena = std::make_unique<parallel::Arena>(w->options.threads);
    const auto transform = bake_transform(w->options);
    const auto& o = w->options;
    for (const auto& spec : w->specs) {
        openvdb::GridBase::Ptr g;
        if (spec.channels == 1)
            g = openvdb::FloatGrid::create(0.0f);
        else if (spec.channels == 3)
            g = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
        else
            throw std::invalid_argument("VDB grids have 1 or 3 channels");
        g->setName(spec.name);
        g->setGridClass(openvdb::GRID_FOG_VOLUME);
        g->setTransform(transform->copy());
        g->insertMeta("texgraph:size",
                      openvdb::StringMetadata(std::to_string(o.width) + "x" + std::to_string(o.height) + "x" +
                                              std::to_string(o.depth)));
        for (const auto& [k, v] : o.metadata) g->insertMeta(k, openvdb::StringMetadata(v));
        w->grids.push_back(g);
    }
    return w.release();
}

void destroy_writer(VdbWriter::Impl* w) { delete w; }

void add_slab(VdbWriter::Impl& w, size_t grid, const Volume& slab, int z0) {
    const auto& o = w.options;
    if (grid >= w.grids.size() || slab.width() != o.width || slab.height() != o.height || z0 < 0 ||
        z0 + slab.depth() > o.depth || slab.channels() != w.specs[grid].channels)
        throw std::invalid_argument("VDB slab does not fit its grid");
    openvdb::GridBase& g = *w.grids[grid];
    if (auto* f = dynamic_cast<openvdb::FloatGrid*>(&g))
        insert_slab(*f, slab, z0, o.tolerance, *w.arena);
    else
        insert_slab(static_cast<openvdb::Vec3SGrid&>(g), slab, z0, o.tolerance, *w.arena);
}

/// OpenVDB writes a random UUID into every file's header (36 characters at byte 21 for file
/// versions from 222 on), so two writes of the same grids would differ. This replaces it with
/// one derived from the rest of the file (two 64-bit FNV-1a hashes, mixed, written as an
/// RFC 9562 version-8 UUID): the same grids give the same bytes, different files still get
/// different UUIDs. A file that does not look as expected is left as OpenVDB wrote it. The
/// file is read back from disk for the hash, so every byte written is read once more.
bool content_uuid(OutputFile& f) {
    char head[57];
    if (f.read_at(head, sizeof head, 0) != static_cast<long long>(sizeof head)) return f.ok();
    const unsigned char magic[8] = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0};
    uint32_t version = 0;
    std::memcpy(&version, head + 8, 4);
    if (std::memcmp(head, magic, 8) != 0 || version < 222 || version > 1000) return true;
    const char* uuid = head + 21;
    for (int i = 0; i < 36; ++i) {
        const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
        if (dash != (uuid[i] == '-') || (!dash && !std::isxdigit(static_cast<unsigned char>(uuid[i]))))
            return true;
    }
    uint64_t h1 = 0xcbf29ce484222325ull, h2 = 0x84222325cbf29ce4ull;
    std::vector<char> buf(1 << 16);
    for (uint64_t at = sizeof head;;) {
        const long long n = f.read_at(buf.data(), buf.size(), at);
        if (n < 0) return false;
        if (n == 0) break;
        for (long long i = 0; i < n; ++i) {
            const auto b = static_cast<unsigned char>(buf[static_cast<size_t>(i)]);
            h1 = (h1 ^ b) * 0x100000001b3ull;
            h2 = (h2 ^ b) * 0x100000001b3ull;
        }
        at += static_cast<uint64_t>(n);
    }
    auto mix = [](uint64_t z) {  // SplitMix64's finaliser
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    };
    uint8_t bytes[16];
    const uint64_t a = mix(h1), b = mix(h2 ^ a);
    for (int i = 0; i < 8; ++i) {
        bytes[i] = static_cast<uint8_t>(a >> (8 * i));
        bytes[8 + i] = static_cast<uint8_t>(b >> (8 * i));
    }
    bytes[6] = static_cast<uint8_t>((bytes[6] & 0x0f) | 0x80);  // version 8
    bytes[8] = static_cast<uint8_t>((bytes[8] & 0x3f) | 0x80);  // variant 10
    static const char* kHex = "0123456789abcdef";
    std::string text;
    for (int i = 0; i < 16; ++i) {
        if (i == 4 || i == 6 || i == 8 || i == 10) text += '-';
        text += kHex[bytes[i] >> 4];
        text += kHex[bytes[i] & 15];
    }
    return f.write_at(text.data(), 36, 21);
}

/// io::File writes through a std::ofstream whose state it never checks, so a full disk gave a
/// truncated file and no error. Its archive writer is protected; this writes the same bytes
/// (seekable, with grid offsets, as io::File::write) into a stream the caller checks.
class CheckedArchive : public openvdb::io::File {
public:
    using openvdb::io::File::File;
    void write_to(std::ostream& os, const openvdb::GridPtrVec& grids, const openvdb::MetaMap& meta) const {
        openvdb::io::Archive::write(os, grids, /*seekable=*/true, meta);
    }
};

bool write_grids(VdbWriter::Impl& w, OutputFile& file, const std::string& display_path, std::string& error) {
    const auto& o = w.options;
    try {
        openvdb::GridPtrVec grids;
        for (auto& g : w.grids) {
            // Drop leaves left without active voxels, then merge constant leaves into tiles
            // (exact: zero tolerance).
            if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(g)) {
                openvdb::tools::pruneInactive(f->tree());
                openvdb::tools::prune(f->tree());
            } else if (auto v = openvdb::gridPtrCast<openvdb::Vec3SGrid>(g)) {
                openvdb::tools::pruneInactive(v->tree());
                openvdb::tools::prune(v->tree());
            }
            g->setSaveFloatAsHalf(o.half);
            g->addStatsMetadata();
            grids.push_back(g);
        }
        openvdb::MetaMap meta;
        for (const auto& [k, v] : o.metadata) meta.insertMeta(k, openvdb::StringMetadata(v));
        CheckedArchive archive(file.path());
        uint32_t flags = openvdb::io::COMPRESS_NONE;
        if (o.compression == VdbCompression::Zip)
            flags = openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK;
        else if (o.compression == VdbCompression::Blosc)
            flags = openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK;
        archive.setCompression(flags);
        {
            OutputFileBuf buffer(file);
            std::ostream os(&buffer);
            archive.write_to(os, grids, meta);
            os.flush();
        }
        if (file.ok()) content_uuid(file);
    } catch (const std::exception& e) {
        error = display_path + ": cannot write the VDB file: " + (file.ok() ? e.what() : file.error());
        return false;
    }
    if (!file.ok()) {
        error = display_path + ": write failed: " + file.error();
        return false;
    }
    return true;
}

std::vector<VdbGridStats> grid_stats(const VdbWriter::Impl& w) {
    std::vector<VdbGridStats> s;
    for (const auto& g : w.grids) s.push_back({g->getName(), g->activeVoxelCount(), g->memUsage()});
    return s;
}

std::optional<SampledVolume> read_vdb_file(const std::string& path, const std::string& grid, size_t max_bytes,
                                           std::string& error) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
        error = path + ": no such file";
        return std::nullopt;
    }
    const size_t file_bytes = fs::file_size(path, ec);
    try {
        initialise_openvdb();
        // OpenVDB allocates lengths read from the file before reading them: no single
        // allocation of a well-formed grid's parts (nodes of at most 32^3 entries, buffers
        // of at most the file's size) comes near this, a corrupt length does.
        std::optional<AllocationGuard> guard(std::in_place,
                                             std::max<size_t>(size_t{64} << 20, 2 * file_bytes));
        // A stream whose reads throw at the end of the file: OpenVDB loops over counts it
        // reads from the file, and a corrupt count must end with the file, not run for
        // billions of iterations on failed reads.
        std::ifstream in(path, std::ios::binary);
        in.exceptions(std::ios::failbit | std::ios::badbit);
        openvdb::io::Stream stream(in, /*delayLoad=*/false);
        const openvdb::GridPtrVecPtr grids = stream.getGrids();
        guard.reset();
        std::vector<std::string> names;
        if (grids)
            for (const auto& g : *grids)
                if (g) names.push_back(g->getName());
        if (names.empty()) {
            error = path + ": the VDB file has no grids";
            return std::nullopt;
        }
        // Without a name, take the grid renderers look for first, density, else the first
        // name in sorted order (whatever the order in the file).
        std::sort(names.begin(), names.end());
        std::string name = grid;
        if (name.empty())
            name =
                std::find(names.begin(), names.end(), "density") != names.end() ? "density" : names.front();
        if (std::find(names.begin(), names.end(), name) == names.end()) {
            std::string list;
            for (const auto& n : names) list += (list.empty() ? "'" : ", '") + n + "'";
            error = path + ": the VDB file has no grid '" + name + "' (it has " + list + ")";
            return std::nullopt;
        }
        openvdb::GridBase::Ptr header;
        for (const auto& g : *grids)
            if (g && g->getName() == name) header = g;
        int channels = 0;
        if (header->isType<openvdb::FloatGrid>())
            channels = 1;
        else if (header->isType<openvdb::Vec3SGrid>())
            channels = 3;
        if (channels == 0) {
            error = path + ": grid '" + name + "' holds " + header->valueType() +
                    " values; only float and vec3s grids can be sampled";
            return std::nullopt;
        }
        const openvdb::math::Transform& xf = header->transform();
        const auto affine = xf.baseMap()->getAffineMap();
        const openvdb::math::Mat4d m = affine->getMat4();
        bool axis_aligned = xf.isLinear();
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                if (r != c && m(r, c) != 0.0) axis_aligned = false;
        for (int a = 0; a < 3; ++a)
            if (!(m(a, a) > 0.0) || !std::isfinite(m(a, a))) axis_aligned = false;
        if (!axis_aligned) {
            error =
                path + ": grid '" + name +
                "' has a rotated, non-linear or mirrored transform; only axis-aligned grids can be sampled";
            return std::nullopt;
        }

        auto too_big = [&](double bytes) {
            if (bytes <= static_cast<double>(max_bytes)) return false;
            error = path + ": grid '" + name + "' needs " +
                    std::to_string(static_cast<long long>(bytes) >> 20) +
                    " MiB as dense voxels, more than the " + std::to_string(max_bytes >> 20) +
                    " MiB a volume node may load";
            return true;
        };
        std::optional<CoordBBox> domain = bake_domain(*header);
        if (!domain) {
            const auto lo = (*header)["file_bbox_min"], hi = (*header)["file_bbox_max"];
            if (lo && hi && lo->typeName() == openvdb::Vec3IMetadata::staticTypeName() &&
                hi->typeName() == openvdb::Vec3IMetadata::staticTypeName()) {
                const auto a = static_cast<openvdb::Vec3IMetadata&>(*lo).value();
                const auto b = static_cast<openvdb::Vec3IMetadata&>(*hi).value();
                domain = CoordBBox(Coord(a), Coord(b));
            }
        }
        if (const auto mem = (*header)["file_mem_bytes"];
            mem && mem->typeName() == openvdb::Int64Metadata::staticTypeName() &&
            too_big(static_cast<double>(static_cast<openvdb::Int64Metadata&>(*mem).value()) / 2))
            return std::nullopt;
        auto dense_bytes = [&](const CoordBBox& b) {
            const auto d = b.dim();
            return static_cast<double>(d.x()) * d.y() * d.z() * channels * sizeof(float);
        };
        if (domain && (domain->empty() || too_big(dense_bytes(*domain)))) {
            if (domain->empty()) error = path + ": grid '" + name + "' has no active voxels";
            return std::nullopt;
        }

        const openvdb::GridBase::Ptr& g = header;
        if (!domain) {
            domain = g->evalActiveVoxelBoundingBox();
            if (domain->empty()) {
                error = path + ": grid '" + name + "' has no active voxels";
                return std::nullopt;
            }
            if (too_big(dense_bytes(*domain))) return std::nullopt;
        }
        const auto dim = domain->dim();
        SampledVolume out;
        out.voxels =
            Volume(static_cast<int>(dim.x()), static_cast<int>(dim.y()), static_cast<int>(dim.z()), channels);
        if (channels == 1)
            densify(*openvdb::gridConstPtrCast<openvdb::FloatGrid>(g), *domain, out.voxels);
        else
            densify(*openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(g), *domain, out.voxels);
        const openvdb::Vec3d origin = xf.indexToWorld(domain->min());
        for (int a = 0; a < 3; ++a) {
            out.origin[a] = origin[a];
            out.step[a] = m(a, a);
        }
        out.description = "grid '" + name + "' of " + path + ", " + std::to_string(dim.x()) + "x" +
                          std::to_string(dim.y()) + "x" + std::to_string(dim.z());
        return out;
    } catch (const std::bad_alloc&) {
        error =
            path + ": not a readable OpenVDB file (corrupt: it asks for more memory than its size can hold)";
        return std::nullopt;
    } catch (const std::exception& e) {
        // OpenVDB quotes what it read from the file, which may be anything of any length.
        std::string what = e.what();
        if (what.size() > 160) what = what.substr(0, 160) + "...";
        for (char& c : what)
            if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
        error = path + ": not a readable OpenVDB file (" + what + ")";
        return std::nullopt;
    }
}

}  // namespace

const VdbBackend& openvdb_volume_io() {
    static const VdbBackend table{create_writer, destroy_writer, add_slab,
                                  write_grids,   grid_stats,     read_vdb_file};
    return table;
}

// Programs that link texgraph_volume use OpenVDB directly; the texgraph command defines its
// own vdb_backend() (cli/io_module.cpp), so that this file is not linked into it.
const VdbBackend& vdb_backend() { return openvdb_volume_io(); }

}  // namespace texgraph
