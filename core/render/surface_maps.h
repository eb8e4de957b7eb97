// Texture maps at a surface point: every filled slot of a mapped draw sampled
// with its own uv set, KHR_texture_transform and sampler, and glTF's tangent-space
// normal map. Internal to the pixel kernels (core/render/kernels.cpp).
#pragma once

#include <cmath>

#include <glm/glm.hpp>

#include "core/lighting/materials.h"
#include "core/lighting/shading.h"
#include "core/render/frame.h"

namespace shade {

/// A uv set at a point and its screen-space derivatives (one pixel right, one down).
struct UvAtPoint {
    glm::vec2 uv{0.0f}, dx{0.0f}, dy{0.0f};
};

/// The texels of every filled slot, or of `only` that one (white where a slot is
/// empty). A transform moves the derivatives with its linear part, so the mip
/// level follows the scale.
inline MapTexels sample_maps(const Draw& d, const UvAtPoint (&sets)[2], int only = -1) {
    MapTexels texels;
    const GltfMaterialInputs& in = *d.material.gltf;
    for (int s = 0; s < map_slot_count; ++s) {
        const Texture* texture = d.maps[std::size_t(s)];
        if (!texture || (only >= 0 && s != only)) continue;
        const TextureSlot& slot = in.maps[std::size_t(s)];
        const UvAtPoint& p = sets[slot.texcoord];
        if (!slot.transformed) {
            texels.texel[std::size_t(s)] = texture->sample(p.uv, p.dx, p.dy);
            continue;
        }
        const glm::mat3& m = slot.uv_transform;
        const glm::mat2 linear(m);
        texels.texel[std::size_t(s)] =
            texture->sample(glm::vec2(m * glm::vec3(p.uv, 1.0f)), linear * p.dx, linear * p.dy);
    }
    return texels;
}

/// glTF's normal map (2.0, 3.9.3): the texel's tangent-space normal
/// (2·t − 1)·(scale, scale, 1) in the frame of the interpolated normal n (unit),
/// tangent T made orthogonal to n, and bitangent B = w·(n × T). A tangent that
/// degenerates leaves n as it is.
template <typename T>
Vec3<T> perturb_normal(const Vec3<T>& n, const glm::vec4& tangent, const glm::vec4& texel, float scale) {
    Vec3<T> t = Vec3<T>(glm::vec3(tangent));
    t -= n * glm::dot(n, t);
    const T len_t = glm::length(t);
    if (!(len_t > T(1e-12)) || !std::isfinite(len_t)) return n;
    t /= len_t;
    const Vec3<T> b = T(tangent.w < 0.0f ? -1 : 1) * glm::cross(n, t);
    const Vec3<T> local((T(2) * T(texel.x) - T(1)) * T(scale), (T(2) * T(texel.y) - T(1)) * T(scale),
                        T(2) * T(texel.z) - T(1));
    const Vec3<T> p = local.x * t + local.y * b + local.z * n;
    const T len = glm::length(p);
    return len > T(0) && std::isfinite(len) ? p / len : n;
}

}  // namespace shade
