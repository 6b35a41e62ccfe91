// Image: premultiplied, linear RGBA in float (SPEC section 4), row 0 at the top.
#pragma once

#include <cstddef>
#include <vector>

namespace tetscan {

struct Image {
    int width = 0, height = 0;
    std::vector<float> rgba; // 4 floats per pixel, row-major from the top-left

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgba(size_t(w) * size_t(h) * 4, 0.0f) {}
    float *pixel(int i, int j) { return &rgba[(size_t(j) * size_t(width) + size_t(i)) * 4]; }
    const float *pixel(int i, int j) const { return &rgba[(size_t(j) * size_t(width) + size_t(i)) * 4]; }
};

} // namespace tetscan
