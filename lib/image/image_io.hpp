#pragma once
// Image files through OpenImageIO: the only files of texgraph that include it.
//
// Writes are atomic and checked: the file is written under a temporary name in the same
// folder (output_file.hpp: every write, the fsync and the size on disk checked) and renamed
// over the destination when complete, so a failed write (a full disk, a file-size limit, a
// read-only folder) is an error naming the file and the reason, leaves no partial file and
// keeps an existing file intact.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "image/image.hpp"
#include "image/output_file.hpp"
#include "image/pixel_format.hpp"

namespace texgraph {

/// What a file format can hold, by the path's extension (lower-cased): "png", "tif", ...
struct FormatInfo {
    std::string name;  // e.g. "PNG"
    bool u8 = false, u16 = false, half = false, f32 = false;
    bool supports(BitDepth d) const;
    /// The depth used when the user names none: sRGB data -> 8-bit; linear -> 16-bit, or
    /// half for float formats.
    BitDepth default_depth(bool srgb) const;
};
/// nullopt when the extension is not a supported image format.
std::optional<FormatInfo> format_for_path(const std::string& path);

struct WriteOptions {
    BitDepth depth = BitDepth::U8;
    /// Encode with the sRGB curve (integer depths only; float files stay linear). An alpha
    /// channel (the last of 2 or 4) is never encoded.
    bool srgb = false;
    std::map<std::string, std::string> metadata;
    /// Mipmapped files only: the wrap mode OpenImageIO's texture system applies at the
    /// borders ("periodic", "clamp", "mirror" or "black"), and the tile side.
    std::string wrap = "periodic";
    int tile = 64;
    /// EXR and TIFF: write tiles of `tile` pixels even for a single level (mipmapped files
    /// are always tiled).
    bool tiled = false;
    /// EXR and TIFF compression, as OpenImageIO names it: "zip" (the default), "zip:1"
    /// (faster, larger), "piz", "rle", "none", ...
    std::string compression = "zip";
    /// The fourth channel is data (a packed map's smoothness), not coverage: written as
    /// given, never divided by as PNG and Targa writers otherwise do, and tagged
    /// unassociated (`oiio:UnassociatedAlpha`).
    bool unassociated_alpha = false;
};

/// Whether the format of `path` can hold a tiled mip pyramid in one file (EXR, TIFF).
bool mipmapped_format(const std::string& path);

/// Writes img to path. Returns false and sets error (naming the path) on failure.
bool write_image(const Image& img, const std::string& path, const WriteOptions& options, std::string& error);

/// Fills rows [y0, y1) of an image that is written band by band (WriteTransaction::write_rows)
/// into `rows`, (y1 - y0) * width * channels floats, row by row; false (error set) stops the
/// write.
using RowSource = std::function<bool(int y0, int y1, float* rows, std::string& error)>;
/// The same for mip level `level` of a pyramid written band by band
/// (WriteTransaction::write_mipmapped_rows).
using LevelRowSource = std::function<bool(int level, int y0, int y1, float* rows, std::string& error)>;

/// Several files written all or nothing: each write goes to a temporary file beside its
/// destination (an OutputFile: written, synced to disk and its size checked before the write
/// call returns), and commit() renames them all into place, then syncs their folders; a
/// transaction destroyed without commit() (a failed write, an exception) removes its
/// temporary files. Errors start with the destination's path: "out/a.png: write failed: no
/// space left on device".
class WriteTransaction {
public:
    WriteTransaction() = default;
    WriteTransaction(const WriteTransaction&) = delete;
    WriteTransaction& operator=(const WriteTransaction&) = delete;
    ~WriteTransaction();

