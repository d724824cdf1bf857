#include "image/image_io.hpp"

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

#include "image/color_space.hpp"

namespace texgraph {

namespace fs = std::filesystem;

const char* bit_depth_name(BitDepth d) {
    switch (d) {
        case BitDepth::U8:
            return "8";
        case BitDepth::U16:
            return "16";
        case BitDepth::Half:
            return "half";
        case BitDepth::Float:
            return "float";
    }
    return "?";
}

std::optional<BitDepth> parse_bit_depth(const std::string& s) {
    if (s == "8") return BitDepth::U8;
    if (s == "16") return BitDepth::U16;
    if (s == "half") return BitDepth::Half;
    if (s == "float" || s == "32") return BitDepth::Float;
    return std::nullopt;
}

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

/// A name in the destination's folder for the file under construction: hidden, unique
/// per process and call, and matched by the repository's ignore rule `*.tmp-*`.
fs::path temporary_name(const fs::path& dest) {
    static std::atomic<unsigned> counter{0};
    const fs::path dir = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
    std::string name = ".";
    name += dest.filename().string();
    name += ".tmp-";
    name += std::to_string(::getpid());
    name += '-';
    name += std::to_string(counter++);
    return dir / name;
}

}  // namespace

namespace {

/// Writes img in the format of `path` (its extension) to the file `target`.
bool write_file(const Image& img, const std::string& path, const fs::path& target,
                const WriteOptions& options, std::string& error) {
    const auto format = format_for_path(path);
    if (!format) {
        error = path + ": unsupported image format (use .png, .tif, .exr, .jpg, .tga or .hdr)";
        return false;
    }
    if (!format->supports(options.depth)) {
        static const char* kDescription[] = {"8-bit", "16-bit", "half-float", "float"};
        error = path + ": " + format->name + " cannot store " +
                kDescription[static_cast<int>(options.depth)] + " data";
        return false;
    }
    const int w = img.width(), h = img.height(), nc = img.channels();
    const size_t count = img.size();
    const bool integer = options.depth == BitDepth::U8 || options.depth == BitDepth::U16;
    const bool encode = options.srgb && integer;

    // Quantise here (not in OpenImageIO) so the encoded values are exactly texgraph's:
    // round to nearest after clamping to [0, 1] and applying the transfer curve.
    std::vector<uint8_t> u8;
    std::vector<uint16_t> u16;
    const void* pixels = img.data();
    OIIO::TypeDesc src_type = OIIO::TypeDesc::FLOAT;
    if (integer) {
        const float scale = options.depth == BitDepth::U8 ? 255.0f : 65535.0f;
        auto quantise = [&](float v) {
            float x = encode ? srgb_encode(v) : std::clamp(v, 0.0f, 1.0f);
            if (x != x) x = 0.0f;
            return x * scale + 0.5f;
        };
        if (options.depth == BitDepth::U8) {
            u8.resize(count);
            for (size_t i = 0; i < count; ++i) u8[i] = static_cast<uint8_t>(quantise(img.data()[i]));
            pixels = u8.data();
            src_type = OIIO::TypeDesc::UINT8;
        } else {
            u16.resize(count);
            for (size_t i = 0; i < count; ++i) u16[i] = static_cast<uint16_t>(quantise(img.data()[i]));
            pixels = u16.data();
            src_type = OIIO::TypeDesc::UINT16;
        }
    }

    OIIO::ImageSpec spec(w, h, nc, type_for(options.depth));
    spec.attribute("oiio:ColorSpace", encode ? "sRGB" : "Linear");
    spec.attribute("Software", "texgraph");
    for (const auto& [k, v] : options.metadata) spec.attribute(k, v);
    if (format->name == "OpenEXR") spec.attribute("compression", "zip");

    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
        error = path + ": cannot create a writer: " + OIIO::geterror();
        return false;
    }
    const bool ok = out->open(target.string(), spec) && out->write_image(src_type, pixels) && out->close();
    if (!ok) {
        error = path + ": write failed: " + out->geterror();
        out.reset();
        std::error_code ec;
        fs::remove(target, ec);
        return false;
    }
    return true;
}

}  // namespace

WriteTransaction::~WriteTransaction() {
    std::error_code ec;
    for (const auto& [tmp, dest] : m_files) fs::remove(tmp, ec);
}

bool WriteTransaction::write(const Image& img, const std::string& path, const WriteOptions& options,
                             std::string& error) {
    const fs::path tmp = temporary_name(fs::path(path));
    if (!write_file(img, path, tmp, options, error)) return false;
    m_files.emplace_back(tmp.string(), path);
    return true;
}

bool WriteTransaction::write_text(const std::string& text, const std::string& path, std::string& error) {
    return write_with(
        path,
        [&](const std::string& tmp, std::string& err) {
            std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
            out << text;
            out.close();
            if (!out) {
                err = path + ": write failed";
                return false;
            }
            return true;
        },
        error);
}

bool WriteTransaction::write_with(const std::string& path,
                                  const std::function<bool(const std::string&, std::string&)>& writer,
                                  std::string& error) {
    const fs::path tmp = temporary_name(fs::path(path));
    if (!writer(tmp.string(), error)) {
        std::error_code ec;
        fs::remove(tmp, ec);
        return false;
    }
    m_files.emplace_back(tmp.string(), path);
    return true;
}

bool WriteTransaction::commit(std::string& error) {
    for (size_t i = 0; i < m_files.size(); ++i) {
        std::error_code ec;
        fs::rename(m_files[i].first, m_files[i].second, ec);
        if (ec) {
            error = m_files[i].second + ": cannot move the finished file into place: " + ec.message();
            m_files.erase(m_files.begin(), m_files.begin() + static_cast<long>(i));  // those are in place
            return false;
        }
    }
    m_files.clear();
    return true;
}

bool write_image(const Image& img, const std::string& path, const WriteOptions& options, std::string& error) {
    WriteTransaction t;
    return t.write(img, path, options, error) && t.commit(error);
}

std::optional<Image> read_image(const std::string& path, std::string& error, bool decode_srgb) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        error = path + ": cannot read image: " + OIIO::geterror();
        return std::nullopt;
    }
    const OIIO::ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth > 1) {
        error = path + ": not a 2D image";
        return std::nullopt;
    }
    Image img(spec.width, spec.height, spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, img.data())) {
        error = path + ": cannot read image: " + in->geterror();
        return std::nullopt;
    }
    const std::string cs = spec.get_string_attribute("oiio:ColorSpace");
    if (decode_srgb && (cs == "sRGB" || cs.empty()) && spec.format.basetype != OIIO::TypeDesc::FLOAT &&
        spec.format.basetype != OIIO::TypeDesc::HALF) {
        for (size_t i = 0; i < img.size(); ++i) img.data()[i] = srgb_decode(img.data()[i]);
    }
    return img;
}

}  // namespace texgraph
