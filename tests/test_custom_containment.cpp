// Custom code stays in its box (docs/ROBUSTNESS.md, "What a shader can do"; docs/CUSTOM_NODES.md,
// "What custom code may use"): the parser refuses extensions off the allowed list, directives that
// reach past the file, reserved names and code past the size limits, each at the file's line; the
// SPIR-V check refuses what the project's kernels do not use, whatever the GLSL said; a file's
// macros end with it; and work the device's loop limit cut short is a failure.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "procsdf/custom_types.h"
#include "procsdf/field_check.h"
#include "procsdf/generator.h"
#include "procsdf/limits.h"
#include "procsdf/scene_io.h"
#include "procsdf/vk/probe.h"
#include "procsdf/vk/shader_compiler.h"
#include "procsdf/vk/spirv_containment.h"
#include "test_support.h"

using namespace procsdf;

namespace {

// A primitive "Blob" with `body` as its function's body and `before` between header and function.
std::string blob(const std::string& body, const std::string& before = "") {
  return "// type primitive\n// name Blob\n// float_params r\n" + before +
         "float Blob(vec3 p, float r) {\n" + body + "\n}\n";
}

// The errors of parsing `text` as "blob.glsl", one per line.
std::string errors_of(const std::string& text) {
  return format_diagnostics(parse_custom_glsl(text, "blob.glsl").errors);
}

bool accepted(const std::string& text) {
  const ParsedCustomType t = parse_custom_glsl(text, "blob.glsl");
  INFO(format_diagnostics(t.errors));
  return t.errors.empty() && t.node.has_value();
}

std::string scene_of_blob() {
  return R"({
  "camera": {"position": [0, 0, 4], "target": [0, 0, 0], "fov_y": 40},
  "render": {"width": 24, "height": 16, "samples": 2, "max_bounces": 2},
  "materials": {"m": {"type": "diffuse", "color": [0.8, 0.5, 0.3]}},
  "nodes": {"b": {"type": "Blob", "r": 1}, "o": {"type": "object", "input": "b", "material": "m"}},
  "objects": ["o"]})";
}

Result<CompiledScene> compile_blob(const std::string& glsl, KernelKind kind = KernelKind::Render) {
  Result<Scene> scene = load_scene_from_string(scene_of_blob(), "scene.json", {{"blob.glsl", glsl}});
  if (!scene) return scene.errors();
  return compile_scene(*scene, GeneratorOptions{kind});
}

std::string repeat(const std::string& s, std::size_t n, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < n; ++i) out += (i ? sep : "") + s;
  return out;
}

// A minimal module: header, then `body` words.
std::vector<std::uint32_t> module(std::vector<std::uint32_t> body) {
  std::vector<std::uint32_t> m = {0x07230203u, 0x00010300u, 0u, 100u, 0u};
  m.insert(m.end(), body.begin(), body.end());
  return m;
}
std::uint32_t op(std::uint32_t code, std::uint32_t words) { return words << 16 | code; }

}  // namespace

TEST_CASE("containment: extensions off the allowed list are refused at the custom file's line") {
  for (const char* e : {"GL_EXT_buffer_reference", "GL_EXT_buffer_reference2", "GL_EXT_buffer_reference_uvec2",
                        "GL_ARB_gpu_shader_int64", "GL_EXT_shader_explicit_arithmetic_types_int64",
                        "GL_EXT_shader_atomic_float", "GL_EXT_debug_printf", "GL_EXT_ray_query"}) {
    const std::string text = errors_of(blob("return length(p) - r;", std::string("#extension ") + e + " : require\n"));
    INFO(text);
    CHECK(text.find("blob.glsl:4: node 'Blob': #extension " + std::string(e) + " is not allowed in custom code") !=
          std::string::npos);
    CHECK(text.find("may enable only GL_EXT_control_flow_attributes") != std::string::npos);
  }
  CHECK(accepted(blob("[[unroll]] for (int i = 0; i < 2; ++i) r += 0.0;\nreturn length(p) - r;",
                      "#extension GL_EXT_control_flow_attributes : enable\n")));
  // In a comment or a continued comment line it is no directive.
  CHECK(accepted(blob("return length(p) - r;", "/* #extension GL_EXT_buffer_reference : require */\n")));
}

