#include "peer/mesa_peer.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/gtc/type_ptr.hpp>

namespace shade {
namespace {

// The lecture's per-pixel shaders with their typos fixed (the en dash for minus,
// the missing parentheses, dot(a*b) for dot(a, b), writes to inputs, the light
// vector taken from the object-space vertex), and extended to what the model has:
// several lights, attenuation, GL's spot cone, two-sided lighting, GL's f_i gate on
// the highlight, the Blinn half vector, an infinite viewer and GL's three fog modes.
constexpr const char* vertex_shader = R"(#version 130
in vec3 vertex;
in vec3 normal;
in vec4 color;      // COLOR_0 (1 when the primitive has none)
in vec2 texcoord;
in vec4 tangent;    // glTF TANGENT: xyz, w the bitangent's sign
uniform mat4 modelViewProjectionMatrix;
uniform mat4 modelViewMatrix;
uniform mat3 normalMatrix;
uniform float handedness;  // −1 when the model-view matrix mirrors
out vec3 N;         // eye space, renormalised per pixel
out vec3 position;  // eye space
out vec4 vertexColor;
out vec2 uv;
out vec4 T;         // eye-space tangent, w the bitangent's sign
void main() {
    gl_Position = modelViewProjectionMatrix * vec4(vertex, 1.0);
    vertexColor = color;
    uv = texcoord;
    position = vec3(modelViewMatrix * vec4(vertex, 1.0));
    N = normalize(normalMatrix * normal);
    T = vec4(normalize(mat3(modelViewMatrix) * tangent.xyz), tangent.w * handedness);
}
)";

constexpr const char* fragment_shader = R"(#version 130
const int MAX_LIGHTS = 8;
in vec3 N;
in vec3 position;
in vec4 vertexColor;
in vec2 uv;
in vec4 T;
uniform bool textured;
uniform sampler2D baseColor;
uniform bool normalMapped;
uniform sampler2D normalMap;  // glTF's: tangent space, green up
uniform float normalScale;
uniform int lightCount;
uniform vec4 lightPos[MAX_LIGHTS];        // eye space; w = 0: toward a directional light
uniform vec3 lightAmb[MAX_LIGHTS], lightDiffuse[MAX_LIGHTS], lightSpec[MAX_LIGHTS];
uniform vec3 lightAtten[MAX_LIGHTS];      // constant, linear, quadratic
uniform vec3 spotDirection[MAX_LIGHTS];   // eye space, the way the light travels
uniform float spotExponent[MAX_LIGHTS];
uniform float spotCosCutoff[MAX_LIGHTS];  // −2: no cone (GL's cut-off 180)
uniform vec3 mtrlAmb, mtrlDiffuse, mtrlSpec, mtrlEmission;
uniform float mtrlAlpha, shininess;
uniform vec3 globalAmbient;
uniform bool localViewer, twoSided, reflectModel;
uniform int fogMode;  // 0 none, 1 linear, 2 exp, 3 exp2
uniform bool fogRadial;
uniform float fogDensity, fogStart, fogEnd;
uniform vec3 fogColor;
out vec4 fragColor;

float specularPower(float x) { return shininess == 0.0 ? 1.0 : pow(max(x, 0.0), shininess); }

void main() {
    vec3 n = normalize(N);  // renormalise after the interpolation
    if (normalMapped) {
        // glTF 2.0's normal map: the texel in the frame of n, the tangent made
        // orthogonal to it, and b = w·(n × t).
        vec3 t = normalize(T.xyz - n * dot(n, T.xyz));
        vec3 b = (T.w < 0.0 ? -1.0 : 1.0) * cross(n, t);
        vec3 c = texture(normalMap, uv).xyz * 2.0 - 1.0;
        n = normalize(c.x * normalScale * t + c.y * normalScale * b + c.z * n);
    }
    if (twoSided && !gl_FrontFacing) n = -n;
    vec3 viewVec = localViewer ? normalize(-position) : vec3(0.0, 0.0, 1.0);
    // The vertex colour modulates ambient and diffuse (colour material).
    // The vertex colour and the base-colour texture modulate ambient and diffuse
    // (colour material, and the separate specular colour added after texturing).
    vec4 texel = textured ? texture(baseColor, uv) : vec4(1.0);
    vec3 amb = mtrlAmb * vertexColor.rgb * texel.rgb, diffuse = mtrlDiffuse * vertexColor.rgb * texel.rgb;
    vec3 outColor = mtrlEmission + globalAmbient * amb;
    for (int i = 0; i < lightCount; ++i) {
        vec3 lightDirection;
        float scale = 1.0;
        if (lightPos[i].w == 0.0) {
            lightDirection = normalize(lightPos[i].xyz);
        } else {
            vec3 toLight = lightPos[i].xyz - position;
            float d = length(toLight);
            lightDirection = toLight / d;
            scale = 1.0 / (lightAtten[i].x + lightAtten[i].y * d + lightAtten[i].z * d * d);
            if (spotCosCutoff[i] > -1.5) {
                float s = dot(-lightDirection, spotDirection[i]);
                scale *= s >= spotCosCutoff[i] ? (spotExponent[i] == 0.0 ? 1.0 : pow(max(s, 0.0), spotExponent[i])) : 0.0;
            }
        }
        // ambient
        vec3 term = lightAmb[i] * amb;
        // diffuse
        float intensity = dot(n, lightDirection);
        if (intensity > 0.0) {
            term += lightDiffuse[i] * diffuse * intensity;
            // specular: Phong's reflected vector or Blinn's half vector
            float s = reflectModel ? dot(reflect(-lightDirection, n), viewVec)
                                   : dot(n, normalize(lightDirection + viewVec));
            term += lightSpec[i] * mtrlSpec * specularPower(s);
        }
        outColor += scale * term;
    }
    if (fogMode != 0) {
        float c = fogRadial ? length(position) : abs(position.z);
        float f = fogMode == 1 ? (fogEnd - c) / (fogEnd == fogStart ? 1.0 : fogEnd - fogStart)
                : fogMode == 2 ? exp(-fogDensity * c)
                               : exp(-(fogDensity * c) * (fogDensity * c));
        outColor = mix(fogColor, outColor, clamp(f, 0.0, 1.0));
    }
    // What a fixed-point framebuffer receives: the colour clamped before blending
    // (llvmpipe leaves a shader's output unclamped in a float buffer, whatever
    // GL_CLAMP_FRAGMENT_COLOR says, so the shader does it).
    fragColor = clamp(vec4(outColor, mtrlAlpha * vertexColor.a * texel.a), 0.0, 1.0);
}
)";

