// procsdf check FILE.glsl: evaluates a custom primitive on a Vulkan device over a sampled region
// and reports NaN and infinite values, its Lipschitz constant, whether it is an exact distance,
// and its bounds. Exits 1 when a declared property (or the tracer's assumption of Lipschitz 1)
// does not hold, so it can run in a researcher's CI on lavapipe.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_args.h"
#include "commands.h"
#include "load_flags.h"
#include "procsdf/field_check.h"
#include "procsdf/vk/context.h"
#include "procsdf/vk/probe.h"

namespace procsdf::cli {
namespace {

bool parse_param(const std::string& text, std::string& name, glm::dvec3& value) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) return false;
  name = text.substr(0, eq);
  std::stringstream values(text.substr(eq + 1));
  std::string part;
  int n = 0;
  while (std::getline(values, part, ',') && n < 3) {
    char* end = nullptr;
    value[n++] = std::strtod(part.c_str(), &end);
    if (end == part.c_str() || *end != '\0') return false;
  }
  if (n == 1) value.y = value.z = value.x;
  return n == 1 || n == 3;
}

}  // namespace

int check_command(int argc, char** argv) {
  Args args(argc, argv, 2);
  FieldCheckOptions options;
  const auto region = args.take("--region");
  const auto points = args.take_int<int>("--points", 4, 256);
  const auto device = args.take("--device");
  std::vector<std::string> param_texts;
  while (auto p = args.take_next("--param")) param_texts.push_back(*p);
  // The scene-loading flags, taken so that one set of flags works for every command: check runs
  // the custom code it is given, so --no-custom-code refuses that outright.
  const LoadOptions load_options = take_load_flags(args);
  if (!args.error().empty() || args.rest().size() != 1) {
    if (!args.error().empty()) std::fprintf(stderr, "procsdf check: %s\n", args.error().c_str());
    std::fprintf(stderr,
                 "usage: procsdf check FILE.glsl [--region R] [--points N] [--param NAME=V or NAME=X,Y,Z]... [--device D]\n"
                 "  samples the custom primitive of FILE.glsl over [-R, R]^3 (default: its declared bounds grown\n"
                 "  by 25%%, else R = 2) on a jittered N^3 grid (default 32) and reports NaN and infinite values,\n"
                 "  its Lipschitz constant, whether it is an exact distance, and its bounds; exits 1 when a\n"
                 "  declared property does not hold.\n");
    return 2;
  }
  if (region) {
    char* end = nullptr;
    const double r = std::strtod(region->c_str(), &end);
    if (end == region->c_str() || *end != '\0' || !(r > 0)) {
      std::fprintf(stderr, "procsdf check: --region expects a positive half-size, got '%s'\n", region->c_str());
      return 2;
    }
    options.region_min = glm::dvec3(-r);
    options.region_max = glm::dvec3(r);
  }
  if (points) options.points_per_axis = *points;
  for (const std::string& t : param_texts) {
    std::string name;
    glm::dvec3 v(0.0);
    if (!parse_param(t, name, v)) {
      std::fprintf(stderr, "procsdf check: --param expects NAME=VALUE or NAME=X,Y,Z, got '%s'\n", t.c_str());
      return 2;
    }
    options.params[name] = v;
  }
  const std::string path = args.rest()[0];
  if (!load_options.allow_custom_code) {
    std::fprintf(stderr, "%s: custom code is refused (--no-custom-code), and check compiles and runs it on the device\n",
                 path.c_str());
    return 2;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "%s: cannot open the custom file\n", path.c_str());
    return 2;
  }
  std::ostringstream text;
  text << in.rdbuf();

  vk::ContextOptions context_options;
  context_options.device = device.value_or("");
  auto context = vk::VulkanContext::create(context_options);
  if (!context) {
    std::fprintf(stderr, "%s\n", context.error_text().c_str());
    return 2;
  }
  Result<FieldCheckReport> report = check_custom_primitive(
      {path, text.str()}, options, vk::field_check_probe(**context));
  if (!report) {
    std::fprintf(stderr, "%s\n", report.error_text().c_str());
    return 2;
  }
  std::fputs(report->text().c_str(), stdout);
  return report->ok() ? 0 : 1;
}

}  // namespace procsdf::cli
