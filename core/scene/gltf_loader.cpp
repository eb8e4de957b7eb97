// glTF 2.0 loading through tinygltf. This is the only translation unit that
// includes tiny_gltf.h (a heavy header); Debian ships tinygltf's implementation
// compiled in libtinygltf.so, so no TINYGLTF_IMPLEMENTATION here.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <thread>

#include <stb/stb_image.h>  // stb_image decodes for tinygltf; its header check is used before decoding
#include <tiny_gltf.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "core/scene/gltf_integers.h"
#include "core/scene/scene.h"
#include "core/scene/scene_files.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace shade {
namespace {

constexpr const char* stage = "scene";
/// An accessor with no bufferView is all zeros (plus sparse values); more than this
/// many such elements is taken for a hostile count, not allocated.
constexpr std::size_t max_elements_without_data = std::size_t(1) << 26;
/// Larger textures are refused: a 16384² texture already takes 5.3 GiB as float RGBA with
/// its mipmaps, and it is the largest side GPUs commonly sample.
constexpr int max_texture_side = 16384;

/// Every extension the loader models; anything else the file uses is reported.
constexpr const char* modelled_extensions[] = {"KHR_lights_punctual",
                                               "KHR_materials_emissive_strength",
                                               "KHR_materials_unlit",
                                               "KHR_texture_transform",
                                               "KHR_mesh_quantization",
                                               "EXT_mesh_gpu_instancing",
                                               "KHR_materials_pbrSpecularGlossiness",
                                               "KHR_materials_specular"};

bool modelled(const std::string& ext) {
    return std::find(std::begin(modelled_extensions), std::end(modelled_extensions), ext) !=
           std::end(modelled_extensions);
}
bool material_extension_modelled(const std::string& ext) {
    return ext == "KHR_materials_emissive_strength" || ext == "KHR_materials_unlit" ||
           ext == "KHR_materials_pbrSpecularGlossiness" || ext == "KHR_materials_specular";
}

class Loader {
public:
    Loader(const std::filesystem::path& path, tinygltf::Model& model, Scene& scene)
        : path_(path), model_(model), scene_(scene) {}

    void load() {
        check_required_extensions();
        scene_.encoded_images.resize(model_.images.size());
        load_materials();  // the images their slots use, kept encoded (Scene::pending_textures)
        load_meshes();
        load_lights();
        load_nodes();
        place_default_scene();
        report_unmodelled();
        scene_.world_bounds = compute_world_bounds(scene_);
    }

private:
    [[noreturn]] void fail(const std::string& where, const std::string& what) const {
        throw InputError(stage, path_.string() + ": " + where + ": " + what);
    }

    /// What the file uses and the render leaves out: one warning per feature and place.
    void ignore(const std::string& feature, const std::string& where, const std::string& consequence) const {
        for (const Scene::Ignored& i : scene_.ignored) {
            if (i.feature == feature && i.where == where) return;
        }
        scene_.ignored.push_back({feature, where});
        scene_.warnings.push_back(path_.string() + ": " + where + ": " + feature + " is not modelled (" + consequence +
                                  ")");
    }

    void check_required_extensions() const {
        for (const std::string& ext : model_.extensionsRequired) {
            if (modelled(ext)) continue;
            std::string why = "it is required by the file but not supported";
            if (ext == "KHR_draco_mesh_compression" || ext == "EXT_meshopt_compression") {
                why += " (compressed meshes: decompress the file first, e.g. with gltf-transform)";
            }
            fail("extensionsRequired", "extension '" + ext + "': " + why);
        }
    }

    /// Extensions the file lists as used that no loader step met (and so no warning
    /// has named yet), skins and animations.
    void report_unmodelled() const {
        for (const std::string& ext : model_.extensionsUsed) {
            if (modelled(ext)) continue;
            const bool named = std::any_of(scene_.ignored.begin(), scene_.ignored.end(),
                                           [&](const Scene::Ignored& i) { return i.feature == ext; });
            if (!named) ignore(ext, "extensionsUsed", "nothing of it is drawn");
        }
        if (!model_.animations.empty()) {
            ignore("animation", "animations (" + std::to_string(model_.animations.size()) + ")",
                   "the scene is drawn as its nodes place it");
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
            default:
                return 0.0f;
        }
    }

