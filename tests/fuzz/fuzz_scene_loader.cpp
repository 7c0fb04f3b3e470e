// libFuzzer target: the JSON scene loader (load_scene_from_string) and what follows a load. The
// scene is named as if it lay in samples/custom/, so seeds that list that folder's custom files
// load them and reach the generator with custom nodes.
#include "fuzz_main.h"

PROCSDF_FUZZ_TARGET(procsdf::fuzz::check_scene_text, PROCSDF_FUZZ_SCENE_DIR "/fuzz.json")