constexpr GLuint attribute_vertex = 0, attribute_normal = 1, attribute_color = 2, attribute_texcoord = 3,
                 attribute_tangent = 4;

GLint gl_wrap(Wrap w) {
    switch (w) {
        case Wrap::clamp_to_edge:
            return GL_CLAMP_TO_EDGE;
        case Wrap::mirrored_repeat:
            return GL_MIRRORED_REPEAT;
        case Wrap::repeat:
        default:
            return GL_REPEAT;
    }
}

/// Our texture, every mip level as we made it, in a float GL texture with the
/// same sampler: so GL filters exactly our texels.
GLuint upload_texture(const Texture& t) {
    GLuint id = 0;
    glGenTextures(1, &id);
    glBindTexture(GL_TEXTURE_2D, id);
    for (std::size_t i = 0; i < t.levels.size(); ++i) {
        const MipLevel& l = t.levels[i];
        const std::vector<glm::vec4> texels = t.level_texels(int(i));
        glTexImage2D(GL_TEXTURE_2D, GLint(i), GL_RGBA32F, l.width, l.height, 0, GL_RGBA, GL_FLOAT, texels.data());
    }
    const Sampler& s = t.sampler;
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, GLint(t.levels.size()) - 1);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, gl_wrap(s.wrap_s));
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, gl_wrap(s.wrap_t));
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, s.mag == Filter::nearest ? GL_NEAREST : GL_LINEAR);
    GLint min = s.min == Filter::nearest ? GL_NEAREST : GL_LINEAR;
    if (s.mipmaps) {
        min = s.min == Filter::nearest
                  ? (s.mip == Filter::nearest ? GL_NEAREST_MIPMAP_NEAREST : GL_NEAREST_MIPMAP_LINEAR)
                  : (s.mip == Filter::nearest ? GL_LINEAR_MIPMAP_NEAREST : GL_LINEAR_MIPMAP_LINEAR);
    }
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, min);
    glBindTexture(GL_TEXTURE_2D, 0);
    return id;
}

[[noreturn]] void fail(const std::string& what) { throw std::runtime_error("Mesa peer: " + what); }

GLuint compile(GLenum type, const char* source) {
    const GLuint shader = glCreateShader(type);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetShaderInfoLog(shader, sizeof log, nullptr, log);
        fail(std::string("shader does not compile: ") + log);
    }
    return shader;
}

void set4(GLenum light, GLenum name, const glm::vec3& v, float w) {
    const float p[4] = {v.x, v.y, v.z, w};
    glLightfv(light, name, p);
}