    static std::uint32_t component_to_index(const unsigned char* p, int component_type) {
        switch (component_type) {
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
                return *p;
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
            default:
                return 0;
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
            view = checked_view(where, acc.bufferView, acc.byteOffset, acc.count, element_size,
                                stride_of(where, acc.bufferView));
        } else if (acc.count > max_elements_without_data) {
            fail(where,
                 "accessor " + std::to_string(index) + " has " + std::to_string(acc.count) + " elements and no data");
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
            const View idx =
                checked_view(where + " sparse indices", acc.sparse.indices.bufferView,
                             std::size_t(acc.sparse.indices.byteOffset), count, std::size_t(index_size), 0);
            const View val = checked_view(where + " sparse values", acc.sparse.values.bufferView,
                                          std::size_t(acc.sparse.values.byteOffset), count, element_size, 0);
            for (std::size_t s = 0; s < count; ++s) {
                const std::uint32_t target =
                    component_to_index(idx.base + s * idx.stride, acc.sparse.indices.componentType);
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
        if (acc.type != TINYGLTF_TYPE_SCALAR || (acc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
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
            if (acc.count > max_elements_without_data)
                fail(where, "indices accessor " + std::to_string(index) + " has no data");
            return std::vector<std::uint32_t>(acc.count);
        }
        const View view = checked_view(where, acc.bufferView, acc.byteOffset, acc.count, std::size_t(size),
                                       stride_of(where, acc.bufferView));
        std::vector<std::uint32_t> out(acc.count);
        for (std::size_t i = 0; i < acc.count; ++i)
            out[i] = component_to_index(view.base + i * view.stride, acc.componentType);
        return out;
    }

    // ---- textures and materials -----------------------------------------

    static Wrap to_wrap(int mode) {
        switch (mode) {
            case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
                return Wrap::clamp_to_edge;
            case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
                return Wrap::mirrored_repeat;
            default:
                return Wrap::repeat;
        }
    }

    static Sampler to_sampler(const tinygltf::Sampler& s) {
        Sampler out;
        out.wrap_s = to_wrap(s.wrapS);
        out.wrap_t = to_wrap(s.wrapT);
        out.mag = s.magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST ? Filter::nearest : Filter::linear;
        switch (s.minFilter) {
            case TINYGLTF_TEXTURE_FILTER_NEAREST:
                out.min = Filter::nearest;
                out.mipmaps = false;
                break;
            case TINYGLTF_TEXTURE_FILTER_LINEAR:
                out.min = Filter::linear;
                out.mipmaps = false;
                break;
            case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_NEAREST:
                out.min = Filter::nearest;
                out.mip = Filter::nearest;
                break;
            case TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_NEAREST:
                out.min = Filter::linear;
                out.mip = Filter::nearest;
                break;
            case TINYGLTF_TEXTURE_FILTER_NEAREST_MIPMAP_LINEAR:
                out.min = Filter::nearest;
                out.mip = Filter::linear;
                break;
            default:
                out.min = Filter::linear;
                out.mip = Filter::linear;
                break;  // trilinear when unspecified
        }
        return out;
    }

    /// Images are kept encoded at parse time (keep_encoded) and decoded after the
    /// plan, only those a slot the render reads needs (decode_textures). Here an
    /// image's header is checked, and its bytes move to the scene.
    Scene::PendingTexture pending_image(const std::string& where, int index) {
        if (index < 0 || std::size_t(index) >= model_.images.size())
            fail(where, "source image " + std::to_string(index) + " does not exist");
        tinygltf::Image& encoded = model_.images[std::size_t(index)];
        const std::string name = "images[" + std::to_string(index) + "]" +
                                 (encoded.uri.empty() || encoded.uri.size() > 64 ? "" : " ('" + encoded.uri + "')");
        std::vector<unsigned char>& bytes = scene_.encoded_images[std::size_t(index)];
        if (bytes.empty()) bytes = std::move(encoded.image);
        if (bytes.empty()) fail(where, name + " has no data");
        Scene::PendingTexture pending;
        pending.image = index;
        pending.what = path_.string() + ": " + where + ": " + name;
        // Refused by its header before a decoder is asked for gigabytes (the decoder
        // would only say "unknown image format").
        int channels = 0;
        if (bytes.size() > std::size_t(std::numeric_limits<int>::max()) ||
            !stbi_info_from_memory(bytes.data(), int(bytes.size()), &pending.width, &pending.height, &channels)) {
            fail(where, name + " could not be decoded (shade reads PNG, JPEG, BMP, GIF, TGA, PSD, HDR and PNM images)");
        }
        if (pending.width > max_texture_side || pending.height > max_texture_side) {
            fail(where, name + " is " + std::to_string(pending.width) + "×" + std::to_string(pending.height) +
                            " pixels; shade reads textures up to " + std::to_string(max_texture_side) + " on a side");
        }
        return pending;
    }

    /// The texture of glTF texture `index` for a slot: decoded from sRGB for colour
    /// slots, as stored for data slots. -1 when the texture has no core image.
    int texture_for(const std::string& where, int index, MapSlot map) {
        if (index < 0 || std::size_t(index) >= model_.textures.size())
            fail(where, "texture " + std::to_string(index) + " does not exist");
        const bool srgb = slot_is_srgb(map);
        const auto key = std::make_pair(index, srgb);
        if (auto it = texture_cache_.find(key); it != texture_cache_.end()) return it->second;
        const tinygltf::Texture& tex = model_.textures[std::size_t(index)];
        if (tex.source < 0) {
            std::string source = "an extension's image";
            for (const auto& [name, value] : tex.extensions) source = name;
            ignore(source + " texture source", where + " (textures[" + std::to_string(index) + "])",
                   "the slot is left empty");
            return texture_cache_[key] = -1;
        }
        Scene::PendingTexture pending = pending_image(where, tex.source);
        pending.srgb = srgb;
        Sampler sampler;
        if (tex.sampler >= 0 && std::size_t(tex.sampler) < model_.samplers.size()) {
            sampler = to_sampler(model_.samplers[std::size_t(tex.sampler)]);
        }
        const tinygltf::Image& encoded = model_.images[std::size_t(tex.source)];
        std::string name = !encoded.name.empty()  ? encoded.name
                           : !encoded.uri.empty() ? encoded.uri
                                                  : "image " + std::to_string(tex.source);
        if (name.size() > 64) name = "image " + std::to_string(tex.source);  // data URIs
        Texture texture;
        texture.name = name + (srgb ? "" : " (linear)");
        texture.sampler = sampler;
        pending.texture = int(scene_.textures.size());
        scene_.textures.push_back(std::move(texture));
        scene_.pending_textures.push_back(std::move(pending));
        return texture_cache_[key] = int(scene_.textures.size() - 1);
    }

    static glm::vec4 vec4_or(const std::vector<double>& v, glm::vec4 fallback) {
        if (v.size() < 4) return fallback;
        return glm::vec4(float(v[0]), float(v[1]), float(v[2]), float(v[3]));
    }
    static glm::vec3 vec3_or(const std::vector<double>& v, glm::vec3 fallback) {
        if (v.size() < 3) return fallback;
        return glm::vec3(float(v[0]), float(v[1]), float(v[2]));
    }
    static float number_or(const tinygltf::Value& object, const char* key, float fallback) {
        if (!object.IsObject() || !object.Has(key)) return fallback;
        const tinygltf::Value& v = object.Get(key);
        return v.IsNumber() ? float(v.GetNumberAsDouble()) : fallback;
    }
    static glm::vec4 numbers_or(const tinygltf::Value& object, const char* key, glm::vec4 fallback, int count) {
        if (!object.IsObject() || !object.Has(key)) return fallback;
        const tinygltf::Value& v = object.Get(key);
        if (!v.IsArray() || int(v.ArrayLen()) != count) return fallback;
        for (int i = 0; i < count; ++i)
            fallback[i] = v.Get(i).IsNumber() ? float(v.Get(i).GetNumberAsDouble()) : fallback[i];
        return fallback;
    }

    /// A textureInfo: its texture for the slot, TEXCOORD_n and KHR_texture_transform.
    TextureSlot read_slot(const std::string& where, int index, int texcoord, const tinygltf::ExtensionMap& extensions,
                          MapSlot map) {
        TextureSlot slot;
        if (index < 0) return slot;
        if (auto it = extensions.find("KHR_texture_transform"); it != extensions.end()) {
            const tinygltf::Value& t = it->second;
            const glm::vec4 offset = numbers_or(t, "offset", glm::vec4(0.0f), 2);
            const glm::vec4 scale = numbers_or(t, "scale", glm::vec4(1.0f), 2);
            slot.uv_transform = texture_transform(glm::vec2(offset), number_or(t, "rotation", 0.0f), glm::vec2(scale));
            slot.transformed = true;
            if (t.Has("texCoord") && t.Get("texCoord").IsInt()) texcoord = t.Get("texCoord").GetNumberAsInt();
        }
        if (texcoord != 0 && texcoord != 1) {
            ignore("TEXCOORD_" + std::to_string(texcoord), where,
                   "shade reads TEXCOORD_0 and TEXCOORD_1; the slot is left empty");
            return slot;
        }
        slot.texcoord = texcoord;
        slot.texture = texture_for(where, index, map);
        return slot;
    }

    /// A textureInfo held in an extension (a JSON object rather than a tinygltf struct).
    TextureSlot read_slot(const std::string& where, const tinygltf::Value& info, MapSlot map) {
        if (!info.IsObject() || !info.Has("index") || !info.Get("index").IsInt()) return {};
        tinygltf::ExtensionMap extensions;
        if (info.Has("extensions") && info.Get("extensions").IsObject()) {
            const tinygltf::Value& e = info.Get("extensions");
            for (const std::string& key : e.Keys()) extensions[key] = e.Get(key);
        }
        const int texcoord =
            info.Has("texCoord") && info.Get("texCoord").IsInt() ? info.Get("texCoord").GetNumberAsInt() : 0;
        return read_slot(where, info.Get("index").GetNumberAsInt(), texcoord, extensions, map);
    }

    GltfMaterialInputs material_inputs(const tinygltf::Material& gm, const std::string& where) {
        const auto& pbr = gm.pbrMetallicRoughness;
        GltfMaterialInputs in;
        in.base_color = vec4_or(pbr.baseColorFactor, glm::vec4(1.0f));
        in.metallic = float(pbr.metallicFactor);
        in.roughness = float(pbr.roughnessFactor);
        in.emissive = vec3_or(gm.emissiveFactor, glm::vec3(0.0f));
        in.normal_scale = float(gm.normalTexture.scale);
        in.occlusion_strength = float(gm.occlusionTexture.strength);
        auto slot_where = [&](const char* name) { return where + " " + name; };
        in.map(MapSlot::normal) = read_slot(slot_where("normalTexture"), gm.normalTexture.index,
                                            gm.normalTexture.texCoord, gm.normalTexture.extensions, MapSlot::normal);
        in.map(MapSlot::occlusion) =
            read_slot(slot_where("occlusionTexture"), gm.occlusionTexture.index, gm.occlusionTexture.texCoord,
                      gm.occlusionTexture.extensions, MapSlot::occlusion);
        in.map(MapSlot::emissive) =
            read_slot(slot_where("emissiveTexture"), gm.emissiveTexture.index, gm.emissiveTexture.texCoord,
                      gm.emissiveTexture.extensions, MapSlot::emissive);
        if (auto it = gm.extensions.find("KHR_materials_emissive_strength"); it != gm.extensions.end()) {
            in.emissive *= number_or(it->second, "emissiveStrength", 1.0f);
        }
        if (auto it = gm.extensions.find("KHR_materials_pbrSpecularGlossiness"); it != gm.extensions.end()) {
            // The extension replaces metallic-roughness (its inputs are the lecture's own).
            const tinygltf::Value& sg = it->second;
            in.workflow = Workflow::specular_glossiness;
            in.base_color = numbers_or(sg, "diffuseFactor", glm::vec4(1.0f), 4);
            in.specular_color = glm::vec3(numbers_or(sg, "specularFactor", glm::vec4(1.0f), 3));
            in.roughness = 1.0f - number_or(sg, "glossinessFactor", 1.0f);
            in.metallic = 0.0f;
            if (sg.Has("diffuseTexture"))
                in.map(MapSlot::base_color) =
                    read_slot(slot_where("diffuseTexture"), sg.Get("diffuseTexture"), MapSlot::base_color);
            if (sg.Has("specularGlossinessTexture")) {
                in.map(MapSlot::specular_glossiness) =
                    read_slot(slot_where("specularGlossinessTexture"), sg.Get("specularGlossinessTexture"),
                              MapSlot::specular_glossiness);
            }
            return in;
        }
        in.map(MapSlot::base_color) =
            read_slot(slot_where("baseColorTexture"), pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord,
                      pbr.baseColorTexture.extensions, MapSlot::base_color);
        in.map(MapSlot::metallic_roughness) =
            read_slot(slot_where("metallicRoughnessTexture"), pbr.metallicRoughnessTexture.index,
                      pbr.metallicRoughnessTexture.texCoord, pbr.metallicRoughnessTexture.extensions,
                      MapSlot::metallic_roughness);
        if (auto it = gm.extensions.find("KHR_materials_specular"); it != gm.extensions.end()) {
            const tinygltf::Value& s = it->second;
            in.specular_weight = number_or(s, "specularFactor", 1.0f);
            in.specular_color = glm::vec3(numbers_or(s, "specularColorFactor", glm::vec4(1.0f), 3));
            if (s.Has("specularTexture"))
                in.map(MapSlot::specular) =
                    read_slot(slot_where("specularTexture"), s.Get("specularTexture"), MapSlot::specular);
            if (s.Has("specularColorTexture")) {
                in.map(MapSlot::specular_color) = read_slot(slot_where("specularColorTexture"),
                                                            s.Get("specularColorTexture"), MapSlot::specular_color);
            }
        }
        if (gm.extensions.count("KHR_materials_unlit")) in.workflow = Workflow::unlit;
        return in;
    }

    void load_materials() {
        for (std::size_t i = 0; i < model_.materials.size(); ++i) {
            const tinygltf::Material& gm = model_.materials[i];
            const std::string name = gm.name.empty() ? "material " + std::to_string(i) : gm.name;
            const std::string where = "materials[" + std::to_string(i) + "] ('" + name + "')";
            for (const auto& [ext, value] : gm.extensions) {
                if (!material_extension_modelled(ext)) ignore(ext, where, "the material is drawn without it");
            }
            const GltfMaterialInputs in = material_inputs(gm, where);
            Material m = material_from_gltf(in);
            m.name = name;
            m.alpha_mode = gm.alphaMode == "BLEND"  ? AlphaMode::blend
                           : gm.alphaMode == "MASK" ? AlphaMode::mask
                                                    : AlphaMode::opaque;
            m.alpha_cutoff = float(gm.alphaCutoff);
            m.double_sided = gm.doubleSided;
            const TextureSlot& base = in.map(MapSlot::base_color);
            m.base_color_texture = base.texture;
            m.base_color_texcoord = base.texcoord;
            scene_.materials.push_back(std::move(m));
        }
    }

    // ---- meshes ------------------------------------------------------------

    static const char* mode_name(int mode) {
        switch (mode) {
            case TINYGLTF_MODE_POINTS:
                return "POINTS";
            case TINYGLTF_MODE_LINE:
                return "LINES";
            case TINYGLTF_MODE_LINE_LOOP:
                return "LINE_LOOP";
            case TINYGLTF_MODE_LINE_STRIP:
                return "LINE_STRIP";
            default:
                return "an unknown mode";
        }
    }

    /// An attribute of `count` elements of `components` floats, or empty when absent.
    std::vector<float> attribute(const std::string& where, const std::map<std::string, int>& attributes,
                                 const std::string& name, int components, std::size_t count) const {
        auto it = attributes.find(name);
        if (it == attributes.end()) return {};
        std::vector<float> v = read_floats(where + " " + name, it->second, components);
        if (v.size() / std::size_t(components) != count) fail(where, name + " count differs from POSITION count");
        return v;
    }

    template <typename V>
    static std::vector<V> as_vectors(const std::vector<float>& v) {
        constexpr int n = V::length();
        std::vector<V> out(v.size() / n);
        for (std::size_t i = 0; i < out.size(); ++i) {
            for (int c = 0; c < n; ++c) out[i][c] = v[i * n + std::size_t(c)];
        }
        return out;
    }

    /// Morph targets at the given weights: position, normal and tangent displacements
    /// added, weighted (glTF 2.0, 3.7.2.2).
    void apply_morph_targets(const std::string& where, const tinygltf::Primitive& gp,
                             const std::vector<double>& weights, Primitive& p) const {
        if (gp.targets.empty()) return;
        const std::size_t n = p.positions.size();
        for (std::size_t t = 0; t < gp.targets.size() && t < weights.size(); ++t) {
            const float w = float(weights[t]);
            if (w == 0.0f) continue;
            const std::string at = where + " targets[" + std::to_string(t) + "]";
            const std::vector<float> dp = attribute(at, gp.targets[t], "POSITION", 3, n);
            for (std::size_t i = 0; i < dp.size() / 3; ++i)
                p.positions[i] += w * glm::vec3(dp[3 * i], dp[3 * i + 1], dp[3 * i + 2]);
            const std::vector<float> dn = attribute(at, gp.targets[t], "NORMAL", 3, n);
            if (!p.normals.empty()) {
                for (std::size_t i = 0; i < dn.size() / 3; ++i)
                    p.normals[i] += w * glm::vec3(dn[3 * i], dn[3 * i + 1], dn[3 * i + 2]);
            }
            const std::vector<float> dt = attribute(at, gp.targets[t], "TANGENT", 3, n);
            if (!p.tangents.empty()) {
                for (std::size_t i = 0; i < dt.size() / 3; ++i)
                    p.tangents[i] += glm::vec4(w * glm::vec3(dt[3 * i], dt[3 * i + 1], dt[3 * i + 2]), 0.0f);
            }
        }
        // Blended normals and tangents are no longer unit.
        for (glm::vec3& v : p.normals) {
            const float len = glm::length(v);
            if (len > 0.0f && std::isfinite(len)) v /= len;
        }
        for (glm::vec4& v : p.tangents) {
            const float len = glm::length(glm::vec3(v));
            if (len > 0.0f && std::isfinite(len)) v = glm::vec4(glm::vec3(v) / len, v.w);
        }
    }

    Primitive load_primitive(const tinygltf::Primitive& gp, const std::string& where, const std::string& name,
                             const std::vector<double>& weights) const {
        Primitive p;
        p.name = name;
        p.material = gp.material;
        if (p.material >= int(scene_.materials.size()))
            fail(where, "material " + std::to_string(p.material) + " does not exist");

        if (!gp.attributes.count("POSITION")) fail(where, "has no POSITION attribute");
        p.positions = as_vectors<glm::vec3>(read_floats(where + " POSITION", gp.attributes.at("POSITION"), 3));
        const std::size_t n = p.positions.size();
        p.normals = as_vectors<glm::vec3>(attribute(where, gp.attributes, "NORMAL", 3, n));
        p.texcoords = as_vectors<glm::vec2>(attribute(where, gp.attributes, "TEXCOORD_0", 2, n));
        p.texcoords1 = as_vectors<glm::vec2>(attribute(where, gp.attributes, "TEXCOORD_1", 2, n));
        p.tangents = as_vectors<glm::vec4>(attribute(where, gp.attributes, "TANGENT", 4, n));
        if (auto it = gp.attributes.find("COLOR_0"); it != gp.attributes.end()) {
            const tinygltf::Accessor& acc = accessor(where + " COLOR_0", it->second);
            const int comps = acc.type == TINYGLTF_TYPE_VEC4 ? 4 : 3;
            const std::vector<float> v = attribute(where, gp.attributes, "COLOR_0", comps, n);
            p.colors.resize(n);
            for (std::size_t i = 0; i < n; ++i) {
                const float* c = &v[i * std::size_t(comps)];
                p.colors[i] = glm::vec4(c[0], c[1], c[2], comps == 4 ? c[3] : 1.0f);
            }
        }
        apply_morph_targets(where, gp, weights, p);

        std::vector<std::uint32_t> idx;
        if (gp.indices >= 0) {
            idx = read_indices(where + " indices", gp.indices);
            for (std::uint32_t i : idx) {
                if (i >= n)
                    fail(where, "index " + std::to_string(i) + " is out of range (" + std::to_string(n) + " vertices)");
            }
        } else {
            idx.resize(n);
            for (std::size_t i = 0; i < n; ++i) idx[i] = std::uint32_t(i);
        }
        p.indices = to_triangle_list(gp.mode, std::move(idx));  // TINYGLTF_MODE_* are glTF's mode numbers
        if (p.normals.empty()) make_flat_normals(p);
        if (const std::size_t repaired = repair_normals(p)) {
            scene_.warnings.push_back(path_.string() + ": " + where + ": " + std::to_string(repaired) +
                                      " zero, denormal, NaN or Inf normals replaced by the faces' normal");
        }
        // A normal map needs a tangent frame: the file's, or MikkTSpace's rule.
        const Material* material = p.material >= 0 ? &scene_.materials[std::size_t(p.material)] : nullptr;
        if (material && material->has_map(MapSlot::normal) && p.tangents.empty()) {
            generate_tangents(p, material->gltf->map(MapSlot::normal).texcoord);
        }
        std::size_t non_finite = 0;
        for (const glm::vec3& v : p.positions) non_finite += !std::isfinite(v.x + v.y + v.z);
        if (non_finite) {
            scene_.warnings.push_back(path_.string() + ": " + where + ": " + std::to_string(non_finite) +
                                      " NaN or Inf positions; their triangles are not drawn");
        }
        return p;
    }

    /// One glTF mesh at the given morph weights (the mesh's own, or a node's).
    Mesh build_mesh(std::size_t m, const std::vector<double>& weights) {
        const tinygltf::Mesh& gm = model_.meshes[m];
        Mesh mesh;
        mesh.name = gm.name.empty() ? "mesh " + std::to_string(m) : gm.name;
        for (std::size_t k = 0; k < gm.primitives.size(); ++k) {
            const tinygltf::Primitive& gp = gm.primitives[k];
            const std::string where =
                "meshes[" + std::to_string(m) + "] ('" + mesh.name + "') primitive " + std::to_string(k);
            if (gp.mode != TINYGLTF_MODE_TRIANGLES && gp.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
                gp.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
                ignore(std::string(mode_name(gp.mode)) + " primitive", where, "skipped: shade renders triangles");
                continue;
            }
            for (const auto& [ext, value] : gp.extensions) {
                // A compression extension the file does not require comes with uncompressed
                // data, which is what is drawn.
                const bool compression = ext == "KHR_draco_mesh_compression" || ext == "EXT_meshopt_compression";
                ignore(ext, where,
                       compression ? "the uncompressed attributes are drawn" : "the primitive is drawn without it");
            }
            Primitive p = load_primitive(gp, where, mesh.name + "/" + std::to_string(k), weights);
            mesh.primitives.push_back(int(scene_.primitives.size()));
            scene_.primitives.push_back(std::move(p));
        }
        return mesh;
    }

    void load_meshes() {
        for (std::size_t m = 0; m < model_.meshes.size(); ++m)
            scene_.meshes.push_back(build_mesh(m, model_.meshes[m].weights));
    }

    // ---- lights, nodes, the default scene ----------------------------------

    void load_lights() {
        for (std::size_t i = 0; i < model_.lights.size(); ++i) {
            const tinygltf::Light& gl = model_.lights[i];
            Light l;
            l.name = gl.name.empty() ? "light " + std::to_string(i) : gl.name;
            if (gl.type == "directional")
                l.type = LightType::directional;
            else if (gl.type == "point")
                l.type = LightType::point;
            else if (gl.type == "spot")
                l.type = LightType::spot;
            else
                fail("KHR_lights_punctual.lights[" + std::to_string(i) + "]", "unknown light type '" + gl.type + "'");
            const glm::vec3 colour = vec3_or(gl.color, glm::vec3(1.0f)) * float(gl.intensity);
            l.ambient = glm::vec3(0.0f);
            l.diffuse = l.specular = colour;
            l.photometric = true;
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
            if (gn.mesh >= int(model_.meshes.size()))
                fail(where, "mesh " + std::to_string(gn.mesh) + " does not exist");
            if (gn.camera >= int(model_.cameras.size()))
                fail(where, "camera " + std::to_string(gn.camera) + " does not exist");
            if (auto it = gn.extensions.find("KHR_lights_punctual"); it != gn.extensions.end()) {
                const tinygltf::Value& light = it->second.Get("light");
                if (light.IsInt()) node.light = light.GetNumberAsInt();
                if (node.light >= int(gltf_lights_.size()))
                    fail(where, "light " + std::to_string(node.light) + " does not exist");
            }
            for (int child : gn.children) {
                if (child < 0 || std::size_t(child) >= model_.nodes.size()) {
                    fail(where, "child " + std::to_string(child) + " does not exist");
                }
            }
            node.children = gn.children;
            if (gn.skin >= 0) ignore("skin", where + " ('" + node.name + "')", "drawn in its bind pose");
            // A node's own morph weights override its mesh's: it draws a copy of the mesh.
            if (gn.mesh >= 0 && !gn.weights.empty() && gn.weights != model_.meshes[std::size_t(gn.mesh)].weights) {
                Mesh variant = build_mesh(std::size_t(gn.mesh), gn.weights);
                variant.name += " (morph weights of " + node.name + ")";
                node.mesh = int(scene_.meshes.size());
                scene_.meshes.push_back(std::move(variant));
            }
            if (auto it = gn.extensions.find("EXT_mesh_gpu_instancing"); it != gn.extensions.end() && gn.mesh >= 0) {
                node.instances = read_instances(where + " EXT_mesh_gpu_instancing", it->second);
            }
        }
    }

    /// EXT_mesh_gpu_instancing: one transform T·R·S per instance, from the
    /// TRANSLATION, ROTATION (a unit quaternion, possibly normalized integers) and
    /// SCALE accessors, each optional, all of one count.
    std::vector<glm::mat4> read_instances(const std::string& where, const tinygltf::Value& ext) const {
        const tinygltf::Value& attrs = ext.Get("attributes");
        if (!attrs.IsObject()) fail(where, "expected an 'attributes' object");
        std::size_t count = 0;
        bool counted = false;
        auto read = [&](const char* name, int components) {
            if (!attrs.Has(name)) return std::vector<float>{};
            const tinygltf::Value& index = attrs.Get(name);
            if (!index.IsInt()) fail(where, std::string(name) + ": expected an accessor index");
            std::vector<float> v = read_floats(where + " " + name, index.GetNumberAsInt(), components);
            const std::size_t n = v.size() / std::size_t(components);
            if (counted && n != count)
                fail(where, std::string(name) + " has " + std::to_string(n) + " instances, another attribute " +
                                std::to_string(count));
            count = n;
            counted = true;
            return v;
        };
        const std::vector<float> t = read("TRANSLATION", 3), r = read("ROTATION", 4), s = read("SCALE", 3);
        std::vector<glm::mat4> out(count);
        for (std::size_t i = 0; i < count; ++i) {
            glm::dmat4 m(1.0);
            if (!t.empty()) m = glm::translate(m, glm::dvec3(t[3 * i], t[3 * i + 1], t[3 * i + 2]));
            if (!r.empty())
                m *= glm::mat4_cast(glm::normalize(glm::dquat(r[4 * i + 3], r[4 * i], r[4 * i + 1], r[4 * i + 2])));
            if (!s.empty()) m = glm::scale(m, glm::dvec3(s[3 * i], s[3 * i + 1], s[3 * i + 2]));
            out[i] = glm::mat4(m);
        }
        return out;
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
            for (const auto& n : model_.nodes)
                for (int c : n.children) is_child[std::size_t(c)] = true;
            for (std::size_t i = 0; i < model_.nodes.size(); ++i)
                if (!is_child[i]) roots.push_back(int(i));
        }
        std::vector<int> state(model_.nodes.size(), 0);  // 0 unseen, 1 on the path, 2 done
        std::function<void(int, const glm::mat4&)> visit = [&](int index, const glm::mat4& parent) {
            if (index < 0 || std::size_t(index) >= model_.nodes.size())
                fail("scenes", "node " + std::to_string(index) + " does not exist");
            if (state[std::size_t(index)] == 1)
                fail("nodes[" + std::to_string(index) + "]", "the node graph has a cycle through this node");
            state[std::size_t(index)] = 1;
            const tinygltf::Node& gn = model_.nodes[std::size_t(index)];
            const Node& node = scene_.nodes[std::size_t(index)];
            const glm::mat4 world = parent * local_transform(gn);
            if (node.mesh >= 0 && node.instances.empty()) scene_.instances.push_back({node.mesh, index, world});
            for (const glm::mat4& instance : node.instances)
                scene_.instances.push_back({node.mesh, index, world * instance});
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
    tinygltf::Model& model_;  ///< its images' bytes move to the scene
    Scene& scene_;
    std::map<std::pair<int, bool>, int> texture_cache_;  ///< (glTF texture, sRGB) → Scene::textures
    std::vector<Light> gltf_lights_;
};

/// tinygltf's image callback: keeps the encoded bytes; an image is decoded only when
/// a slot the render reads needs it (decode_textures). `model` is the model being
/// parsed. For an image in a bufferView, tinygltf 2.7 passes a pointer to the view's
/// start and the length the view claims, checked against nothing (a view past its
/// buffer read the heap into the image), so the bytes are taken from the buffer
/// here, after the view is checked against what the buffer holds.
bool keep_encoded(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                  const unsigned char* bytes, int size, void* model) {
    if (image->bufferView < 0) {  // a URI: tinygltf read or decoded exactly these bytes
        image->image.assign(bytes, bytes + std::max(size, 0));
        image->as_is = true;
        return true;
    }
    const auto& parsed = *static_cast<const tinygltf::Model*>(model);
    // tinygltf has checked that the view and its buffer exist before calling.
    const tinygltf::BufferView& view = parsed.bufferViews.at(std::size_t(image->bufferView));
    const std::vector<unsigned char>& buffer = parsed.buffers.at(std::size_t(view.buffer)).data;
    if (view.byteOffset > buffer.size() || view.byteLength > buffer.size() - view.byteOffset) {
        *err += "images[" + std::to_string(index) + "]: bufferView " + std::to_string(image->bufferView) +
                " (byteOffset " + std::to_string(view.byteOffset) + ", byteLength " + std::to_string(view.byteLength) +
                ") runs past the end of buffer " + std::to_string(view.buffer) + " (" + std::to_string(buffer.size()) +
                " bytes)";
        return false;
    }
    const auto begin = buffer.begin() + std::ptrdiff_t(view.byteOffset);
    image->image.assign(begin, begin + std::ptrdiff_t(view.byteLength));
    image->as_is = true;
    return true;
}

/// The JSON of a .gltf, or the JSON chunk of a .glb; empty when a .glb's header is
/// malformed (tinygltf then reports what is wrong).
std::string_view json_text(const std::vector<unsigned char>& bytes, bool binary) {
    const char* text = reinterpret_cast<const char*>(bytes.data());
    if (!binary) return std::string_view(text, bytes.size());
    auto u32 = [&](std::size_t at) {
        std::uint32_t v = 0;
        std::memcpy(&v, bytes.data() + at, 4);
        return v;
    };
    constexpr std::uint32_t json_chunk = 0x4E4F534A;  // "JSON", little-endian
    if (bytes.size() < 20 || std::memcmp(text, "glTF", 4) != 0 || u32(16) != json_chunk || u32(12) > bytes.size() - 20)
        return {};
    return std::string_view(text + 20, u32(12));
}

/// One image decoded as tinygltf decodes it (stb_image, expanded to RGBA, 8 or 16
/// bits), or an InputError naming it.
tinygltf::Image decode_image(const std::vector<unsigned char>& bytes, const std::string& what) {
    tinygltf::Image out;
    std::string err, warn;
    // No options: tinygltf then expands every image to RGBA (8 or 16 bits).
    if (bytes.size() > std::size_t(std::numeric_limits<int>::max()) ||
        !tinygltf::LoadImageData(&out, 0, &err, &warn, 0, 0, bytes.data(), int(bytes.size()), nullptr)) {
        throw InputError(
            stage, what + " could not be decoded (shade reads PNG, JPEG, BMP, GIF, TGA, PSD, HDR and PNM images)");
    }
    const std::size_t size =
        std::size_t(out.width) * std::size_t(out.height) * std::size_t(out.component) * std::size_t(out.bits / 8);
    if (out.component < 1 || out.component > 4 || (out.bits != 8 && out.bits != 16) || out.image.size() < size) {
        throw InputError(stage, what + ": decoded image data is shorter than its size says");
    }
    return out;
}

}  // namespace

std::uint64_t decoded_texture_bytes(const Scene::PendingTexture& pending) {
    // The mip chain adds a third; the decoded codes (RGBA, up to 16 bits) live while it is built.
    const std::uint64_t texels = std::uint64_t(pending.width) * std::uint64_t(pending.height);
    return texels * sizeof(glm::vec4) * 4 / 3 + texels * 8;
}

void decode_textures(Scene& scene, const std::vector<bool>& needed, int threads) {
    const auto start = std::chrono::steady_clock::now();
    // Each image once, however many textures (sRGB and linear, other samplers) read it.
    std::map<int, std::vector<std::size_t>> by_image;
    std::vector<Scene::PendingTexture> still_pending;
    for (std::size_t i = 0; i < scene.pending_textures.size(); ++i) {
        const Scene::PendingTexture& p = scene.pending_textures[i];
        if (needed.empty() || (std::size_t(p.texture) < needed.size() && needed[std::size_t(p.texture)]))
            by_image[p.image].push_back(i);
        else
            still_pending.push_back(p);
    }
    std::vector<std::pair<int, std::vector<std::size_t>>> work(by_image.begin(), by_image.end());
    if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
    parallel_for(work.size(), threads, [&](std::size_t w) {
        const auto& [image, textures] = work[w];
        const Scene::PendingTexture& first = scene.pending_textures[textures.front()];
        const tinygltf::Image decoded = decode_image(scene.encoded_images[std::size_t(image)], first.what);
        for (std::size_t i : textures) {
            const Scene::PendingTexture& p = scene.pending_textures[i];
            Texture& t = scene.textures[std::size_t(p.texture)];
            t = Texture::from_pixels(std::move(t.name), decoded.width, decoded.height, decoded.image.data(),
                                     decoded.component, decoded.bits, p.srgb, t.sampler);
        }
    });
    scene.images.decoded += int(work.size());
    // The images still pending are the skipped ones; every other has been built from
    // and is not needed again.
    std::set<int> skipped;
    for (const Scene::PendingTexture& p : still_pending) skipped.insert(p.image);
    scene.images.skipped = int(skipped.size());
    scene.pending_textures = std::move(still_pending);
    for (std::size_t i = 0; i < scene.encoded_images.size(); ++i) {
        if (!skipped.count(int(i))) std::vector<unsigned char>().swap(scene.encoded_images[i]);
    }
    scene.images.decode_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

Scene load_gltf(const std::filesystem::path& path, const LoadOptions& options) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        throw InputError(stage, path.string() + ": no such file");
    }
    tinygltf::TinyGLTF gltf;
    SceneSandbox sandbox;
    sandbox.root = std::filesystem::weakly_canonical(std::filesystem::absolute(path)).parent_path();
    gltf.SetFsCallbacks(
        {&tinygltf::FileExists, &tinygltf::ExpandFilePath, &sandboxed_read, &tinygltf::WriteWholeFile, &sandbox});
    tinygltf::Model model;
    gltf.SetImageLoader(&keep_encoded, &model);
    std::string err, warn;
    const std::string ext = path.extension().string();
    const bool binary = ext == ".glb" || ext == ".GLB";
    if (!binary && ext != ".gltf" && ext != ".GLTF")
        throw InputError(stage, path.string() + ": expected a .gltf or .glb file");
    // Read here (fingerprinted like every file the scene reads) so that the integer
    // fields can be checked before tinygltf narrows them.
    std::vector<unsigned char> bytes;
    if (!sandboxed_read(&bytes, &err, path.string(), &sandbox))
        throw InputError(stage, path.string() + ": " + one_line(err));
    if (bytes.size() > std::numeric_limits<unsigned int>::max())
        throw InputError(stage, path.string() + ": larger than 4 GiB");
    if (const std::string_view json = json_text(bytes, binary); !json.empty()) {
        const nlohmann::json tree = nlohmann::json::parse(json.begin(), json.end(), nullptr, false);
        if (!tree.is_discarded()) check_gltf_integers(tree, path.string());  // invalid JSON: tinygltf says where
    }
    const std::string base_dir = path.parent_path().string();
    bool ok = false;
    try {
        ok = binary ? gltf.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), unsigned(bytes.size()), base_dir)
                    : gltf.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                               unsigned(bytes.size()), base_dir);
    } catch (const std::bad_alloc&) {
        throw InputError(stage, path.string() + ": the file asks for more memory than there is");
    } catch (const std::exception& e) {
        // tinygltf itself can throw on some malformed files (found by fuzz_gltf).
        throw InputError(stage, path.string() + ": malformed glTF (" + e.what() + ")");
    }
    if (!sandbox.refused.empty()) {
        throw InputError(stage, path.string() + ": refused to read '" + sandbox.refused +
                                    "': URIs must stay inside the scene's folder");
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
        if (!options.defer_textures) decode_textures(scene, {}, options.threads);
    } catch (const std::out_of_range& e) {
        // Every index is checked where it is read; this is the backstop for one that was not.
        throw InputError(stage,
                         path.string() + ": an index in the file points past the end of its array (" + e.what() + ")");
    } catch (const std::bad_alloc&) {
        throw InputError(stage, path.string() + ": the file asks for more memory than there is");
    }
    return scene;
}

}  // namespace shade
