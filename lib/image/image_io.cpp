// The OpenImageIO half of image_io.hpp: the encoders and decoders of image_io_backend.hpp
// (image_files.cpp holds the rest).

#include "image/image_io.hpp"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "image/allocation_guard.hpp"
#include "image/color_space.hpp"
#include "image/image_io_backend.hpp"

namespace texgraph {

namespace fs = std::filesystem;

namespace {

OIIO::TypeDesc type_for(BitDepth d) {
    switch (d) {
        case BitDepth::U8:
            return OIIO::TypeDesc::UINT8;
        case BitDepth::U16:
            return OIIO::TypeDesc::UINT16;
        case BitDepth::Half:
            return OIIO::TypeDesc::HALF;
        case BitDepth::Float:
            return OIIO::TypeDesc::FLOAT;
    }
    return OIIO::TypeDesc::FLOAT;
}

}  // namespace

namespace {

/// OpenEXR compresses and decompresses chunks on its own thread pool, which OpenImageIO
/// leaves unsized unless told: give it every core, once, before the first file.
void init_io_threads() {
    static std::once_flag once;
    std::call_once(once, [] {
#ifdef TEXGRAPH_STD_THREADS
        // ThreadSanitizer builds: OpenImageIO's and OpenEXR's pools hand work between
        // threads through atomics TSan cannot see (as oneTBB's, parallel/parallel.hpp), so
        // files are read and written on the calling thread.
        OIIO::attribute("threads", 1);
        OIIO::attribute("exr_threads", -1);
#else
        const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
        OIIO::attribute("exr_threads", cores);
#endif
    });
}

/// Whether channel c of an nc-channel image is alpha (the last of 2 or 4 channels).
bool is_alpha(int c, int nc) { return (nc == 2 || nc == 4) && c == nc - 1; }

/// Pixels converted for a file: quantised here (not in OpenImageIO) so the encoded values
/// are exactly texgraph's: round to nearest after clamping to [0, 1] and applying the
/// transfer curve. Float depths pass through.
struct Encoded {
    std::vector<uint8_t> u8;
    std::vector<uint16_t> u16;
    const void* pixels = nullptr;
    OIIO::TypeDesc type = OIIO::TypeDesc::FLOAT;
};

void encode(const ImageView& img, const WriteOptions& options, Encoded& e) {
    const size_t count = img.size();
    const int nc = img.channels;
    const bool integer = options.depth == BitDepth::U8 || options.depth == BitDepth::U16;
    e.pixels = img.data;
    e.type = OIIO::TypeDesc::FLOAT;
    if (!integer) return;
    const float scale = options.depth == BitDepth::U8 ? 255.0f : 65535.0f;
    auto quantise = [&](float v, size_t i) {
        const bool curve = options.srgb && !is_alpha(static_cast<int>(i % nc), nc);
        float x = curve ? srgb_encode(v) : std::clamp(v, 0.0f, 1.0f);
        if (x != x) x = 0.0f;
        return x * scale + 0.5f;
    };
    if (options.depth == BitDepth::U8) {
        e.u8.resize(count);
        for (size_t i = 0; i < count; ++i) e.u8[i] = static_cast<uint8_t>(quantise(img.data[i], i));
        e.pixels = e.u8.data();
        e.type = OIIO::TypeDesc::UINT8;
    } else {
        e.u16.resize(count);
        for (size_t i = 0; i < count; ++i) e.u16[i] = static_cast<uint16_t>(quantise(img.data[i], i));
        e.pixels = e.u16.data();
        e.type = OIIO::TypeDesc::UINT16;
    }
}

/// The format of `path` (its extension) if it can store options.depth; else sets error.
std::optional<FormatInfo> checked_format(const std::string& path, const WriteOptions& options,
                                         std::string& error) {
    const auto format = format_for_path(path);
    if (!format) {
        error = path + ": unsupported image format (use .png, .tif, .exr, .jpg, .tga or .hdr)";
        return std::nullopt;
    }
    if (!format->supports(options.depth)) {
        static const char* kDescription[] = {"8-bit", "16-bit", "half-float", "float"};
        error = path + ": " + format->name + " cannot store " +
                kDescription[static_cast<int>(options.depth)] + " data";
        return std::nullopt;
    }
    return format;
}

/// The files' "DateTime": OpenImageIO's EXR and TIFF writers stamp the current time when it
/// is not given, so that two bakes of the same graph would differ in those bytes. A bake's
/// files are a function of its inputs: the time is SOURCE_DATE_EPOCH (seconds, UTC) when it
/// is set, as reproducible builds do, else the Unix epoch.
std::string file_date_time() {
    long long seconds = 0;
    if (const char* env = std::getenv("SOURCE_DATE_EPOCH")) {
        char* end = nullptr;
        const long long v = std::strtoll(env, &end, 10);
        if (end != env && *end == 0 && v >= 0 && v < 253402300800LL) seconds = v;  // before year 10000
    }
    const std::time_t t = static_cast<std::time_t>(seconds);
    std::tm utc{};
    gmtime_r(&t, &utc);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y:%m:%d %H:%M:%S", &utc);
    return buf;
}

/// The writer OpenImageIO has for path's format; null with `error` set if none.
std::unique_ptr<OIIO::ImageOutput> create_writer(const std::string& path, std::string& error) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) error = path + ": cannot create a writer: " + OIIO::geterror();
    return out;
}

