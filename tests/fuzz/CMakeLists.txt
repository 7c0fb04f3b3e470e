# libFuzzer targets for the parsers of untrusted input (issue 7): the JSON scene loader, the
# .procsdf importer and the annotated custom GLSL parser, each followed by the CPU-only stages a
# loaded scene goes through (fuzz_checks.h). Built when PROCSDF_FUZZ is on, with clang and
# PROCSDF_SANITIZE only; scripts/fuzz.sh builds them in build-san/ and runs them on the seed
# corpora under corpus/.
#
# procsdf_core carries libFuzzer's coverage instrumentation (fuzzer-no-link) besides the
# sanitizers, so a bug deep in the generator is found and reported like one in a parser. The
# sanitizer runtime gives the coverage hooks a no-op default, so the tests and the command linked
# to this core run as usual.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang" OR NOT PROCSDF_SANITIZE)
  message(FATAL_ERROR "PROCSDF_FUZZ needs clang's libFuzzer and PROCSDF_SANITIZE=ON; configure "
                      "with scripts/configure-sanitized.sh (scripts/fuzz.sh does)")
endif()

target_compile_options(procsdf_core PRIVATE -fsanitize=fuzzer-no-link)

foreach(target fuzz_scene_loader fuzz_procsdf_import fuzz_custom_glsl)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE procsdf_core)
  target_compile_definitions(${target} PRIVATE PROCSDF_FUZZ_SCENE_DIR="${PROJECT_SOURCE_DIR}/samples/custom")
endforeach()