void material4(GLenum name, const glm::vec3& v, float w) {
    const float p[4] = {v.x, v.y, v.z, w};
    glMaterialfv(GL_FRONT_AND_BACK, name, p);
}

/// One instanced primitive in GL buffers, with what its state needs.
struct PeerDraw {
    GLuint vertices = 0, elements = 0;
    GLsizei index_count = 0;
    const Primitive* primitive = nullptr;
    Material material;
    ShadingMode mode = ShadingMode::phong;
    bool two_sided = false, mirrored = false;
    bool colors = false;    ///< COLOR_0 in the buffer, after position and normal
    GLuint texture = 0;     ///< the base-colour texture; its uv follow in the buffer
    GLuint normal_map = 0;  ///< a glTF normal map (per-pixel shading): uv and TANGENT in the buffer
    float normal_scale = 1.0f;
    bool uvs() const { return texture || normal_map; }
    glm::dmat4 world_from_object{1.0};
    float depth = 0.0f;  ///< view depth of the world-bounds centre (sort: object)
};

/// A transparent triangle in blending order.
struct PeerTriangle {
    std::uint32_t draw;
    std::uint32_t first;  ///< its first index in the primitive's index list
    float key;
};

}  // namespace

struct MesaPeer::State {
    const RenderPlan* plan = nullptr;
    OSMesaContext context = nullptr;
    std::vector<float> framebuffer;
    GLuint program = 0;
    std::vector<PeerDraw> draws;
    std::vector<PeerTriangle> transparent;
    float exponent_scale = 1.0f;  ///< blinn-matched: 4

    ~State() {
        if (!context) return;
        for (PeerDraw& d : draws) {
            if (d.texture) glDeleteTextures(1, &d.texture);
            if (d.normal_map) glDeleteTextures(1, &d.normal_map);
            glDeleteBuffers(1, &d.vertices);
            glDeleteBuffers(1, &d.elements);
        }
        if (program) glDeleteProgram(program);
        OSMesaDestroyContext(context);
    }

    GLint uniform(const char* name) const { return glGetUniformLocation(program, name); }

