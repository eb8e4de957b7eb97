// The pixel kernels: one template, instantiated once per combination of the
// features a frame can have, so a scene pays only for what it uses. Each
// parameter is a value fixed at compile time, or `dynamic` to read it at run
// time (the generic kernel, which the benchmark compares against).
#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/config/choices.h"
#include "core/lighting/brdf.h"
#include "core/lighting/fog.h"
#include "core/lighting/shading.h"
#include "core/render/frame.h"
#include "core/render/render.h"
#include "core/render/surface_maps.h"

namespace shade {

namespace {

LightingTerms<float> mix(const LightingTerms<float>& a, const LightingTerms<float>& b, float t) {
    return {glm::mix(a.emission, b.emission, t), glm::mix(a.ambient, b.ambient, t), glm::mix(a.diffuse, b.diffuse, t),
            glm::mix(a.specular, b.specular, t)};
}

template <typename W>
LightingTerms<float> interpolate_terms(const W& w, const LightingTerms<float>& a, const LightingTerms<float>& b,
                                       const LightingTerms<float>& c) {
    const float x = float(w.x), y = float(w.y), z = float(w.z);
    return x * a + y * b + z * c;
}

}  // namespace

Varyings lerp(const Varyings& a, const Varyings& b, float t) {
    Varyings r;
    r.world = glm::mix(a.world, b.world, t);
    r.normal = glm::mix(a.normal, b.normal, t);
    r.uv = glm::mix(a.uv, b.uv, t);
    r.color = glm::mix(a.color, b.color, t);
    r.fog = a.fog + (b.fog - a.fog) * t;
    return r;
}

VertexLight lerp(const VertexLight& a, const VertexLight& b, float t) {
    return {mix(a.front, b.front, t), mix(a.back, b.back, t)};
}

LitColour lerp(const LitColour& a, const LitColour& b, float t) {
    return {glm::mix(a.front, b.front, t), glm::mix(a.back, b.back, t)};
}

MapVaryings lerp(const MapVaryings& a, const MapVaryings& b, float t) {
    MapVaryings r;
    r.uv[0] = glm::mix(a.uv[0], b.uv[0], t);
    r.uv[1] = glm::mix(a.uv[1], b.uv[1], t);
    r.tangent = glm::vec4(glm::mix(glm::vec3(a.tangent), glm::vec3(b.tangent), t), a.tangent.w);
    return r;
}

namespace {

constexpr int dynamic = -1;

/// Inputs that modulate the material: bit 0 a base-colour texture, bit 1 vertex
/// colours, bit 2 texture maps evaluated per point (normal, metallic-roughness,
/// occlusion, emissive, transforms, ...: a frame with any mapped draw).
constexpr int input_texture = 1, input_vertex_color = 2, input_maps = 4;

template <typename T, typename W, typename A>
A interpolate(const W& w, const A& a, const A& b, const A& c) {
    return A(T(w.x) * a + T(w.y) * b + T(w.z) * c);
}

/// A uv at a sample with its screen-space derivatives: the uv one pixel right and one
/// down, on the triangle's plane, less the uv at the sample (they choose the mip level).
UvAtPoint uv_at(const ScreenTriangle& t, const glm::vec3& w, double px, double py, const glm::vec2& a,
                const glm::vec2& b, const glm::vec2& c) {
    const glm::vec2 uv = interpolate<float>(w, a, b, c);
    const glm::vec3 right = perspective_weights(t, screen_weights(t, px + 1.0, py));
    const glm::vec3 down = perspective_weights(t, screen_weights(t, px, py + 1.0));
    return {uv, interpolate<float>(right, a, b, c) - uv, interpolate<float>(down, a, b, c) - uv};
}

/// A mapped draw's two uv sets at a sample, with their derivatives.
void map_uvs_at(const Frame& frame, const ScreenTriangle& t, const glm::vec3& w, double px, double py,
                UvAtPoint (&sets)[2]) {
    const MapVaryings& a = frame.maps[t.attributes[0]];
    const MapVaryings& b = frame.maps[t.attributes[1]];
    const MapVaryings& c = frame.maps[t.attributes[2]];
    for (int k = 0; k < 2; ++k) sets[k] = uv_at(t, w, px, py, a.uv[k], b.uv[k], c.uv[k]);
}

template <typename T>
const LightSet<T>& lights_of(const RenderPlan& plan) {
    if constexpr (std::is_same_v<T, float>)
        return plan.lights_f;
    else
        return plan.lights_d;
}
template <typename T>
const LightingParams<T>& params_of(const RenderPlan& plan) {
    if constexpr (std::is_same_v<T, float>)
        return plan.params;
    else
        return plan.params_d;
}

/// What one sample contributes: the four terms (fogged), what fog adds, and for
/// the AOVs its fog factor, normal and depth.
struct Sample {
    LightingTerms<float> terms;
    glm::vec3 fog{0.0f};
    float fog_factor = 1.0f;
    float alpha = 1.0f;  ///< the surface's alpha (used only when it is blended)
    glm::vec3 normal{0.0f};
    float depth = 0.0f;
};

/// What a sample of the image holds while transparent surfaces are blended onto
/// it: premultiplied colour kept in its parts (terms, fog, background) so that
/// the AOVs are blended exactly as the beauty is.
struct SampleColour {
    LightingTerms<float> terms;
    glm::vec3 fog{0.0f};
    glm::vec3 background{0.0f};
    float alpha = 0.0f;
    /// How much of the background the sample still shows: 1 for a sample no surface
    /// covers, 0 behind an opaque one, Π(1 − α) behind glass. 1 − it is the alpha AOV,
    /// so the AOVs sum to the beauty at any background alpha and sample count.
    float background_share = 0.0f;

