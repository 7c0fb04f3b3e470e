// libFuzzer target: the importer of ProcSDF projects (import_procsdf) and what follows an import.
#include "fuzz_main.h"

PROCSDF_FUZZ_TARGET(procsdf::fuzz::check_procsdf_text, "fuzz.procsdf")