    void setup_lights() {
        const RenderPlan& p = *plan;
        if (p.lights.size() > 8) fail("more than GL's 8 lights");
        // Positions and directions given under the view matrix, as GL expects them.
        glMatrixMode(GL_MODELVIEW);
        glLoadMatrixd(glm::value_ptr(p.view.view_from_world));
        const float global[4] = {p.params.global_ambient.x, p.params.global_ambient.y, p.params.global_ambient.z, 1.0f};
        glLightModelfv(GL_LIGHT_MODEL_AMBIENT, global);
        glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, p.params.local_viewer ? GL_TRUE : GL_FALSE);
        const glm::mat3 view3(p.view.view_from_world);
        std::vector<glm::vec4> pos;
        std::vector<glm::vec3> amb, dif, spec, att, spot_dir;
        std::vector<float> spot_exp, spot_cos;
        for (std::size_t i = 0; i < p.lights.size(); ++i) {
            const Light& l = p.lights[i];
            if (l.positional() && l.falloff != Falloff::polynomial)
                fail("light '" + l.name + "': glTF falloff (use gl_compat)");
            if (l.type == LightType::spot && l.spot_shape != SpotShape::gl_exponent)
                fail("light '" + l.name + "': glTF cone (use gl_compat)");
            const GLenum gl = GLenum(GL_LIGHT0 + i);
            glEnable(gl);
            set4(gl, GL_AMBIENT, l.ambient, 1.0f);
            set4(gl, GL_DIFFUSE, l.diffuse, 1.0f);
            set4(gl, GL_SPECULAR, l.specular, 1.0f);
            const glm::vec4 world = l.positional() ? glm::vec4(l.position, 1.0f) : glm::vec4(-l.direction, 0.0f);
            set4(gl, GL_POSITION, glm::vec3(world), world.w);
            const bool cone = l.type == LightType::spot && l.spot_cutoff_deg != 180.0f;
            const float direction[3] = {l.direction.x, l.direction.y, l.direction.z};
            glLightfv(gl, GL_SPOT_DIRECTION, direction);
            glLightf(gl, GL_SPOT_EXPONENT, cone ? l.spot_exponent : 0.0f);
            glLightf(gl, GL_SPOT_CUTOFF, cone ? l.spot_cutoff_deg : 180.0f);
            glLightf(gl, GL_CONSTANT_ATTENUATION, l.positional() ? l.constant : 1.0f);
            glLightf(gl, GL_LINEAR_ATTENUATION, l.positional() ? l.linear : 0.0f);
            glLightf(gl, GL_QUADRATIC_ATTENUATION, l.positional() ? l.quadratic : 0.0f);

            const glm::dvec4 eye = p.view.view_from_world * glm::dvec4(world);
            pos.push_back(glm::vec4(eye));
            if (!l.positional()) pos.back() = glm::vec4(glm::normalize(glm::vec3(eye)), 0.0f);
            amb.push_back(l.ambient);
            dif.push_back(l.diffuse);
            spec.push_back(l.specular);
            att.push_back(l.positional() ? glm::vec3(l.constant, l.linear, l.quadratic) : glm::vec3(1, 0, 0));
            spot_dir.push_back(glm::normalize(view3 * l.direction));
            spot_exp.push_back(l.spot_exponent);
            spot_cos.push_back(cone ? std::cos(glm::radians(l.spot_cutoff_deg)) : -2.0f);
        }
        glUseProgram(program);
        const GLsizei n = GLsizei(p.lights.size());
        glUniform1i(uniform("lightCount"), n);
        if (n > 0) {
            glUniform4fv(uniform("lightPos"), n, glm::value_ptr(pos[0]));
            glUniform3fv(uniform("lightAmb"), n, glm::value_ptr(amb[0]));
            glUniform3fv(uniform("lightDiffuse"), n, glm::value_ptr(dif[0]));
            glUniform3fv(uniform("lightSpec"), n, glm::value_ptr(spec[0]));
            glUniform3fv(uniform("lightAtten"), n, glm::value_ptr(att[0]));
            glUniform3fv(uniform("spotDirection"), n, glm::value_ptr(spot_dir[0]));
            glUniform1fv(uniform("spotExponent"), n, spot_exp.data());
            glUniform1fv(uniform("spotCosCutoff"), n, spot_cos.data());
        }
        glUniform3fv(uniform("globalAmbient"), 1, glm::value_ptr(p.params.global_ambient));
        glUniform1i(uniform("localViewer"), p.params.local_viewer);
        glUniform1i(uniform("reflectModel"), p.params.specular == SpecularModel::phong);
        glUseProgram(0);
    }

    void setup_fog() {
        const FogSettings& fog = plan->fog;
        int mode = 0;
        switch (fog.mode) {
            case FogMode::none:
                break;
            case FogMode::linear:
                mode = 1;
                break;
            case FogMode::exp:
                mode = 2;
                break;
            case FogMode::exp2:
                mode = 3;
                break;
            case FogMode::height:
                fail("height fog is no GL fog mode");
        }
        if (fog.background) fail("GL does not fog the background");
        const float colour[4] = {fog.color.r, fog.color.g, fog.color.b, 1.0f};
        glFogfv(GL_FOG_COLOR, colour);
        glFogi(GL_FOG_MODE, mode == 1 ? GL_LINEAR : mode == 3 ? GL_EXP2 : GL_EXP);
        glFogf(GL_FOG_DENSITY, fog.density);
        glFogf(GL_FOG_START, fog.start);
        glFogf(GL_FOG_END, fog.end);
        // GL_NV_fog_distance: |z_e| is Mesa's default; radial is the other choice.
        glFogi(GL_FOG_DISTANCE_MODE_NV,
               fog.coordinate == FogCoordinate::radial ? GL_EYE_RADIAL_NV : GL_EYE_PLANE_ABSOLUTE_NV);
        glUseProgram(program);
        glUniform1i(uniform("fogMode"), mode);
        glUniform1i(uniform("fogRadial"), fog.coordinate == FogCoordinate::radial);
        glUniform1f(uniform("fogDensity"), fog.density);
        glUniform1f(uniform("fogStart"), fog.start);
        glUniform1f(uniform("fogEnd"), fog.end);
        glUniform3fv(uniform("fogColor"), 1, glm::value_ptr(fog.color));
        glUseProgram(0);
    }

    void make_draws(const Scene& scene) {
        const RenderPlan& p = *plan;
        for (const Instance& inst : scene.instances) {
            for (int index : scene.meshes[std::size_t(inst.mesh)].primitives) {
                PeerDraw d;
                d.primitive = &scene.primitives[std::size_t(index)];
                const Primitive& prim = *d.primitive;
                d.material = prim.material >= 0 ? scene.materials[std::size_t(prim.material)] : Material{};
                if (d.material.alpha_mode == AlphaMode::mask) fail(prim.name + ": alpha mask is not drawn");
                if (p.gl_compat) d.material.shininess = std::min(d.material.shininess, gl_max_exponent);
                d.mode = d.material.shading.value_or(p.shading);
                if (d.mode == ShadingMode::flat && p.flat_source != FlatSource::provoking)
                    fail("flat shading needs flat: provoking");
                if (d.mode != ShadingMode::phong && p.params.specular == SpecularModel::phong)
                    fail("fixed-function GL has no Phong specular");
                d.two_sided = lit_two_sided(p.two_sided, d.material.double_sided);
                d.world_from_object = glm::dmat4(inst.world_from_object);
                d.mirrored = glm::determinant(glm::mat3(inst.world_from_object)) < 0.0f;
                Bounds b;
                for (const glm::vec3& v : prim.positions)
                    b.extend(glm::vec3(inst.world_from_object * glm::vec4(v, 1.0f)));
                d.depth = b.empty() ? 0.0f : glm::dot(b.center() - p.view.eye, p.view.forward);

                d.colors = !prim.colors.empty();
                const bool textured = d.material.base_color_texture >= 0 && !prim.texcoords.empty();
                if (textured) d.texture = upload_texture(scene.textures[std::size_t(d.material.base_color_texture)]);
                if (d.material.needs_maps()) {
                    // Only the normal map is drawn: any other map would change the material per point.
                    for (int s = 0; s < map_slot_count; ++s) {
                        if (MapSlot(s) != MapSlot::normal && MapSlot(s) != MapSlot::base_color &&
                            d.material.has_map(MapSlot(s))) {
                            fail(prim.name + ": the peer draws no " + to_string(MapSlot(s)) + " map");
                        }
                    }
                    const TextureSlot& slot = d.material.gltf->map(MapSlot::normal);
                    if (d.mode != ShadingMode::phong || slot.transformed || slot.texcoord != 0 ||
                        prim.tangents.empty() || prim.texcoords.empty()) {
                        fail(prim.name +
                             ": the peer draws a normal map with Phong shading, TEXCOORD_0, no transform and TANGENT "
                             "only");
                    }
                    d.normal_map = upload_texture(scene.textures[std::size_t(slot.texture)]);
                    d.normal_scale = d.material.gltf->normal_scale;
                }
                // Fixed-function colour material replaces ambient and diffuse by the colour,
                // where ours multiplies them by it: the same only when they are equal, and
                // then the colour given is diffuse × COLOR_0 (alpha × COLOR_0's alpha).
                const bool fixed_function = d.mode != ShadingMode::phong;
                if (d.colors && fixed_function && d.material.ambient != d.material.diffuse) {
                    fail(prim.name + ": vertex colours with ambient ≠ diffuse have no fixed-function equivalent");
                }
                std::vector<float> interleaved;
                interleaved.reserve(prim.positions.size() * 12);
                for (std::size_t i = 0; i < prim.positions.size(); ++i) {
                    interleaved.insert(interleaved.end(),
                                       {prim.positions[i].x, prim.positions[i].y, prim.positions[i].z,
                                        prim.normals[i].x, prim.normals[i].y, prim.normals[i].z});
                    if (d.colors) {
                        glm::vec4 c = prim.colors[i];
                        if (fixed_function) c = glm::vec4(glm::vec3(c) * d.material.diffuse, c.a * d.material.alpha);
                        interleaved.insert(interleaved.end(), {c.r, c.g, c.b, c.a});
                    }
                    if (d.uvs()) interleaved.insert(interleaved.end(), {prim.texcoords[i].x, prim.texcoords[i].y});
                    if (d.normal_map) {
                        const glm::vec4 t = prim.tangents[i];
                        interleaved.insert(interleaved.end(), {t.x, t.y, t.z, t.w});
                    }
                }
                glGenBuffers(1, &d.vertices);
                glBindBuffer(GL_ARRAY_BUFFER, d.vertices);
                glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(interleaved.size() * sizeof(float)), interleaved.data(),
                             GL_STATIC_DRAW);
                glGenBuffers(1, &d.elements);
                glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, d.elements);
                glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(prim.indices.size() * sizeof(std::uint32_t)),
                             prim.indices.data(), GL_STATIC_DRAW);
                d.index_count = GLsizei(prim.indices.size());
                draws.push_back(d);
            }
        }
        glBindBuffer(GL_ARRAY_BUFFER, 0);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);

        // Transparent triangles back to front, by the same keys as ours (a stable sort).
        if (p.transparency_sort == TransparencySort::exact)
            fail("no A-buffer in GL: use sort none, object or triangle");
        for (std::uint32_t di = 0; di < draws.size(); ++di) {
            const PeerDraw& d = draws[di];
            if (d.material.alpha_mode != AlphaMode::blend) continue;
            const glm::mat4 m(d.world_from_object);
            for (std::uint32_t t = 0; t + 2 < std::uint32_t(d.index_count); t += 3) {
                const auto world = [&](std::uint32_t k) {
                    return glm::vec3(m * glm::vec4(d.primitive->positions[d.primitive->indices[t + k]], 1.0f));
                };
                const glm::vec3 centroid = (world(0) + world(1) + world(2)) / 3.0f;
                const float key = p.transparency_sort == TransparencySort::object
                                      ? d.depth
                                      : glm::dot(centroid - p.view.eye, p.view.forward);
                transparent.push_back({di, t, key});
            }
        }
        if (p.transparency_sort != TransparencySort::none) {
            std::stable_sort(transparent.begin(), transparent.end(),
                             [](const PeerTriangle& a, const PeerTriangle& b) { return a.key > b.key; });
        }
    }

    void bind(const PeerDraw& d) {
        const RenderPlan& p = *plan;
        const glm::dmat4 model_view = p.view.view_from_world * d.world_from_object;
        glMatrixMode(GL_MODELVIEW);
        glLoadMatrixd(glm::value_ptr(model_view));
        const Material& m = d.material;
        glDisable(GL_COLOR_MATERIAL);  // so that the glMaterial calls below hold
        const bool specular = p.params.specular != SpecularModel::none;
        const glm::vec3 spec = specular ? m.specular : glm::vec3(0.0f);
        const float shininess = m.shininess * exponent_scale;
        if (d.mode != ShadingMode::phong && shininess > gl_max_exponent)
            fail("shininess over GL's 128 (use gl_compat)");
        material4(GL_AMBIENT, m.ambient, 1.0f);
        material4(GL_DIFFUSE, m.diffuse, m.alpha);
        material4(GL_SPECULAR, spec, 1.0f);
        material4(GL_EMISSION, m.emission, 1.0f);
        glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, std::min(shininess, gl_max_exponent));
        glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, d.two_sided ? GL_TRUE : GL_FALSE);
        if (m.double_sided)
            glDisable(GL_CULL_FACE);
        else
            glEnable(GL_CULL_FACE);
        glFrontFace(d.mirrored ? GL_CW : GL_CCW);

        glBindBuffer(GL_ARRAY_BUFFER, d.vertices);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, d.elements);
        const std::size_t floats = 6 + (d.colors ? 4 : 0) + (d.uvs() ? 2 : 0) + (d.normal_map ? 4 : 0);
        const GLsizei stride = GLsizei(floats * sizeof(float));
        const void* normal_offset = reinterpret_cast<const void*>(3 * sizeof(float));
        const void* color_offset = reinterpret_cast<const void*>(6 * sizeof(float));
        const void* uv_offset = reinterpret_cast<const void*>((d.colors ? 10 : 6) * sizeof(float));
        const void* tangent_offset = reinterpret_cast<const void*>((d.colors ? 12 : 8) * sizeof(float));
        glBindTexture(GL_TEXTURE_2D, d.texture);
        if (d.mode == ShadingMode::phong) {
            glUseProgram(program);
            const glm::mat4 mv(model_view), mvp(p.view.clip_from_view * model_view);
            const glm::mat3 normal_matrix = glm::transpose(glm::inverse(glm::mat3(mv)));
            glUniformMatrix4fv(uniform("modelViewMatrix"), 1, GL_FALSE, glm::value_ptr(mv));
            glUniformMatrix4fv(uniform("modelViewProjectionMatrix"), 1, GL_FALSE, glm::value_ptr(mvp));
            glUniformMatrix3fv(uniform("normalMatrix"), 1, GL_FALSE, glm::value_ptr(normal_matrix));
            glUniform3fv(uniform("mtrlAmb"), 1, glm::value_ptr(m.ambient));
            glUniform3fv(uniform("mtrlDiffuse"), 1, glm::value_ptr(m.diffuse));
            glUniform3fv(uniform("mtrlSpec"), 1, glm::value_ptr(spec));
            glUniform3fv(uniform("mtrlEmission"), 1, glm::value_ptr(m.emission));
            glUniform1f(uniform("mtrlAlpha"), m.alpha);
            glUniform1f(uniform("shininess"), shininess);
            glUniform1i(uniform("twoSided"), d.two_sided);
            glDisableClientState(GL_VERTEX_ARRAY);
            glDisableClientState(GL_NORMAL_ARRAY);
            glEnableVertexAttribArray(attribute_vertex);
            glEnableVertexAttribArray(attribute_normal);
            glVertexAttribPointer(attribute_vertex, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
            glVertexAttribPointer(attribute_normal, 3, GL_FLOAT, GL_FALSE, stride, normal_offset);
            if (d.colors) {
                glEnableVertexAttribArray(attribute_color);
                glVertexAttribPointer(attribute_color, 4, GL_FLOAT, GL_FALSE, stride, color_offset);
            } else {
                glDisableVertexAttribArray(attribute_color);
                glVertexAttrib4f(attribute_color, 1.0f, 1.0f, 1.0f, 1.0f);
            }
            glUniform1i(uniform("textured"), d.texture != 0);
            glUniform1i(uniform("baseColor"), 0);
            if (d.uvs()) {
                glEnableVertexAttribArray(attribute_texcoord);
                glVertexAttribPointer(attribute_texcoord, 2, GL_FLOAT, GL_FALSE, stride, uv_offset);
            } else {
                glDisableVertexAttribArray(attribute_texcoord);
            }
            glUniform1i(uniform("normalMapped"), d.normal_map != 0);
            glUniform1i(uniform("normalMap"), 1);
            glUniform1f(uniform("normalScale"), d.normal_scale);
            glUniform1f(uniform("handedness"), glm::determinant(glm::mat3(mv)) < 0.0f ? -1.0f : 1.0f);
            if (d.normal_map) {
                glActiveTexture(GL_TEXTURE1);
                glBindTexture(GL_TEXTURE_2D, d.normal_map);
                glActiveTexture(GL_TEXTURE0);
                glEnableVertexAttribArray(attribute_tangent);
                glVertexAttribPointer(attribute_tangent, 4, GL_FLOAT, GL_FALSE, stride, tangent_offset);
            } else {
                glDisableVertexAttribArray(attribute_tangent);
                glVertexAttrib4f(attribute_tangent, 1.0f, 0.0f, 0.0f, 1.0f);
            }
        } else {
            glUseProgram(0);
            glShadeModel(d.mode == ShadingMode::flat ? GL_FLAT : GL_SMOOTH);
            glDisableVertexAttribArray(attribute_vertex);
            glDisableVertexAttribArray(attribute_normal);
            glEnableClientState(GL_VERTEX_ARRAY);
            glEnableClientState(GL_NORMAL_ARRAY);
            glVertexPointer(3, GL_FLOAT, stride, nullptr);
            glNormalPointer(GL_FLOAT, stride, normal_offset);
            glDisableVertexAttribArray(attribute_color);
            glDisableVertexAttribArray(attribute_texcoord);
            glDisableVertexAttribArray(attribute_tangent);
            // GL_MODULATE: the texture times the whole lit colour (GL_SINGLE_COLOR).
            if (d.texture) {
                glEnable(GL_TEXTURE_2D);
                glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
                glEnableClientState(GL_TEXTURE_COORD_ARRAY);
                glTexCoordPointer(2, GL_FLOAT, stride, uv_offset);
            } else {
                glDisable(GL_TEXTURE_2D);
                glDisableClientState(GL_TEXTURE_COORD_ARRAY);
            }
            if (d.colors) {
                glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
                glEnable(GL_COLOR_MATERIAL);
                glEnableClientState(GL_COLOR_ARRAY);
                glColorPointer(4, GL_FLOAT, stride, color_offset);
            } else {
                glDisable(GL_COLOR_MATERIAL);
                glDisableClientState(GL_COLOR_ARRAY);
            }
        }
    }
};

