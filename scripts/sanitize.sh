#!/usr/bin/env bash
# Builds the test suite and the fuzz targets with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer in build-san/ and runs the suite: any memory error or
# undefined behaviour fails a test. One sanitized build serves both, so the test
# command compiles the code twice (release and sanitized), not three times.
# Usage: bash scripts/sanitize.sh [--build-only]   (fuzz.sh builds through it)
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ! -f build-san/CMakeCache.txt ]]; then
  # SHADE_FUZZ: -O1 with ASan + UBSan, and libFuzzer's coverage instrumentation in core/
  # and the fuzz targets (the suite links that core); sanitizer builds are for finding errors.
  # The build type's own flags are replaced: -O2 -g would only be overridden (-O1) or
  # cost compile time (full debug information).
  CC=clang CXX=clang++ cmake -S . -B build-san -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-DNDEBUG" \
    -DSHADE_FUZZ=ON -DSHADE_BUILD_BENCH=OFF > /dev/null
fi
# Paths below the repository are hashed relative to it: a fresh clone reuses the cache.
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
cmake --build build-san -j2
[[ ${1:-} == --build-only ]] && exit 0
cd build-san
# Leaks are not checked: the image and colour libraries keep caches alive until exit.
# Left to the release suite: the 16384² image (under ASan it alone took 38 s, and its
# code is every render's) and the byte-identity of outputs across thread counts and
# shards (the same renders again: determinism checks, not memory ones), the count of a
# 36-frame orbit's files (Sequence.ATurntable… renders the same code in-process), and
# four checks of numbers over renders every other test makes too, whose own loops are
# test code (built at -O0 here): the random scenes' analytic bound (24 s under ASan),
# the environment study's convergence (68 s: it prefilters the studio map nine times and
# at 256 wide with 1024 samples; the environment tests prefilter under the sanitizers too),
# the mirrored tangents, the generated tangents and the AOV sums with every map (5-6 s each),
# glTF's BRDF on three spheres against Appendix B in double and the white furnace (13 s
# each: per-pixel references and an albedo integral; the BRDF's lanes run sanitized in
# ShadeSimd's agreement tests, its renders in every glTF test),
# and the kernel-agreement guard (every bundled model through every kernel: its question is
# whether the images agree, which the release suite answers); likewise the image decoders'
# agreement with stb_image over every bundled PNG and JPEG and the DamagedHelmet render
# (23 s here): every decode path still runs sanitized, on the generated PNG layouts, the
# grey and CMYK JPEGs and the files cut short, and DamagedHelmet's maps forming one group
# (5 s: its five 2048² JPEGs decoded; the groups' building and reading run sanitized in
# the texture and lanes tests); and the multisample coverage's bit-identity with the
# scalar loop (its SIMD loop runs sanitized in every 4-sample render).
ASAN_OPTIONS=detect_leaks=0:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
  GTEST_FILTER='-Extremes.SixteenThousandSquaredImageRenders:Batch.OutputsAreByteIdenticalAcrossThreadsShardsAndSingleRenders:Render.ImageIsIdenticalForOneTwoAndSevenThreads:Sequence.Orbit36OfTheDuckWrites36FramesInOneProcess:Extremes.RandomScenesStayFiniteAndWithinTheAnalyticBound:GltfSamples.NormalTangentMirrorTestMirroredAndUnmirroredAgree:Tangents.GeneratedAgreeWithTheFilesMikkTSpaceTangents:GltfSamples.AovsSumToTheBeautyWithEveryMap:Trade.TheEnvironmentStudyConvergesWithResolutionAndSamples:KernelAgreement.*:ImageDecode.EveryModelsPngDecodesToStbImagesCodes:ImageDecode.EveryModelsJpegIsWithinTheStatedToleranceOfStbImage:ImageDecode.DamagedHelmetRendersWithinTheToleranceOfItsTexturesDecodedByStbImage:ImageDecode.AMaterialsMapsReadAtTheSamePlacesShareOneMipArray:CoverageSimd.SeveralSamplesAPixelGiveTheScalarLoopsOwnersAndDepthsBitForBit:Brdf/GltfSphere.MatchesAppendixBInFloat64/*:Furnace.AWhiteMirrorMetalInAUniformEnvironmentIsOneEverywhereAndRougherOnesLoseWhatGgxLoses' \
  ctest --output-on-failure -j2
