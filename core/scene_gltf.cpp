// glTF 2.0 loading through tinygltf. This is the only translation unit that
// includes tiny_gltf.h (a heavy header); Debian ships tinygltf's implementation
// compiled in libtinygltf.so, so no TINYGLTF_IMPLEMENTATION here.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <OpenImageIO/hash.h>
#include <tiny_gltf.h>

#include "core/error.h"
#include "core/scene.h"

namespace shade {
namespace {

constexpr const char* stage = "scene";
/// An accessor with no bufferView is all zeros (plus sparse values); more than this
/// many such elements is taken for a hostile count, not allocated.
constexpr std::size_t max_elements_without_data = std::size_t(1) << 26;
/// External buffers and images larger than this are refused rather than read.
constexpr std::uintmax_t max_external_file_bytes = std::uintmax_t(4) << 30;

class Loader {
public:
    Loader(const std::filesystem::path& path, const tinygltf::Model& model, Scene& scene)
        : path_(path), model_(model), scene_(scene) {}

    void load() {
        check_required_extensions();
        load_textures();
        load_materials();
        load_meshes();
        load_lights();
        load_nodes();
        place_default_scene();
        scene_.world_bounds = compute_world_bounds(scene_);
    }

private:
    [[noreturn]] void fail(const std::string& where, const std::string& what) const {
        throw InputError(stage, path_.string() + ": " + where + ": " + what);
    }

    void check_required_extensions() const {
        static const char* supported[] = {"KHR_lights_punctual", "KHR_materials_emissive_strength",
                                          "KHR_materials_unlit"};
        for (const std::string& ext : model_.extensionsRequired) {
            if (std::find(std::begin(supported), std::end(supported), ext) == std::end(supported)) {
                fail("extensionsRequired", "extension '" + ext + "' is required by the file but not supported");
            }
        }
    }

    // ---- accessors -------------------------------------------------------

    static float component_to_float(const unsigned char* p, int component_type, bool normalized) {
        switch (component_type) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: {
                float f;
                std::memcpy(&f, p, 4);
                return f;
            }
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                const auto v = static_cast<std::int8_t>(*p);
                return normalized ? std::max(float(v) / 127.0f, -1.0f) : float(v);
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                return normalized ? float(*p) / 255.0f : float(*p);
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                std::int16_t v;
                std::memcpy(&v, p, 2);
                return normalized ? std::max(float(v) / 32767.0f, -1.0f) : float(v);
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                std::uint16_t v;
                std::memcpy(&v, p, 2);
                return normalized ? float(v) / 65535.0f : float(v);
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
                std::uint32_t v;
                std::memcpy(&v, p, 4);
                return normalized ? float(double(v) / 4294967295.0) : float(v);
            }
            default: return 0.0f;
        }
    }