/// A mip pyramid's attributes, as maketx writes them: a plain texture and its wrap modes.
void mark_texture(OIIO::ImageSpec& spec, const WriteOptions& options) {
    spec.attribute("textureformat", "Plain Texture");
    spec.attribute("wrapmodes", options.wrap + "," + options.wrap);
}

OIIO::ImageSpec file_spec(const ImageView& img, const FormatInfo& format, const WriteOptions& options) {
    const bool integer = options.depth == BitDepth::U8 || options.depth == BitDepth::U16;
    OIIO::ImageSpec spec(img.width, img.height, img.channels, type_for(options.depth));
    spec.attribute("oiio:ColorSpace", options.srgb && integer ? "sRGB" : "Linear");
    spec.attribute("Software", "texgraph");
    if (format.name == "OpenEXR" || format.name == "TIFF") spec.attribute("DateTime", file_date_time());
    if (img.channels == 4) spec.alpha_channel = 3;
    if (options.unassociated_alpha) spec.attribute("oiio:UnassociatedAlpha", 1);
    for (const auto& [k, v] : options.metadata) spec.attribute(k, v);
    if (format.name == "OpenEXR" || format.name == "TIFF") spec.attribute("compression", options.compression);
    return spec;
}

/// OpenImageIO's writers write through this into an OutputFile, so that every byte's write is
/// checked: some of them (PNG in OpenImageIO 2.4) do not check their own writes, and report
/// success for a truncated file.
class OutputFileProxy final : public OIIO::Filesystem::IOProxy {
public:
    explicit OutputFileProxy(OutputFile& file) : IOProxy(file.path(), Write), m_file(file) {}
    const char* proxytype() const override { return "texgraph"; }
    void close() override { m_mode = Closed; }  // the transaction finishes the file
    bool seek(int64_t offset) override {
        if (offset < 0) return false;
        m_pos = offset;
        return true;
    }
    size_t write(const void* buf, size_t size) override {
        if (!m_file.write_at(buf, size, static_cast<uint64_t>(m_pos))) return 0;
        m_pos += static_cast<int64_t>(size);
        return size;
    }
    size_t pwrite(const void* buf, size_t size, int64_t offset) override {
        return offset >= 0 && m_file.write_at(buf, size, static_cast<uint64_t>(offset)) ? size : 0;
    }
    size_t read(void* buf, size_t size) override {
        const size_t n = pread(buf, size, m_pos);
        m_pos += static_cast<int64_t>(n);
        return n;
    }
    size_t pread(void* buf, size_t size, int64_t offset) override {
        const long long n = offset < 0 ? -1 : m_file.read_at(buf, size, static_cast<uint64_t>(offset));
        return n < 0 ? 0 : static_cast<size_t>(n);
    }
    size_t size() const override { return static_cast<size_t>(m_file.size()); }

private:
    OutputFile& m_file;
};

