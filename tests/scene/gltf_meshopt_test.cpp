// EXT_meshopt_compression: a quad compressed with meshoptimizer's own encoders (positions
// as they are, normals through the octahedral filter, triangles through the index
// codec), as gltfpack writes it, read back exactly; and what a bad view says.
#include <meshoptimizer.h>

#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/scene/scene.h"
#include "core/util/error.h"
#include "tests/scene/gltf_json.h"
#include "tests/test_util.h"

namespace shade {
namespace {

const std::vector<float> positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5f, 0.5f, 0.25f};
const std::vector<float> normals = {0, 0, 1, 0, 0.6f, 0.8f, 0.6f, 0, 0.8f, 0, -0.6f, 0.8f, 0, 0, 1};
const std::vector<unsigned> triangles = {0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4};

/// One stream encoded, appended to `blob`, and the extension object that names it.
nlohmann::json compressed(std::vector<unsigned char>& blob, const std::vector<unsigned char>& encoded,
                          std::size_t stride, std::size_t count, const char* mode, const char* filter) {
    nlohmann::json ext = {{"buffer", 0},
                          {"byteOffset", blob.size()},
                          {"byteLength", encoded.size()},
                          {"byteStride", stride},
                          {"count", count},
                          {"mode", mode}};
    if (std::string(filter) != "NONE") ext["filter"] = filter;
    blob.insert(blob.end(), encoded.begin(), encoded.end());
    blob.resize((blob.size() + 3) / 4 * 4);
    return ext;
}

/// The quad as gltfpack would write it: compressed streams in meshopt.bin (or, with
/// `glb`, in the .glb's BIN chunk, returned there), and a fallback buffer without data
/// that the views nominally read.
nlohmann::json compressed_quad(const test::TempDir& dir, std::vector<unsigned char>* glb = nullptr) {
    const std::size_t n = positions.size() / 3;
    std::vector<unsigned char> blob;
    std::vector<unsigned char> out(meshopt_encodeVertexBufferBound(n, 12));
    out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), positions.data(), n, 12));
    const nlohmann::json position_ext = compressed(blob, out, 12, n, "ATTRIBUTES", "NONE");
    std::vector<signed char> octahedral(4 * n);
    std::vector<float> xyzw;  // the encoder reads 4 floats a vector
    for (std::size_t i = 0; i < n; ++i)
        xyzw.insert(xyzw.end(), {normals[3 * i], normals[3 * i + 1], normals[3 * i + 2], 0});
    meshopt_encodeFilterOct(octahedral.data(), n, 4, 8, xyzw.data());
    out.assign(meshopt_encodeVertexBufferBound(n, 4), 0);
    out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), octahedral.data(), n, 4));
    const nlohmann::json normal_ext = compressed(blob, out, 4, n, "ATTRIBUTES", "OCTAHEDRAL");
    out.assign(meshopt_encodeIndexBufferBound(triangles.size(), n), 0);
    out.resize(meshopt_encodeIndexBuffer(out.data(), out.size(), triangles.data(), triangles.size()));
    const nlohmann::json index_ext = compressed(blob, out, 2, triangles.size(), "TRIANGLES", "NONE");
    if (glb)
        *glb = blob;
    else
        std::ofstream(dir / "meshopt.bin", std::ios::binary)
            .write(reinterpret_cast<const char*>(blob.data()), std::streamsize(blob.size()));
    nlohmann::json g = nlohmann::json::parse(R"({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["EXT_meshopt_compression", "KHR_mesh_quantization"],
        "extensionsRequired": ["EXT_meshopt_compression", "KHR_mesh_quantization"],
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
        "buffers": [{"uri": "meshopt.bin"}, {"extensions": {"EXT_meshopt_compression": {"fallback": true}}}],
        "bufferViews": [{"buffer": 1, "byteStride": 12}, {"buffer": 1, "byteStride": 4}, {"buffer": 1}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0.25]},
                      {"bufferView": 1, "componentType": 5120, "normalized": true, "type": "VEC3"},
                      {"bufferView": 2, "componentType": 5123, "type": "SCALAR"}]})");
    g["buffers"][0]["byteLength"] = blob.size();
    if (glb) g["buffers"][0].erase("uri");
    g["buffers"][1]["byteLength"] = 16 * n + 2 * triangles.size();
    const nlohmann::json exts[3] = {position_ext, normal_ext, index_ext};
    const std::size_t lengths[3] = {12 * n, 4 * n, 2 * triangles.size()};
    const std::size_t counts[3] = {n, n, triangles.size()};
    for (std::size_t v = 0, offset = 0; v < 3; offset += lengths[v], ++v) {
        g["bufferViews"][v]["byteOffset"] = offset;
        g["bufferViews"][v]["byteLength"] = lengths[v];
        g["bufferViews"][v]["extensions"]["EXT_meshopt_compression"] = exts[v];
        g["accessors"][v]["count"] = counts[v];
    }
    if (glb) {  // the header, the JSON chunk (space-padded), the BIN chunk
        std::string json = g.dump();
        json.resize((json.size() + 3) / 4 * 4, ' ');
        std::vector<unsigned char> file;
        const auto u32 = [&](std::uint32_t v) {
            for (int k = 0; k < 4; ++k) file.push_back(static_cast<unsigned char>(v >> (8 * k)));
        };
        file.insert(file.end(), {'g', 'l', 'T', 'F'});
        u32(2), u32(std::uint32_t(12 + 8 + json.size() + 8 + blob.size()));
        u32(std::uint32_t(json.size())), u32(0x4E4F534A);
        file.insert(file.end(), json.begin(), json.end());
        u32(std::uint32_t(blob.size())), u32(0x004E4942);
        file.insert(file.end(), blob.begin(), blob.end());
        *glb = std::move(file);
    }
    return g;
}