TEST_CASE("containment: the SPIR-V check refuses capabilities - extensions - addressing and storage classes the kernels do not use") {
  SUBCASE("hand-built modules") {
    // OpCapability Int64 (11); OpCapability PhysicalStorageBufferAddresses (5347)
    Status s = vk::check_spirv_containment(module({op(17, 2), 1u, op(17, 2), 11u, op(17, 2), 5347u}), "m.spv");
    REQUIRE(!s);
    CHECK(s.error_text().find("m.spv: the shader declares the SPIR-V capability Int64; procsdf's kernels do not use it "
                              "and custom code may not") != std::string::npos);
    CHECK(s.error_text().find("PhysicalStorageBufferAddresses") != std::string::npos);
    // OpExtension "SPV_KHR_physical_storage_buffer"
    std::vector<std::uint32_t> words = {op(10, 9)};
    const std::string name = "SPV_KHR_physical_storage_buffer";
    for (std::size_t i = 0; i < 8 * 4; i += 4) {
      std::uint32_t w = 0;
      for (int b = 0; b < 4; ++b) w |= std::uint32_t(i + b < name.size() ? name[i + b] : 0) << (8 * b);
      words.push_back(w);
    }
    s = vk::check_spirv_containment(module(words));
    REQUIRE(!s);
    CHECK(s.error_text().find("the SPIR-V extension SPV_KHR_physical_storage_buffer") != std::string::npos);
    // OpMemoryModel PhysicalStorageBuffer64 (5348) GLSL450
    s = vk::check_spirv_containment(module({op(14, 3), 5348u, 1u}));
    REQUIRE(!s);
    CHECK(s.error_text().find(", not Logical: pointers would be numbers") != std::string::npos);
    // OpTypePointer %2 PhysicalStorageBuffer (5349) %1
    s = vk::check_spirv_containment(module({op(22, 3), 1u, 32u, op(32, 4), 2u, 5349u, 1u}));
    REQUIRE(!s);
    CHECK(s.error_text().find("storage class PhysicalStorageBuffer") != std::string::npos);
    // An instruction that runs past the end.
    CHECK(!vk::check_spirv_containment(module({op(17, 9), 1u})));
    CHECK(!vk::check_spirv_containment({1u, 2u, 3u}));
    // What the kernels use passes.
    CHECK(vk::check_spirv_containment(module({op(17, 2), 1u, op(17, 2), 46u, op(14, 3), 0u, 1u})));
  }
  SUBCASE("GLSL the front check lets through: double precision (Float64) in a custom node") {
    Result<CompiledScene> compiled = compile_blob(blob("double d = double(length(p)) - double(r);\nreturn float(d);"));
    INFO(compiled.error_text());
    REQUIRE(compiled.ok());
    Result<vk::CompileResult> spirv = vk::compile_glsl(*compiled);
    REQUIRE(spirv.ok());
    Status s = vk::check_spirv_containment(spirv->spirv, compiled->source_name);
    REQUIRE(!s);
    CHECK(s.error_text().find("the SPIR-V capability Float64") != std::string::npos);
    // and the renderer's own path refuses it the same way
    CHECK(vk::check_reflection(spirv->spirv, *compiled).error_text().find("Float64") != std::string::npos);
  }
  SUBCASE("an array sized by a constant expression") {
    Result<CompiledScene> compiled =
        compile_blob(blob("float a[1000 * 1000 * 1000];\na[int(p.x) & 3] = r;\nreturn length(p) - a[0];"));
    INFO(compiled.error_text());
    REQUIRE(compiled.ok());
    Result<vk::CompileResult> spirv = vk::compile_glsl(*compiled);
    REQUIRE(spirv.ok());
    Status s = vk::check_spirv_containment(spirv->spirv);
    REQUIRE(!s);
    CHECK(s.error_text().find("holds 1000000000 scalars, more than the 4096") != std::string::npos);
  }
  SUBCASE("a loop nothing leaves") {
    Result<CompiledScene> compiled = compile_blob(blob("for (;;) {}\nreturn length(p) - r;"));
    INFO(compiled.error_text());
    REQUIRE(compiled.ok());
    Result<vk::CompileResult> spirv = vk::compile_glsl(*compiled);
    REQUIRE(spirv.ok());
    CHECK(vk::check_spirv_containment(spirv->spirv).error_text().find("a loop that nothing leaves") != std::string::npos);
    // a loop left by a return is fine
    compiled = compile_blob(blob("for (;;) { if (p.x > -1e30) return length(p) - r; }"));
    INFO(compiled.error_text());
    REQUIRE(compiled.ok());
    spirv = vk::compile_glsl(*compiled);
    REQUIRE(spirv.ok());
    CHECK(vk::check_spirv_containment(spirv->spirv).ok());
  }
  SUBCASE("every sample scene's kernels pass") {
    for (const char* name : {"default.json", "every_node.json"}) {
      Scene scene = test::load_sample(name);
      for (int generic = 0; generic < 2; ++generic) {
        Result<CompiledScene> compiled = generic ? compile_scene(scene, GeneratorOptions{KernelKind::Render, true}) : compile_scene(scene);
        INFO(compiled.error_text());
        REQUIRE(compiled.ok());
        Result<vk::CompileResult> spirv = vk::compile_glsl(*compiled);
        REQUIRE(spirv.ok());
        Status s = vk::check_spirv_containment(spirv->spirv);
        INFO(s.error_text());
        CHECK(s.ok());
      }
    }
  }
}

