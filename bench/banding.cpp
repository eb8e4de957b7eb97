// 8-bit quantisation of a dark linear ramp, measured: the error in codes
// against the unquantised code, and the bands a viewer sees, for pure gamma 2.2
// and the sRGB curve, with and without dithering. Prints a Markdown table.
// Run: build/bin/shade_banding [max_intensity (default 0.05)]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/output/colour.h"

namespace {

using namespace shade;

struct Result {
    double mean_error = 0, max_error = 0;
    double seen_error = 0;  ///< mean |column mean − unquantised|: what the eye, averaging, sees
    int bands = 0, codes = 0;
};

Result measure(const std::string& transform, bool dither, double max_intensity, int width, int height) {
    DisplaySettings settings;
    settings.transform.parse(transform);
    const DisplayPipeline pipeline(settings);
    // One grey channel per pixel is enough: the transform is per channel.
    std::vector<float> rgb(std::size_t(width) * 3);
    for (int x = 0; x < width; ++x) {
        const float intensity = float(max_intensity * x / (width - 1));
        rgb[3 * std::size_t(x)] = rgb[3 * std::size_t(x) + 1] = rgb[3 * std::size_t(x) + 2] = intensity;
    }
    std::vector<float> ideal = rgb;
    pipeline.apply(ideal.data(), std::size_t(width));
    std::vector<float> codes(std::size_t(width) * std::size_t(height));
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) codes[std::size_t(y * width + x)] = ideal[3 * std::size_t(x)];
    }
    const std::vector<std::uint16_t> q = quantise(codes, width, 1, 8, dither);
    Result r;
    std::vector<double> column_mean(std::size_t(width), 0.0);
    std::vector<bool> used(256, false);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            const double want = double(ideal[3 * std::size_t(x)]) * 255.0;
            const std::uint16_t got = q[std::size_t(y * width + x)];
            const double e = std::abs(double(got) - want);
            r.mean_error += e;
            r.max_error = std::max(r.max_error, e);
            column_mean[std::size_t(x)] += got;
            used[got] = true;
        }
    }
    r.mean_error /= double(width) * height;
    // A band edge: between neighbouring columns, the mean code over all rows (what
    // the eye integrates) steps by half a code more than the unquantised ramp does.
    r.bands = 1;
    for (int x = 0; x + 1 < width; ++x) {
        const double step = (column_mean[std::size_t(x + 1)] - column_mean[std::size_t(x)]) / height;
        const double ideal_step = (double(ideal[3 * std::size_t(x + 1)]) - double(ideal[3 * std::size_t(x)])) * 255.0;
        if (std::abs(step - ideal_step) >= 0.5) ++r.bands;
    }
    for (bool u : used) r.codes += u;
    for (int x = 0; x < width; ++x) {
        r.seen_error += std::abs(column_mean[std::size_t(x)] / height - double(ideal[3 * std::size_t(x)]) * 255.0);
    }
    r.seen_error /= width;
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    const double max_intensity = argc > 1 ? std::atof(argv[1]) : 0.05;
    const int width = 1024, height = 64;
    std::printf("Dark ramp: linear intensity 0 to %g over %d columns, %d rows, quantised to 8 bits.\n\n", max_intensity,
                width, height);
    std::printf(
        "| transform | dither | mean error (codes) | max error (codes) | error of the %d-row mean (codes) | codes used "
        "| visible bands |\n",
        height);
    std::printf("|---|---|---:|---:|---:|---:|---:|\n");
    for (const char* transform : {"gamma:2.2", "srgb"}) {
        for (bool dither : {false, true}) {
            const Result r = measure(transform, dither, max_intensity, width, height);
            std::printf("| %s | %s | %.3f | %.3f | %.3f | %d | %d |\n", transform, dither ? "on" : "off", r.mean_error,
                        r.max_error, r.seen_error, r.codes, r.bands);
        }
    }
    std::printf(
        "\nError: |quantised code − unquantised code|. Bands: 1 + the band edges, where between neighbouring\n"
        "columns the mean code over all rows steps by half a code more than the unquantised ramp does.\n");
    return 0;
}
