#include "core/output/chart.h"

#include <algorithm>
#include <cmath>

namespace shade {

Image make_gamma_chart(int width, int height, int steps) {
    Image image(width, height, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
    const int band = std::max(1, height / 4);
    for (int y = 0; y < height; ++y) {
        const int row = std::min(3, y / band);
        for (int x = 0; x < width; ++x) {
            const double t = width > 1 ? double(x) / double(width - 1) : 0.0;
            const double stepped =
                steps > 1 ? std::min(std::floor(t * steps), double(steps - 1)) / double(steps - 1) : t;
            double intensity = 0.0;
            switch (row) {
                case 0:
                    intensity = std::pow(t, 2.2);
                    break;  // even steps in code value
                case 1:
                    intensity = std::pow(stepped, 2.2);
                    break;
                case 2:
                    intensity = stepped;
                    break;  // even steps in intensity
                default:
                    intensity = t;
                    break;
            }
            image.at(x, y) = glm::vec4(glm::vec3(float(intensity)), 1.0f);
        }
    }
    return image;
}

}  // namespace shade