TEST_CASE("containment: a custom file's #define ends with the file - the image is the one without it") {
  const std::string plain = blob("return length(p) - r;");
  const std::string with_macro = blob("return distance(p, vec3(0.0)) - r;", "#define length(x) 0.0\n");
  REQUIRE(accepted(with_macro));
  Result<CompiledScene> compiled = compile_blob(with_macro);
  INFO(compiled.error_text());
  REQUIRE(compiled.ok());
  // the #undef comes right after the file's last line
  const std::size_t function = compiled->source.find("float Blob(vec3 p, float r)");
  REQUIRE(function != std::string::npos);
  const std::size_t undef = compiled->source.find("#undef length", function);
  REQUIRE(undef != std::string::npos);
  CHECK(compiled->source.find("scene_field", function) > undef);

  auto context = test::make_context();
  Result<Scene> a = load_scene_from_string(scene_of_blob(), "scene.json", {{"blob.glsl", plain}});
  Result<Scene> b = load_scene_from_string(scene_of_blob(), "scene.json", {{"blob.glsl", with_macro}});
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  const ImageRGBA32F ia = test::render_scene(*context, *a);
  const ImageRGBA32F ib = test::render_scene(*context, *b);
  REQUIRE(ia.pixels.size() == ib.pixels.size());
  // The same bits; and independently, the sphere is there: the centre pixel is lit clay, not black.
  CHECK(ia.pixels == ib.pixels);
  CHECK(ib.at(ib.width / 2, ib.height / 2)[0] > 0.02f);
}

TEST_CASE("containment: directives that reach past the file are refused at its line") {
  CHECK(errors_of(blob("return length(p) - r;", "#line 100 \"other.glsl\"\n")).find(
            "blob.glsl:4: node 'Blob': #line is not allowed in custom code") != std::string::npos);
  CHECK(errors_of(blob("return length(p) - r;", "#version 450\n")).find("blob.glsl:4: node 'Blob': #version is not allowed") !=
        std::string::npos);
  CHECK(errors_of(blob("return length(p) - r;", "#include \"x.glsl\"\n")).find("#include is not allowed") != std::string::npos);
  CHECK(errors_of(blob("return length(p) - r;", "#pragma optimize(off)\n")).find("#pragma is not allowed") != std::string::npos);
  // An unterminated #if, at its own line; an #endif too many; #else without #if.
  CHECK(errors_of(blob("return length(p) - r;", "\n#ifdef FOO\n")).find(
            "blob.glsl:5: node 'Blob': #ifdef is never closed by an #endif in this file") != std::string::npos);
  CHECK(errors_of(blob("return length(p) - r;", "#endif\n")).find("blob.glsl:4: node 'Blob': #endif without an #if") !=
        std::string::npos);
  CHECK(errors_of(blob("return length(p) - r;", "#else\n")).find("#else without an #if") != std::string::npos);
  CHECK(accepted(blob("return length(p) - r;", "#if 1\n#define K 2.0\n#else\n#define K 3.0\n#endif\n")));
  // #undef of a name the file did not define (a template's guard), and of its own.
  CHECK(errors_of(blob("return length(p) - r;", "#undef PI\n")).find(
            "blob.glsl:4: node 'Blob': #undef PI: this file did not #define PI") != std::string::npos);
  CHECK(accepted(blob("return length(p) - r;", "#define K 2.0\n#undef K\n")));
  // A directive continued by a backslash, and one inside a comment.
  CHECK(errors_of(blob("return length(p) - r;", "#define A 1.0 \\\n  + 2.0\n#li\\\nne 7\n")).find(
            "blob.glsl:6: node 'Blob': #line is not allowed") != std::string::npos);
  CHECK(accepted(blob("return length(p) - r;", "/*\n#line 5\n*/\n// #version 100\n")));
  // A comment the file never closes, a backslash on its last line: both would swallow the code
  // after the file.
  CHECK(errors_of(blob("return length(p) - r;") + "/* open").find("this /* comment is never closed") != std::string::npos);
  CHECK(errors_of(blob("return length(p) - r;") + "// \\").find("last line ends in a backslash") != std::string::npos);
}