/// Rows [y0, y1) (in the spec's coordinates) of the current subimage and level of `in` as
/// float into dst. A tiled file is read by whole rows of tiles (OpenImageIO 2.4's TIFF reader
/// divides by zero reading scanlines of a tiled level), of which the rows asked are kept.
bool read_rows(OIIO::ImageInput& in, int y0, int y1, float* dst, std::vector<float>& scratch) {
    const OIIO::ImageSpec& spec = in.spec();
    const int nc = spec.nchannels, sub = in.current_subimage(), level = in.current_miplevel();
    if (spec.tile_width <= 0 || spec.tile_height <= 0)
        return in.read_scanlines(sub, level, y0, y1, 0, 0, nc, OIIO::TypeDesc::FLOAT, dst);
    const int th = spec.tile_height;
    const int a = spec.y + (y0 - spec.y) / th * th;
    const int b = std::min(spec.y + spec.height, spec.y + (y1 - spec.y + th - 1) / th * th);
    const size_t row = static_cast<size_t>(spec.width) * static_cast<size_t>(nc);
    scratch.resize(row * static_cast<size_t>(b - a));
    if (!in.read_tiles(sub, level, spec.x, spec.x + spec.width, a, b, 0, 1, 0, nc, OIIO::TypeDesc::FLOAT,
                       scratch.data()))
        return false;
    std::copy_n(scratch.data() + static_cast<size_t>(y0 - a) * row, row * static_cast<size_t>(y1 - y0), dst);
    return true;
}

/// Reads every level of a file that OpenImageIO wrote by its path (writers without IOProxy
/// support) to the end: a truncated or short file fails here. Band by band, so that checking
/// a file written by rows (WriteTransaction::write_rows) needs no more memory than writing it.
bool read_back(const std::string& file, size_t levels, std::string& error) {
    auto in = OIIO::ImageInput::open(file);
    if (!in) {
        error = OIIO::geterror();
        return false;
    }
    constexpr int kBand = 64;
    std::vector<float> pixels, scratch;
    for (size_t k = 0; k < levels; ++k) {
        const bool found =
            k == 0 || in->seek_subimage(0, static_cast<int>(k)) || in->seek_subimage(static_cast<int>(k), 0);
        if (!found) {
            error = "level " + std::to_string(k) + " is missing";
            return false;
        }
        const OIIO::ImageSpec& spec = in->spec();
        pixels.resize(static_cast<size_t>(spec.width) * kBand * static_cast<size_t>(spec.nchannels));
        for (int y = spec.y; y < spec.y + spec.height; y += kBand)
            if (!read_rows(*in, y, std::min(y + kBand, spec.y + spec.height), pixels.data(), scratch)) {
                error = in->geterror();
                return false;
            }
    }
    return true;
}

/// The end of a write into `file` by `out` (`ok` its outcome so far): the writer closed and
/// destroyed (before the proxy it may write through, and before the file is read back); a
/// failure of the rows' source (`source_error`) told as the source's own message; else the
/// reason of a failure as well as it can be told, a file written by path read back. False
/// with error.
bool finish_write(std::unique_ptr<OIIO::ImageOutput>& out, const std::string& source_error,
                  const std::string& path, OutputFile& file, bool by_path, size_t levels, bool ok,
                  std::string& error) {
    ok = out->close() && ok;
    std::string reason = out->geterror();
    out.reset();
    if (!source_error.empty()) {
        error = source_error;  // the source's own message: the file is not the one to blame
        return false;
    }
    // A failed system call says why best ("no space left on device"), whatever the writer made of it.
    if (!file.ok()) reason = file.error();
    if (ok && file.ok() && by_path && !read_back(file.path(), levels, reason)) ok = false;
    if (!ok && file.ok() && by_path)
        if (const std::string why = likely_write_failure(file.path()); !why.empty())
            reason = why + " (" + reason + ")";
    if (!ok || !file.ok()) {
        error =
            path + ": write failed: " + (reason.empty() ? std::string("the writer gave no reason") : reason);
        return false;
    }
    return true;
}