    static std::uint32_t component_to_index(const unsigned char* p, int component_type) {
        switch (component_type) {
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
                std::uint16_t v;
                std::memcpy(&v, p, 2);
                return v;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
                std::uint32_t v;
                std::memcpy(&v, p, 4);
                return v;
            }
            default: return 0;
        }
    }

    /// A validated window into a buffer view: element i starts at base + i·stride.
    struct View {
        const unsigned char* base = nullptr;
        std::size_t stride = 0;
    };

    View checked_view(const std::string& where, int buffer_view, std::size_t byte_offset, std::size_t count,
                      std::size_t element_size, std::size_t declared_stride) const {
        if (buffer_view < 0 || std::size_t(buffer_view) >= model_.bufferViews.size()) {
            fail(where, "bufferView " + std::to_string(buffer_view) + " does not exist");
        }
        const tinygltf::BufferView& bv = model_.bufferViews[std::size_t(buffer_view)];
        if (bv.buffer < 0 || std::size_t(bv.buffer) >= model_.buffers.size()) {
            fail(where, "bufferView " + std::to_string(buffer_view) + " names a buffer that does not exist");
        }
        const tinygltf::Buffer& buffer = model_.buffers[std::size_t(bv.buffer)];
        if (bv.byteOffset > buffer.data.size() || bv.byteLength > buffer.data.size() - bv.byteOffset) {
            fail(where, "bufferView " + std::to_string(buffer_view) + " runs past the end of its buffer (" +
                            std::to_string(buffer.data.size()) + " bytes)");
        }
        const std::size_t stride = declared_stride ? declared_stride : element_size;
        if (count > 0) {
            // Checked as (count − 1)·stride ≤ length − offset − size, so huge counts cannot overflow.
            if (byte_offset > bv.byteLength || element_size > bv.byteLength - byte_offset ||
                (count - 1) > (bv.byteLength - byte_offset - element_size) / stride) {
                fail(where, std::to_string(count) + " elements of " + std::to_string(element_size) +
                                " bytes at offset " + std::to_string(byte_offset) + " do not fit in bufferView " +
                                std::to_string(buffer_view) + " (" + std::to_string(bv.byteLength) + " bytes)");
            }
        }
        return {buffer.data.data() + bv.byteOffset + byte_offset, stride};
    }

    std::size_t stride_of(const std::string& where, int buffer_view) const {
        if (buffer_view < 0 || std::size_t(buffer_view) >= model_.bufferViews.size()) {
            fail(where, "bufferView " + std::to_string(buffer_view) + " does not exist");
        }
        return model_.bufferViews[std::size_t(buffer_view)].byteStride;
    }

    const tinygltf::Accessor& accessor(const std::string& where, int index) const {
        if (index < 0 || std::size_t(index) >= model_.accessors.size()) {
            fail(where, "accessor " + std::to_string(index) + " does not exist");
        }
        return model_.accessors[std::size_t(index)];
    }

    /// Reads a float accessor of `want` components (sparse and normalized
    /// integer data included) into rows of `want` floats.
    std::vector<float> read_floats(const std::string& where, int index, int want) const {
        const tinygltf::Accessor& acc = accessor(where, index);
        const int components = tinygltf::GetNumComponentsInType(std::uint32_t(acc.type));
        const int component_size = tinygltf::GetComponentSizeInBytes(std::uint32_t(acc.componentType));
        if (components != want) {
            fail(where, "accessor " + std::to_string(index) + " has " + std::to_string(components) +
                            " components, expected " + std::to_string(want));
        }
        if (component_size <= 0) fail(where, "accessor " + std::to_string(index) + " has an invalid componentType");
        const std::size_t element_size = std::size_t(components * component_size);
        // Nothing is allocated before the counts are checked against the data.
        View view;
        if (acc.bufferView >= 0) {
            view = checked_view(where, acc.bufferView, acc.byteOffset, acc.count, element_size, stride_of(where, acc.bufferView));
        } else if (acc.count > max_elements_without_data) {
            fail(where, "accessor " + std::to_string(index) + " has " + std::to_string(acc.count) + " elements and no data");
        }
        std::vector<float> out(acc.count * std::size_t(want), 0.0f);
        if (acc.bufferView >= 0) {
            for (std::size_t i = 0; i < acc.count; ++i) {
                const unsigned char* p = view.base + i * view.stride;
                for (int c = 0; c < want; ++c) {
                    out[i * want + c] = component_to_float(p + c * component_size, acc.componentType, acc.normalized);
                }
            }
        }
        if (acc.sparse.isSparse) {
            const auto count = std::size_t(std::max(acc.sparse.count, 0));
            const int index_size = tinygltf::GetComponentSizeInBytes(std::uint32_t(acc.sparse.indices.componentType));
            if (index_size <= 0) fail(where, "sparse indices have an invalid componentType");
            const View idx = checked_view(where + " sparse indices", acc.sparse.indices.bufferView,
                                          std::size_t(acc.sparse.indices.byteOffset), count, std::size_t(index_size), 0);
            const View val = checked_view(where + " sparse values", acc.sparse.values.bufferView,
                                          std::size_t(acc.sparse.values.byteOffset), count, element_size, 0);
            for (std::size_t s = 0; s < count; ++s) {
                const std::uint32_t target = component_to_index(idx.base + s * idx.stride, acc.sparse.indices.componentType);
                if (target >= acc.count) {
                    fail(where, "sparse index " + std::to_string(target) + " is out of range (count " +
                                    std::to_string(acc.count) + ")");
                }
                for (int c = 0; c < want; ++c) {
                    out[target * want + c] = component_to_float(val.base + s * val.stride + c * component_size,
                                                                acc.componentType, acc.normalized);
                }
            }
        }
        return out;
    }

    std::vector<std::uint32_t> read_indices(const std::string& where, int index) const {
        const tinygltf::Accessor& acc = accessor(where, index);
        if (acc.type != TINYGLTF_TYPE_SCALAR ||
            (acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
             acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
             acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)) {
            fail(where, "indices accessor " + std::to_string(index) + " must be an unsigned SCALAR");
        }
        // Sparse index data is read through the float path: indices up to 2^24
        // are exact there, and sparse indices are rare enough not to need more.
        if (acc.sparse.isSparse) {
            std::vector<float> f = read_floats(where, index, 1);
            return std::vector<std::uint32_t>(f.begin(), f.end());
        }
        const int size = tinygltf::GetComponentSizeInBytes(std::uint32_t(acc.componentType));
        if (acc.bufferView < 0) {
            if (acc.count > max_elements_without_data) fail(where, "indices accessor " + std::to_string(index) + " has no data");
            return std::vector<std::uint32_t>(acc.count);
        }
        const View view = checked_view(where, acc.bufferView, acc.byteOffset, acc.count, std::size_t(size), stride_of(where, acc.bufferView));
        std::vector<std::uint32_t> out(acc.count);
        for (std::size_t i = 0; i < acc.count; ++i) out[i] = component_to_index(view.base + i * view.stride, acc.componentType);
        return out;
    }

    // ---- textures and materials -----------------------------------------

    static Wrap to_wrap(int mode) {
        switch (mode) {
            case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return Wrap::clamp_to_edge;
            case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return Wrap::mirrored_repeat;
            default: return Wrap::repeat;
        }
    }

    static Sampler to_sampler(const tinygltf::Sampler& s) {
        Sampler out;
        out.wrap_s = to_wrap(s.wrapS);
        out.wrap_t = to_wrap(s.wrapT);
        out.mag = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST ? Filter::nearest : Filter::linear;
        switch (s.minFilter) {
            case TINYGLTF_TEXTURE_FILTER_NEAREST: out.min = Filter::nearest; out.mipmaps = false; break;
            case TINYGLTF_TEXTURE_FILTER_LINEAR: out.min = Filter::linear; out.mipmaps = false; break;
            case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST: out.min = Filter::nearest; out.mip = Filter::nearest; break;
            case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST: out.min = Filter::linear; out.mip = Filter::nearest; break;
            case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR: out.min = Filter::nearest; out.mip = Filter::linear; break;
            default: out.min = Filter::linear; out.mip = Filter::linear; break;  // trilinear when unspecified
        }
        return out;
    }

    void load_textures() {
        texture_of_gltf_texture_.assign(model_.textures.size(), -1);
        for (std::size_t t = 0; t < model_.textures.size(); ++t) {
            const tinygltf::Texture& tex = model_.textures[t];
            const std::string where = "textures[" + std::to_string(t) + "]";
            if (tex.source < 0) continue;  // no image (e.g. only an extension source): sampled as white
            if (std::size_t(tex.source) >= model_.images.size()) fail(where, "source image does not exist");
            const tinygltf::Image& img = model_.images[std::size_t(tex.source)];
            if (img.width <= 0 || img.height <= 0 || img.image.empty()) {
                fail("images[" + std::to_string(tex.source) + "]", "image '" + img.uri + "' could not be decoded");
            }
            Sampler sampler;
            if (tex.sampler >= 0 && std::size_t(tex.sampler) < model_.samplers.size()) {
                sampler = to_sampler(model_.samplers[std::size_t(tex.sampler)]);
            }
            const std::size_t pixels = std::size_t(img.width) * std::size_t(img.height);
            const int comp = img.component;
            const int bytes = img.bits == 16 ? 2 : 1;
            if (comp < 1 || comp > 4 || img.image.size() < pixels * std::size_t(comp * bytes)) {
                fail("images[" + std::to_string(tex.source) + "]", "decoded image data is shorter than its size says");
            }
            std::vector<std::uint8_t> rgba(pixels * 4);
            for (std::size_t i = 0; i < pixels; ++i) {
                std::uint8_t c[4] = {0, 0, 0, 255};
                for (int k = 0; k < comp; ++k) {
                    // 16-bit images keep their high byte: base colour is 8-bit sRGB in practice.
                    const std::size_t at = (i * std::size_t(comp) + std::size_t(k)) * std::size_t(bytes);
                    c[k] = bytes == 2 ? img.image[at + 1] : img.image[at];
                }
                if (comp <= 2) {  // grey (+ alpha)
                    const std::uint8_t a = comp == 2 ? c[1] : 255;
                    c[1] = c[2] = c[0];
                    c[3] = a;
                }
                std::memcpy(&rgba[i * 4], c, 4);
            }
            texture_of_gltf_texture_[t] = int(scene_.textures.size());
            std::string name = !img.name.empty() ? img.name : !img.uri.empty() ? img.uri : "image " + std::to_string(tex.source);
            if (name.size() > 64) name = "image " + std::to_string(tex.source);  // data URIs
            scene_.textures.push_back(Texture::from_srgb8(name, img.width, img.height, rgba.data(), sampler));
        }
    }

    static glm::vec4 vec4_or(const std::vector<double>& v, glm::vec4 fallback) {
        if (v.size() < 4) return fallback;
        return glm::vec4(float(v[0]), float(v[1]), float(v[2]), float(v[3]));
    }
    static glm::vec3 vec3_or(const std::vector<double>& v, glm::vec3 fallback) {
        if (v.size() < 3) return fallback;
        return glm::vec3(float(v[0]), float(v[1]), float(v[2]));
    }

    void load_materials() {
        for (std::size_t i = 0; i < model_.materials.size(); ++i) {
            const tinygltf::Material& gm = model_.materials[i];
            const auto& pbr = gm.pbrMetallicRoughness;
            MetallicRoughness mr;
            mr.base_color = vec4_or(pbr.baseColorFactor, glm::vec4(1.0f));
            mr.metallic = float(pbr.metallicFactor);
            mr.roughness = float(pbr.roughnessFactor);
            mr.emissive = vec3_or(gm.emissiveFactor, glm::vec3(0.0f));
            if (auto it = gm.extensions.find("KHR_materials_emissive_strength"); it != gm.extensions.end()) {
                const tinygltf::Value& s = it->second.Get("emissiveStrength");
                if (s.IsNumber()) mr.emissive_strength = float(s.GetNumberAsDouble());
            }
            Material m = material_from_metallic_roughness(mr);
            if (gm.extensions.count("KHR_materials_unlit")) {
                // Unlit: the base colour is shown as is, which in this model is emission.
                m.emission = glm::vec3(mr.base_color);
                m.ambient = m.diffuse = m.specular = glm::vec3(0.0f);
            }
            m.name = gm.name.empty() ? "material " + std::to_string(i) : gm.name;
            m.alpha_mode = gm.alphaMode == "BLEND" ? AlphaMode::blend
                           : gm.alphaMode == "MASK" ? AlphaMode::mask
                                                    : AlphaMode::opaque;
            m.alpha_cutoff = float(gm.alphaCutoff);
            m.double_sided = gm.doubleSided;
            const int tex = pbr.baseColorTexture.index;
            if (tex >= 0) {
                if (std::size_t(tex) >= model_.textures.size()) {
                    fail("materials[" + std::to_string(i) + "]", "baseColorTexture " + std::to_string(tex) + " does not exist");
                }
                m.base_color_texture = texture_of_gltf_texture_[std::size_t(tex)];
                m.base_color_texcoord = pbr.baseColorTexture.texCoord;
            }
            scene_.materials.push_back(std::move(m));
        }
    }

    // ---- meshes ------------------------------------------------------------

    static std::vector<std::uint32_t> to_triangle_list(int mode, std::vector<std::uint32_t> idx) {
        if (mode == TINYGLTF_MODE_TRIANGLES) {
            idx.resize(idx.size() / 3 * 3);
            return idx;
        }
        std::vector<std::uint32_t> out;
        if (idx.size() < 3) return out;
        out.reserve((idx.size() - 2) * 3);
        for (std::size_t i = 0; i + 2 < idx.size(); ++i) {
            if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
                // Odd triangles swap their first two vertices to keep the winding.
                if (i % 2 == 0) out.insert(out.end(), {idx[i], idx[i + 1], idx[i + 2]});
                else out.insert(out.end(), {idx[i + 1], idx[i], idx[i + 2]});
            } else {  // fan: (i+1, i+2, 0) as the glTF spec orders it
                out.insert(out.end(), {idx[i + 1], idx[i + 2], idx[0]});
            }
        }
        return out;
    }

    static const char* mode_name(int mode) {
        switch (mode) {
            case TINYGLTF_MODE_POINTS: return "POINTS";
            case TINYGLTF_MODE_LINE: return "LINES";
            case TINYGLTF_MODE_LINE_LOOP: return "LINE_LOOP";
            case TINYGLTF_MODE_LINE_STRIP: return "LINE_STRIP";
            default: return "an unknown mode";
        }
    }

    /// glTF: a primitive without NORMAL is flat shaded. Unwelding gives each
    /// triangle its own three vertices carrying the face normal.
    static void make_flat_normals(Primitive& p) {
        auto unweld = [&](auto& attribute) {
            using T = typename std::decay_t<decltype(attribute)>::value_type;
            if (attribute.empty()) return;
            std::vector<T> out;
            out.reserve(p.indices.size());
            for (std::uint32_t i : p.indices) out.push_back(attribute[i]);
            attribute = std::move(out);
        };
        unweld(p.positions);
        unweld(p.texcoords);
        unweld(p.colors);
        for (std::size_t i = 0; i < p.indices.size(); ++i) p.indices[i] = std::uint32_t(i);
        p.normals.assign(p.positions.size(), glm::vec3(0.0f));
        for (std::size_t t = 0; t + 2 < p.positions.size(); t += 3) {
            const glm::vec3 n = glm::cross(p.positions[t + 1] - p.positions[t], p.positions[t + 2] - p.positions[t]);
            const float len = glm::length(n);
            // A degenerate triangle keeps a zero normal; shading treats it as unlit-by-direction.
            const glm::vec3 unit = len > 0.0f && std::isfinite(len) ? n / len : glm::vec3(0.0f);
            p.normals[t] = p.normals[t + 1] = p.normals[t + 2] = unit;
        }
        p.normals_generated = true;
    }

    void load_meshes() {
        for (std::size_t m = 0; m < model_.meshes.size(); ++m) {
            const tinygltf::Mesh& gm = model_.meshes[m];
            Mesh mesh;
            mesh.name = gm.name.empty() ? "mesh " + std::to_string(m) : gm.name;
            for (std::size_t k = 0; k < gm.primitives.size(); ++k) {
                const tinygltf::Primitive& gp = gm.primitives[k];
                const std::string where = "meshes[" + std::to_string(m) + "] ('" + mesh.name + "') primitive " + std::to_string(k);
                if (gp.mode != TINYGLTF_MODE_TRIANGLES && gp.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                    gp.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
                    fail(where, std::string("mode ") + mode_name(gp.mode) + " is not supported: shade renders triangles only");
                }
                Primitive p;
                p.name = mesh.name + "/" + std::to_string(k);
                p.material = gp.material;
                if (p.material >= int(scene_.materials.size())) fail(where, "material " + std::to_string(p.material) + " does not exist");

                auto pos_it = gp.attributes.find("POSITION");
                if (pos_it == gp.attributes.end()) fail(where, "has no POSITION attribute");
                const std::vector<float> pos = read_floats(where + " POSITION", pos_it->second, 3);
                const std::size_t n = pos.size() / 3;
                p.positions.resize(n);
                for (std::size_t i = 0; i < n; ++i) p.positions[i] = glm::vec3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);

                if (auto it = gp.attributes.find("NORMAL"); it != gp.attributes.end()) {
                    const std::vector<float> v = read_floats(where + " NORMAL", it->second, 3);
                    if (v.size() / 3 != n) fail(where, "NORMAL count differs from POSITION count");
                    p.normals.resize(n);
                    for (std::size_t i = 0; i < n; ++i) p.normals[i] = glm::vec3(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
                }
                const int texcoord_set = p.material >= 0 ? scene_.materials[std::size_t(p.material)].base_color_texcoord : 0;
                if (auto it = gp.attributes.find("TEXCOORD_" + std::to_string(texcoord_set)); it != gp.attributes.end()) {
                    const std::vector<float> v = read_floats(where + " TEXCOORD", it->second, 2);
                    if (v.size() / 2 != n) fail(where, "TEXCOORD count differs from POSITION count");
                    p.texcoords.resize(n);
                    for (std::size_t i = 0; i < n; ++i) p.texcoords[i] = glm::vec2(v[2 * i], v[2 * i + 1]);
                }
                if (auto it = gp.attributes.find("COLOR_0"); it != gp.attributes.end()) {
                    const tinygltf::Accessor& acc = accessor(where + " COLOR_0", it->second);
                    const int comps = acc.type == TINYGLTF_TYPE_VEC4 ? 4 : 3;
                    const std::vector<float> v = read_floats(where + " COLOR_0", it->second, comps);
                    if (v.size() / std::size_t(comps) != n) fail(where, "COLOR_0 count differs from POSITION count");
                    p.colors.resize(n);
                    for (std::size_t i = 0; i < n; ++i) {
                        const float* c = &v[i * std::size_t(comps)];
                        p.colors[i] = glm::vec4(c[0], c[1], c[2], comps == 4 ? c[3] : 1.0f);
                    }
                }

                std::vector<std::uint32_t> idx;
                if (gp.indices >= 0) {
                    idx = read_indices(where + " indices", gp.indices);
                    for (std::uint32_t i : idx) {
                        if (i >= n) fail(where, "index " + std::to_string(i) + " is out of range (" + std::to_string(n) + " vertices)");
                    }
                } else {
                    idx.resize(n);
                    for (std::size_t i = 0; i < n; ++i) idx[i] = std::uint32_t(i);
                }
                p.indices = to_triangle_list(gp.mode, std::move(idx));
                if (p.normals.empty()) make_flat_normals(p);
                if (const std::size_t repaired = repair_normals(p)) {
                    scene_.warnings.push_back(path_.string() + ": " + where + ": " + std::to_string(repaired) +
                                              " zero, denormal, NaN or Inf normals replaced by the faces' normal");
                }
                std::size_t non_finite = 0;
                for (const glm::vec3& v : p.positions) non_finite += !std::isfinite(v.x + v.y + v.z);
                if (non_finite) {
                    scene_.warnings.push_back(path_.string() + ": " + where + ": " + std::to_string(non_finite) +
                                              " NaN or Inf positions; their triangles are not drawn");
                }
                mesh.primitives.push_back(int(scene_.primitives.size()));
                scene_.primitives.push_back(std::move(p));
            }
            scene_.meshes.push_back(std::move(mesh));
        }
    }

    // ---- lights, nodes, the default scene ----------------------------------

    void load_lights() {
        for (std::size_t i = 0; i < model_.lights.size(); ++i) {
            const tinygltf::Light& gl = model_.lights[i];
            Light l;
            l.name = gl.name.empty() ? "light " + std::to_string(i) : gl.name;
            if (gl.type == "directional") l.type = LightType::directional;
            else if (gl.type == "point") l.type = LightType::point;
            else if (gl.type == "spot") l.type = LightType::spot;
            else fail("KHR_lights_punctual.lights[" + std::to_string(i) + "]", "unknown light type '" + gl.type + "'");
            const glm::vec3 colour = vec3_or(gl.color, glm::vec3(1.0f)) * float(gl.intensity);
            l.ambient = glm::vec3(0.0f);
            l.diffuse = l.specular = colour;
            l.falloff = Falloff::inverse_square;
            l.range = float(gl.range);
            if (l.type == LightType::spot) {
                l.spot_shape = SpotShape::smooth_cone;
                l.inner_cone = float(gl.spot.innerConeAngle);
                l.outer_cone = float(gl.spot.outerConeAngle);
            }
            gltf_lights_.push_back(l);
        }
    }

    void load_nodes() {
        scene_.nodes.resize(model_.nodes.size());
        for (std::size_t i = 0; i < model_.nodes.size(); ++i) {
            const tinygltf::Node& gn = model_.nodes[i];
            Node& node = scene_.nodes[i];
            const std::string where = "nodes[" + std::to_string(i) + "]";
            node.name = gn.name.empty() ? "node " + std::to_string(i) : gn.name;
            node.mesh = gn.mesh;
            node.camera = gn.camera;
            if (gn.mesh >= int(model_.meshes.size())) fail(where, "mesh " + std::to_string(gn.mesh) + " does not exist");
            if (gn.camera >= int(model_.cameras.size())) fail(where, "camera " + std::to_string(gn.camera) + " does not exist");
            if (auto it = gn.extensions.find("KHR_lights_punctual"); it != gn.extensions.end()) {
                const tinygltf::Value& light = it->second.Get("light");
                if (light.IsInt()) node.light = light.GetNumberAsInt();
                if (node.light >= int(gltf_lights_.size())) fail(where, "light " + std::to_string(node.light) + " does not exist");
            }
            for (int child : gn.children) {
                if (child < 0 || std::size_t(child) >= model_.nodes.size()) {
                    fail(where, "child " + std::to_string(child) + " does not exist");
                }
            }
            node.children = gn.children;
        }
    }

    static glm::mat4 local_transform(const tinygltf::Node& n) {
        if (n.matrix.size() == 16) {
            glm::dmat4 m = glm::make_mat4(n.matrix.data());  // column-major, as glTF stores it
            return glm::mat4(m);
        }
        glm::dvec3 t(0.0), s(1.0);
        glm::dquat r(1.0, 0.0, 0.0, 0.0);
        if (n.translation.size() == 3) t = glm::dvec3(n.translation[0], n.translation[1], n.translation[2]);
        if (n.scale.size() == 3) s = glm::dvec3(n.scale[0], n.scale[1], n.scale[2]);
        if (n.rotation.size() == 4) r = glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
        glm::dmat4 m = glm::translate(glm::dmat4(1.0), t) * glm::mat4_cast(r) * glm::scale(glm::dmat4(1.0), s);
        return glm::mat4(m);
    }

    void place_default_scene() {
        scene_.scene_count = int(model_.scenes.size());
        std::vector<int> roots;
        if (!model_.scenes.empty()) {
            scene_.scene_index = model_.defaultScene >= 0 ? model_.defaultScene : 0;
            if (std::size_t(scene_.scene_index) >= model_.scenes.size()) fail("scene", "default scene does not exist");
            roots = model_.scenes[std::size_t(scene_.scene_index)].nodes;
        } else {
            // No scene: every node that is nobody's child is a root.
            std::vector<bool> is_child(model_.nodes.size(), false);
            for (const auto& n : model_.nodes) for (int c : n.children) is_child[std::size_t(c)] = true;
            for (std::size_t i = 0; i < model_.nodes.size(); ++i) if (!is_child[i]) roots.push_back(int(i));
        }
        std::vector<int> state(model_.nodes.size(), 0);  // 0 unseen, 1 on the path, 2 done
        std::function<void(int, const glm::mat4&)> visit = [&](int index, const glm::mat4& parent) {
            if (index < 0 || std::size_t(index) >= model_.nodes.size()) fail("scenes", "node " + std::to_string(index) + " does not exist");
            if (state[std::size_t(index)] == 1) fail("nodes[" + std::to_string(index) + "]", "the node graph has a cycle through this node");
            state[std::size_t(index)] = 1;
            const tinygltf::Node& gn = model_.nodes[std::size_t(index)];
            const Node& node = scene_.nodes[std::size_t(index)];
            const glm::mat4 world = parent * local_transform(gn);
            if (node.mesh >= 0) scene_.instances.push_back({node.mesh, index, world});
            if (node.camera >= 0) place_camera(node.camera, world);
            if (node.light >= 0) place_light(node.light, world);
            for (int c : gn.children) visit(c, world);
            state[std::size_t(index)] = 2;
        };
        for (int r : roots) visit(r, glm::mat4(1.0f));
    }

    void place_camera(int index, const glm::mat4& world) {
        const tinygltf::Camera& gc = model_.cameras[std::size_t(index)];
        Camera c;
        c.name = gc.name.empty() ? "camera " + std::to_string(index) : gc.name;
        if (gc.type == "orthographic") {
            c.projection = Projection::orthographic;
            c.xmag = float(gc.orthographic.xmag);
            c.ymag = float(gc.orthographic.ymag);
            c.znear = float(gc.orthographic.znear);
            c.zfar = float(gc.orthographic.zfar);
        } else {
            c.projection = Projection::perspective;
            c.yfov = float(gc.perspective.yfov);
            c.aspect = float(gc.perspective.aspectRatio);
            c.znear = float(gc.perspective.znear);
            c.zfar = float(gc.perspective.zfar);
        }
        c.world_from_camera = world;
        scene_.cameras.push_back(c);
    }

    void place_light(int index, const glm::mat4& world) {
        Light l = gltf_lights_[std::size_t(index)];
        l.position = glm::vec3(world * glm::vec4(0, 0, 0, 1));
        const glm::vec3 d = glm::vec3(world * glm::vec4(0, 0, -1, 0));
        l.direction = glm::length(d) > 0.0f ? glm::normalize(d) : glm::vec3(0, 0, -1);
        scene_.lights.push_back(l);
    }

    const std::filesystem::path& path_;
    const tinygltf::Model& model_;
    Scene& scene_;
    std::vector<int> texture_of_gltf_texture_;
    std::vector<Light> gltf_lights_;
};