/// What the quad must read back as, however it was stored.
void expect_the_quad(const Scene& scene) {
    ASSERT_EQ(scene.primitives.size(), 1u);
    const Primitive& p = scene.primitives[0];
    ASSERT_EQ(p.positions.size(), 5u);
    for (std::size_t i = 0; i < 5; ++i) {
        EXPECT_EQ(p.positions[i], glm::vec3(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2])) << i;
        // 8-bit octahedral normals: within a degree of the encoded ones.
        const glm::vec3 n(normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]);
        EXPECT_GT(glm::dot(glm::normalize(p.normals[i]), n), 0.9998f) << i;
    }
    // The index codec may start a triangle at another corner; the winding is kept.
    ASSERT_EQ(p.indices.size(), triangles.size());
    for (std::size_t t = 0; t < triangles.size(); t += 3) {
        bool same = false;
        for (int r = 0; r < 3; ++r)
            same |= p.indices[t] == triangles[t + r] && p.indices[t + 1] == triangles[t + (r + 1) % 3] &&
                    p.indices[t + 2] == triangles[t + (r + 2) % 3];
        EXPECT_TRUE(same) << "triangle " << t / 3;
    }
    bool supported = false;
    for (const Scene::Extension& e : scene.extensions)
        supported |= e.name == "EXT_meshopt_compression" && e.status == "supported";
    EXPECT_TRUE(supported);
}

TEST(GltfMeshopt, ACompressedQuadReadsBackAsItWasEncoded) {
    test::TempDir dir;
    expect_the_quad(test::load_gltf_json(dir, compressed_quad(dir)));
}

// tests/fuzz/seeds/meshopt-quad.glb, fuzz_gltf's way into the decoder, is this quad as a
// .glb (SHADE_WRITE_SEEDS=1 writes it again); it must read back as the quad.
TEST(GltfMeshopt, TheFuzzSeedIsTheQuadAsAGlb) {
    test::TempDir dir;
    std::vector<unsigned char> glb;
    compressed_quad(dir, &glb);
    const std::filesystem::path seed = test::source_dir() / "tests" / "fuzz" / "seeds" / "meshopt-quad.glb";
    if (const char* write = std::getenv("SHADE_WRITE_SEEDS"); write && std::string(write) == "1")
        std::ofstream(seed, std::ios::binary)
            .write(reinterpret_cast<const char*>(glb.data()), std::streamsize(glb.size()));
    std::ofstream(dir / "made.glb", std::ios::binary)
        .write(reinterpret_cast<const char*>(glb.data()), std::streamsize(glb.size()));
    expect_the_quad(load_gltf(dir / "made.glb"));
    expect_the_quad(load_gltf(seed));
}

TEST(GltfMeshopt, ABadViewIsRefusedWithWhatIsWrong) {
    test::TempDir dir;
    const nlohmann::json good = compressed_quad(dir);
    auto ext = [](nlohmann::json& g, int view) -> nlohmann::json& {
        return g["bufferViews"][view]["extensions"]["EXT_meshopt_compression"];
    };
    nlohmann::json g = good;
    ext(g, 0)["byteLength"] = ext(g, 0)["byteLength"].get<int>() - 8;  // the stream cut short
    EXPECT_NE(
        test::gltf_refusal(dir, g).find("bufferViews[0] EXT_meshopt_compression: the ATTRIBUTES data does not decode"),
        std::string::npos)
        << test::gltf_refusal(dir, g);
    g = good;
    ext(g, 2)["count"] = 6;  // not the view's length
    EXPECT_NE(test::gltf_refusal(dir, g).find("count 6 × byteStride 2 is not the view's byteLength 24"),
              std::string::npos)
        << test::gltf_refusal(dir, g);
    g = good;
    ext(g, 0)["byteOffset"] = 1 << 20;
    EXPECT_NE(test::gltf_refusal(dir, g).find("run past the end of buffer 0"), std::string::npos)
        << test::gltf_refusal(dir, g);
    g = good;
    ext(g, 1)["filter"] = "QUATERNION";  // needs 8-byte elements
    EXPECT_NE(test::gltf_refusal(dir, g).find("byteStride 4 does not suit filter QUATERNION"), std::string::npos)
        << test::gltf_refusal(dir, g);
    g = good;
    ext(g, 0)["buffer"] = 1;  // the fallback, which holds nothing
    EXPECT_NE(test::gltf_refusal(dir, g).find("buffer 1 holds no data"), std::string::npos)
        << test::gltf_refusal(dir, g);
    g = good;
    ext(g, 2)["mode"] = "STRIPS";
    EXPECT_NE(test::gltf_refusal(dir, g).find("mode 'STRIPS': expected ATTRIBUTES, TRIANGLES or INDICES"),
              std::string::npos);
}

}  // namespace
}  // namespace shade
