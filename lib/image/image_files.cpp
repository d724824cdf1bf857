// image_io.hpp's promises that need no OpenImageIO: formats by extension and the write
// transaction. Encoding and decoding go to image_io_backend() (image_io_backend.hpp), which is
// image_io.cpp's OpenImageIO code, linked in or loaded as the texgraph command's module.

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <filesystem>

#include "image/image_io.hpp"
#include "image/image_io_backend.hpp"

namespace texgraph {

namespace fs = std::filesystem;

bool FormatInfo::supports(BitDepth d) const {
    switch (d) {
        case BitDepth::U8:
            return u8;
        case BitDepth::U16:
            return u16;
        case BitDepth::Half:
            return half;
        case BitDepth::Float:
            return f32;
    }
    return false;
}

BitDepth FormatInfo::default_depth(bool srgb) const {
    if (srgb && u8) return BitDepth::U8;
    if (u16) return BitDepth::U16;
    if (half) return BitDepth::Half;
    return u8 ? BitDepth::U8 : BitDepth::Float;
}

std::optional<FormatInfo> format_for_path(const std::string& path) {
    std::string ext = fs::path(path).extension().string();
    if (!ext.empty()) ext.erase(0, 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    FormatInfo f;
    if (ext == "png") {
        f = {"PNG", true, true, false, false};
    } else if (ext == "tif" || ext == "tiff") {
        f = {"TIFF", true, true, true, true};
    } else if (ext == "exr") {
        f = {"OpenEXR", false, false, true, true};
    } else if (ext == "jpg" || ext == "jpeg") {
        f = {"JPEG", true, false, false, false};
    } else if (ext == "tga") {
        f = {"Targa", true, false, false, false};
    } else if (ext == "hdr") {
        f = {"HDR", false, false, false, true};
    } else {
        return std::nullopt;
    }
    return f;
}

bool mipmapped_format(const std::string& path) {
    const auto f = format_for_path(path);
    return f && (f->name == "OpenEXR" || f->name == "TIFF");
}

WriteTransaction::~WriteTransaction() {
    for (const auto& f : m_files) {
        ::unlink(f.temporary.c_str());
        unregister_temporary(f.registration);
    }
}

bool WriteTransaction::keep(OutputFile& file, const std::string& destination, std::string& error,
                            bool check_size) {
    if (!file.finish(check_size)) {
        error = destination + ": write failed: " + file.error();
        return false;
    }
    m_files.push_back({file.path(), destination, file.release()});
    return true;
}

namespace {

/// A new temporary file for `path`, or false with the error naming `path`.
bool create(OutputFile& file, const std::string& path, std::string& error) {
    if (file.create_for(path)) return true;
    error = path + ": cannot create the file: " + file.error();
    return false;
}

}  // namespace

bool WriteTransaction::write(const ImageView& img, const std::string& path, const WriteOptions& options,
                             std::string& error) {
    OutputFile file;
    bool by_path = false;
    return create(file, path, error) &&
           image_io_backend().write_levels({img}, path, file, options, by_path, error) &&
           keep(file, path, error, !by_path);
}

bool WriteTransaction::write_mipmapped(const std::vector<ImageView>& levels, const std::string& path,
                                       const WriteOptions& options, std::string& error) {
    if (levels.empty()) {
        error = path + ": no mip levels to write";
        return false;
    }
    if (!mipmapped_format(path)) {
        error = path + ": only EXR and TIFF files hold a mip pyramid in one file";
        return false;
    }
    OutputFile file;
    bool by_path = false;
    return create(file, path, error) &&
           image_io_backend().write_levels(levels, path, file, options, by_path, error) &&
           keep(file, path, error, !by_path);
}

bool WriteTransaction::write_rows(const std::string& path, int width, int height, int channels, int band,
                                  const WriteOptions& options, const RowSource& rows, std::string& error) {
    if (width <= 0 || height <= 0 || channels <= 0 || band <= 0 ||
        (options.tiled && mipmapped_format(path) && band % options.tile != 0)) {
        error = path + ": bad band or image size for a write by rows";
        return false;
    }
    OutputFile file;
    bool by_path = false;
    return create(file, path, error) &&
           image_io_backend().write_rows(path, file, width, height, channels, band, options, rows, by_path,
                                         error) &&
           keep(file, path, error, !by_path);
}

bool WriteTransaction::write_mipmapped_rows(const std::string& path, int width, int height, int channels,
                                            int band, const WriteOptions& options, const LevelRowSource& rows,
                                            std::string& error) {
    if (!mipmapped_format(path)) {
        error = path + ": only EXR and TIFF files hold a mip pyramid in one file";
        return false;
    }
    if (width <= 0 || height <= 0 || channels <= 0 || band <= 0 || options.tile <= 0 ||
        band % options.tile != 0) {
        error = path + ": bad band or image size for a write by rows";
        return false;
    }
    OutputFile file;
    bool by_path = false;
    return create(file, path, error) &&
           image_io_backend().write_mipmapped_rows(path, file, width, height, channels, band, options, rows,
                                                   by_path, error) &&
           keep(file, path, error, !by_path);
}

bool WriteTransaction::write_bytes(const void* data, size_t size, const std::string& path,
                                   std::string& error) {
    OutputFile file;
    if (!create(file, path, error)) return false;
    if (!file.write(data, size)) {
        error = path + ": write failed: " + file.error();
        return false;
    }
    return keep(file, path, error);
}

bool WriteTransaction::write_text(const std::string& text, const std::string& path, std::string& error) {
    return write_bytes(text.data(), text.size(), path, error);
}

bool WriteTransaction::write_with(const std::string& path,
                                  const std::function<bool(OutputFile&, std::string&)>& writer,
                                  std::string& error) {
    OutputFile file;
    if (!create(file, path, error)) return false;
    if (!writer(file, error)) return false;
    if (!file.ok()) {
        error = path + ": write failed: " + file.error();
        return false;
    }
    return keep(file, path, error);
}

bool WriteTransaction::commit(std::string& error) {
    // A destination that is a folder cannot be replaced: found before anything moves.
    for (const auto& f : m_files) {
        std::error_code ec;
        if (fs::is_directory(fs::symlink_status(f.destination, ec))) {
            error = f.destination + ": cannot write the file: it is a folder";
            return false;
        }
    }
    std::vector<std::string> folders;
    for (size_t i = 0; i < m_files.size(); ++i) {
        if (::rename(m_files[i].temporary.c_str(), m_files[i].destination.c_str()) != 0) {
            error = m_files[i].destination +
                    ": cannot move the finished file into place: " + errno_message(errno);
            for (size_t k = 0; k < i; ++k) unregister_temporary(m_files[k].registration);
            m_files.erase(m_files.begin(), m_files.begin() + static_cast<long>(i));  // those are in place
            return false;
        }
        unregister_temporary(m_files[i].registration);
        const fs::path dest(m_files[i].destination);
        const std::string folder = dest.has_parent_path() ? dest.parent_path().string() : ".";
        if (std::find(folders.begin(), folders.end(), folder) == folders.end()) folders.push_back(folder);
    }
    m_files.clear();
    // The renames themselves are durable only once their folders are synced.
    for (const auto& folder : folders)
        if (!sync_folder(folder, error)) return false;
    return true;
}

bool write_image(const Image& img, const std::string& path, const WriteOptions& options, std::string& error) {
    WriteTransaction t;
    return t.write(img, path, options, error) && t.commit(error);
}

bool read_image_into(const std::string& path, float* dst, size_t floats, std::string& error,
                     bool decode_srgb) {
    return image_io_backend().read_image_into(path, dst, floats, error, decode_srgb);
}

std::optional<Image> read_image(const std::string& path, std::string& error, bool decode_srgb) {
    return image_io_backend().read_image(path, error, decode_srgb);
}

std::optional<ImageFileInfo> read_image_info(const std::string& path, std::string& error) {
    return image_io_backend().read_image_info(path, error);
}

std::optional<Image> read_image_bounded(const std::string& path, size_t max_bytes, ImageFileInfo& info,
                                        std::string& error) {
    return image_io_backend().read_image_bounded(path, max_bytes, info, error);
}

bool read_image_rows(const std::string& path, int y0, int y1, float* dst, size_t floats, std::string& error) {
    return image_io_backend().read_image_rows(path, y0, y1, dst, floats, error);
}

std::optional<Image> read_image_level(const std::string& path, int level, std::string& error) {
    return image_io_backend().read_image_level(path, level, error);
}

}  // namespace texgraph
