#pragma once
// Volume: linear float voxels, interleaved channels, x fastest, then y, then z.

#include <cstddef>
#include <vector>

namespace texgraph {

class Volume {
public:
    Volume() = default;
    Volume(int width, int height, int depth, int channels)
        : m_width(width),
          m_height(height),
          m_depth(depth),
          m_channels(channels),
          m_data(static_cast<size_t>(width) * height * depth * channels, 0.0f) {}

    int width() const { return m_width; }
    int height() const { return m_height; }
    int depth() const { return m_depth; }
    int channels() const { return m_channels; }
    float* data() { return m_data.data(); }
    const float* data() const { return m_data.data(); }
    size_t size() const { return m_data.size(); }

    float* voxel(int x, int y, int z) { return m_data.data() + index(x, y, z); }
    const float* voxel(int x, int y, int z) const { return m_data.data() + index(x, y, z); }

private:
    size_t index(int x, int y, int z) const {
        return ((static_cast<size_t>(z) * m_height + y) * m_width + x) * m_channels;
    }
    int m_width = 0;
    int m_height = 0;
    int m_depth = 0;
    int m_channels = 0;
    std::vector<float> m_data;
};

}  // namespace texgraph
