# libFuzzer targets for the parsers of untrusted input (issue 7): the JSON scene loader, the
# .procsdf importer and the annotated custom GLSL parser, each followed by the CPU-only stages a
# loaded scene goes through (fuzz_checks.h). Built when PROCSDF_FUZZ is on, with clang only;
# scripts/fuzz.sh configures build-fuzz/ and runs them on the seed corpora under corpus/.
#
# procsdf_core itself is compiled with the sanitizers and libFuzzer's coverage instrumentation
# (fuzzer-no-link), so a bug deep in the generator is found and reported like one in a parser.
# Only core is instrumented: nothing here links Vulkan or glslang (glslang has no RTTI, which
# UBSan's vptr check would need).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PROCSDF_FUZZ needs clang's libFuzzer; configure with CC=clang CXX=clang++ "
                      "(scripts/fuzz.sh does)")
endif()

set(PROCSDF_SANITIZERS address,undefined)
# A UBSan report aborts, so libFuzzer keeps the input, instead of printing and going on.
set(PROCSDF_FUZZ_COMPILE_FLAGS -fsanitize=${PROCSDF_SANITIZERS} -fno-sanitize-recover=undefined
                               -fno-omit-frame-pointer -g)
target_compile_options(procsdf_core PRIVATE -fsanitize=fuzzer-no-link ${PROCSDF_FUZZ_COMPILE_FLAGS})

foreach(target fuzz_scene_loader fuzz_procsdf_import fuzz_custom_glsl)
  add_executable(${target} ${target}.cpp)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer ${PROCSDF_FUZZ_COMPILE_FLAGS})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,${PROCSDF_SANITIZERS})
  target_link_libraries(${target} PRIVATE procsdf_core)
  target_compile_definitions(${target} PRIVATE PROCSDF_FUZZ_SCENE_DIR="${PROJECT_SOURCE_DIR}/samples/custom")
endforeach()
