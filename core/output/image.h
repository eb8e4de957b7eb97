// A linear float RGBA image: the framebuffer and what image_io writes.
#pragma once

#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

#include "core/util/uninitialized.h"

namespace shade {

struct Image {
    int width = 0, height = 0;
    UninitializedVector<glm::vec4> pixels;  ///< row-major, row 0 at the top

    Image() = default;
    Image(int w, int h, glm::vec4 fill = glm::vec4(0.0f))
        : width(w), height(h), pixels(std::size_t(w) * std::size_t(h), fill) {}
    /// Pixels left unwritten, for a caller that writes every one (the renderer's tiles).
    struct Unwritten {};
    Image(int w, int h, Unwritten) : width(w), height(h), pixels(std::size_t(w) * std::size_t(h)) {}

    glm::vec4& at(int x, int y) { return pixels[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
    const glm::vec4& at(int x, int y) const { return pixels[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
};

}  // namespace shade