/// External files (buffers, images) may only come from the scene's own folder or
/// below it: a URI like ../../etc/passwd is refused, not read.
struct Sandbox {
    std::filesystem::path root;
    std::string refused;  ///< the first URI refused, for the message
    std::vector<Scene::SourceFile> read;  ///< what was read, relative to root
};

bool sandboxed_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
    auto* sandbox = static_cast<Sandbox*>(user);
    std::error_code ec;
    const std::filesystem::path file = std::filesystem::weakly_canonical(path, ec);
    const std::filesystem::path rel = file.lexically_relative(sandbox->root);
    if (ec || rel.empty() || *rel.begin() == "..") {
        if (sandbox->refused.empty()) sandbox->refused = path;
        if (err) *err += "refused to read '" + path + "': it is outside the scene's folder\n";
        return false;
    }
    // Read here rather than by tinygltf's reader, which takes a folder for a file of
    // size 2^63 − 1 and asks for that much memory.
    if (!std::filesystem::is_regular_file(file, ec)) {
        if (err) *err += "'" + path + "' is not a file\n";
        return false;
    }
    const std::uintmax_t size = std::filesystem::file_size(file, ec);
    if (ec || size > max_external_file_bytes) {
        if (err) *err += "'" + path + "' is larger than shade reads (" + std::to_string(max_external_file_bytes >> 30) + " GiB)\n";
        return false;
    }
    std::ifstream in(file, std::ios::binary);
    out->resize(std::size_t(size));
    if (!in.read(reinterpret_cast<char*>(out->data()), std::streamsize(size))) {
        if (err) *err += "cannot read '" + path + "'\n";
        return false;
    }
    sandbox->read.push_back({rel.generic_string(), OIIO::farmhash::Fingerprint64(reinterpret_cast<const char*>(out->data()), out->size())});
    return true;
}

}  // namespace

