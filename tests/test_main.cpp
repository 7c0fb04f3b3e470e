// The doctest runner for the whole suite. Before any test runs, the SPIR-V disk cache is pointed
// at the build folder (unless PROCSDF_CACHE_DIR already names one), so the suite never writes to
// the user's home however it is started. This is done here rather than through
// doctest_discover_tests' ENVIRONMENT, which keeps only the first entry of a list.
#define DOCTEST_CONFIG_IMPLEMENT
#include <doctest/doctest.h>

#include <cstdlib>

int main(int argc, char** argv) {
  setenv("PROCSDF_CACHE_DIR", PROCSDF_TEST_CACHE_DIR, /*overwrite=*/0);
  doctest::Context context(argc, argv);
  return context.run();
}