/// Writes the levels (one, or a mip chain) in the format of `path` into `file`. False with
/// error (naming `path`) on failure; `by_path` is set when the writer wrote the file by its
/// name instead of through `file` (then read back to check it).
bool write_file(const std::vector<ImageView>& levels, const std::string& path, OutputFile& file,
                const WriteOptions& options, bool& by_path, std::string& error) {
    const auto format = checked_format(path, options, error);
    if (!format) return false;
    init_io_threads();
    const bool mipmapped = levels.size() > 1;
    const bool tiled = mipmapped || (options.tiled && mipmapped_format(path));
    OIIO::ImageSpec spec = file_spec(levels[0], *format, options);
    if (tiled) spec.tile_width = spec.tile_height = options.tile;
    if (mipmapped) mark_texture(spec, options);
    auto out = create_writer(path, error);
    if (!out) return false;
    // OpenImageIO's TIFF writer has no "mipmap": like maketx, append each level as a
    // subimage; tiled TIFF textures list their subimages as MIP levels when read back.
    const bool as_subimages = mipmapped && !out->supports("mipmap") && out->supports("multiimage");
    if (mipmapped && !out->supports("mipmap") && !as_subimages) {
        error = path + ": " + format->name + " cannot store a mip pyramid in one file";
        return false;
    }
    // OpenImageIO 2.4's TIFF writer reopens its file by name to append a subimage, so TIFF is
    // written by path and read back in full.
    OutputFileProxy proxy(file);
    by_path = format->name == "TIFF" || !out->supports("ioproxy") || !out->set_ioproxy(&proxy);
    bool ok = true;
    Encoded e;
    for (size_t k = 0; ok && k < levels.size(); ++k) {
        OIIO::ImageSpec level_spec = spec;
        level_spec.width = level_spec.full_width = levels[k].width;
        level_spec.height = level_spec.full_height = levels[k].height;
        encode(levels[k], options, e);
        ok = out->open(file.path(), level_spec,
                       k == 0         ? OIIO::ImageOutput::Create
                       : as_subimages ? OIIO::ImageOutput::AppendSubimage
                                      : OIIO::ImageOutput::AppendMIPLevel);
        // A tiled level goes in one call, so OpenEXR compresses its tiles in parallel.
        if (ok && tiled)
            ok = out->write_tiles(0, levels[k].width, 0, levels[k].height, 0, 1, e.type, e.pixels);
        else if (ok)
            ok = out->write_image(e.type, e.pixels);
    }
    return finish_write(out, "", path, file, by_path, levels.size(), ok, error);
}

