// The choices that say how the lighting model is evaluated (the names users
// give in configs and on the command line).
#pragma once

namespace shade {

/// Where the equation is evaluated: per face, per vertex, per pixel.
enum class ShadingMode { flat, gouraud, phong };
/// The specular term spec_k.
enum class SpecularModel { phong, blinn, blinn_matched, blinn_normalized, none };
/// The reflectance model: the lecture's classic equation, or glTF 2.0's metallic-roughness
/// BRDF (its Appendix B) for the asset's own look (core/lighting/brdf.h).
enum class Brdf { classic, gltf };
/// Flat shading's colour: the face normal at the centroid, or GL's provoking (last) vertex.
enum class FlatSource { face, provoking };
/// The scalar the equation is evaluated in.
enum class Precision { single, double_ };
/// Which pixel kernel runs: the one specialised to the scene's features, or the generic one.
/// automatic: the SIMD kernel where the frame's features allow it, else the scalar one
/// specialised to them; scalar: always the specialised scalar kernel (the reference);
/// generic: the scalar kernel that reads every feature at run time.
enum class KernelChoice { automatic, scalar, generic };

/// The order transparent surfaces are blended in: as submitted, back to front by
/// object (bounds centre) or by triangle (centroid), or exactly per sample (an A-buffer).
enum class TransparencySort { none, object, triangle, exact };
/// How a transparent sample combines with what is behind it.
enum class BlendMode { over, premultiplied, additive, multiply };

const char* to_string(TransparencySort sort);
const char* to_string(BlendMode mode);
const char* to_string(ShadingMode mode);
const char* to_string(SpecularModel model);
const char* to_string(Brdf brdf);
const char* to_string(FlatSource source);
const char* to_string(Precision precision);

}  // namespace shade