    /// Writes img to a temporary file for `path`. False (and error set) on failure.
    bool write(const Image& img, const std::string& path, const WriteOptions& options, std::string& error) {
        return write(img.view(), path, options, error);
    }
    bool write(const ImageView& img, const std::string& path, const WriteOptions& options,
               std::string& error);
    /// Writes a tiled, mipmapped texture (level 0 first, each level half the previous one)
    /// to a temporary file for `path`, with the metadata OpenImageIO's texture system reads
    /// (`textureformat`, `wrapmodes`). Only formats where mipmapped_format() is true.
    bool write_mipmapped(const std::vector<ImageView>& levels, const std::string& path,
                         const WriteOptions& options, std::string& error);
    /// Writes a `width` x `height` image of `channels` (one level) to a temporary file for
    /// `path` band by band, asking `rows` for `band` rows at a time from the top (the last
    /// band may be shorter): memory holds one band, never the image. EXR and TIFF are tiled
    /// when options.tiled (then `band` must be a multiple of options.tile); every format
    /// takes scanlines. The bytes are those write() gives the whole image, except that an
    /// EXR or TIFF is tiled as asked. A TIFF is read back band by band to check it.
    bool write_rows(const std::string& path, int width, int height, int channels, int band,
                    const WriteOptions& options, const RowSource& rows, std::string& error);
    /// Writes the tiled, mipmapped texture write_mipmapped() writes, band by band as
    /// write_rows() does: levels 0 (`width` x `height`) to 1x1, each halving the one before,
    /// in order, each asked for `band` rows at a time from the top (`band` a multiple of
    /// options.tile). Memory holds one band of one level. The bytes are those
    /// write_mipmapped() gives the same levels.
    bool write_mipmapped_rows(const std::string& path, int width, int height, int channels, int band,
                              const WriteOptions& options, const LevelRowSource& rows, std::string& error);
    /// Writes raw bytes (a file format texgraph encodes itself) to a temporary file.
    bool write_bytes(const void* data, size_t size, const std::string& path, std::string& error);
    /// Writes text (a sidecar file, say) to a temporary file for `path`.
    bool write_text(const std::string& text, const std::string& path, std::string& error);
    /// For files that other code encodes (OpenVDB through OutputFileBuf): calls
    /// writer(file, error), which writes the whole file through `file` and returns false
    /// (error set) on failure; a write that failed inside `file` fails here too.
    bool write_with(const std::string& path,
                    const std::function<bool(OutputFile& file, std::string& error)>& writer,
                    std::string& error);
    /// Renames every temporary file to its destination, then syncs the folders. False (and
    /// error set) on failure: a destination that is a folder is found before any rename;
    /// files renamed before a later failure stay.
    bool commit(std::string& error);

private:
    struct Pending {
        std::string temporary, destination;
        int registration;  // in output_file.hpp's registry until renamed or removed
    };
    /// Finishes `file` (sync, size check) and keeps it for commit(); false with the error.
    bool keep(OutputFile& file, const std::string& destination, std::string& error, bool check_size = true);
    std::vector<Pending> m_files;
};

/// Reads a whole image as linear float (sRGB-tagged 8/16-bit files are decoded when
/// `decode_srgb`; alpha never is). Returns nullopt and sets error on failure.
std::optional<Image> read_image(const std::string& path, std::string& error, bool decode_srgb = false);

/// The same into caller memory of width * height * channels floats (read_image_info says
/// the size): for large inputs that go straight into a mip pyramid's base level. Alpha is
/// read as stored: PNG and Targa colour is not multiplied by alpha on the way in, OpenEXR's
/// is associated already (ImageFileInfo::associated_alpha says which).
bool read_image_into(const std::string& path, float* dst, size_t floats, std::string& error,
                     bool decode_srgb = false);

/// Rows [y0, y1) of the first subimage of `path` (0 <= y0 < y1 <= its height), as stored
/// (no colour conversion), into `floats` = (y1 - y0) * width * channels floats at dst. Only
/// those rows are decoded (for a scanline EXR, the chunks holding them; for a tiled file, the
/// row of tiles): texgraph assemble reads its tiles this way, band by band.
bool read_image_rows(const std::string& path, int y0, int y1, float* dst, size_t floats, std::string& error);

/// What read_image_info() reports about a file.
struct ImageFileInfo {
    int width = 0, height = 0, channels = 0;
    int alpha_channel = -1;
    /// The file stores colour multiplied by alpha (OpenEXR; TIFF when it says so), as
    /// OpenImageIO's `oiio:UnassociatedAlpha` tells; false for PNG and Targa, and without alpha.
    bool associated_alpha = false;
    bool srgb = false;  // integer data tagged (or presumed) sRGB
    BitDepth depth = BitDepth::U8;
    int mip_levels = 1;
    int tile_width = 0, tile_height = 0;                // 0 for scanline files
    std::string wrapmodes, textureformat, compression;  // as OpenImageIO reports them
    std::map<std::string, std::string> texgraph;        // the "texgraph:..." string metadata
};
std::optional<ImageFileInfo> read_image_info(const std::string& path, std::string& error);

/// Reads the first subimage of an untrusted file (the `image` node's input) as float, exactly
/// as stored: no colour conversion, and alpha unassociated (PNG, TIFF and TGA colour is not
/// multiplied by alpha on the way in). A file whose pixels would take more than max_bytes
/// as floats is refused from its header, before any pixel is read, and while OpenImageIO
/// reads, single allocations on this thread are bounded by max_bytes, or 128 MiB if larger
/// (AllocationGuard).
/// Sets `info` from the header. Returns nullopt and sets error (starting with the path) for
/// a missing, unreadable, corrupt, truncated or too large file, or a folder. Thread-safe.
std::optional<Image> read_image_bounded(const std::string& path, size_t max_bytes, ImageFileInfo& info,
                                        std::string& error);

/// Reads mip level `level` of a file (all levels of a mipmapped file, level 0 otherwise)
/// as linear float, without decoding. For tests and tools that inspect written textures.
std::optional<Image> read_image_level(const std::string& path, int level, std::string& error);

}  // namespace texgraph