/// WriteTransaction::write_rows: one level, band by band, each band encoded as write_file
/// encodes a whole level.
bool write_rows_file(const std::string& path, OutputFile& file, int width, int height, int channels, int band,
                     const WriteOptions& options, const RowSource& rows, bool& by_path, std::string& error) {
    const auto format = checked_format(path, options, error);
    if (!format) return false;
    init_io_threads();
    const bool tiled = options.tiled && mipmapped_format(path);
    OIIO::ImageSpec spec = file_spec(ImageView{nullptr, width, height, channels}, *format, options);
    if (tiled) spec.tile_width = spec.tile_height = options.tile;
    auto out = create_writer(path, error);
    if (!out) return false;
    OutputFileProxy proxy(file);
    by_path = format->name == "TIFF" || !out->supports("ioproxy") || !out->set_ioproxy(&proxy);
    bool ok = out->open(file.path(), spec, OIIO::ImageOutput::Create);
    std::vector<float> pixels;
    Encoded e;
    std::string source_error;
    for (int y0 = 0; ok && y0 < height; y0 += band) {
        const int y1 = std::min(height, y0 + band);
        pixels.resize(static_cast<size_t>(width) * static_cast<size_t>(y1 - y0) *
                      static_cast<size_t>(channels));
        if (!rows(y0, y1, pixels.data(), source_error)) {
            ok = false;
            break;
        }
        encode(ImageView{pixels.data(), width, y1 - y0, channels}, options, e);
        // A row of tiles in one call, so that OpenEXR compresses them in parallel.
        ok = tiled ? out->write_tiles(0, width, y0, y1, 0, 1, e.type, e.pixels)
                   : out->write_scanlines(y0, y1, 0, e.type, e.pixels);
    }
    return finish_write(out, source_error, path, file, by_path, 1, ok, error);
}

/// WriteTransaction::write_mipmapped_rows: write_file's levels, each band by band as
/// write_rows_file writes its one level.
bool write_mipmapped_rows_file(const std::string& path, OutputFile& file, int width, int height, int channels,
                               int band, const WriteOptions& options, const LevelRowSource& rows,
                               bool& by_path, std::string& error) {
    const auto format = checked_format(path, options, error);
    if (!format) return false;
    init_io_threads();
    OIIO::ImageSpec spec = file_spec(ImageView{nullptr, width, height, channels}, *format, options);
    spec.tile_width = spec.tile_height = options.tile;
    mark_texture(spec, options);
    auto out = create_writer(path, error);
    if (!out) return false;
    // As write_file: TIFF levels are subimages, and TIFF is written by path.
    const bool as_subimages = !out->supports("mipmap") && out->supports("multiimage");
    if (!out->supports("mipmap") && !as_subimages) {
        error = path + ": " + format->name + " cannot store a mip pyramid in one file";
        return false;
    }
    OutputFileProxy proxy(file);
    by_path = format->name == "TIFF" || !out->supports("ioproxy") || !out->set_ioproxy(&proxy);
    bool ok = true;
    std::vector<float> pixels;
    Encoded e;
    std::string source_error;
    size_t levels = 0;
    for (int w = width, h = height, k = 0; ok; ++k) {
        OIIO::ImageSpec level_spec = spec;
        level_spec.width = level_spec.full_width = w;
        level_spec.height = level_spec.full_height = h;
        ok = out->open(file.path(), level_spec,
                       k == 0         ? OIIO::ImageOutput::Create
                       : as_subimages ? OIIO::ImageOutput::AppendSubimage
                                      : OIIO::ImageOutput::AppendMIPLevel);
        ++levels;
        for (int y0 = 0; ok && y0 < h; y0 += band) {
            const int y1 = std::min(h, y0 + band);
            pixels.resize(static_cast<size_t>(w) * static_cast<size_t>(y1 - y0) *
                          static_cast<size_t>(channels));
            if (!rows(k, y0, y1, pixels.data(), source_error)) {
                ok = false;
                break;
            }
            encode(ImageView{pixels.data(), w, y1 - y0, channels}, options, e);
            ok = out->write_tiles(0, w, y0, y1, 0, 1, e.type, e.pixels);
        }
        if (w == 1 && h == 1) break;
        w = std::max(1, w / 2);
        h = std::max(1, h / 2);
    }
    return finish_write(out, source_error, path, file, by_path, levels, ok, error);
}

}  // namespace

