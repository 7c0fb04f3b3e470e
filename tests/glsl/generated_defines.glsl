// Stand-ins for the #defines the generator writes before the templates (the generic program's
// constants, core/src/generic_program.h), so that each template compiles on its own. The values
// only need to be of the right kinds: the kernels the renderer compiles get the generator's.
#define GENERIC_BASE 0
#define GENERIC_END_OF_OBJECTS 4294967295u
#define GENERIC_PLANE -2.0
#define GENERIC_FLAG_HIT_OBJECT_NORMALS 1u
#define GENERIC_FLAG_SCENE_BOUNDS 2u
#define GENERIC_PUSH_POINT 3u
#define GENERIC_POP_POINT 4u
#define GENERIC_FIRST_NODE 8u
#define GENERIC_MOVE_SHIFT 1u
#define GENERIC_MOVE_MATRIX 2u
#define GENERIC_MOVE_FROM_FRAME 4u
#define GENERIC_EFFECT_PUSH 0u
#define GENERIC_EFFECT_REPLACE 1u
#define GENERIC_EFFECT_COMBINE 2u
#define GENERIC_EFFECT_COMBINE_WITH 3u
#define GENERIC_DISTANCES 8
#define GENERIC_NESTED_CHAINS 5
