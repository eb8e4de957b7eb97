// glTF 2.0 loading through tinygltf: the file read (sandboxed, its integers checked
// before tinygltf narrows them), parsed with images kept encoded, and handed to the
// Loader (core/scene/gltf_loader.h), whose steps live in the gltf_*.cpp files beside
// this one; and the deferred decode of the images the render samples.
#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <string_view>
#include <thread>

#include "core/scene/gltf_draco.h"
#include "core/scene/gltf_integers.h"
#include "core/scene/gltf_loader.h"
#include "core/scene/gltf_meshopt.h"
#include "core/scene/gltf_spec_fixups.h"
#include "core/scene/image_decode.h"
#include "core/scene/scene.h"
#include "core/scene/scene_files.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace shade {
namespace gltf {
namespace {

/// Every extension the loader models; anything else the file uses is reported.
constexpr const char* modelled_extensions[] = {"KHR_lights_punctual",
                                               "KHR_materials_emissive_strength",
                                               "KHR_materials_unlit",
                                               "KHR_texture_transform",
                                               "KHR_mesh_quantization",
                                               "EXT_mesh_gpu_instancing",
                                               "KHR_materials_pbrSpecularGlossiness",
                                               "KHR_materials_specular",
                                               "KHR_draco_mesh_compression",
                                               "EXT_meshopt_compression",
                                               "KHR_materials_variants"};

bool modelled(const std::string& ext) {
    return std::find(std::begin(modelled_extensions), std::end(modelled_extensions), ext) !=
           std::end(modelled_extensions);
}

}  // namespace
}  // namespace gltf

const std::vector<std::string>& supported_gltf_extensions() {
    static const std::vector<std::string> names(std::begin(gltf::modelled_extensions),
                                                std::end(gltf::modelled_extensions));
    return names;
}

namespace gltf {

void Loader::fail(const std::string& where, const std::string& what) const {
    throw InputError(stage, path_.string() + ": " + where + ": " + what);
}

void Loader::ignore(const std::string& feature, const std::string& where, const std::string& consequence) const {
    for (const Scene::Ignored& i : scene_.ignored) {
        if (i.feature == feature && i.where == where) return;
    }
    scene_.ignored.push_back({feature, where});
    scene_.warnings.push_back(path_.string() + ": " + where + ": " + feature + " is not modelled (" + consequence +
                              ")");
}

void Loader::check_asset_version() const {
    // "major.minor", each a number without leading zeros (the schema's pattern).
    const auto parse = [](const std::string& text, int& major, int& minor) {
        const std::size_t dot = text.find('.');
        const auto number = [](const std::string& part, int& out) {
            if (part.empty() || part.size() > 6 || part.find_first_not_of("0123456789") != std::string::npos ||
                (part.size() > 1 && part[0] == '0'))
                return false;
            out = std::stoi(part);
            return true;
        };
        return dot != std::string::npos && number(text.substr(0, dot), major) && number(text.substr(dot + 1), minor);
    };
    int major = 0, minor = 0;
    const std::string& version = model_.asset.version;
    if (!parse(version, major, minor))
        fail("asset.version", "'" + version.substr(0, 40) + "': expected a version such as 2.0");
    if (major != 2) fail("asset.version", version + ": shade reads glTF 2.x");
    if (model_.asset.minVersion.empty()) return;
    int min_major = 0, min_minor = 0;
    const std::string& min_version = model_.asset.minVersion;
    if (!parse(min_version, min_major, min_minor))
        fail("asset.minVersion", "'" + min_version.substr(0, 40) + "': expected a version such as 2.0");
    if (min_major != 2 || min_minor > 0)
        fail("asset.minVersion", min_version + ": the file needs a glTF later than the 2.0 shade reads");
}

void Loader::check_required_extensions() const {
    for (const std::string& ext : model_.extensionsRequired) {
        if (modelled(ext)) continue;
        std::string why = "it is required by the file but not supported";
        if (ext == "KHR_meshopt_compression") {
            why += " (its v1 codec is newer than Debian's meshoptimizer 0.18; EXT_meshopt_compression is read)";
        }
        fail("extensionsRequired", "extension '" + ext + "': " + why);
    }
}

void Loader::report_unmodelled() const {
    for (const std::string& ext : model_.extensionsUsed) {
        const std::string status = modelled(ext) ? "supported" : "warned";
        scene_.extensions.push_back({ext, status});
        if (modelled(ext)) continue;
        const bool named = std::any_of(scene_.ignored.begin(), scene_.ignored.end(),
                                       [&](const Scene::Ignored& i) { return i.feature == ext; });
        if (!named) ignore(ext, "extensionsUsed", "nothing of it is drawn");
    }
    if (!model_.animations.empty() && !choice_.time) {
        ignore("animation", "animations (" + std::to_string(model_.animations.size()) + ")",
               "without a time (--time, animation.time) the scene is drawn in its rest pose");
    }
}

}  // namespace gltf