namespace {

/// Reads the whole first subimage of `in` (opened on `path`) as float. Large scanline EXR
/// files are read in horizontal bands, each by its own reader on its own thread:
/// OpenImageIO reads a scanline file chunk by chunk, so OpenEXR's thread pool would
/// otherwise decompress one chunk at a time.
bool read_pixels(const std::string& path, OIIO::ImageInput& in, float* dst, std::string& error) {
    const OIIO::ImageSpec& spec = in.spec();
    const int nc = spec.nchannels;
    const size_t row = static_cast<size_t>(spec.width) * nc;
    const int bands =
        std::min<int>(static_cast<int>(std::max(1u, std::thread::hardware_concurrency())), spec.height / 256);
    if (bands < 2 || spec.tile_width != 0 || std::string(in.format_name()) != "openexr") {
        if (in.read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, dst)) return true;
        error = path + ": cannot read image: " + in.geterror();
        return false;
    }
    std::vector<std::string> errors(static_cast<size_t>(bands));
    std::vector<std::thread> threads;
    for (int b = 0; b < bands; ++b)
        threads.emplace_back([&, b] {
            // Bands start on multiples of 64 rows, a multiple of every EXR chunk height.
            const int y0 = spec.y + spec.height * b / bands / 64 * 64;
            const int y1 =
                b + 1 == bands ? spec.y + spec.height : spec.y + spec.height * (b + 1) / bands / 64 * 64;
            auto reader = OIIO::ImageInput::open(path);
            if (!reader || !reader->read_scanlines(0, 0, y0, y1, 0, 0, nc, OIIO::TypeDesc::FLOAT,
                                                   dst + static_cast<size_t>(y0 - spec.y) * row))
                errors[static_cast<size_t>(b)] = reader ? reader->geterror() : OIIO::geterror();
        });
    for (auto& t : threads) t.join();
    for (const auto& e : errors)
        if (!e.empty()) {
            error = path + ": cannot read image: " + e;
            return false;
        }
    return true;
}

/// False, with the error, unless `path` is a regular file this process may read: OpenImageIO
/// reports a missing or unreadable file as "Could not open file", without the reason, and
/// opening a FIFO would wait for a writer.
bool readable(const std::string& path, std::string& error) {
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (!fs::exists(st)) {
        error = path + ": no such file";
        return false;
    }
    if (fs::is_directory(st)) {
        error = path + ": is a folder, not an image file";
        return false;
    }
    if (!fs::is_regular_file(st)) {
        error = path + ": not a regular file";
        return false;
    }
    if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
        std::fclose(f);
        return true;
    }
    if (errno != EACCES && errno != EPERM) return true;  // OpenImageIO's own message then
    error = path + ": cannot open the file: permission denied";
    return false;
}

/// Opens `path` for reading, or sets error. `stored_alpha`: colour as the file stores it (PNG
/// and Targa readers then do not multiply it by alpha).
std::unique_ptr<OIIO::ImageInput> open_input(const std::string& path, std::string& error,
                                             bool stored_alpha = false) {
    init_io_threads();
    if (!readable(path, error)) return nullptr;
    OIIO::ImageSpec config;
    if (stored_alpha) config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) error = path + ": cannot read image: " + OIIO::geterror();
    return in;
}

/// Whether the open file is a 2D image, else sets error.
bool is_2d(const std::string& path, const OIIO::ImageSpec& spec, std::string& error) {
    if (spec.width > 0 && spec.height > 0 && spec.nchannels > 0 && spec.depth <= 1) return true;
    error = path + ": not a 2D image";
    return false;
}

/// Whether the file's data is sRGB-encoded: integer data tagged sRGB, or not tagged at all.
bool presumed_srgb(const OIIO::ImageSpec& spec) {
    const std::string cs = spec.get_string_attribute("oiio:ColorSpace");
    const auto base = spec.format.basetype;
    return (cs == "sRGB" || cs.empty()) && base != OIIO::TypeDesc::FLOAT && base != OIIO::TypeDesc::HALF;
}

