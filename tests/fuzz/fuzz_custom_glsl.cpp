// libFuzzer target: the annotated GLSL parser of custom node types and materials
// (parse_custom_glsl), and a scene that uses the type when it parses.
#include "fuzz_main.h"

PROCSDF_FUZZ_TARGET(procsdf::fuzz::check_custom_text, "fuzz.glsl")
