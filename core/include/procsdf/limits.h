// The limits of a scene (docs/ROBUSTNESS.md, "Limits"). A file or a scene built in code that
// passes one of them is refused with a located error before anything is allocated for it or any
// recursion goes deep: the loader, validate_scene and the generator all check against these.
// They sit far above any scene a person writes; they exist so that a damaged or hostile input is
// an error message, not an exhausted allocator or an overflowed stack.
#pragma once

#include <cstddef>
#include <cstdint>

namespace procsdf::limits {

// Bytes of one scene file (JSON or .procsdf); larger files are refused before they are read.
inline constexpr std::size_t kMaxSceneFileBytes = std::size_t(64) << 20;
// Values (numbers, strings, arrays, objects) in one scene file: the located parser keeps two
// lines per value, so this bounds its memory where the byte count alone would not.
inline constexpr std::size_t kMaxJsonValues = 2'000'000;
// Bytes of one key of a JSON object (a node or material name, a parameter name).
inline constexpr std::size_t kMaxKeyBytes = 4096;

// Nodes in a scene, and materials.
inline constexpr std::size_t kMaxNodes = 100'000;
inline constexpr std::size_t kMaxMaterials = 100'000;
// Bytes of a node's or material's name.
inline constexpr std::size_t kMaxNameBytes = 1024;
// Nodes along the longest input chain from any node down to a primitive, the node itself
// included. The generator and the CPU evaluator recurse along input chains, except along a
// fold's links (graph_folds.h), which they walk in a loop and which count as one node here.
inline constexpr int kMaxGraphDepth = 1000;
// The graph unfolded into a tree: every node counted once for each path from an object that
// reaches it. This is what the CPU evaluator computes per point and bounds what the generator
// emits; a small graph whose nodes feed each other twice over doubles it at every level.
inline constexpr std::uint64_t kMaxUnfoldedNodes = 1'000'000;

// Entries of a scene's "custom" list, bytes of one entry (a path), of one custom file, and of all
// of a scene's custom code together.
inline constexpr std::size_t kMaxCustomFiles = 1000;
inline constexpr std::size_t kMaxCustomPathBytes = 4096;
inline constexpr std::size_t kMaxCustomFileBytes = std::size_t(16) << 20;
inline constexpr std::size_t kMaxCustomBytesTotal = std::size_t(64) << 20;

// The code of a custom file, checked by the parser before anything is compiled (glslang recurses
// along an expression and crashes on a 20,000-term sum; the driver allocates private arrays in
// full). Tokens between two of `;`, `{`, `}`, a #define's expansion counted in full; brackets
// ( [ { open at once; scalars of one array of a custom file (literal sizes in the text, every
// array of a function's, private or shared variable in the SPIR-V).
inline constexpr std::size_t kMaxCustomStatementTokens = 4096;
inline constexpr std::size_t kMaxCustomNesting = 256;
inline constexpr std::uint64_t kMaxCustomArrayScalars = 4096;

// The image: pixels per side and samples per pixel. A device may allow less per side
// (maxImageDimension2D); the Vulkan backend checks that against the device it runs on.
inline constexpr int kMaxImageSide = 16384;
inline constexpr int kMaxSamples = 1 << 24;
inline constexpr int kMaxBounces = 1024;
inline constexpr int kMaxSteps = 1 << 20;

}  // namespace procsdf::limits