TEST_CASE("containment: reserved names are refused as the function's - a parameter's or a macro's name") {
  CHECK(errors_of("// type primitive\n// name main\n// float_params r\nfloat main(vec3 p, float r) { return 0.0; }\n")
            .find("blob.glsl:2: `// name main`: 'main' is a GLSL keyword or reserved name") != std::string::npos);
  CHECK(errors_of("// type primitive\n// name scene_map2\nfloat scene_map2(vec3 p) { return 0.0; }\n")
            .find("names starting with 'scene_' are reserved") != std::string::npos);
  CHECK(errors_of("// type primitive\n// name Blob\n// float_params gl_r\nfloat Blob(vec3 p, float gl_r) { return 0.0; }\n")
            .find("blob.glsl:3: node 'Blob': parameter label 'gl_r': names starting with 'gl_' are reserved") !=
        std::string::npos);
  CHECK(errors_of("// type primitive\n// name Blob\n// float_params r\nfloat Blob(vec3 sdf_p, float r) { return 0.0; }\n")
            .find("parameter 'sdf_p': names starting with 'sdf_' are reserved") != std::string::npos);
  CHECK(errors_of(blob("return length(p) - r;", "#define float double\n")).find(
            "blob.glsl:4: node 'Blob': #define float: 'float' is a GLSL keyword") != std::string::npos);
  CHECK(errors_of(blob("return length(p) - r;", "#define PROCSDF_COMMON_GLSL\n")).find("reserved") != std::string::npos);
  CHECK(errors_of(blob("return length(p) - r;", "#define g_seed 1\n")).find("'g_' are reserved") != std::string::npos);
}

