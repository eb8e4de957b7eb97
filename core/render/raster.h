// The rasteriser, in three phases with a stated boundary (as llvmpipe splits it):
//   setup    — clip in homogeneous space, snap to 1/256-pixel fixed point, cull;
//   binning  — drop each triangle into the 64×64 tiles its bounds touch;
//   coverage — per tile, exact integer edge functions with the top-left fill rule.
// It knows nothing of lighting: callers interpolate their own varyings with the
// perspective-correct weights it returns.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

namespace shade {

inline constexpr int subpixel_bits = 8;
inline constexpr std::int64_t subpixel_one = std::int64_t(1) << subpixel_bits;
inline constexpr int tile_size = 64;

/// A clip-space vertex with the index of its attributes in the caller's array.
struct ClipVertex {
    glm::dvec4 clip;           ///< in double: depth and the near plane keep their precision at near/far ratios of 1e-7
    std::uint32_t attributes;  ///< caller's varyings index
};

/// Planes the clipper tests, each as a·clip ≥ 0.
struct ClipPlanes {
    std::array<glm::dvec4, 6> planes;
    int count = 0;
    /// make_clip_planes' set: near, far and the guard band x ≤ ±guard_x·w, y ≤ ±guard_y·w,
    /// which outcode tests with one subtraction each.
    bool standard = false;
    double guard_x = 0.0, guard_y = 0.0;
};

/// Near and far planes, and a guard band on x and y wide enough that snapped
/// coordinates fit comfortably in the 64-bit edge functions.
ClipPlanes make_clip_planes(int width, int height);

/// Sutherland–Hodgman clipping of one triangle. New vertices are made by
/// `make_vertex(a, b, t)` = a + t·(b − a) in clip space, which returns the new
/// ClipVertex (the caller creates the interpolated attributes). Returns the
/// polygon (0, or 3 to 9 vertices).
template <typename MakeVertex>
std::vector<ClipVertex> clip_triangle(const std::array<ClipVertex, 3>& tri, const ClipPlanes& planes,
                                      MakeVertex&& make_vertex) {
    std::vector<ClipVertex> poly(tri.begin(), tri.end());
    std::vector<ClipVertex> next;
    for (int p = 0; p < planes.count && !poly.empty(); ++p) {
        const glm::dvec4& plane = planes.planes[std::size_t(p)];
        next.clear();
        for (std::size_t i = 0; i < poly.size(); ++i) {
            const ClipVertex& a = poly[i];
            const ClipVertex& b = poly[(i + 1) % poly.size()];
            const double da = glm::dot(plane, a.clip);
            const double db = glm::dot(plane, b.clip);
            if (da >= 0.0) next.push_back(a);
            if ((da >= 0.0) != (db >= 0.0)) {
                const double t = da / (da - db);
                next.push_back(make_vertex(a, b, t));
            }
        }
        poly.swap(next);
    }
    if (poly.size() < 3) poly.clear();
    return poly;
}

/// A vertex projected to the screen once, in the vertex stage: every triangle that
/// shares it reads it instead of projecting it again. Meaningful only for a vertex
/// inside every clip plane (outcode 0).
/// Trivial (no initialisers): the frame's array of them is allocated unwritten.
struct ScreenVertex {
    double fx, fy;      ///< in pixels, y down, unsnapped: interpolation weights come from these
    double z;           ///< window depth in [0, 1], in double (see ClipVertex)
    double inv_w;       ///< 1/w_clip, for perspective correction
    std::int32_t x, y;  ///< snapped, fixed point with subpixel_bits fraction (|x| ≤ 2^25)
};

/// Snapped coordinates stay within ±2^17 pixels, so edge products stay below 2^51:
/// exact in int64 and in the doubles the weights are computed in.
inline constexpr double max_pixel_coordinate = 131072.0;

/// std::llround (half away from zero) without the libm call: exact here, since
/// |x| ≤ 2^25 leaves x ± 0.5 exactly representable, and truncation then rounds.
inline std::int64_t round_to_int(double x) { return static_cast<std::int64_t>(x + std::copysign(0.5, x)); }

inline constexpr std::uint8_t outcode_unprojectable = 0x80;

/// The planes a clip-space position is outside of, a bit each (NaN counts as outside
/// every one), and bit 7 when it cannot be projected (w ≤ 0 or not finite): 0 means
/// the vertex is inside and its ScreenVertex is valid. Inline: the vertex stage calls
/// it (and project_vertex) once per vertex.
inline std::uint8_t outcode(const glm::dvec4& clip, const ClipPlanes& planes) {
    const bool finite = std::isfinite(clip.x + clip.y + clip.z + clip.w);
    if (planes.standard && finite) {
        // The dot products below with their zero terms dropped: the same values for
        // finite input (only a zero's sign can differ, and the test is ≥ 0).
        const double gw_x = planes.guard_x * clip.w, gw_y = planes.guard_y * clip.w;
        const auto outside = [](double d, int bit) { return d >= 0.0 ? 0 : 1 << bit; };
        return std::uint8_t(outside(clip.z + clip.w, 0) | outside(clip.w - clip.z, 1) | outside(gw_x - clip.x, 2) |
                            outside(gw_x + clip.x, 3) | outside(gw_y - clip.y, 4) | outside(gw_y + clip.y, 5) |
                            (clip.w > 0.0 ? 0 : outcode_unprojectable));
    }
    std::uint8_t code = 0;
    for (int p = 0; p < planes.count; ++p) {
        if (!(glm::dot(planes.planes[std::size_t(p)], clip) >= 0.0))
            code |= std::uint8_t(1u << p);  // NaN counts as outside
    }
    if (!std::isfinite(clip.x + clip.y + clip.z + clip.w) || !(clip.w > 0.0)) code |= outcode_unprojectable;
    return code;
}

/// Projects and snaps one clip-space position; false when it cannot be (w ≤ 0, NaN/Inf).
inline bool project_vertex(const glm::dvec4& p, int width, int height, ScreenVertex& out) {
    if (!std::isfinite(p.x + p.y + p.z + p.w) || !(p.w > 0.0)) return false;  // NaN/Inf input, or not clipped
    const double inv_w = 1.0 / p.w;
    out.inv_w = inv_w;
    out.fx = (p.x * inv_w * 0.5 + 0.5) * width;
    out.fy = (0.5 - p.y * inv_w * 0.5) * height;  // y down
    out.x = std::int32_t(round_to_int(std::clamp(out.fx, -max_pixel_coordinate, max_pixel_coordinate) * subpixel_one));
    out.y = std::int32_t(round_to_int(std::clamp(out.fy, -max_pixel_coordinate, max_pixel_coordinate) * subpixel_one));
    out.z = std::clamp(p.z * inv_w * 0.5 + 0.5, 0.0, 1.0);
    return true;
}

/// What set-up keeps of a triangle (40 bytes, against 200 for ScreenTriangle): its
/// vertices' indices into the frame's ScreenVertex and attribute arrays, ordered so
/// that the edge functions are positive inside, and its pixel bounds. Coverage and
/// shading expand it with `expand_triangle`.
/// Trivial (no initialisers), as ScreenVertex: setup_record writes every field.
struct TriangleRecord {
    std::array<std::uint32_t, 3> vertices;
    std::uint32_t draw;                       ///< the caller's draw (material, primitive) index
    std::uint32_t face;                       ///< the caller's index of the source triangle
    std::int32_t min_x, min_y, max_x, max_y;  ///< inclusive pixel bounds, clamped to the image
    bool front_facing;
    bool snapped_weights;  ///< interpolate on the snapped positions (see ScreenTriangle::fx)
};

/// A triangle ready for coverage: snapped screen coordinates with y down and
/// pixel centres at half-integers, ordered so that its edge functions are
/// positive inside (area2 > 0) whichever way it faced.
struct ScreenTriangle {
    std::array<std::int64_t, 3> x, y;  ///< fixed point, subpixel_bits fraction: coverage
    /// The unsnapped positions in pixels: interpolation weights come from these, so
    /// snapping (needed for an exact fill rule) never moves a shaded point. When
    /// snapping turned a sliver the other way (or made it non-degenerate), these are
    /// the snapped positions instead.
    std::array<double, 3> fx, fy;
    double farea2 = 0.0;          ///< twice the area on (fx, fy), > 0
    std::array<double, 3> z;      ///< window depth in [0, 1], in double (see ClipVertex)
    std::array<double, 3> inv_w;  ///< 1/w_clip, for perspective correction
    std::array<std::uint32_t, 3> attributes;
    std::int64_t area2 = 0;  ///< twice the signed area, > 0
    std::uint32_t draw = 0;  ///< the caller's draw (material, primitive) index
    std::uint32_t face = 0;  ///< the caller's index of the source triangle
    bool front_facing = true;
    int min_x = 0, min_y = 0, max_x = 0, max_y = 0;  ///< inclusive pixel bounds, clamped to the image
};

enum class CullMode { none, back };

/// Where in a pixel its sample points lie, in 1/256 pixel (inclusive): a triangle's
/// bounds are the pixels whose samples can fall in its box. The default, the whole
/// pixel, suits any pattern; one centred sample gives {128, 128, 128, 128}, and then
/// a small triangle that misses every pixel centre is dropped at set-up.
struct SampleExtent {
    std::int32_t x_lo = 0, x_hi = subpixel_one - 1, y_lo = 0, y_hi = subpixel_one - 1;
};

/// Orders, culls and bounds one triangle of projected vertices (each inside every
/// clip plane). Returns false when it covers no sample (zero area, culled, off the
/// image, or between samples). Front faces are counter-clockwise in normalized
/// device coordinates, as in glTF and GL. Inline: set-up calls it once per triangle.
inline bool setup_record(const std::array<const ScreenVertex*, 3>& vertices,
                         const std::array<std::uint32_t, 3>& indices, int width, int height, CullMode cull,
                         std::uint32_t draw, std::uint32_t face, TriangleRecord& out,
                         const SampleExtent& samples = {}) {
    std::array<const ScreenVertex*, 3> v = vertices;
    const std::int64_t area2 = (std::int64_t(v[1]->x) - v[0]->x) * (std::int64_t(v[2]->y) - v[0]->y) -
                               (std::int64_t(v[1]->y) - v[0]->y) * (std::int64_t(v[2]->x) - v[0]->x);
    if (area2 == 0) return false;
    // y points down on screen, so a triangle counter-clockwise in NDC (a front face)
    // has negative area here.
    out.front_facing = area2 < 0;
    if (cull == CullMode::back && !out.front_facing) return false;
    out.vertices = indices;
    if (area2 < 0) {
        std::swap(v[1], v[2]);
        std::swap(out.vertices[1], out.vertices[2]);
    }
    // Snapping made a sliver of the opposite orientation (or none) non-degenerate:
    // interpolate on the snapped triangle instead.
    const double farea2 = (v[1]->fx - v[0]->fx) * (v[2]->fy - v[0]->fy) - (v[1]->fy - v[0]->fy) * (v[2]->fx - v[0]->fx);
    out.snapped_weights = !(farea2 > 0.0);
    out.draw = draw;
    out.face = face;
    // Pixel p's samples lie in [p·256 + lo, p·256 + hi]: the pixels from
    // ceil((min − hi)/256) to floor((max − lo)/256) can have one in the box. Floor
    // division by 256 of values within ±2^26 is an arithmetic shift; ceil(a/256) is
    // −floor(−a/256).
    const std::int32_t min_x = -((samples.x_hi - std::min({v[0]->x, v[1]->x, v[2]->x})) >> subpixel_bits);
    const std::int32_t max_x = (std::max({v[0]->x, v[1]->x, v[2]->x}) - samples.x_lo) >> subpixel_bits;
    const std::int32_t min_y = -((samples.y_hi - std::min({v[0]->y, v[1]->y, v[2]->y})) >> subpixel_bits);
    const std::int32_t max_y = (std::max({v[0]->y, v[1]->y, v[2]->y}) - samples.y_lo) >> subpixel_bits;
    out.min_x = std::max(0, min_x);
    out.min_y = std::max(0, min_y);
    out.max_x = std::min(width - 1, max_x);
    out.max_y = std::min(height - 1, max_y);
    return out.min_x <= out.max_x && out.min_y <= out.max_y;
}

/// The positions a record's interpolation weights come from (see ScreenTriangle::fx),
/// and twice the area they span (> 0): what screen_weights divides by.
struct WeightTriangle {
    std::array<double, 3> fx, fy;
    double area2 = 0.0;
};
/// Where record r's interpolation weights take its vertex v's position from, in pixels:
/// unsnapped, or the snapped position where snapping turned the triangle (see ScreenTriangle::fx).
inline glm::dvec2 weight_position(const TriangleRecord& r, const ScreenVertex& v) {
    return r.snapped_weights ? glm::dvec2(double(v.x) / double(subpixel_one), double(v.y) / double(subpixel_one))
                             : glm::dvec2(v.fx, v.fy);
}
inline WeightTriangle weight_triangle(const TriangleRecord& r, const ScreenVertex* vertices) {
    WeightTriangle w;
    std::int32_t x[3], y[3];
    for (std::size_t i = 0; i < 3; ++i) {
        const ScreenVertex& v = vertices[r.vertices[i]];
        x[i] = v.x, y[i] = v.y;
        const glm::dvec2 at = weight_position(r, v);
        w.fx[i] = at.x, w.fy[i] = at.y;
    }
    if (r.snapped_weights) {
        const std::int64_t area2 = (std::int64_t(x[1]) - x[0]) * (std::int64_t(y[2]) - y[0]) -
                                   (std::int64_t(y[1]) - y[0]) * (std::int64_t(x[2]) - x[0]);
        w.area2 = double(area2) / double(subpixel_one * subpixel_one);
    } else {
        w.area2 = (w.fx[1] - w.fx[0]) * (w.fy[2] - w.fy[0]) - (w.fy[1] - w.fy[0]) * (w.fx[2] - w.fx[0]);
    }
    return w;
}

/// The record with its vertices' data, as coverage and shading read it.
ScreenTriangle expand_triangle(const TriangleRecord& r, const ScreenVertex* vertices);

/// Projects, snaps and culls one clipped triangle: project_vertex, setup_record and
/// expand_triangle in one (the reference the frame's split path must match).
bool setup_triangle(const ClipVertex& a, const ClipVertex& b, const ClipVertex& c, int width, int height, CullMode cull,
                    std::uint32_t draw, std::uint32_t face, ScreenTriangle& out);

/// Triangle lists per 64×64 tile, in submission order (blending needs it kept).
struct TileBins {
    int tiles_x = 0, tiles_y = 0;
    std::vector<std::vector<std::uint32_t>> triangles;  ///< per tile, row-major
};

/// Bins on up to `threads` threads; the lists are the same whatever the count.
TileBins bin_triangles(std::span<const TriangleRecord> triangles, int width, int height, int threads = 1);

/// Visits every pixel of the tile whose sample point — (x, y) plus (sample_x,
/// sample_y)/256, the centre by default — the triangle covers, following the
/// top-left rule so a shared edge's samples belong to exactly one triangle.
/// visit(px, py) for each covered pixel.
template <typename Visit>
void cover_tile(const ScreenTriangle& t, int tile_x0, int tile_y0, int tile_x1, int tile_y1, Visit&& visit,
                std::int64_t sample_x = subpixel_one / 2, std::int64_t sample_y = subpixel_one / 2) {
    const int x0 = std::max(t.min_x, tile_x0), x1 = std::min(t.max_x, tile_x1);
    const int y0 = std::max(t.min_y, tile_y0), y1 = std::min(t.max_y, tile_y1);
    if (x0 > x1 || y0 > y1) return;
    // Edge i is opposite vertex i: E_i(p) = (b−a)×(p−a) for the edge a→b.
    std::int64_t step_x[3], step_y[3], row[3];
    const std::int64_t px = std::int64_t(x0) * subpixel_one + sample_x;
    const std::int64_t py = std::int64_t(y0) * subpixel_one + sample_y;
    for (int i = 0; i < 3; ++i) {
        const int a = (i + 1) % 3, b = (i + 2) % 3;
        const std::int64_t dx = t.x[b] - t.x[a], dy = t.y[b] - t.y[a];
        // Top-left rule (y down, counter-clockwise on screen): an edge going up
        // (dy < 0) is a left edge, a horizontal edge going right a top edge. Pixels
        // exactly on other edges are left to the neighbour: bias −1.
        const bool top_left = dy < 0 || (dy == 0 && dx > 0);
        row[i] = dx * (py - t.y[a]) - dy * (px - t.x[a]) - (top_left ? 0 : 1);
        step_x[i] = -dy * subpixel_one;
        step_y[i] = dx * subpixel_one;
    }
    for (int y = y0; y <= y1; ++y) {
        std::int64_t e0 = row[0], e1 = row[1], e2 = row[2];
        for (int x = x0; x <= x1; ++x) {
            if ((e0 | e1 | e2) >= 0) visit(x, y);  // all three signs non-negative
            e0 += step_x[0];
            e1 += step_x[1];
            e2 += step_x[2];
        }
        row[0] += step_y[0];
        row[1] += step_y[1];
        row[2] += step_y[2];
    }
}

/// Screen-space (affine) barycentric weights of the point (px, py) in pixels, on
/// the unsnapped triangle.
glm::dvec3 screen_weights(const ScreenTriangle& t, double px, double py);

/// Perspective-correct weights from screen-space ones.
template <typename T = float>
glm::vec<3, T> perspective_weights(const ScreenTriangle& t, const glm::dvec3& s) {
    const double w0 = s.x * t.inv_w[0], w1 = s.y * t.inv_w[1], w2 = s.z * t.inv_w[2];
    const double inv = 1.0 / (w0 + w1 + w2);
    return glm::vec<3, T>(T(w0 * inv), T(w1 * inv), T(w2 * inv));
}

/// Sample positions within a pixel, in 1/256 pixel: the centre for 1; the rotated
/// grid for 4 (better than a square grid on near-horizontal and near-vertical
/// edges); a regular k×k grid for other squares.
std::vector<glm::i64vec2> sample_pattern(int samples);

/// Window depth at the screen-space weights.
inline double window_depth(const ScreenTriangle& t, const glm::dvec3& w) {
    return w.x * t.z[0] + w.y * t.z[1] + w.z * t.z[2];
}

}  // namespace shade
