#include "core/lighting/environment.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <thread>

#include "core/lighting/brdf.h"
#include "core/util/parallel.h"

namespace shade {
namespace {

constexpr double pi = std::numbers::pi;

/// The irradiance convolution per function (A_0 = π, A_1 = 2π/3, A_2 = π/4), over π.
constexpr double sh_band_over_pi[9] = {1.0, 2.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0, 0.25, 0.25, 0.25, 0.25, 0.25};

/// The 9 real SH basis functions at a unit direction (band 0, 1, 2).
template <typename T>
std::array<T, 9> sh_basis(const glm::vec<3, T>& d) {
    return {T(sh_c0),
            T(sh_c1) * d.y,
            T(sh_c1) * d.z,
            T(sh_c1) * d.x,
            T(sh_c2) * d.x * d.y,
            T(sh_c2) * d.y * d.z,
            T(sh_c3) * (T(3) * d.z * d.z - T(1)),
            T(sh_c2) * d.x * d.z,
            T(sh_c4) * (d.x * d.x - d.y * d.y)};
}

/// Van der Corput / Hammersley point i of n.
glm::dvec2 hammersley(std::uint32_t i, std::uint32_t n) {
    std::uint32_t bits = i;
    bits = (bits << 16u) | (bits >> 16u);
    bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
    bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
    bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
    bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
    return {double(i) / double(n), double(bits) * 2.3283064365386963e-10};
}

/// A GGX half vector about +z for α = roughness², from a uniform point.
glm::dvec3 ggx_half_vector(const glm::dvec2& xi, double alpha) {
    const double phi = 2.0 * pi * xi.x;
    const double cos_theta = std::sqrt((1.0 - xi.y) / (1.0 + (alpha * alpha - 1.0) * xi.y));
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
    return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

/// A frame whose z is n.
void basis(const glm::dvec3& n, glm::dvec3& t, glm::dvec3& b) {
    const glm::dvec3 up = std::abs(n.z) < 0.999 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
    t = glm::normalize(glm::cross(up, n));
    b = glm::cross(n, t);
}

/// A texel's patch is θ in [θ0, θ1] (from +y) by φ in [φ0, φ1] (from −z toward +x), with
/// d = (sin θ sin φ, cos θ, −sin θ cos φ). The basis integrated over it, ∫∫ Y sin θ dθ dφ,
/// separates into integrals in θ (per row) and in φ (per column) of powers of sines and
/// cosines, each in closed form. These are the row's θ integrals:
/// [sin, cos·sin, sin², sin²·cos, sin³, cos²·sin].
std::array<double, 9> sh_row_integrals(int y, int /*width*/, int height) {
    const double t0 = pi * double(y) / double(height), t1 = pi * double(y + 1) / double(height);
    const double c0 = std::cos(t0), c1 = std::cos(t1), s0 = std::sin(t0), s1 = std::sin(t1);
    return {c0 - c1,
            (s1 * s1 - s0 * s0) / 2.0,
            (t1 - t0) / 2.0 - (std::sin(2.0 * t1) - std::sin(2.0 * t0)) / 4.0,
            (s1 * s1 * s1 - s0 * s0 * s0) / 3.0,
            (c0 - c1) - (c0 * c0 * c0 - c1 * c1 * c1) / 3.0,
            (c0 * c0 * c0 - c1 * c1 * c1) / 3.0,
            0.0,
            0.0,
            0.0};
}

/// A column's φ integrals: [dφ, cos, sin, sin·cos, cos², sin²] over [φ0, φ1].
std::array<double, 6> sh_column_integrals(int x, int width) {
    const double p0 = (double(x) / width - 0.5) * 2.0 * pi, p1 = (double(x + 1) / width - 0.5) * 2.0 * pi;
    const double dphi = p1 - p0, sin2 = (std::sin(2.0 * p1) - std::sin(2.0 * p0)) / 4.0;
    return {dphi,
            std::sin(p1) - std::sin(p0),
            std::cos(p0) - std::cos(p1),
            (std::sin(p1) * std::sin(p1) - std::sin(p0) * std::sin(p0)) / 2.0,
            dphi / 2.0 + sin2,
            dphi / 2.0 - sin2};
}

/// The 9 basis functions (sh_basis's order) integrated over one texel, from its row's θ
/// integrals and its column's φ integrals.
std::array<double, 9> sh_texel_integral(const std::array<double, 9>& row, const std::array<double, 6>& column) {
    const double dphi = column[0], i_cos = column[1], i_sin = column[2], i_sin_cos = column[3], i_cos2 = column[4],
                 i_sin2 = column[5];
    const double sin1 = row[0], cos_sin = row[1], sin2 = row[2], sin2_cos = row[3], sin3 = row[4], cos2_sin = row[5];
    return {sh_c0 * sin1 * dphi,
            sh_c1 * cos_sin * dphi,                       // y = cos θ
            sh_c1 * -sin2 * i_cos,                        // z = −sin θ cos φ
            sh_c1 * sin2 * i_sin,                         // x = sin θ sin φ
            sh_c2 * sin2_cos * i_sin,                     // x·y
            sh_c2 * -sin2_cos * i_cos,                    // y·z
            sh_c3 * (3.0 * sin3 * i_cos2 - sin1 * dphi),  // 3z² − 1
            sh_c2 * -sin3 * i_sin_cos,                    // x·z
            sh_c4 * (sin3 * i_sin2 - cos2_sin * dphi)};   // x² − y²
}

/// Bilinear, wrapping in u and clamped in v.
glm::vec3 bilinear(const EquirectImage& image, const glm::dvec2& uv) {
    const double fx = uv.x * image.width - 0.5, fy = uv.y * image.height - 0.5;
    const double x0 = std::floor(fx), y0 = std::floor(fy);
    const float tx = float(fx - x0), ty = float(fy - y0);
    auto texel = [&](double x, double y) {
        int ix = int(x) % image.width;
        if (ix < 0) ix += image.width;
        const int iy = std::clamp(int(y), 0, image.height - 1);
        return image.at(ix, iy);
    };
    const glm::vec3 top = glm::mix(texel(x0, y0), texel(x0 + 1, y0), tx);
    const glm::vec3 bottom = glm::mix(texel(x0, y0 + 1), texel(x0 + 1, y0 + 1), tx);
    return glm::mix(top, bottom, ty);
}

}  // namespace

EquirectImage half_size(const EquirectImage& in) {
    EquirectImage out;
    out.width = std::max(1, in.width / 2);
    out.height = std::max(1, in.height / 2);
    out.texels.resize(std::size_t(out.width) * std::size_t(out.height));
    for (int y = 0; y < out.height; ++y) {
        for (int x = 0; x < out.width; ++x) {
            glm::vec3 sum(0.0f);
            int n = 0;
            for (int dy = 0; dy < 2; ++dy) {
                for (int dx = 0; dx < 2; ++dx) {
                    const int sx = std::min(2 * x + dx, in.width - 1), sy = std::min(2 * y + dy, in.height - 1);
                    sum += in.at(sx, sy);
                    ++n;
                }
            }
            out.texels[std::size_t(y) * std::size_t(out.width) + std::size_t(x)] = sum / float(n);
        }
    }
    return out;
}

glm::dvec2 direction_to_uv(const glm::dvec3& d) {
    const double u = 0.5 + std::atan2(d.x, -d.z) / (2.0 * pi);
    const double v = std::acos(std::clamp(d.y, -1.0, 1.0)) / pi;
    return {u, v};
}

glm::dvec3 uv_to_direction(double u, double v) {
    const double phi = (u - 0.5) * 2.0 * pi, theta = v * pi;
    return {std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi)};
}

glm::dvec2 integrate_dfg(double n_dot_v, double roughness, int samples) {
    const glm::dvec3 v(std::sqrt(std::max(0.0, 1.0 - n_dot_v * n_dot_v)), 0.0, n_dot_v);
    const double alpha = roughness * roughness;
    double a = 0.0, b = 0.0;
    for (int i = 0; i < samples; ++i) {
        const glm::dvec3 h = ggx_half_vector(hammersley(std::uint32_t(i), std::uint32_t(samples)), alpha);
        const glm::dvec3 l = 2.0 * glm::dot(v, h) * h - v;
        const double n_dot_l = l.z, n_dot_h = std::max(h.z, 0.0), v_dot_h = std::max(glm::dot(v, h), 0.0);
        if (n_dot_l <= 0.0) continue;
        // The sample's weight: V · 4 · n·l · v·h / n·h (the lobe over its pdf D·n·h/(4 v·h)).
        const double g = smith_visibility(n_dot_l, n_dot_v, alpha) * 4.0 * n_dot_l * v_dot_h / n_dot_h;
        const double fc = std::pow(1.0 - v_dot_h, 5.0);
        a += (1.0 - fc) * g;
        b += fc * g;
    }
    return {a / samples, b / samples};
}

Environment::Environment(const EquirectImage& radiance, const EnvironmentOptions& options) {
    cos_rotation_ = float(std::cos(double(options.rotation_deg) * pi / 180.0));
    sin_rotation_ = float(std::sin(double(options.rotation_deg) * pi / 180.0));
    EquirectImage source = radiance;
    for (glm::vec3& t : source.texels) t *= options.intensity;

    // SH9 of the radiance, each texel's radiance times the basis integrated exactly over
    // the texel's patch of the sphere: a uniform image projects on band 0 alone, and
    // E(n)/π returns its radiance to rounding, whatever the image's size.
    std::array<glm::dvec3, 9> sh{};
    std::vector<std::array<double, 6>> columns(std::size_t(source.width));
    for (int x = 0; x < source.width; ++x) columns[std::size_t(x)] = sh_column_integrals(x, source.width);
    for (int y = 0; y < source.height; ++y) {
        const std::array<double, 9> row = sh_row_integrals(y, source.width, source.height);
        for (int x = 0; x < source.width; ++x) {
            const std::array<double, 9> w = sh_texel_integral(row, columns[std::size_t(x)]);
            const glm::dvec3 l(source.at(x, y));
            for (int k = 0; k < 9; ++k) sh[std::size_t(k)] += l * w[std::size_t(k)];
        }
    }
    // Kept convolved: E(n)/π is then Σ sh_k · Y_k(n).
    for (int k = 0; k < 9; ++k) sh_[std::size_t(k)] = glm::vec3(sh[std::size_t(k)] * sh_band_over_pi[k]);

    mips_.push_back(std::move(source));
    while (mips_.back().width > 8) mips_.push_back(half_size(mips_.back()));

    // Prefiltered radiance: level 0 is the source (a mirror); level k the GGX lobe of
    // roughness k/5 about each texel's direction (n = v = r), importance-sampled and read
    // from the mip whose texels match each sample's solid angle (Křivánek and Colbert).
    prefiltered_.push_back({});  // level 0 is mips_[0] itself: not copied
    const int samples = std::max(1, options.specular_samples);
    const double source_texel = 4.0 * pi / (double(mips_[0].width) * double(mips_[0].height));
    for (int level = 1; level < prefiltered_levels; ++level) {
        const double roughness = double(level) / double(prefiltered_levels - 1), alpha = roughness * roughness;
        EquirectImage out;
        out.width = std::max(16, options.specular_size >> (level - 1));
        out.height = out.width / 2;
        out.texels.resize(std::size_t(out.width) * std::size_t(out.height));
        // The samples are the same about every texel's direction: each one's direction in
        // the lobe's frame (n = v, so l = 2(n·h)h − n), weight n·l and mip level, made once.
        struct LobeSample {
            glm::dvec3 l;
            double weight;
            int lo, hi;
            float t;
        };
        std::vector<LobeSample> lobe;
        for (int i = 0; i < samples; ++i) {
            const glm::dvec3 h = ggx_half_vector(hammersley(std::uint32_t(i), std::uint32_t(samples)), alpha);
            const glm::dvec3 l = 2.0 * h.z * h - glm::dvec3(0, 0, 1);
            if (l.z <= 0.0) continue;
            const double pdf = ggx_distribution(std::max(h.z, 1e-6), alpha) / 4.0;  // n = v: D·n·h/(4 v·h) = D/4
            const double sample_angle = 1.0 / (double(samples) * pdf + 1e-9);
            const double lod =
                std::clamp(0.5 * std::log2(sample_angle / source_texel) + 1.0, 0.0, double(mips_.size() - 1));
            const int lo = int(lod);
            lobe.push_back({l, l.z, lo, std::min(lo + 1, int(mips_.size()) - 1), float(lod - lo)});
        }
        parallel_for(std::size_t(out.height), int(std::max(1u, std::thread::hardware_concurrency())),
                     [&](std::size_t row) {
                         const int y = int(row);
                         for (int x = 0; x < out.width; ++x) {
                             const glm::dvec3 n = uv_to_direction((x + 0.5) / out.width, (y + 0.5) / out.height);
                             glm::dvec3 t, b;
                             basis(n, t, b);
                             glm::dvec3 sum(0.0);
                             double weight = 0.0;
                             for (const LobeSample& ls : lobe) {
                                 const glm::dvec2 uv = direction_to_uv(ls.l.x * t + ls.l.y * b + ls.l.z * n);
                                 const glm::vec3 c = glm::mix(bilinear(mips_[std::size_t(ls.lo)], uv),
                                                              bilinear(mips_[std::size_t(ls.hi)], uv), ls.t);
                                 sum += glm::dvec3(c) * ls.weight;
                                 weight += ls.weight;
                             }
                             out.texels[std::size_t(y) * std::size_t(out.width) + std::size_t(x)] =
                                 glm::vec3(weight > 0.0 ? sum / weight : sum);
                         }
                     });
        prefiltered_.push_back(std::move(out));
    }

    // The DFG table depends on the BRDF alone: made once per process.
    static const std::vector<glm::vec2> table = [] {
        std::vector<glm::vec2> t(std::size_t(dfg_size) * std::size_t(dfg_size));
        for (int r = 0; r < dfg_size; ++r) {
            for (int c = 0; c < dfg_size; ++c) {
                const double n_dot_v = (c + 0.5) / dfg_size, roughness = double(r) / double(dfg_size - 1);
                t[std::size_t(r) * dfg_size + std::size_t(c)] = glm::vec2(integrate_dfg(n_dot_v, roughness, 512));
            }
        }
        return t;
    }();
    dfg_ = table;
}

glm::vec3 Environment::local(const glm::vec3& d) const {
    // The environment turned by +rotation about y: a world direction looks up the image
    // turned back by it.
    return {cos_rotation_ * d.x - sin_rotation_ * d.z, d.y, sin_rotation_ * d.x + cos_rotation_ * d.z};
}

glm::vec2 Environment::uv_of(const glm::vec3& d) const {
    const glm::vec3 l = local(d);
    const float len = glm::length(l);
    if (!(len > 0.0f)) return glm::vec2(0.5f);
    // direction_to_uv in float: a lookup's precision is its texels', far coarser.
    return {0.5f + std::atan2(l.x, -l.z) * float(0.5 / pi),
            std::acos(std::clamp(l.y / len, -1.0f, 1.0f)) * float(1.0 / pi)};
}

glm::vec3 Environment::irradiance_over_pi(const glm::vec3& n) const {
    const glm::vec3 d = local(n);
    const float len = glm::length(d);
    if (!(len > 0.0f)) return sh_[0] * float(sh_c0);  // no normal: the average radiance
    const std::array<float, 9> y = sh_basis(d / len);
    glm::vec3 e(0.0f);
    for (int k = 0; k < 9; ++k) e += sh_[std::size_t(k)] * y[std::size_t(k)];
    return glm::max(e, glm::vec3(0.0f));
}

glm::vec3 Environment::radiance(const glm::vec3& d) const { return bilinear(mips_[0], glm::dvec2(uv_of(d))); }

glm::vec3 Environment::prefiltered(const glm::vec3& d, float roughness) const {
    const float level = std::clamp(roughness, 0.0f, 1.0f) * float(prefiltered_levels - 1);
    const int lo = int(level);
    const int hi = std::min(lo + 1, prefiltered_levels - 1);
    const glm::dvec2 uv(uv_of(d));
    const auto level_image = [&](int k) -> const EquirectImage& {
        return k == 0 ? mips_[0] : prefiltered_[std::size_t(k)];
    };
    const glm::vec3 a = bilinear(level_image(lo), uv);
    return lo == hi ? a : glm::mix(a, bilinear(level_image(hi), uv), level - float(lo));
}

glm::vec2 Environment::dfg(float n_dot_v, float roughness) const {
    const float x = std::clamp(n_dot_v * dfg_size - 0.5f, 0.0f, float(dfg_size - 1));
    const float y = std::clamp(roughness, 0.0f, 1.0f) * float(dfg_size - 1);
    const int x0 = int(x), y0 = int(y);
    const int x1 = std::min(x0 + 1, dfg_size - 1), y1 = std::min(y0 + 1, dfg_size - 1);
    const float tx = x - float(x0), ty = y - float(y0);
    auto at = [&](int c, int r) { return dfg_[std::size_t(r) * dfg_size + std::size_t(c)]; };
    return glm::mix(glm::mix(at(x0, y0), at(x1, y0), tx), glm::mix(at(x0, y1), at(x1, y1), tx), ty);
}

}  // namespace shade
