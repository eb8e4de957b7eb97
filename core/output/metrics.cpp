#include "core/output/metrics.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace shade {
namespace {

void check_sizes(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height) {
        throw std::invalid_argument("images of different sizes: " + std::to_string(a.width) + "×" +
                                    std::to_string(a.height) + " and " + std::to_string(b.width) + "×" +
                                    std::to_string(b.height));
    }
}

double luma(const glm::vec4& p) { return 0.2126 * p.r + 0.7152 * p.g + 0.0722 * p.b; }

}  // namespace

double rmse(const Image& a, const Image& b) {
    check_sizes(a, b);
    double sum = 0.0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            const double d = double(a.pixels[i][c]) - double(b.pixels[i][c]);
            sum += d * d;
        }
    }
    return a.pixels.empty() ? 0.0 : std::sqrt(sum / (3.0 * double(a.pixels.size())));
}

double psnr(const Image& a, const Image& b) {
    const double e = rmse(a, b);
    return e > 0.0 ? 20.0 * std::log10(1.0 / e) : std::numeric_limits<double>::infinity();
}

double ssim(const Image& a, const Image& b) {
    check_sizes(a, b);
    constexpr int radius = 5;  // 11×11 window
    constexpr double sigma = 1.5, c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
    if (a.width < 2 * radius + 1 || a.height < 2 * radius + 1) {
        // Too small for a window: SSIM of the whole image as one window.
        double ma = 0, mb = 0, va = 0, vb = 0, cov = 0;
        const double n = double(a.pixels.size());
        for (std::size_t i = 0; i < a.pixels.size(); ++i) ma += luma(a.pixels[i]), mb += luma(b.pixels[i]);
        ma /= n, mb /= n;
        for (std::size_t i = 0; i < a.pixels.size(); ++i) {
            const double da = luma(a.pixels[i]) - ma, db = luma(b.pixels[i]) - mb;
            va += da * da, vb += db * db, cov += da * db;
        }
        va /= n, vb /= n, cov /= n;
        return ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
    }
    double weights[2 * radius + 1];
    double total = 0.0;
    for (int i = -radius; i <= radius; ++i) total += weights[i + radius] = std::exp(-(i * i) / (2 * sigma * sigma));
    for (double& w : weights) w /= total;
    std::vector<double> la(a.pixels.size()), lb(b.pixels.size());
    for (std::size_t i = 0; i < la.size(); ++i) la[i] = luma(a.pixels[i]), lb[i] = luma(b.pixels[i]);
    double sum = 0.0;
    std::size_t windows = 0;
    for (int y = radius; y < a.height - radius; ++y) {
        for (int x = radius; x < a.width - radius; ++x) {
            double ma = 0, mb = 0, saa = 0, sbb = 0, sab = 0;
            for (int dy = -radius; dy <= radius; ++dy) {
                for (int dx = -radius; dx <= radius; ++dx) {
                    const double w = weights[dx + radius] * weights[dy + radius];
                    const std::size_t i = std::size_t(y + dy) * std::size_t(a.width) + std::size_t(x + dx);
                    ma += w * la[i], mb += w * lb[i];
                    saa += w * la[i] * la[i], sbb += w * lb[i] * lb[i], sab += w * la[i] * lb[i];
                }
            }
            const double va = saa - ma * ma, vb = sbb - mb * mb, cov = sab - ma * mb;
            sum += ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
            ++windows;
        }
    }
    return sum / double(windows);
}

ImageError compare_images(const Image& test, const Image& reference, double threshold) {
    check_sizes(test, reference);
    ImageError e;
    double abs_sum = 0.0;
    std::size_t over = 0;
    for (std::size_t i = 0; i < test.pixels.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            const double d = std::abs(double(test.pixels[i][c]) - double(reference.pixels[i][c]));
            abs_sum += d;
            e.max_abs = std::max(e.max_abs, d);
            over += d > threshold;
        }
    }
    const double n = 3.0 * double(test.pixels.size());
    e.mean_abs = n > 0 ? abs_sum / n : 0.0;
    e.over_threshold = n > 0 ? double(over) / n : 0.0;
    e.rmse = rmse(test, reference);
    e.psnr = psnr(test, reference);
    e.ssim = ssim(test, reference);
    return e;
}

Image to_display(const Image& linear, const DisplayPipeline& pipeline) {
    Image out = linear;
    std::vector<float> rgb(linear.pixels.size() * 3);
    for (std::size_t i = 0; i < linear.pixels.size(); ++i) {
        const glm::vec4& p = linear.pixels[i];
        const float inv = p.a > 0.0f ? 1.0f / p.a : 0.0f;  // display images are straight colour
        for (int c = 0; c < 3; ++c) rgb[3 * i + std::size_t(c)] = p[c] * inv;
    }
    pipeline.apply(rgb.data(), linear.pixels.size());
    for (std::size_t i = 0; i < out.pixels.size(); ++i) {
        out.pixels[i] = glm::vec4(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], linear.pixels[i].a);
    }
    return out;
}

std::vector<float> signed_luma_difference(const Image& test, const Image& reference) {
    check_sizes(test, reference);
    std::vector<float> d(test.pixels.size());
    for (std::size_t i = 0; i < d.size(); ++i) d[i] = float(luma(test.pixels[i]) - luma(reference.pixels[i]));
    return d;
}

nlohmann::json error_json(const ImageError& e) {
    const bool identical = std::isinf(e.psnr);
    return {{"rmse", e.rmse},
            {"psnr_db", identical ? nlohmann::json(nullptr) : nlohmann::json(e.psnr)},
            {"max_abs", e.max_abs},
            {"mean_abs", e.mean_abs},
            {"over_1_255", e.over_threshold},
            {"ssim", e.ssim},
            {"identical", identical}};
}

}  // namespace shade
