// Inputs that once broke the loader, the importer or the custom GLSL parser (found by the fuzzers
// of tests/fuzz/ or while writing them), kept under tests/data/fuzz_regressions/<target>/. Each one
// goes through the same checks as in the fuzz target (fuzz_checks.h: located diagnostics, and an
// accepted scene that validates, generates, evaluates and saves to what loads back the same), in
// this ordinary build; and each has its own expectation below, through the entry point a user
// reaches (load_scene_file, parse_custom_glsl), so a kept input never passes by saying nothing.
#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "fuzz/fuzz_checks.h"
#include "procsdf/custom_types.h"
#include "procsdf/procsdf_import.h"
#include "procsdf/scene_io.h"

using namespace procsdf;
namespace fs = std::filesystem;

namespace {

// A REQUIRE would end the whole test case (doctest stops at the first fatal failure, subcases too),
// hiding the entries after it: check, and leave only this entry.
#define CHECK_OR_RETURN(condition) \
  do {                             \
    CHECK(condition);              \
    if (!(condition)) return;      \
  } while (0)

const fs::path kRegressions = fs::path(PROCSDF_TEST_DATA_DIR) / "fuzz_regressions";

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The kept inputs, as "<target>/<file>", in a stable order.
std::vector<std::string> kept_inputs() {
  std::vector<std::string> out;
  // A target with no kept input has no folder (git keeps no empty folders).
  for (const char* target : {"scene", "procsdf", "custom"}) {
    if (!fs::is_directory(kRegressions / target)) continue;
    for (const auto& entry : fs::directory_iterator(kRegressions / target))
      if (entry.is_regular_file()) out.push_back(std::string(target) + "/" + entry.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The fuzz target's checks, under the name the target gives its input.
fuzz::Findings fuzz_checks(const std::string& kept) {
  const std::string text = read_text(kRegressions / kept);
  const std::string target = kept.substr(0, kept.find('/'));
  if (target == "scene") return fuzz::check_scene_text(text, std::string(PROCSDF_SOURCE_DIR) + "/samples/custom/fuzz.json");
  if (target == "procsdf") return fuzz::check_procsdf_text(text, "fuzz.procsdf");
  return fuzz::check_custom_text(text, "fuzz.glsl");
}

Result<Scene> load_kept(const std::string& kept) {
  const std::string path = (kRegressions / kept).string();
  Result<Scene> scene = load_scene_file(path);
  for (const Diagnostic& d : scene.errors()) {
    INFO(d.format());
    CHECK(d.file == path);
    CHECK(d.line >= 1);
  }
  return scene;
}

// The warning of `scene` whose message holds `text`, or null.
const Diagnostic* warning_with(const Scene& scene, const std::string& text) {
  for (const Diagnostic& d : scene.warnings)
    if (d.message.find(text) != std::string::npos) return &d;
  return nullptr;
}

// What each kept input must give, beyond passing the fuzz checks. A new file needs an entry here.
const std::map<std::string, std::function<void(const std::string&)>>& expectations() {
  static const std::map<std::string, std::function<void(const std::string&)>> table = {
      // The range clamp of a float parameter's default set y and z too, so a node written with
      // its default value differed from one that left it out, and a saved scene loaded back
      // different.
      {"custom/float_default_clamped_yz.glsl",
       [](const std::string& kept) {
         ParsedCustomType parsed = parse_custom_glsl(read_text(kRegressions / kept), kept);
         INFO(format_diagnostics(parsed.errors));
         CHECK_OR_RETURN(parsed.node);
         CHECK_OR_RETURN(parsed.node->params.size() == 1);
         CHECK(parsed.node->params[0].default_value == glm::dvec3(0.5, 0, 0));
       }},
      // A camera origin past 1e12 was imported as it stood: the converted scene did not load
      // back (the loader's camera range), and at 1e17 the target one unit ahead was the same point.
      {"procsdf/camera_origin_far_out.procsdf",
       [](const std::string& kept) {
         Result<Scene> scene = load_kept(kept);
         INFO(scene.error_text());
         CHECK_OR_RETURN(scene.ok());
         CHECK(scene->camera.position == glm::dvec3(0, 0, 1e12));
         CHECK(scene->camera.target != scene->camera.position);
         const Diagnostic* w = warning_with(*scene, "cameraOrigin");
         CHECK_OR_RETURN(w);
         CHECK(w->line == 3);
         CHECK(w->message.find("clamped to [0, 0, 1000000000000]") != std::string::npos);
       }},
      // A focal length of 1e308 gave a field of view of 1e-306 degrees, below what a scene file
      // may hold.
      {"procsdf/focal_length_huge.procsdf",
       [](const std::string& kept) {
         Result<Scene> scene = load_kept(kept);
         INFO(scene.error_text());
         CHECK_OR_RETURN(scene.ok());
         CHECK(scene->camera.fov_y == 0.01);
         const Diagnostic* w = warning_with(*scene, "under 0.01 degrees");
         CHECK_OR_RETURN(w);
         CHECK(w->line == 8);
       }},
      // (fuzzer) With no nodeLink the Final node has no objects; the error was validate_scene's
      // scene-wide "no objects", with no line.
      {"procsdf/final_node_without_links.procsdf",
       [](const std::string& kept) {
         Result<Scene> scene = load_kept(kept);
         CHECK_OR_RETURN(!scene.ok());
         CHECK_OR_RETURN(scene.errors().size() == 1);
         const Diagnostic& d = scene.errors()[0];
         CHECK(d.line == 46);
         CHECK(d.node == "2 (Final node)");
         CHECK(d.message.find("no node is linked to the Final node") != std::string::npos);
       }},
  };
  return table;
}

}  // namespace

TEST_CASE("fuzz regressions: every kept input passes the fuzz targets' checks") {
  const std::vector<std::string> kept = kept_inputs();
  REQUIRE(!kept.empty());
  for (const std::string& k : kept) {
    CAPTURE(k);
    for (const std::string& finding : fuzz_checks(k)) {
      INFO(finding);
      CHECK(false);
    }
  }
}

TEST_CASE("fuzz regressions: every kept input gives what its entry expects") {
  // One subcase per input: each entry is reported under its own name.
  for (const auto& [k, check] : expectations()) {
    SUBCASE(k.c_str()) { check(k); }
  }
}

TEST_CASE("fuzz regressions: every kept input has an expectation and every expectation its input") {
  const std::vector<std::string> kept = kept_inputs();
  for (const std::string& k : kept) {
    CAPTURE(k);
    CHECK_MESSAGE(expectations().count(k) == 1, "a kept input without an expectation in test_fuzz_regressions.cpp");
  }
  for (const auto& entry : expectations()) {
    const std::string& k = entry.first;
    CAPTURE(k);
    CHECK_MESSAGE(std::find(kept.begin(), kept.end(), k) != kept.end(), "an expectation whose file is gone");
  }
}

// The function scan of the custom parser searched for the ')' after every '(' afresh: quadratic,
// some 12 minutes for these 8 MiB (a custom file may have 16). Linear now, so this ends at once;
// before, the ctest timeout ended it. The input is made here rather than kept: it is only its size.
// The containment scan (custom_code_scan.cpp) now refuses it first, as linearly: brackets past the
// nesting limit, a statement past the token limit and the outermost '(' never closed, one message
// each, all on the code's line.
TEST_CASE("fuzz regressions: 8 MiB of open parentheses in a custom file is an error at its code's line") {
  const std::string text = "// type primitive\n// name Deep\n" + std::string(std::size_t(8) << 20, '(') + ")";
  ParsedCustomType parsed = parse_custom_glsl(text, "deep.glsl");
  REQUIRE(parsed.errors.size() == 3);
  for (const Diagnostic& d : parsed.errors) CHECK(d.line == 3);
  CHECK(format_diagnostics(parsed.errors).find("brackets nest more than 256 deep") != std::string::npos);
  CHECK(format_diagnostics(parsed.errors).find("'(' is never closed in this file (nor are") != std::string::npos);
}