TEST_CASE("containment: size limits - at the limit it compiles - past it a located error") {
  SUBCASE("tokens per statement") {
    // `return a+a+...;`: return, the terms and their '+', ';'.
    const std::size_t terms = (limits::kMaxCustomStatementTokens - 2 + 1) / 2;  // 2 * terms - 1 + 2 <= limit
    const std::string at = blob("float a = r;\nreturn " + repeat("a", terms, "+") + ";");
    REQUIRE(accepted(at));
    Result<CompiledScene> compiled = compile_blob(at);
    INFO(compiled.error_text());
    REQUIRE(compiled.ok());
    Result<vk::CompileResult> spirv = vk::compile_glsl(*compiled);
    INFO(spirv.error_text());
    CHECK(spirv.ok());
    const std::string past = errors_of(blob("float a = r;\nreturn " + repeat("a", terms + 1, "+") + ";"));
    CHECK(past.find("blob.glsl:6: node 'Blob': this statement is more than 4096 tokens long") != std::string::npos);
    // the 20,000-term sum that crashed glslang, and a macro that multiplies a shorter one
    CHECK(errors_of(blob("return " + repeat("r", 20000, "+") + ";")).find("more than 4096 tokens") != std::string::npos);
    CHECK(errors_of(blob("return B;", "#define A " + repeat("r", 100, "+") + "\n#define B " + repeat("A", 100, "+") + "\n"))
              .find("blob.glsl:7: node 'Blob': this statement is more than 4096 tokens long (macros expanded)") !=
          std::string::npos);
    // A function-like macro that uses its argument twice doubles it at each nested call: 2^8 r's
    // stay within the limit, 2^13 do not, however short the text (and a macro calling it too).
    const std::string twice = "#define F(x) (x + x)\n";
    auto nested = [](const char* f, int depth) { return repeat(std::string(f) + "(", std::size_t(depth), "") + "r" + repeat(")", std::size_t(depth), ""); };
    const std::string within = blob("return " + nested("F", 8) + ";", twice);
    REQUIRE(accepted(within));
    CHECK(vk::compile_glsl(*compile_blob(within)).ok());
    CHECK(errors_of(blob("return " + nested("F", 13) + ";", twice)).find("blob.glsl:6: node 'Blob': this statement is more than 4096 tokens long (macros expanded)") !=
          std::string::npos);
    CHECK(errors_of(blob("return " + nested("G", 7) + ";", twice + "#define G(y) F(F(y))\n")).find("more than 4096 tokens") !=
          std::string::npos);
  }
  SUBCASE("nesting") {
    const std::size_t depth = limits::kMaxCustomNesting - 1;  // the function's { is one level
    const std::string at = blob("return " + repeat("abs(", depth, "") + "r" + repeat(")", depth, "") + " + length(p);");
    REQUIRE(accepted(at));
    Result<CompiledScene> compiled = compile_blob(at);
    INFO(compiled.error_text());
    REQUIRE(compiled.ok());
    CHECK(vk::compile_glsl(*compiled).ok());
    const std::string past = blob("return " + repeat("abs(", depth + 1, "") + "r" + repeat(")", depth + 1, "") + ";");
    CHECK(errors_of(past).find("blob.glsl:5: node 'Blob': brackets nest more than 256 deep here") != std::string::npos);
  }
  SUBCASE("array sizes") {
    const std::string at = blob("vec4 a[1024];\na[int(p.x) & 7] = vec4(r);\nreturn length(p) - a[0].x;");
    REQUIRE(accepted(at));
    Result<CompiledScene> compiled = compile_blob(at);
    INFO(compiled.error_text());
    REQUIRE(compiled.ok());
    Result<vk::CompileResult> spirv = vk::compile_glsl(*compiled);
    REQUIRE(spirv.ok());
    CHECK(vk::check_spirv_containment(spirv->spirv).ok());
    CHECK(errors_of(blob("vec4 a[1025];\nreturn r;")).find("blob.glsl:5: node 'Blob': an array of more than 4096 scalars") !=
          std::string::npos);
    CHECK(errors_of(blob("float a[1000000000];\nreturn r;")).find("an array of more than 4096 scalars") != std::string::npos);
    CHECK(errors_of(blob("float a[200][200];\nreturn r;")).find("an array of more than 4096 scalars") != std::string::npos);
    CHECK(errors_of(blob("ivec4 a[1025];\nreturn r;")).find("an array of more than 4096 scalars") != std::string::npos);
    // one scalar past the limit, sized by an expression: the SPIR-V check
    compiled = compile_blob(blob("float a[4096 + 1];\na[int(p.x) & 7] = r;\nreturn length(p) - a[0];"));
    INFO(compiled.error_text());
    REQUIRE(compiled.ok());
    spirv = vk::compile_glsl(*compiled);
    REQUIRE(spirv.ok());
    CHECK(vk::check_spirv_containment(spirv->spirv).error_text().find("holds 4097 scalars") != std::string::npos);
  }
}

TEST_CASE("containment: procsdf check reports a field the loop limit cut short as a fault - not exact") {
  auto context = test::make_context();
  const ProbeFunction probe = vk::field_check_probe(*context);
  FieldCheckOptions options;
  options.points_per_axis = 6;
  // An exact sphere behind a loop that runs past the device's limit (it would end after a
  // million iterations): what the loop does not reach, the sphere, is what the probes return.
  const std::string looping =
      "// type primitive\n// name Blob\n// float_params r\n// default r 1\n// exact\n"
      "float Blob(vec3 p, float r) {\n  for (int i = 0; i < 1000000; i++) { r += 1e-12; }\n  return length(p) - r;\n}\n";
  Result<FieldCheckReport> report = check_custom_primitive({"blob.glsl", looping}, options, probe);
  INFO(report.error_text());
  REQUIRE(report.ok());
  CHECK(report->loop_limited == report->probes);
  CHECK(report->classification != "exact distance");
  CHECK(!report->ok());
  CHECK(report->text().find("FAULT: the device's loop limit cut") != std::string::npos);
  // Without a place to report it, probe_distances fails.
  Result<Scene> scene = load_scene_from_string(scene_of_blob(), "scene.json", {{"blob.glsl", looping}});
  INFO(scene.error_text());
  REQUIRE(scene.ok());
  Result<CompiledScene> kernel = compile_scene(*scene, GeneratorOptions{KernelKind::Probe});
  REQUIRE(kernel.ok());
  CHECK(vk::probe_distances(*context, *kernel, {{0, 0, 0}}).error_text().find("loop limit cut 1 of 1 probes short") !=
        std::string::npos);
}
