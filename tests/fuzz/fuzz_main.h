// The body every fuzz target shares: the input as text, the target's checks (fuzz_checks.h), and an
// abort on any finding, which libFuzzer records as a crash and keeps the input of.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "fuzz_checks.h"

#define PROCSDF_FUZZ_TARGET(check, file_name)                                          \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { \
    const std::string text(reinterpret_cast<const char*>(data), size);               \
    const procsdf::fuzz::Findings findings = check(text, file_name);                 \
    for (const std::string& f : findings) std::fprintf(stderr, "FINDING: %s\n", f.c_str()); \
    if (!findings.empty()) std::abort();                                              \
    return 0;                                                                         \
  }
