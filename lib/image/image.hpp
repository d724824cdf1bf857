#pragma once
// Image: linear float pixels, interleaved channels, row 0 at the top.

#include <algorithm>
#include <cstddef>
#include <memory>

namespace texgraph {

/// A read-only view of interleaved float pixels (an Image, or one level of a pyramid).
struct ImageView {
    const float* data = nullptr;
    int width = 0, height = 0, channels = 0;
    size_t size() const { return static_cast<size_t>(width) * height * channels; }
};

class Image {
public:
    Image() = default;
    /// A zero-filled image.
    Image(int width, int height, int channels) : Image(uninitialized(width, height, channels)) {
        std::fill_n(m_data.get(), m_size, 0.0f);
    }
    /// An image whose pixels are not initialised: for writers that fill every pixel (the
    /// bake), so that memory is first touched by the threads that fill it.
    static Image uninitialized(int width, int height, int channels) {
        Image img;
        img.m_width = width;
        img.m_height = height;
        img.m_channels = channels;
        img.m_size = static_cast<size_t>(width) * height * channels;
        img.m_data.reset(new float[img.m_size]);
        return img;
    }

    Image(const Image& o) : Image(uninitialized(o.m_width, o.m_height, o.m_channels)) {
        std::copy_n(o.m_data.get(), m_size, m_data.get());
    }
    Image& operator=(const Image& o) {
        if (this != &o) *this = Image(o);
        return *this;
    }
    Image(Image&&) noexcept = default;
    Image& operator=(Image&&) noexcept = default;

    int width() const { return m_width; }
    int height() const { return m_height; }
    int channels() const { return m_channels; }
    bool empty() const { return m_size == 0; }

    float* data() { return m_data.get(); }
    const float* data() const { return m_data.get(); }
    size_t size() const { return m_size; }

    ImageView view() const { return {m_data.get(), m_width, m_height, m_channels}; }

    float* pixel(int x, int y) { return m_data.get() + (static_cast<size_t>(y) * m_width + x) * m_channels; }
    const float* pixel(int x, int y) const {
        return m_data.get() + (static_cast<size_t>(y) * m_width + x) * m_channels;
    }

    /// Bytes a width x height x channels float image needs.
    static size_t bytes_for(size_t width, size_t height, size_t channels) {
        return width * height * channels * sizeof(float);
    }

private:
    int m_width = 0;
    int m_height = 0;
    int m_channels = 0;
    size_t m_size = 0;
    std::unique_ptr<float[]> m_data;
};

}  // namespace texgraph