    glm::vec3 rgb() const { return terms.sum() + fog + background; }
};

/// Every part times k (a number, or a colour for the multiply blend).
template <typename K>
void scale(SampleColour& c, const K& k) {
    c.terms *= k;
    c.fog *= k;
    c.background *= k;
}

void add_scaled(SampleColour& c, const Sample& s, float k) {
    c.terms += k * s.terms;
    c.fog += k * s.fog;
}

/// One transparent sample onto what is behind it (dst, premultiplied).
///   over           c = α·c_s + (1 − α)·c_d           (straight-alpha source, the lecture's)
///   premultiplied  c = c_s + (1 − α)·c_d             (the source's colour already carries α)
///   additive       c = c_d + α·c_s
///   multiply       c = c_d ⊗ ((1 − α) + α·c_s)       (tinted glass; not linear in the terms)
/// Coverage: α_out = α + (1 − α)·α_d for every mode.
void blend(SampleColour& dst, const Sample& src, BlendMode mode) {
    const float a = std::clamp(src.alpha, 0.0f, 1.0f);
    switch (mode) {
        case BlendMode::over:
            scale(dst, 1.0f - a);
            add_scaled(dst, src, a);
            break;
        case BlendMode::premultiplied:
            scale(dst, 1.0f - a);
            add_scaled(dst, src, 1.0f);
            break;
        case BlendMode::additive:
            add_scaled(dst, src, a);
            break;
        case BlendMode::multiply: {
            scale(dst, (1.0f - a) + a * (src.terms.sum() + src.fog));
            break;
        }
    }
    dst.alpha = a + (1.0f - a) * dst.alpha;
    // multiply tints the background per channel; the share counts the glass's alpha only.
    if (mode != BlendMode::additive) dst.background_share *= 1.0f - a;
}

/// f·terms + (1 − f)·c_fog, keeping the split.
void apply_fog(Sample& s, float f, const glm::vec3& fog_colour) {
    s.terms *= f;
    s.fog = (1.0f - f) * fog_colour;
    s.fog_factor = f;
}

/// Flat and Gouraud fog: the interpolated factor, or (gl_compat, as Mesa) the factor
/// of the interpolated fog coordinate.
template <typename W>
float vertex_fog_factor(const RenderPlan& plan, const W& w, const Varyings& a, const Varyings& b, const Varyings& c) {
    const float v = float(w.x) * a.fog + float(w.y) * b.fog + float(w.z) * c.fog;
    return plan.gl_compat ? float(fog_factor(plan.fog, double(v))) : v;
}

/// gl_compat clamps the fragment colour to [0, 1], as GL does before blending into a
/// fixed-point framebuffer. Each channel's parts are scaled together so that the
/// AOVs still sum to the beauty.
Sample& finish(const RenderPlan& plan, Sample& s) {
    if (!plan.gl_compat) return s;
    const glm::vec3 total = s.terms.sum() + s.fog;
    for (int i = 0; i < 3; ++i) {
        if (!(total[i] > 1.0f)) continue;
        const float k = 1.0f / total[i];
        s.terms.emission[i] *= k;
        s.terms.ambient[i] *= k;
        s.terms.diffuse[i] *= k;
        s.terms.specular[i] *= k;
        s.fog[i] *= k;
    }
    return s;
}

template <typename T>
PbrSurface<T> in_scalar(const PbrSurface<float>& s) {
    PbrSurface<T> o;
    o.base = Vec3<T>(s.base);
    o.metallic = T(s.metallic);
    o.roughness = T(s.roughness);
    o.f0 = Vec3<T>(s.f0);
    o.specular_weight = T(s.specular_weight);
    o.emission = Vec3<T>(s.emission);
    o.occlusion = T(s.occlusion);
    return o;
}

/// `Extended`: the kernel reads the reflectance model and the environment from the
/// plan (shading.brdf gltf, environment:), as the generic kernel reads the rest.
template <typename T, int Mode, int Model, int Local, int Inputs, bool Fog, bool Aovs = false, bool Blend = false,
          bool Extended = false>
struct Kernel {
    static constexpr bool static_lighting = Model != dynamic && Local != dynamic;
    using Options =
        std::conditional_t<static_lighting, StaticLighting<SpecularModel(Model < 0 ? 0 : Model), Local == 1>,
                           DynamicLighting>;

