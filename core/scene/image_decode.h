// A texture's encoded image (the bytes a glTF image names) decoded to RGBA codes.
// PNG through libpng and JPEG through libjpeg-turbo, straight into the texture's own
// storage (huge pages, written once); every other format stb_image reads (BMP, GIF, TGA,
// PSD, HDR, PNM, CMYK JPEG) through stb_image, as tinygltf decodes them.
//
// Why not stb_image for all: on DamagedHelmet's five 2048² JPEGs it took 366 ms where
// libjpeg-turbo took 279, and its buffer is malloc's (4 KiB pages, each faulted in, then
// copied by tinygltf into a zero-filled vector): three passes over every texel where one
// will do. PNG decodes to the same codes as stb_image; JPEG, a lossy format whose
// decoders may round differently, to codes within the tolerance docs/performance.md
// states and tests/scene/image_decode_test.cpp measures.
#pragma once

#include <string>
#include <vector>

#include "core/scene/texture.h"

namespace shade {

/// The decoder that decode_image_codes uses for `bytes`: "libpng", "libjpeg-turbo" or
/// "stb_image" (by the file's signature).
const char* image_decoder_for(const std::vector<unsigned char>& bytes);

/// `bytes` decoded to RGBA (8 bits, or 16 for 16-bit PNGs, little-endian), grey expanded
/// to RGB and opaque alpha added where the image has none. Throws InputError("scene",
/// `what` + why) for a file that cannot be decoded or whose data ends early.
TextureCodes decode_image_codes(const std::vector<unsigned char>& bytes, const std::string& what);

/// The same through stb_image alone, whatever the format: the reference the tests hold
/// libpng and libjpeg-turbo's codes against.
TextureCodes decode_image_codes_with_stb(const std::vector<unsigned char>& bytes, const std::string& what);

}  // namespace shade