/// Reads the open 2D file into `floats` floats at dst, decoding sRGB data when asked.
bool read_into(const std::string& path, OIIO::ImageInput& in, float* dst, size_t floats, std::string& error,
               bool decode_srgb) {
    const OIIO::ImageSpec& spec = in.spec();
    const int nc = spec.nchannels;
    if (static_cast<size_t>(spec.width) * spec.height * nc != floats) {
        error = path + ": the image changed size while it was being read";
        return false;
    }
    if (!read_pixels(path, in, dst, error)) return false;
    if (decode_srgb && presumed_srgb(spec)) {
        for (size_t i = 0; i < floats; ++i)
            if (static_cast<int>(i % nc) != spec.alpha_channel) dst[i] = srgb_decode(dst[i]);
    }
    return true;
}

bool oiio_read_image_into(const std::string& path, float* dst, size_t floats, std::string& error,
                          bool decode_srgb) {
    const auto in = open_input(path, error, true);
    return in && is_2d(path, in->spec(), error) && read_into(path, *in, dst, floats, error, decode_srgb);
}

std::optional<Image> oiio_read_image(const std::string& path, std::string& error, bool decode_srgb) {
    const auto in = open_input(path, error);
    if (!in || !is_2d(path, in->spec(), error)) return std::nullopt;
    Image img = Image::uninitialized(in->spec().width, in->spec().height, in->spec().nchannels);
    if (!read_into(path, *in, img.data(), img.size(), error, decode_srgb)) return std::nullopt;
    return img;
}

ImageFileInfo info_from_spec(const OIIO::ImageSpec& spec) {
    ImageFileInfo info;
    info.width = spec.width;
    info.height = spec.height;
    info.channels = spec.nchannels;
    info.alpha_channel = spec.alpha_channel;
    const auto base = spec.format.basetype;
    info.depth = base == OIIO::TypeDesc::UINT8    ? BitDepth::U8
                 : base == OIIO::TypeDesc::UINT16 ? BitDepth::U16
                 : base == OIIO::TypeDesc::HALF   ? BitDepth::Half
                                                  : BitDepth::Float;
    info.srgb = presumed_srgb(spec);
    info.tile_width = spec.tile_width;
    info.tile_height = spec.tile_height;
    return info;
}

std::optional<ImageFileInfo> oiio_read_image_info(const std::string& path, std::string& error) {
    const auto in = open_input(path, error, true);
    if (!in) return std::nullopt;
    const OIIO::ImageSpec& spec = in->spec();
    ImageFileInfo info = info_from_spec(spec);
    // Asked to keep alpha as stored, a reader of straight colour says so.
    info.associated_alpha =
        spec.alpha_channel >= 0 && spec.get_int_attribute("oiio:UnassociatedAlpha", 0) == 0;
    info.wrapmodes = spec.get_string_attribute("wrapmodes");
    info.textureformat = spec.get_string_attribute("textureformat");
    info.compression = spec.get_string_attribute("compression");
    for (const auto& a : spec.extra_attribs) {
        const std::string name = a.name().string();
        if (name.rfind("texgraph:", 0) == 0 && a.type() == OIIO::TypeDesc::STRING)
            info.texgraph[name] = a.get_string();
    }
    int levels = 1;
    while (in->seek_subimage(0, levels)) ++levels;
    info.mip_levels = levels;
    return info;
}