    static ShadingMode mode(const Draw& d) { return Mode == dynamic ? d.mode : ShadingMode(Mode); }
    static bool textured(const Draw& d) {
        if constexpr (Inputs == dynamic)
            return d.texture != nullptr;
        else
            return (Inputs & input_texture) && d.texture != nullptr;
    }
    static bool vertex_colored(const Draw& d) {
        if constexpr (Inputs == dynamic)
            return !d.primitive->colors.empty();
        else
            return (Inputs & input_vertex_color) && !d.primitive->colors.empty();
    }

    static bool mapped(const Draw& d) {
        if constexpr (Inputs == dynamic)
            return d.mapped;
        else
            return (Inputs & input_maps) && d.mapped;
    }

    /// A mapped draw's material at the sample: every slot sampled, then the mapping
    /// (Material::at), with vertex colours modulating ambient and diffuse.
    static ClassicMaterial mapped_material(const Frame& frame, const Draw& d, const ScreenTriangle& t,
                                           const glm::vec3& w, double px, double py, MapTexels& texels) {
        UvAtPoint sets[2];
        map_uvs_at(frame, t, w, px, py, sets);
        texels = sample_maps(d, sets);
        ClassicMaterial m = d.material.at(texels);
        if (vertex_colored(d)) {
            const Varyings& va = frame.varyings[t.attributes[0]];
            const Varyings& vb = frame.varyings[t.attributes[1]];
            const Varyings& vc = frame.varyings[t.attributes[2]];
            const glm::vec4 colour = interpolate<float>(w, va.color, vb.color, vc.color);
            m.ambient *= glm::vec3(colour);
            m.diffuse *= glm::vec3(colour);
            m.alpha *= colour.a;
        }
        return m;
    }

    static MapTexels base_texels(const glm::vec4& texel) {
        MapTexels texels;
        texels[MapSlot::base_color] = texel;
        return texels;
    }

    /// The glTF BRDF at a sample: the material's glTF inputs at its texels (a classic
    /// draw's only texel is its base texture), the vertex colour on the base, every light
    /// and the environment's light as the ambient term.
    template <typename W>
    static LightingTerms<T> shade_gltf(const Frame& frame, const Draw& d, const ScreenTriangle& t, const W& w,
                                       const Vec3<T>& p, const Vec3<T>& n, const MapTexels& texels) {
        const RenderPlan& plan = *frame.plan;
        PbrSurface<float> surface = pbr_surface(d.material, texels);
        if (vertex_colored(d)) {
            surface.base *= glm::vec3(interpolate<float>(w, frame.varyings[t.attributes[0]].color,
                                                         frame.varyings[t.attributes[1]].color,
                                                         frame.varyings[t.attributes[2]].color));
        }
        const PbrSurface<T> s = in_scalar<T>(surface);
        const LightingParams<T>& params = params_of<T>(plan);
        const Vec3<T> to_eye = params.eye - p;
        const T len = glm::length(to_eye);
        const Vec3<T> v =
            plan.view.projection == Projection::perspective && len > T(0) ? to_eye / len : params.view_direction;
        LightingTerms<T> terms = evaluate_gltf(p, n, v, s, lights_of<T>(plan));
        if (plan.environment) terms.ambient = gltf_environment(*plan.environment, n, v, s);
        return terms;
    }