namespace {

using gltf::stage;

/// What keep_encoded reads: the model being parsed, and the buffers that hold no data.
struct ImageSource {
    const tinygltf::Model* model = nullptr;
    const gltf::SpecFixups* fixups = nullptr;
};

/// tinygltf's image callback: keeps the encoded bytes; an image is decoded only when
/// a slot the render reads needs it (decode_textures). `user` is an ImageSource. For
/// an image in a bufferView, tinygltf 2.7 passes a pointer to the view's
/// start and the length the view claims, checked against nothing (a view past its
/// buffer read the heap into the image), so the bytes are taken from the buffer
/// here, after the view is checked against what the buffer holds.
bool keep_encoded(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                  const unsigned char* bytes, int size, void* user) {
    if (image->bufferView < 0) {  // a URI: tinygltf read or decoded exactly these bytes
        image->image.assign(bytes, bytes + std::max(size, 0));
        image->as_is = true;
        return true;
    }
    const ImageSource& source = *static_cast<const ImageSource*>(user);
    const tinygltf::Model& parsed = *source.model;
    // tinygltf has checked that the view and its buffer exist before calling.
    const tinygltf::BufferView& view = parsed.bufferViews.at(std::size_t(image->bufferView));
    // In a buffer without data the image has none: refused ("has no data") only if a
    // slot the render reads uses it, like an image file that is missing.
    if (source.fixups->buffers_without_data.count(view.buffer)) {
        image->image.clear();
        image->as_is = true;
        return true;
    }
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

/// The bytes the data: URIs of a glTF's JSON decode to (base64: 3 for every 4), found by
/// a scan of the text: before any JSON tree holds a copy of them.
double data_uri_bytes(std::string_view json) {
    double total = 0.0;
    for (std::size_t at = json.find("\"data:"); at != std::string_view::npos; at = json.find("\"data:", at + 1)) {
        std::size_t end = at + 1;
        while (end < json.size() && json[end] != '"') end += json[end] == '\\' ? 2 : 1;
        const std::size_t comma = json.find(',', at);
        if (comma < end) total += double(end - comma - 1) * 0.75;
        at = end;
    }
    return total;
}

/// The little-endian 32-bit word at `at` of a .glb (the caller knows it is there).
std::uint32_t glb_u32(const std::vector<unsigned char>& bytes, std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
}

/// A .glb's chunks checked against the bytes there are, before tinygltf reads them:
/// A .glb's header and chunks (glTF 2.0, 4.4), each fault with its own message, before
/// tinygltf reads them: it says "Invalid glTF binary." of most, and it checks a BIN
/// chunk's length without its 8-byte header, so one that claimed up to 8 bytes more
/// than the file holds was read past its end (fuzz_gltf).
void check_glb_chunks(const std::vector<unsigned char>& bytes, const std::string& file) {
    const auto refuse = [&](const std::string& what) { throw InputError(stage, file + ": " + what); };
    if (bytes.size() < 12)
        refuse("the file is " + std::to_string(bytes.size()) + " bytes, less than a .glb's 12-byte header");
    if (std::memcmp(bytes.data(), "glTF", 4) != 0) refuse("not a .glb: it does not begin with 'glTF'");
    const auto u32 = [&](std::size_t at) { return std::uint64_t(glb_u32(bytes, at)); };
    if (u32(4) != 2) refuse("the .glb is version " + std::to_string(u32(4)) + "; shade reads version 2");
    const std::uint64_t length = u32(8);
    if (length < 12) refuse("the .glb header says " + std::to_string(length) + " bytes, less than the header itself");
    if (length > bytes.size())
        refuse("the .glb header says " + std::to_string(length) + " bytes; the file holds " +
               std::to_string(bytes.size()));
    constexpr std::uint64_t json_type = 0x4E4F534A, bin_type = 0x004E4942;  // "JSON", "BIN\0"
    const auto type_name = [](std::uint64_t type) {
        std::string name;
        for (int i = 0; i < 4; ++i) {
            const char c = char((type >> (8 * i)) & 0xff);
            if (c == 0 && i == 3) break;
            if (c < 0x21 || c > 0x7e) return "of type " + std::to_string(type);
            name += c;
        }
        return name;
    };
    // The chunks (glTF 2.0, 4.4.3): JSON first, then at most one BIN, then any others,
    // which are skipped; each inside the length the header gives.
    std::uint64_t at = 12;
    for (int index = 0; at < length || index == 0; ++index) {
        if (length - at < 8)
            refuse("chunk " + std::to_string(index) + " at byte " + std::to_string(at) +
                   ": its 8-byte header is cut off (" + std::to_string(length - at) + " bytes left)");
        const std::uint64_t chunk = u32(at), type = u32(at + 4);
        if (chunk > length - at - 8) {
            refuse(type == bin_type
                       ? "the .glb's BIN chunk says " + std::to_string(chunk) + " bytes; " +
                             std::to_string(length - at - 8) + " follow its header"
                       : "chunk " + std::to_string(index) + " (" + type_name(type) + ") says " + std::to_string(chunk) +
                             " bytes; " + std::to_string(length - at - 8) + " follow its header");
        }
        if (index == 0 && type != json_type) refuse("the first chunk is " + type_name(type) + ", not JSON");
        if (index == 0 && chunk == 0) refuse("the JSON chunk is empty");
        if (index > 0 && type == json_type) refuse("chunk " + std::to_string(index) + " is a second JSON chunk");
        if (index > 1 && type == bin_type)
            refuse("chunk " + std::to_string(index) + " is BIN: a .glb's one BIN chunk comes right after its JSON");
        at += 8 + chunk;
    }
}

/// The JSON of a .gltf, or the JSON chunk of a .glb; empty when a .glb's header is
/// malformed (tinygltf then reports what is wrong).
std::string_view json_text(const std::vector<unsigned char>& bytes, bool binary) {
    const char* text = reinterpret_cast<const char*>(bytes.data());
    if (!binary) return std::string_view(text, bytes.size());
    const auto u32 = [&](std::size_t at) { return glb_u32(bytes, at); };
    constexpr std::uint32_t json_chunk = 0x4E4F534A;  // "JSON", little-endian
    if (bytes.size() < 20 || std::memcmp(text, "glTF", 4) != 0 || u32(16) != json_chunk || u32(12) > bytes.size() - 20)
        return {};
    return std::string_view(text + 20, u32(12));
}

/// The textures of `built` (of scene.textures) that a material reads at the same places,
/// in groups for build_mip_levels: its maps the SIMD kernel looks up together (one uv
/// set and transform, one size, wrap and mip filter: a footprint, as group_footprints),
/// so that a minified lookup finds the maps' texels in one or two cache lines instead of
/// one a map, and their mips keep only the channels some material reads. Each texture
/// in one group, its first material's.
std::vector<MipGroup> interleaved_maps(const std::vector<Texture*>& built, const Scene& scene) {
    std::map<const Texture*, std::size_t> position;
    for (std::size_t i = 0; i < built.size(); ++i) position.emplace(built[i], i);
    const auto built_index = [&](const TextureSlot& in) -> std::ptrdiff_t {
        if (!in.used() || std::size_t(in.texture) >= scene.textures.size()) return -1;
        const auto at = position.find(&scene.textures[std::size_t(in.texture)]);
        return at == position.end() ? -1 : std::ptrdiff_t(at->second);
    };
    std::vector<unsigned> read(built.size(), 0u);  // by every slot of every material
    for (const Material& m : scene.materials) {
        if (!m.gltf) continue;
        for (int s = 0; s < map_slot_count; ++s) {
            const std::ptrdiff_t k = built_index(m.gltf->maps[std::size_t(s)]);
            if (k >= 0) read[std::size_t(k)] |= slot_channels(MapSlot(s), m.alpha_mode != AlphaMode::opaque);
        }
    }
    std::vector<bool> grouped(built.size(), false);
    std::vector<MipGroup> groups;
    for (const Material& m : scene.materials) {
        if (!m.gltf) continue;
        struct Footprint {
            const TextureSlot* slot;
            std::vector<std::size_t> members;
        };
        std::vector<Footprint> footprints;
        for (const MapSlot s : {MapSlot::base_color, MapSlot::metallic_roughness, MapSlot::normal, MapSlot::occlusion,
                                MapSlot::emissive}) {
            const TextureSlot& in = m.gltf->map(s);
            const std::ptrdiff_t k = built_index(in);
            if (k < 0 || grouped[std::size_t(k)]) continue;  // built earlier, or grouped
            const std::size_t at = std::size_t(k);
            const auto listed = [&](const Footprint& f) {  // an ORM map's second slot
                return std::find(f.members.begin(), f.members.end(), at) != f.members.end();
            };
            if (std::any_of(footprints.begin(), footprints.end(), listed)) continue;
            const Texture& t = *built[at];
            if (!t.codes || t.codes->bits != 8) continue;  // a group's level 0 is 8-bit codes
            const auto same = [&](const Footprint& f) {
                const Texture& o = *built[f.members[0]];
                return f.slot->texcoord == in.texcoord && f.slot->transformed == in.transformed &&
                       (!in.transformed || f.slot->uv_transform == in.uv_transform) &&
                       o.levels[0].width == t.levels[0].width && o.levels[0].height == t.levels[0].height &&
                       o.sampler.wrap_s == t.sampler.wrap_s && o.sampler.wrap_t == t.sampler.wrap_t &&
                       o.sampler.mipmaps == t.sampler.mipmaps;
            };
            const auto f = std::find_if(footprints.begin(), footprints.end(), same);
            if (f == footprints.end())
                footprints.push_back({&in, {at}});
            else
                f->members.push_back(at);
        }
        for (Footprint& f : footprints) {
            // The lanes index the array's 32-bit words in int32: about w·h/3 texels of
            // at most 20 codes, kept well inside.
            const Texture& t = *built[f.members[0]];
            const std::uint64_t codes =
                std::uint64_t(t.levels[0].width) * std::uint64_t(t.levels[0].height) * 4 * f.members.size();
            if (f.members.size() < 2 || codes >= (std::uint64_t(1) << 31)) continue;
            MipGroup g;
            for (std::size_t k : f.members) grouped[k] = true, g.channels.push_back(read[k]);
            g.members = std::move(f.members);
            groups.push_back(std::move(g));
        }
    }
    return groups;
}

}  // namespace

std::uint64_t decoded_texture_bytes(const Scene::PendingTexture& pending) {
    // The codes are kept as level 0 (RGBA, up to 16 bits: the larger), the mips at 16 bits.
    return texture_bytes(pending.width, pending.height, 16);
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
    threads = thread_count(threads);
    parallel_for(work.size(), threads, [&](std::size_t w) {
        const auto& [image, textures] = work[w];
        const Scene::PendingTexture& first = scene.pending_textures[textures.front()];
        // The image's RGBA codes become the textures' level 0 as they are, shared by every
        // texture that reads it (its sRGB and linear uses, other samplers).
        auto codes = std::make_shared<const TextureCodes>(
            decode_image_codes(scene.encoded_images[std::size_t(image)], first.what));
        for (std::size_t i : textures) {
            const Scene::PendingTexture& p = scene.pending_textures[i];
            Texture& t = scene.textures[std::size_t(p.texture)];
            t = Texture::without_mips(std::move(t.name), codes, p.srgb, t.sampler);
        }
    });
    // The mips after every decode: level by level over all the textures, so that the
    // threads share the large images' rows instead of waiting on the last image.
    std::vector<Texture*> built;
    for (const auto& [image, textures] : work)
        for (std::size_t i : textures) built.push_back(&scene.textures[std::size_t(scene.pending_textures[i].texture)]);
    build_mip_levels(built, threads, interleaved_maps(built, scene));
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
    gltf::SpecFixups fixups;  // filled below, before tinygltf parses
    ImageSource image_source{&model, &fixups};
    gltf.SetImageLoader(&keep_encoded, &image_source);
    std::string err, warn;
    const std::string ext = path.extension().string();
    const bool binary = ext == ".glb" || ext == ".GLB";
    if (!binary && ext != ".gltf" && ext != ".GLTF")
        throw InputError(stage, path.string() + ": expected a .gltf or .glb file");
    // Refused by its size before it is read when it alone is over the memory limit.
    const double gib = double(1ull << 30);
    if (const std::uintmax_t size = std::filesystem::file_size(path, ec);
        !ec && options.memory_limit_bytes > 0.0 && double(size) > options.memory_limit_bytes) {
        throw InputError("memory", path.string() + ": the file is " + format_number(double(size) / gib) +
                                       " GiB, over the memory limit of " +
                                       format_number(options.memory_limit_bytes / gib) + " GiB (--memory-limit)");
    }
    // Read here (fingerprinted like every file the scene reads) so that the integer
    // fields can be checked before tinygltf narrows them.
    std::vector<unsigned char> bytes;
    if (!sandboxed_read(&bytes, &err, path.string(), &sandbox))
        throw InputError(stage, path.string() + ": " + one_line(err));
    if (bytes.size() > std::numeric_limits<unsigned int>::max())
        throw InputError(stage, path.string() + ": larger than 4 GiB");
    if (binary) check_glb_chunks(bytes, path.string());
    if (const std::string_view json = json_text(bytes, binary); !json.empty()) {
        // Parsing holds the text three times (the read, the integer check's tree, tinygltf's)
        // and what data: URIs decode to up to three times (decoded, copied into the buffer,
        // read into the scene): measured 240 MB for a 42 MB file of 31 MB of data: URI, 216
        // by this estimate. Refused here, before any of it, when that passes the limit.
        if (const double decoded = data_uri_bytes(json);
            options.memory_limit_bytes > 0.0 &&
            3.0 * double(bytes.size()) + 3.0 * decoded > options.memory_limit_bytes) {
            throw InputError("memory", path.string() + ": its text (" + format_number(double(bytes.size()) / gib) +
                                           " GiB) and what its data: URIs decode to (" + format_number(decoded / gib) +
                                           " GiB), as parsing holds them, pass the memory limit of " +
                                           format_number(options.memory_limit_bytes / gib) + " GiB (--memory-limit)");
        }
        nlohmann::json tree = nlohmann::json::parse(json.begin(), json.end(), nullptr, false);
        if (!tree.is_discarded()) {
            // Draco-only indices, which tinygltf refuses, are left to the Draco data; then
            // what else tinygltf refuses in a valid file (core/scene/gltf_spec_fixups.h).
            bool changed = check_gltf_integers(tree, path.string());
            changed |= json.find("KHR_draco_mesh_compression") != std::string_view::npos &&
                       gltf::drop_draco_only_indices(tree);
            fixups = gltf::fix_for_tinygltf(tree, binary, path.string());
            if (changed || fixups.changed()) bytes = gltf::with_json(bytes, binary, tree.dump());
        }  // else invalid JSON: tinygltf says where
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
    gltf::restore(fixups, model);
    gltf::decode_meshopt_views(model, path.string(), fixups.buffers_without_data, options.memory_limit_bytes);
    Scene scene;
    scene.path = path;
    scene.files_read = sandbox.read;
    try {
        gltf::Loader(path, model, scene, options.choice, fixups.buffers_without_data).load();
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
