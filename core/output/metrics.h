// Image error metrics, for comparing a render with a reference: RMSE, PSNR, max
// and mean absolute error, the fraction of values over a threshold, and SSIM.
// All on RGB (alpha is left out), in whatever space the images are given —
// linear light, or display codes in [0, 1] (see to_display).
#pragma once

#include <nlohmann/json.hpp>

#include "core/output/colour.h"
#include "core/output/image.h"

namespace shade {

struct ImageError {
    double rmse = 0.0;
    double psnr = 0.0;  ///< dB against a peak of 1; +inf for identical images
    double max_abs = 0.0;
    double mean_abs = 0.0;
    double over_threshold = 0.0;  ///< fraction of RGB values whose error exceeds the threshold
    double ssim = 1.0;            ///< mean SSIM of the luma (Rec.709 weights), see compare_images
};

/// Compares `test` with `reference` (same size; throws std::invalid_argument if not).
/// SSIM: Wang et al. 2004 on luma with an 11×11 Gaussian window (σ 1.5), K1 0.01,
/// K2 0.03 and a dynamic range of 1, averaged over every window that fits.
ImageError compare_images(const Image& test, const Image& reference, double threshold = 1.0 / 255.0);

/// The errors as a JSON record: rmse, psnr_db, max_abs, mean_abs, over_1_255, ssim and
/// identical. JSON has no infinity, so the PSNR of identical images is null and
/// "identical" is true (never a number written as a string).
nlohmann::json error_json(const ImageError& e);

double rmse(const Image& a, const Image& b);
double psnr(const Image& a, const Image& b);  ///< 20·log10(1 / RMSE)
double ssim(const Image& a, const Image& b);

/// The image as display codes in [0, 1] through the pipeline (for errors as seen).
Image to_display(const Image& linear, const DisplayPipeline& pipeline);

/// test − reference of the luma, per pixel.
std::vector<float> signed_luma_difference(const Image& test, const Image& reference);

}  // namespace shade