    static Sample shade_sample(const Frame& frame, const Options& options, const ScreenTriangle& t, double px,
                               double py) {
        const RenderPlan& plan = *frame.plan;
        const Draw& d = frame.draws[t.draw];
        const Varyings& a = frame.varyings[t.attributes[0]];
        const Varyings& b = frame.varyings[t.attributes[1]];
        const Varyings& c = frame.varyings[t.attributes[2]];
        const auto w = perspective_weights<T>(t, screen_weights(t, px, py));
        const bool back = !t.front_facing && d.two_sided;
        Sample out;
        if constexpr (Aovs) {
            const glm::vec3 p = interpolate<float>(w, a.world, b.world, c.world);
            out.normal = glm::vec3(safe_normalize(interpolate<float>(w, a.normal, b.normal, c.normal)));
            if (back) out.normal = -out.normal;
            out.depth = glm::dot(p - plan.view.eye, plan.view.forward);
        }

        // The classic path's base texture, or a mapped draw's every slot.
        glm::vec4 texel4(1.0f);
        ClassicMaterial mapped_at;
        MapTexels texels;
        const bool is_mapped = mapped(d);
        if (is_mapped) {
            mapped_at = mapped_material(frame, d, t, glm::vec3(w), px, py, texels);
        } else if (textured(d)) {
            const UvAtPoint p = uv_at(t, glm::vec3(w), px, py, a.uv, b.uv, c.uv);
            texel4 = d.texture->sample(p.uv, p.dx, p.dy);
        }
        const glm::vec3 texel(texel4);
        if constexpr (Blend) {
            if (d.material.alpha_mode == AlphaMode::blend) {
                if (is_mapped) {
                    out.alpha = mapped_at.alpha;
                } else {
                    out.alpha = d.material.alpha * texel4.a;
                    if (vertex_colored(d)) out.alpha *= interpolate<float>(w, a.color.a, b.color.a, c.color.a);
                }
            }
        }

        // Vertex colours are already inside the per-vertex and per-face lighting of
        // classic draws; there only the texture is left to modulate ambient and
        // diffuse. Mapped draws were lit with a unit material: the whole material
        // multiplies each term here.
        const auto apply_material = [&](Sample& s) {
            if (is_mapped) {
                s.terms.emission = mapped_at.emission;
                s.terms.ambient *= mapped_at.ambient;
                s.terms.diffuse *= mapped_at.diffuse;
                s.terms.specular *= mapped_at.specular;
            } else {
                s.terms.ambient *= texel;
                s.terms.diffuse *= texel;
            }
        };
        switch (mode(d)) {
            case ShadingMode::gouraud: {
                const VertexLight& la = frame.lights[t.attributes[0]];
                const VertexLight& lb = frame.lights[t.attributes[1]];
                const VertexLight& lc = frame.lights[t.attributes[2]];
                out.terms = back ? interpolate_terms(w, la.back, lb.back, lc.back)
                                 : interpolate_terms(w, la.front, lb.front, lc.front);
            }
                apply_material(out);
                if (Fog && plan.fog.mode != FogMode::none)
                    apply_fog(out, vertex_fog_factor(plan, w, a, b, c), plan.fog.color);
                return finish(plan, out);
            case ShadingMode::flat: {
                const Face& f = frame.faces[t.face];
                out.terms = back ? f.lit_back : f.lit;
                apply_material(out);
                if (Fog && plan.fog.mode != FogMode::none)
                    apply_fog(out, vertex_fog_factor(plan, w, a, b, c), plan.fog.color);
                return finish(plan, out);
            }
            case ShadingMode::phong:
            default: {
                const Vec3<T> p = interpolate<T>(w, Vec3<T>(a.world), Vec3<T>(b.world), Vec3<T>(c.world));
                Vec3<T> n = safe_normalize(interpolate<T>(w, Vec3<T>(a.normal), Vec3<T>(b.normal), Vec3<T>(c.normal)));
                SurfaceMaterial<T> m;
                if (is_mapped) {
                    if (d.normal_mapped) {
                        const glm::vec4 tangent = interpolate<float>(glm::vec3(w), frame.maps[t.attributes[0]].tangent,
                                                                     frame.maps[t.attributes[1]].tangent,
                                                                     frame.maps[t.attributes[2]].tangent);
                        n = perturb_normal(n, tangent, texels[MapSlot::normal], d.material.gltf->normal_scale);
                        if constexpr (Aovs) out.normal = back ? -glm::vec3(n) : glm::vec3(n);
                    }
                    m.ambient = Vec3<T>(mapped_at.ambient);
                    m.diffuse = Vec3<T>(mapped_at.diffuse);
                    m.specular = Vec3<T>(mapped_at.specular);
                    m.emission = Vec3<T>(mapped_at.emission);
                    m.shininess = T(mapped_at.shininess);
                } else {
                    glm::vec3 modulate = texel;
                    if (vertex_colored(d)) modulate *= glm::vec3(interpolate<float>(w, a.color, b.color, c.color));
                    m.ambient = Vec3<T>(d.material.ambient * modulate);
                    m.diffuse = Vec3<T>(d.material.diffuse * modulate);
                    m.specular = Vec3<T>(d.material.specular);
                    m.emission = Vec3<T>(d.material.emission);
                    m.shininess = T(d.material.shininess);
                }
                if (back) n = -n;
                LightingTerms<T> terms;
                if constexpr (Extended) {
                    if (plan.brdf == Brdf::gltf) {
                        terms = shade_gltf(frame, d, t, w, p, n, is_mapped ? texels : base_texels(texel4));
                    } else {
                        const Vec3<T> ambient = plan.environment
                                                    ? Vec3<T>(plan.environment->irradiance_over_pi(glm::vec3(n)))
                                                    : params_of<T>(plan).global_ambient;
                        terms = evaluate_lighting(p, n, m, lights_of<T>(plan), params_of<T>(plan), options, ambient);
                    }
                } else {
                    terms = evaluate_lighting(p, n, m, lights_of<T>(plan), params_of<T>(plan), options);
                }
                out.terms = {glm::vec3(terms.emission), glm::vec3(terms.ambient), glm::vec3(terms.diffuse),
                             glm::vec3(terms.specular)};
                if (Fog && plan.fog.mode != FogMode::none) {
                    const double f = surface_fog_factor(plan.fog, glm::dvec3(plan.view.eye),
                                                        glm::dvec3(plan.view.forward), glm::dvec3(p));
                    apply_fog(out, float(f), plan.fog.color);
                }
                return finish(plan, out);
            }
        }
    }

