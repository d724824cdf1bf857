#pragma once
// Image: linear float pixels, interleaved channels, row 0 at the top.

#include <cstddef>
#include <vector>

namespace texgraph {

class Image {
public:
    Image() = default;
    Image(int width, int height, int channels)
        : m_width(width), m_height(height), m_channels(channels),
          m_data(static_cast<size_t>(width) * height * channels, 0.0f) {}

    int width() const { return m_width; }
    int height() const { return m_height; }
    int channels() const { return m_channels; }
    bool empty() const { return m_data.empty(); }

    float* data() { return m_data.data(); }
    const float* data() const { return m_data.data(); }
    size_t size() const { return m_data.size(); }

    float* pixel(int x, int y) { return m_data.data() + (static_cast<size_t>(y) * m_width + x) * m_channels; }
    const float* pixel(int x, int y) const {
        return m_data.data() + (static_cast<size_t>(y) * m_width + x) * m_channels;
    }

    /// Bytes a width x height x channels float image needs.
    static size_t bytes_for(size_t width, size_t height, size_t channels) {
        return width * height * channels * sizeof(float);
    }

private:
    int m_width = 0;
    int m_height = 0;
    int m_channels = 0;
    std::vector<float> m_data;
};

}  // namespace texgraph
