// The generic program (GeneratorOptions::generic): one kernel text for every scene of built-in
// node and material types, the scene written as data into the parameter block's last array,
// `generic`, which the kernel interprets (glsl_templates/generic_scene.glsl reads the tables,
// glsl_templates/generic_interpreter.glsl runs the program). This header is the format both
// sides follow: the generator writes each constant below into the kernel as a #define, so the
// GLSL never spells a value of its own.
//
// Texels of `generic`, from its first (PROCSDF_GENERIC_BASE in the block's texel view):
//   0: x objects, y lights, z flags (kGenericFlag*), w first texel of the program
//   1: the scene's bounding sphere (frame-relative centre, radius)
//   2, 3: the scene's bounding box (centre, half size)
//   4: x first texel of the object table, y first texel of the light table, z first texel of
//      the plane table, w its planes
//   object table, one texel per object: x material type (MaterialType::id), y first texel of
//                                       its values, z its light (or -1 as an int)
//   light table, two texels per light: centre and radius; radiance and the object
//   plane table, two texels per plane met by intersection (with culling): the plane as
//                meet_plane takes it; x the object
//   the program: every object's distance, in the order of the object plan (ObjectPlan): per
//                object a record of two texels (x its index, y the texel after its last
//                instruction; its bounding sphere, radius kGenericUnbounded or kGenericPlane:
//                none), then its instructions, for a stack machine. The end is a record whose
//                x is kGenericEndOfObjects.
// Texel indices in the tables are relative to the array's first texel.
//
// An instruction is a header texel:
//   x  its code, and (kCombineWith) the binary operation's code in the third byte
//   y  its stack effect (GenericEffect), its chain's move << 2 (kGenericShift, kGenericMatrix,
//      kGenericFromFrame), its length in texels << 8
//   z  an operation's value (its one parameter), as float bits
//   w  the chain's scale, as float bits (1 without one)
// then, at fixed places, a primitive's parameters packed into two texels (kGenericPacked floats,
// in order), and its chain's move: the shift, or the 3x4 matrix's three rows.
//   PUSH_POINT         the point on top, or the frame-relative point p0 (kGenericFromFrame: the
//                      chain is at the top of the graph, the frame's origin folded in), moved
//                      by the chain, becomes the point on top.
//   POP_POINT          back to the point below; the distance on top times the scale.
//   a node type        kGenericFirstNode + its row's stable id (NodeType::id), so adding a row
//                      moves no other type's code. A primitive at the point on top, or moved by
//                      its own chain of transforms (a placed primitive, the commonest pattern, is
//                      one instruction); an operation that takes a placed primitive at once
//                      (kCombineWith) is in the primitive's instruction.
// Unless `only` is -1 or the object, and the object's sphere is nearer than the nearest distance
// so far (a plane: scene_field is asked for planes), the object is skipped; else its distance is
// the one on top after its last instruction. Shared sub-graphs are written once per use, as the
// CPU evaluator evaluates them.
#pragma once

#include <cstddef>
#include <cstdint>

#include "procsdf/generator.h"

namespace procsdf {

inline constexpr std::uint32_t kGenericPushPoint = 3, kGenericPopPoint = 4, kGenericFirstNode = 8;
inline constexpr std::uint32_t kGenericEndOfObjects = 0xffffffffu;
// A chain's move of the point (bits 2-4 of the header's y): a shift, or a 3x4 matrix;
// kGenericFromFrame: read from p0 (the chain is at the top of the graph).
inline constexpr std::uint32_t kGenericShift = 1, kGenericMatrix = 2, kGenericFromFrame = 4;
// The floats of a primitive's parameters in an instruction, and where its texels are: the
// parameters right after the header, the move after them.
inline constexpr std::size_t kGenericParamsAt = 1, kGenericMoveAt = 3,
                             kGenericPacked = 4 * (kGenericMoveAt - kGenericParamsAt);
// An object's sphere radius (its record) when it has no bounds: marched everywhere, or a plane
// met by intersection, marched only where scene_field is asked for planes.
inline constexpr double kGenericUnbounded = -1, kGenericPlane = -2;
// The flags of the first texel: culling (a normal is the hit object's gradient); every object
// bounded or a plane met by intersection (texels 1-3 hold the scene's bounds).
inline constexpr std::uint32_t kGenericFlagHitObjectNormals = 1, kGenericFlagSceneBounds = 2;
// A node instruction's effect on the distances: push its own; replace the top by it (a unary
// operation); the top two become one (a binary operation); a primitive's own taken at once by
// a binary operation with the top, which it replaces (the pattern union(..., placed primitive)).
enum GenericEffect : std::uint32_t { kPush = 0, kReplace = 1, kCombine = 2, kCombineWith = 3 };

// The interpreter's stacks, in registers: distances live at once, and transform chains nested
// within one another (the world point is the points' bottom). generic_interpreter.glsl holds
// exactly these many.
inline constexpr int kGenericDistances = 8, kGenericNestedChains = 5;
// A bound while the program is written: shared sub-graphs, written once per use, can double
// its size at each level of sharing.
inline constexpr std::size_t kGenericMaxTexels = 1 << 16;
// The whole program runs at each evaluation (less the objects culled), one loop iteration an
// object and an instruction. A few hundred evaluations a sample then stay within lavapipe's
// loop limit; larger scenes (many objects: they want the hierarchy) are the scene's own kernel's.
inline constexpr std::size_t kGenericMaxInstructions = 256;

// The generic program's kernel of `options.kind` (render or probe) for `scene`.
Result<CompiledScene> write_generic_program(const Scene& scene, const GeneratorOptions& options);

}  // namespace procsdf