    /// Shades, blends and resolves pixel by pixel: the resolve is not timed apart.
    static TileTimes shade_tile(const Frame& frame, const TileVisibility& tile, Image& image, AovImages* aovs) {
        const RenderPlan& plan = *frame.plan;
        Options options;
        if constexpr (!static_lighting) options = DynamicLighting{plan.params.specular, plan.params.local_viewer};
        const float inv_samples = 1.0f / float(tile.samples);
        const bool blending = Blend && tile.fragments != nullptr;
        TriangleCache cache;
        for (int y = tile.y0; y <= tile.y1; ++y) {
            for (int x = tile.x0; x <= tile.x1; ++x) {
                const std::size_t first = std::size_t(((y - tile.y0) * tile_size + (x - tile.x0)) * tile.samples);
                const std::int32_t* owner = tile.owner + first;
                if constexpr (!Aovs && !Fog && !Blend) {
                    if (tile.samples == 1) {
                        if (owner[0] >= 0) {
                            image.at(x, y) = glm::vec4(
                                shade_sample(frame, options, cache.get(frame, std::size_t(owner[0])), x + 0.5, y + 0.5)
                                    .terms.sum(),
                                1.0f);
                        }
                        continue;
                    }
                }
                bool anything = false;
                for (int s = 0; s < tile.samples && !anything; ++s) {
                    anything = owner[s] >= 0 || (blending && tile.fragment_start[first + std::size_t(s) + 1] >
                                                                 tile.fragment_start[first + std::size_t(s)]);
                }
                if (!anything && !(Fog && plan.fog.background)) continue;  // the image already holds the background

                // The background, through fog at infinite distance along the pixel's ray when asked.
                glm::vec3 background_rgb(plan.background);
                glm::vec3 background_fog(0.0f);
                if (Fog && plan.fog.background) {
                    const glm::dvec2 ndc((x + 0.5) / image.width * 2.0 - 1.0, 1.0 - (y + 0.5) / image.height * 2.0);
                    const glm::dvec4 near = frame.world_from_clip * glm::dvec4(ndc, -1.0, 1.0);
                    const glm::dvec4 far = frame.world_from_clip * glm::dvec4(ndc, 1.0, 1.0);
                    const glm::dvec3 dir = glm::normalize(glm::dvec3(far) / far.w - glm::dvec3(near) / near.w);
                    const float f = float(background_fog_factor(plan.fog, glm::dvec3(plan.view.eye), dir));
                    background_fog = (1.0f - f) * plan.fog.color * plan.background.a;
                    background_rgb *= f;
                }

                SampleColour sum;
                glm::vec3 normal(0.0f);
                float fog_factor = 0.0f, depth = std::numeric_limits<float>::infinity();
                int covered = 0;
                for (int s = 0; s < tile.samples; ++s) {
                    const double sx = x + double(tile.sample_offsets[s].x) / double(subpixel_one);
                    const double sy = y + double(tile.sample_offsets[s].y) / double(subpixel_one);
                    SampleColour c;
                    if (owner[s] >= 0) {
                        const Sample sample =
                            shade_sample(frame, options, cache.get(frame, std::size_t(owner[s])), sx, sy);
                        c.terms = sample.terms;
                        c.fog = sample.fog;
                        c.alpha = 1.0f;
                        ++covered;
                        fog_factor += sample.fog_factor;
                        if constexpr (Aovs) {
                            normal += sample.normal;
                            depth = std::min(depth, sample.depth);
                        }
                    } else {
                        c.background = background_rgb;
                        c.fog = background_fog;
                        c.alpha = plan.background.a;
                        c.background_share = 1.0f;
                    }
                    if (blending) {
                        const std::size_t k = first + std::size_t(s);
                        for (std::uint32_t i = tile.fragment_start[k]; i < tile.fragment_start[k + 1]; ++i) {
                            const Sample glass =
                                shade_sample(frame, options, frame.triangle(tile.fragments[i].triangle), sx, sy);
                            blend(c, glass, plan.blend);
                            if constexpr (Aovs) depth = std::min(depth, glass.depth);
                        }
                    }
                    sum.terms += c.terms;
                    sum.fog += c.fog;
                    sum.background += c.background;
                    sum.alpha += c.alpha;
                    sum.background_share += c.background_share;
                }
                // Resolved in linear light.
                image.at(x, y) = glm::vec4(sum.rgb() * inv_samples, sum.alpha * inv_samples);
                if constexpr (Aovs) {
                    const std::size_t i = std::size_t(y) * std::size_t(image.width) + std::size_t(x);
                    const float coverage = 1.0f - sum.background_share * inv_samples;
                    aovs->emission.pixels[i] = glm::vec4(sum.terms.emission * inv_samples, coverage);
                    aovs->ambient.pixels[i] = glm::vec4(sum.terms.ambient * inv_samples, coverage);
                    aovs->diffuse.pixels[i] = glm::vec4(sum.terms.diffuse * inv_samples, coverage);
                    aovs->specular.pixels[i] = glm::vec4(sum.terms.specular * inv_samples, coverage);
                    aovs->fog.pixels[i] = glm::vec4(sum.fog * inv_samples, coverage);
                    aovs->fog_factor[i] = covered > 0 ? fog_factor / float(covered) : 1.0f;
                    const float len = glm::length(normal);
                    aovs->normal.pixels[i] = glm::vec4(len > 0.0f ? normal / len : normal, coverage);
                    aovs->depth[i] = depth;
                    aovs->coverage[i] = coverage;
                }
            }
        }
        return {};
    }
};

// ---- the table of variants ---------------------------------------------------

template <int Mode, int Model, int Local, int Inputs, bool Fog>
PixelKernel variant() {
    std::string name = to_string(ShadingMode(Mode));
    if (Mode == int(ShadingMode::phong)) {
        name += '_';
        name += kernel_lighting_name(SpecularModel(Model), Local == 1);
    }
    if (Inputs & input_texture) name += "_tex";
    if (Inputs & input_vertex_color) name += "_vcol";
    if (Inputs & input_maps) name += "_maps";
    if (Fog) name += "_fog";
#ifdef SHADE_FEW_KERNEL_VARIANTS
    // The sanitized build (core/CMakeLists.txt): the specular model and viewer read at
    // run time, the path `generic` takes, which the release suite pins bit-identical to
    // every specialisation (`Render.SpecialisedKernelsEqualTheGenericOne`). Every input, fog and mode
    // path is still its own instantiation: 24 instead of 120, a fifth of the compile.
    return {&Kernel<float, Mode, dynamic, dynamic, Inputs, Fog>::shade_tile, name};
#else
    return {&Kernel<float, Mode, Model, Local, Inputs, Fog>::shade_tile, name};
#endif
}

/// Per-pixel lighting: every specular model × viewer × inputs. Without specular the
/// viewer does not matter, so only one of the two is made.
template <int Inputs, bool Fog>
PixelKernel phong_variant(SpecularModel model, bool local) {
    constexpr int P = int(ShadingMode::phong);
    switch (model) {
        case SpecularModel::phong:
            return local ? variant<P, 0, 1, Inputs, Fog>() : variant<P, 0, 0, Inputs, Fog>();
        case SpecularModel::blinn:
            return local ? variant<P, 1, 1, Inputs, Fog>() : variant<P, 1, 0, Inputs, Fog>();
        case SpecularModel::blinn_matched:
            return local ? variant<P, 2, 1, Inputs, Fog>() : variant<P, 2, 0, Inputs, Fog>();
        case SpecularModel::blinn_normalized:
            return local ? variant<P, 3, 1, Inputs, Fog>() : variant<P, 3, 0, Inputs, Fog>();
        case SpecularModel::none:
        default:
            return variant<P, 4, 0, Inputs, Fog>();
    }
}

template <int Inputs>
PixelKernel phong_variant(SpecularModel model, bool local, bool fog) {
    return fog ? phong_variant<Inputs, true>(model, local) : phong_variant<Inputs, false>(model, local);
}

template <int Mode, bool Fog>
PixelKernel vertex_lit_variant(bool textured, bool mapped) {
    // Flat and Gouraud pixels only interpolate or look up colours; the specular
    // model and viewer live in the vertex and face lighting. Mapped frames read
    // vertex colours at the pixel (their vertices are lit with a unit material).
    if (mapped) return variant<Mode, 4, 0, input_texture | input_vertex_color | input_maps, Fog>();
    return textured ? variant<Mode, 4, 0, input_texture, Fog>() : variant<Mode, 4, 0, 0, Fog>();
}

template <int Mode>
PixelKernel vertex_lit_variant(bool textured, bool mapped, bool fog) {
    return fog ? vertex_lit_variant<Mode, true>(textured, mapped) : vertex_lit_variant<Mode, false>(textured, mapped);
}

}  // namespace

float surface_alpha(const Frame& frame, const ScreenTriangle& t, double px, double py) {
    const Draw& d = frame.draws[t.draw];
    const Varyings& a = frame.varyings[t.attributes[0]];
    const Varyings& b = frame.varyings[t.attributes[1]];
    const Varyings& c = frame.varyings[t.attributes[2]];
    const glm::vec3 w = perspective_weights(t, screen_weights(t, px, py));
    if (d.mapped) {
        // Only the base colour carries alpha.
        MapTexels texels;
        if (d.maps[std::size_t(MapSlot::base_color)]) {
            UvAtPoint sets[2];
            map_uvs_at(frame, t, w, px, py, sets);
            texels = sample_maps(d, sets, int(MapSlot::base_color));
        }
        float alpha = d.material.at(texels).alpha;
        if (!d.primitive->colors.empty()) alpha *= interpolate<float>(w, a.color.a, b.color.a, c.color.a);
        return alpha;
    }
    float alpha = d.material.alpha;
    if (d.texture) {
        const UvAtPoint p = uv_at(t, w, px, py, a.uv, b.uv, c.uv);
        alpha *= d.texture->sample(p.uv, p.dx, p.dy).a;
    }
    if (!d.primitive->colors.empty()) alpha *= interpolate<float>(w, a.color.a, b.color.a, c.color.a);
    return alpha;
}

PixelKernel select_kernel(const Frame& frame, bool aovs) {
    if (auto simd = simd_kernel(frame, aovs)) return *simd;
    const RenderPlan& plan = *frame.plan;
    if (plan.brdf == Brdf::gltf || plan.environment) {
        // The glTF BRDF and the environment read the plan at run time, in the generic kernel.
        const std::string model = plan.brdf == Brdf::gltf ? "_gltf" : "_env";
        if (plan.precision == Precision::double_) {
            if (aovs)
                return {&Kernel<double, dynamic, dynamic, dynamic, dynamic, true, true, true, true>::shade_tile,
                        "generic_double_aov" + model};
            return {&Kernel<double, dynamic, dynamic, dynamic, dynamic, true, false, true, true>::shade_tile,
                    "generic_double" + model};
        }
        if (aovs)
            return {&Kernel<float, dynamic, dynamic, dynamic, dynamic, true, true, true, true>::shade_tile,
                    "generic_aov" + model};
        return {&Kernel<float, dynamic, dynamic, dynamic, dynamic, true, false, true, true>::shade_tile,
                "generic" + model};
    }
    if (plan.precision == Precision::double_) {
        if (aovs)
            return {&Kernel<double, dynamic, dynamic, dynamic, dynamic, true, true, true>::shade_tile,
                    "generic_double_aov"};
        return {&Kernel<double, dynamic, dynamic, dynamic, dynamic, true, false, true>::shade_tile, "generic_double"};
    }
    // AOVs (a diagnostic output) and transparency (blending per sample) run the
    // generic kernel rather than doubling the number of specialised variants.
    if (aovs) return {&Kernel<float, dynamic, dynamic, dynamic, dynamic, true, true, true>::shade_tile, "generic_aov"};
    if (plan.features.transparency)
        return {&Kernel<float, dynamic, dynamic, dynamic, dynamic, true, false, true>::shade_tile, "generic_blend"};
    bool uniform = true, textured = false, vertex_colored = false, mapped = false;
    for (const Draw& d : frame.draws) {
        uniform &= d.mode == frame.draws.front().mode;
        textured |= d.texture != nullptr;
        vertex_colored |= !d.primitive->colors.empty();
        mapped |= d.mapped;
    }
    if (plan.kernel == KernelChoice::generic || !uniform) {
        return {&Kernel<float, dynamic, dynamic, dynamic, dynamic, true, false, true>::shade_tile,
                uniform ? "generic" : "generic_mixed_modes"};
    }
    const ShadingMode mode = frame.draws.empty() ? plan.shading : frame.draws.front().mode;
    const bool fog = plan.fog.mode != FogMode::none;
    switch (mode) {
        case ShadingMode::flat:
            return vertex_lit_variant<int(ShadingMode::flat)>(textured, mapped, fog);
        case ShadingMode::gouraud:
            return vertex_lit_variant<int(ShadingMode::gouraud)>(textured, mapped, fog);
        case ShadingMode::phong:
        default: {
            const SpecularModel model = plan.specular;
            const bool local = plan.params.local_viewer;
            // A frame with maps also runs its classic draws' textures in the same kernel.
            const int inputs = (textured || mapped ? input_texture : 0) | (vertex_colored ? input_vertex_color : 0) |
                               (mapped ? input_maps : 0);
            switch (inputs) {
                case input_texture | input_maps:
                    return phong_variant<input_texture | input_maps>(model, local, fog);
                case input_texture | input_vertex_color | input_maps:
                    return phong_variant<input_texture | input_vertex_color | input_maps>(model, local, fog);
                case 0:
                    return phong_variant<0>(model, local, fog);
                case input_texture:
                    return phong_variant<input_texture>(model, local, fog);
                case input_vertex_color:
                    return phong_variant<input_vertex_color>(model, local, fog);
                default:
                    return phong_variant<input_texture | input_vertex_color>(model, local, fog);
            }
        }
    }
}

}  // namespace shade