MesaPeer::MesaPeer(const Scene& scene, const RenderPlan& plan) : state_(std::make_unique<State>()) {
    State& s = *state_;
    s.plan = &plan;
    const int attributes[] = {OSMESA_FORMAT,
                              OSMESA_RGBA,
                              OSMESA_DEPTH_BITS,
                              24,
                              OSMESA_STENCIL_BITS,
                              0,
                              OSMESA_ACCUM_BITS,
                              0,
                              OSMESA_PROFILE,
                              OSMESA_COMPAT_PROFILE,
                              0};
    s.context = OSMesaCreateContextAttribs(attributes, nullptr);
    if (!s.context) fail("OSMesaCreateContextAttribs failed");
    s.framebuffer.assign(std::size_t(plan.width) * std::size_t(plan.height) * 4, 0.0f);
    if (!OSMesaMakeCurrent(s.context, s.framebuffer.data(), GL_FLOAT, plan.width, plan.height))
        fail("OSMesaMakeCurrent failed");
    OSMesaPixelStore(OSMESA_Y_UP, 0);  // row 0 at the top, as our images
    glViewport(0, 0, plan.width, plan.height);

    const GLuint vs = compile(GL_VERTEX_SHADER, vertex_shader), fs = compile(GL_FRAGMENT_SHADER, fragment_shader);
    s.program = glCreateProgram();
    glAttachShader(s.program, vs);
    glAttachShader(s.program, fs);
    glBindAttribLocation(s.program, attribute_vertex, "vertex");
    glBindAttribLocation(s.program, attribute_normal, "normal");
    glBindAttribLocation(s.program, attribute_color, "color");
    glBindAttribLocation(s.program, attribute_texcoord, "texcoord");
    glBindAttribLocation(s.program, attribute_tangent, "tangent");
    glLinkProgram(s.program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint linked = 0;
    glGetProgramiv(s.program, GL_LINK_STATUS, &linked);
    if (!linked) fail("shader program does not link");

    // A float framebuffer avoids 8-bit rounding of linear values; clamping the
    // fragment colour keeps what an 8-bit framebuffer would hold before blending.
    glClampColor(GL_CLAMP_FRAGMENT_COLOR, GL_TRUE);
    glClampColor(GL_CLAMP_VERTEX_COLOR, GL_TRUE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glEnable(GL_LIGHTING);
    glEnable(GL_NORMALIZE);
    glCullFace(GL_BACK);
    glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, GL_SINGLE_COLOR);
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(glm::value_ptr(plan.view.clip_from_view));
    if (plan.fog.mode != FogMode::none) glEnable(GL_FOG);
    if (plan.samples != 1) fail("one sample per pixel only");
    s.exponent_scale = plan.params.specular == SpecularModel::blinn_matched ? 4.0f : 1.0f;
    if (plan.params.specular == SpecularModel::blinn_normalized) fail("no normalised Blinn-Phong in GL");

    s.setup_lights();
    s.setup_fog();
    s.make_draws(scene);
    if (glGetError() != GL_NO_ERROR) fail("GL error during set-up");
}

MesaPeer::~MesaPeer() = default;

double MesaPeer::draw() {
    State& s = *state_;
    const RenderPlan& p = *s.plan;
    const auto start = std::chrono::steady_clock::now();
    glClearColor(p.background.r, p.background.g, p.background.b, p.background.a);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
    for (const PeerDraw& d : s.draws) {
        if (d.material.alpha_mode == AlphaMode::blend) continue;
        s.bind(d);
        glDrawElements(GL_TRIANGLES, d.index_count, GL_UNSIGNED_INT, nullptr);
    }
    if (!s.transparent.empty()) {
        // Straight-alpha "over" for colour; coverage α + (1 − α)·α_d, as ours.
        if (p.blend != BlendMode::over) fail("only the over blend");
        glEnable(GL_BLEND);
        glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
        glDepthMask(GL_FALSE);
        // Runs of consecutive triangles from one draw go in one call.
        for (std::size_t i = 0; i < s.transparent.size();) {
            const PeerTriangle& first = s.transparent[i];
            const PeerDraw& d = s.draws[first.draw];
            std::size_t j = i + 1;
            while (j < s.transparent.size() && s.transparent[j].draw == first.draw &&
                   s.transparent[j].first == s.transparent[j - 1].first + 3)
                ++j;
            s.bind(d);
            glDrawElements(GL_TRIANGLES, GLsizei(3 * (j - i)), GL_UNSIGNED_INT,
                           reinterpret_cast<const void*>(std::size_t(first.first) * sizeof(std::uint32_t)));
            i = j;
        }
        glDepthMask(GL_TRUE);
    }
    glFinish();
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (glGetError() != GL_NO_ERROR) fail("GL error while drawing");
    return ms;
}

Image MesaPeer::image() const {
    const State& s = *state_;
    Image out(s.plan->width, s.plan->height);
    for (std::size_t i = 0; i < out.pixels.size(); ++i) {
        out.pixels[i] = glm::vec4(s.framebuffer[4 * i], s.framebuffer[4 * i + 1], s.framebuffer[4 * i + 2],
                                  s.framebuffer[4 * i + 3]);
    }
    return out;
}

const char* MesaPeer::renderer() const { return reinterpret_cast<const char*>(glGetString(GL_RENDERER)); }

Image render_with_mesa(const Scene& scene, const RenderPlan& plan) {
    MesaPeer peer(scene, plan);
    peer.draw();
    return peer.image();
}

}  // namespace shade
