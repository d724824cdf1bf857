#pragma once
// What the pyramid tests (mip_test.cpp, mip_stream_test.cpp) share: every filter and border
// rule, and random images to filter.

#include <random>

#include "image/image.hpp"
#include "mip/mip_pyramid.hpp"

namespace texgraph::mip_test {

constexpr MipFilter kFilters[] = {MipFilter::Box, MipFilter::Triangle, MipFilter::Kaiser,
                                  MipFilter::Lanczos3};
constexpr WrapMode kWraps[] = {WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror};

/// A w x h image of nc channels of uniform [0, 1) values from `seed`.
inline Image random_image(int w, int h, int nc, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Image img(w, h, nc);
    for (size_t i = 0; i < img.size(); ++i) img.data()[i] = u(rng);
    return img;
}

}  // namespace texgraph::mip_test