std::optional<Image> read_bounded(const std::string& path, size_t max_bytes, ImageFileInfo& info,
                                  std::string& error) {
    init_io_threads();
    if (!readable(path, error)) return std::nullopt;
    try {
        // Readers size buffers from the header: bound them before the header is trusted. At
        // least 128 MiB: OpenImageIO's read_image converts through a 64 MiB buffer whatever
        // the image's size.
        AllocationGuard guard(std::max(max_bytes, size_t{128} << 20));
        OIIO::ImageSpec config;
        config.attribute("oiio:UnassociatedAlpha", 1);
        auto in = OIIO::ImageInput::open(path, &config);
        if (!in) {
            error = path + ": not a readable image file (" + OIIO::geterror() + ")";
            return std::nullopt;
        }
        const OIIO::ImageSpec& spec = in->spec();
        if (spec.deep) {
            error = path + ": deep images are not supported";
            return std::nullopt;
        }
        if (!is_2d(path, spec, error)) return std::nullopt;
        info = info_from_spec(spec);
        const double bytes = static_cast<double>(spec.width) * spec.height * spec.nchannels * sizeof(float);
        if (bytes > static_cast<double>(max_bytes)) {
            error = path + ": the image is " + std::to_string(spec.width) + "x" +
                    std::to_string(spec.height) + " with " + std::to_string(spec.nchannels) +
                    " channels, more than the " + std::to_string(max_bytes >> 20) +
                    " MiB (as floats) an image node may load";
            return std::nullopt;
        }
        Image img = Image::uninitialized(spec.width, spec.height, spec.nchannels);
        if (!read_into(path, *in, img.data(), img.size(), error, false)) return std::nullopt;
        for (size_t i = 0; i < img.size(); ++i)
            if (!std::isfinite(img.data()[i])) {
                error = path + ": holds a value that is not finite (NaN or infinity) at pixel " +
                        std::to_string(i / spec.nchannels % spec.width) + ", " +
                        std::to_string(i / spec.nchannels / spec.width);
                return std::nullopt;
            }
        return img;
    } catch (const std::bad_alloc&) {
        error = path + ": not a readable image file (its header asks for more memory than it may use)";
    } catch (const std::exception& e) {
        error = path + ": not a readable image file (" + e.what() + ")";
    }
    return std::nullopt;
}

std::optional<Image> oiio_read_image_bounded(const std::string& path, size_t max_bytes, ImageFileInfo& info,
                                             std::string& error) {
    auto img = read_bounded(path, max_bytes, info, error);
    // One line: OpenImageIO's messages may hold several (libpng's, then its own).
    while (!error.empty() && error.back() == '\n') error.pop_back();
    for (size_t i = 0; (i = error.find('\n', i)) != std::string::npos;) error.replace(i, 1, "; ");
    return img;
}

std::optional<Image> oiio_read_image_level(const std::string& path, int level, std::string& error) {
    const auto in = open_input(path, error);
    if (!in) return std::nullopt;
    if (!in->seek_subimage(0, level)) {
        error = path + ": has no mip level " + std::to_string(level);
        return std::nullopt;
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (!is_2d(path, spec, error)) return std::nullopt;
    Image img(spec.width, spec.height, spec.nchannels);
    if (!in->read_image(0, level, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.data())) {
        error = path + ": cannot read image: " + in->geterror();
        return std::nullopt;
    }
    return img;
}

}  // namespace

// The table the texgraph command's module hands out (cli/io_module_entry.cpp).
bool oiio_read_image_rows(const std::string& path, int y0, int y1, float* dst, size_t floats,
                          std::string& error) {
    const auto in = open_input(path, error);
    if (!in || !is_2d(path, in->spec(), error)) return false;
    const OIIO::ImageSpec& spec = in->spec();
    if (y0 < 0 || y1 > spec.height || y0 >= y1 ||
        static_cast<size_t>(spec.width) * static_cast<size_t>(y1 - y0) *
                static_cast<size_t>(spec.nchannels) !=
            floats) {
        error = path + ": the image changed size while it was being read";
        return false;
    }
    std::vector<float> scratch;
    if (read_rows(*in, spec.y + y0, spec.y + y1, dst, scratch)) return true;
    error = path + ": cannot read image: " + in->geterror();
    return false;
}

const ImageIoBackend& oiio_image_io() {
    static const ImageIoBackend table{
        write_file,           oiio_read_image,         oiio_read_image_into,
        oiio_read_image_info, oiio_read_image_bounded, oiio_read_image_level,
        write_rows_file,      oiio_read_image_rows,    write_mipmapped_rows_file};
    return table;
}

// Programs that link texgraph_image use OpenImageIO directly; the texgraph command defines
// its own image_io_backend() (cli/io_module.cpp), so that this file is not linked into it.
const ImageIoBackend& image_io_backend() { return oiio_image_io(); }

}  // namespace texgraph
