#include "core/render/resolve.h"

#include "core/render/raster.h"

namespace shade {

void resolve_one_sample(const std::int32_t* owner, const float* r, const float* g, const float* b,
                        const TileBounds& tile, const glm::vec4& background, Image& image) {
    const int width = tile.x1 - tile.x0 + 1;
    std::size_t k = 0;
    for (int y = tile.y0; y <= tile.y1; ++y) {
        const std::int32_t* row = owner + std::size_t((y - tile.y0) * tile_size);
        glm::vec4* out = &image.at(tile.x0, y);
        for (int dx = 0; dx < width; ++dx) {
            if (row[dx] < 0) {
                out[dx] = background;
            } else {
                out[dx] = glm::vec4(r[k], g[k], b[k], 1.0f);
                ++k;
            }
        }
    }
}

void resolve_samples(const std::int32_t* pixel_of, const float* r, const float* g, const float* b, std::size_t count,
                     int samples, const TileBounds& tile, const glm::vec4& background, ResolveBuffers& buffers,
                     Image& image) {
    buffers.sum.assign(std::size_t(tile_size * tile_size), glm::vec3(0.0f));
    buffers.covered.assign(std::size_t(tile_size * tile_size), 0);
    for (std::size_t k = 0; k < count; ++k) {
        buffers.sum[pixel_of[k]] += glm::vec3(r[k], g[k], b[k]);
        ++buffers.covered[pixel_of[k]];
    }
    const float inv_samples = 1.0f / float(samples);
    for (int y = tile.y0; y <= tile.y1; ++y) {
        for (int x = tile.x0; x <= tile.x1; ++x) {
            const auto p = std::size_t((y - tile.y0) * tile_size + (x - tile.x0));
            if (buffers.covered[p] == 0) {
                image.at(x, y) = background;
                continue;
            }
            const float uncovered = float(samples - buffers.covered[p]);
            const glm::vec3 rgb = (buffers.sum[p] + uncovered * glm::vec3(background)) * inv_samples;
            image.at(x, y) = glm::vec4(rgb, (float(buffers.covered[p]) + uncovered * background.a) * inv_samples);
        }
    }
}

}  // namespace shade