Scene load_gltf(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        throw InputError(stage, path.string() + ": no such file");
    }
    tinygltf::TinyGLTF gltf;
    Sandbox sandbox;
    sandbox.root = std::filesystem::weakly_canonical(std::filesystem::absolute(path)).parent_path();
    gltf.SetFsCallbacks({&tinygltf::FileExists, &tinygltf::ExpandFilePath, &sandboxed_read, &tinygltf::WriteWholeFile, &sandbox});
    tinygltf::Model model;
    std::string err, warn;
    const std::string ext = path.extension().string();
    const bool binary = ext == ".glb" || ext == ".GLB";
    if (!binary && ext != ".gltf" && ext != ".GLTF") throw InputError(stage, path.string() + ": expected a .gltf or .glb file");
    bool ok = false;
    try {
        ok = binary ? gltf.LoadBinaryFromFile(&model, &err, &warn, path.string())
                    : gltf.LoadASCIIFromFile(&model, &err, &warn, path.string());
    } catch (const std::bad_alloc&) {
        throw InputError(stage, path.string() + ": the file asks for more memory than there is");
    } catch (const std::exception& e) {
        // tinygltf itself can throw on some malformed files (found by fuzz_gltf).
        throw InputError(stage, path.string() + ": malformed glTF (" + e.what() + ")");
    }
    if (!sandbox.refused.empty()) {
        throw InputError(stage, path.string() + ": refused to read '" + sandbox.refused + "': URIs must stay inside the scene's folder");
    }
    if (!ok) {
        std::string message = err.empty() ? "tinygltf could not parse the file" : err;
        if (message.rfind("[json.exception", 0) == 0 && message.find("] ") != std::string::npos) {
            message = "invalid JSON: " + message.substr(message.find("] ") + 2);
        }
        while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
        std::replace(message.begin(), message.end(), '\n', ' ');  // InputError makes the rest printable
        throw InputError(stage, path.string() + ": " + message);
    }
    Scene scene;
    scene.path = path;
    scene.files_read = sandbox.read;
    try {
        Loader(path, model, scene).load();
    } catch (const std::out_of_range& e) {
        // Every index is checked where it is read; this is the backstop for one that was not.
        throw InputError(stage, path.string() + ": an index in the file points past the end of its array (" + e.what() + ")");
    } catch (const std::bad_alloc&) {
        throw InputError(stage, path.string() + ": the file asks for more memory than there is");
    }
    return scene;
}

}  // namespace shade
