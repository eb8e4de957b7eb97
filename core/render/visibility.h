// A tile's visibility, the stage between coverage and shading: for every sample the
// nearest opaque or MASK surface (depth test and write; glTF MASK's alpha test decides
// coverage), then the BLEND surfaces in front of it, kept per sample for blending in
// list order, or sorted far to near per sample (the A-buffer, `exact`).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "core/render/frame.h"
#include "core/render/plan.h"

namespace shade {

/// What one tile's visibility pass fills; kept per thread between tiles.
struct TileBuffers {
    std::vector<double> depth;                              ///< nearest opaque depth per sample
    std::vector<std::int32_t> owner;                        ///< its triangle, -1 for none
    std::vector<std::pair<std::uint32_t, Fragment>> found;  ///< BLEND fragments in list order: (sample, fragment)
    std::vector<Fragment> fragments;                        ///< grouped by sample
    std::vector<std::uint32_t> starts;  ///< sample k's fragments: fragments[starts[k] .. starts[k + 1])
};

/// The tile's triangles: list[i] < first_transparent are opaque or MASK, the rest BLEND
/// (their order is the blending order).
struct TileTriangles {
    const std::vector<std::uint32_t>* list = nullptr;
    std::uint32_t first_transparent = 0;
};

/// Runs coverage and the depth test over `vis`'s tile (its bounds, samples and sample
/// offsets set) and points vis.owner (and, when `transparency`, vis.fragments and
/// vis.fragment_start) at `buffers`. Returns the samples covered before the depth test.
std::uint64_t tile_visibility(const Frame& frame, const TileTriangles& triangles, bool transparency,
                              TransparencySort sort, TileVisibility& vis, TileBuffers& buffers);

/// Groups `found` by sample, keeping list order within each (a counting sort), and for
/// `exact` sorts each sample's fragments far to near (ties: list order).
void group_fragments(std::size_t samples, TransparencySort sort, TileBuffers& buffers);

}  // namespace shade
