#pragma once
// The functions of image_io.hpp that call OpenImageIO, as one table (image_io.cpp fills it).
//
// image_files.cpp implements image_io.hpp's other promises (formats, the write transaction)
// and forwards encoding and decoding here. A program that links texgraph_image gets
// image_io.cpp's table from image_io_backend(). The texgraph command defines
// image_io_backend() itself (cli/io_module.cpp): its table comes from a module loaded on first
// use, so that commands which read and write no image never load OpenImageIO and the ~250
// libraries it needs (docs/architecture.md, "Start-up").
//
// The entries promise what the functions of image_io.hpp of the same names promise.

#include <optional>
#include <string>
#include <vector>

#include "image/image.hpp"
#include "image/image_io.hpp"
#include "image/output_file.hpp"

namespace texgraph {

struct ImageIoBackend {
    /// Encodes the levels (one, or a mip chain) in the format of `path` into `file`. False
    /// with error (naming `path`) on failure; `by_path` is set when the writer wrote the file
    /// by its name instead of through `file` (then read back to check it).
    bool (*write_levels)(const std::vector<ImageView>& levels, const std::string& path, OutputFile& file,
                         const WriteOptions& options, bool& by_path, std::string& error);
    std::optional<Image> (*read_image)(const std::string& path, std::string& error, bool decode_srgb);
    bool (*read_image_into)(const std::string& path, float* dst, size_t floats, std::string& error,
                            bool decode_srgb);
    std::optional<ImageFileInfo> (*read_image_info)(const std::string& path, std::string& error);
    std::optional<Image> (*read_image_bounded)(const std::string& path, size_t max_bytes, ImageFileInfo& info,
                                               std::string& error);
    std::optional<Image> (*read_image_level)(const std::string& path, int level, std::string& error);
    /// WriteTransaction::write_rows' encoding into `file` (`by_path` as for write_levels).
    bool (*write_rows)(const std::string& path, OutputFile& file, int width, int height, int channels,
                       int band, const WriteOptions& options, const RowSource& rows, bool& by_path,
                       std::string& error);
    bool (*read_image_rows)(const std::string& path, int y0, int y1, float* dst, size_t floats,
                            std::string& error);
    /// WriteTransaction::write_mipmapped_rows' encoding into `file`.
    bool (*write_mipmapped_rows)(const std::string& path, OutputFile& file, int width, int height,
                                 int channels, int band, const WriteOptions& options,
                                 const LevelRowSource& rows, bool& by_path, std::string& error);
};

/// OpenImageIO's functions (image_io.cpp).
const ImageIoBackend& oiio_image_io();

/// The table in use. Thread-safe.
const ImageIoBackend& image_io_backend();

}  // namespace texgraph
