// The SPIR-V disk cache (issue 6): a second renderer (as a second process would) loads the shader
// from disk and skips glslang; a corrupt or truncated file is rejected, recompiled and rewritten;
// a folder that cannot be written costs one warning and nothing else; the folder comes from
// PROCSDF_CACHE_DIR, XDG_CACHE_HOME or HOME in that order. Each test uses a folder of its own.
#include <doctest/doctest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "procsdf/procsdf.h"
#include "procsdf/vk/shader_compiler.h"
#include "procsdf/vk/spirv_disk_cache.h"
#include "test_support.h"

namespace procsdf {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("procsdf_test_spirv_cache_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

CompiledScene sample_kernel(const std::string& name) {
  Scene scene = test::load_sample(name);
  scene.render.width = 32;
  scene.render.height = 24;
  Result<CompiledScene> compiled = compile_scene(scene);
  INFO(compiled.error_text());
  REQUIRE(compiled.ok());
  return std::move(compiled).value();
}

std::unique_ptr<vk::Renderer> renderer_with_cache(vk::VulkanContext& context, const CompiledScene& kernel,
                                                  const fs::path& dir) {
  vk::RendererOptions options;
  options.cache_dir = dir.string();
  auto made = vk::Renderer::create(context, kernel, 32, 24, options);
  INFO(made.error_text());
  REQUIRE(made.ok());
  return std::move(made).value();
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  if (fs::exists(dir))
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  return out;
}

// Sets an environment variable for one scope, then puts back what was there.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) setenv(name, value, 1);
    else unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_) setenv(name_, old_->c_str(), 1);
    else unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

}  // namespace

TEST_CASE("spirv disk cache: a second renderer loads the shader from disk and skips glslang") {
  auto context = test::make_context();
  const fs::path dir = fresh_dir("second");
  const CompiledScene kernel = sample_kernel("default.json");

  auto first = renderer_with_cache(*context, kernel, dir);
  vk::RenderStats s = first->stats();
  CHECK(s.spirv_origin == vk::SpirvOrigin::Compiled);
  CHECK(s.spirv_cache.compiled == 1);
  CHECK(s.spirv_cache.disk_writes == 1);
  CHECK(s.glslang_ms > 0);
  const std::vector<fs::path> files = files_in(dir / "spirv");
  REQUIRE(files.size() == 1);  // no temporary file left behind
  CHECK(files[0].extension() == ".spv");
  CHECK(files[0].string() == vk::SpirvDiskCache(dir.string()).path_for(kernel.source));
  REQUIRE(first->render(2).ok());
  auto expected = first->read_accumulation();
  REQUIRE(expected.ok());

  // A new renderer has an empty memory cache, as a new process would.
  auto second = renderer_with_cache(*context, kernel, dir);
  s = second->stats();
  CHECK(s.spirv_origin == vk::SpirvOrigin::DiskCache);
  CHECK(s.spirv_cache.from_disk == 1);
  CHECK(s.spirv_cache.compiled == 0);
  CHECK(s.spirv_cache.disk_writes == 0);
  CHECK(s.glslang_ms == 0);
  REQUIRE(second->render(2).ok());
  auto image = second->read_accumulation();
  REQUIRE(image.ok());
  CHECK(image->pixels == expected->pixels);

  // Another structure is another file; going back to the first takes its pipeline from memory.
  REQUIRE(second->set_program(sample_kernel("two_metal_balls.json")).ok());
  CHECK(second->stats().spirv_origin == vk::SpirvOrigin::Compiled);
  CHECK(files_in(dir / "spirv").size() == 2);
  REQUIRE(second->set_program(kernel).ok());
  CHECK(second->stats().spirv_origin == vk::SpirvOrigin::MemoryCache);
  CHECK(second->stats().spirv_cache.pipelines_reused == 1);
  CHECK(second->stats().spirv_cache.from_disk == 1);
  CHECK(second->take_warnings().empty());
  test::check_validation_clean(*context);
}

TEST_CASE("spirv disk cache: a corrupt or truncated file is ignored - recompiled and rewritten") {
  auto context = test::make_context();
  const fs::path dir = fresh_dir("corrupt");
  const CompiledScene kernel = sample_kernel("default.json");
  const std::string path = vk::SpirvDiskCache(dir.string()).path_for(kernel.source);
  (void)renderer_with_cache(*context, kernel, dir);
  REQUIRE(fs::exists(path));
  const auto good_size = fs::file_size(path);

  auto reload = [&] {
    auto r = renderer_with_cache(*context, kernel, dir);
    REQUIRE(r->render(1).ok());  // and it still renders
    return r->stats().spirv_cache;
  };

  SUBCASE("one flipped byte in the SPIR-V") {
    std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
    f.seekg(std::streamoff(good_size / 2));
    char c = 0;
    f.read(&c, 1);
    f.seekp(std::streamoff(good_size / 2));
    c = static_cast<char>(c ^ 0x10);
    f.write(&c, 1);
  }
  SUBCASE("truncated to half") { fs::resize_file(path, good_size / 2); }
  SUBCASE("truncated inside the header") { fs::resize_file(path, 20); }
  SUBCASE("empty") { fs::resize_file(path, 0); }

  const vk::SpirvCacheStats rejected = reload();
  CHECK(rejected.disk_rejected == 1);
  CHECK(rejected.from_disk == 0);
  CHECK(rejected.compiled == 1);
  CHECK(rejected.disk_writes == 1);
  CHECK(fs::file_size(path) == good_size);  // rewritten whole

  const vk::SpirvCacheStats again = reload();
  CHECK(again.from_disk == 1);
  CHECK(again.disk_rejected == 0);
  CHECK(again.compiled == 0);
  test::check_validation_clean(*context);
}

TEST_CASE("spirv disk cache: a file of another source or compiler under the same name is rejected") {
  const fs::path dir = fresh_dir("foreign");
  vk::SpirvDiskCache cache(dir.string());
  const std::vector<std::uint32_t> words = {0x07230203u, 0x00010300u, 1u, 2u, 3u};
  REQUIRE(cache.store("source a", words));
  std::vector<std::uint32_t> loaded;
  CHECK(cache.load("source a", loaded) == vk::DiskLookup::Hit);
  CHECK(loaded == words);
  CHECK(cache.load("source b", loaded) == vk::DiskLookup::Miss);
  // Source b's file replaced by source a's (a renamed file, or a hash collision): caught.
  fs::copy_file(cache.path_for("source a"), cache.path_for("source b"));
  CHECK(cache.load("source b", loaded) == vk::DiskLookup::Rejected);
  // Not SPIR-V (a bad magic number) even with a consistent header: never handed to the driver.
  REQUIRE(cache.store("source c", {1u, 2u, 3u}));
  CHECK(cache.load("source c", loaded) == vk::DiskLookup::Rejected);
  // The compiler's identity is part of the key: it names glslang's version.
  CHECK(vk::compiler_identity().rfind("glslang ", 0) == 0);
  // A disabled cache misses and writes nothing.
  vk::SpirvDiskCache off("");
  CHECK_FALSE(off.enabled());
  CHECK(off.load("source a", loaded) == vk::DiskLookup::Miss);
  CHECK_FALSE(off.store("source a", words));
}

TEST_CASE("spirv disk cache: a write over the size limit removes the least recently used files") {
  const fs::path dir = fresh_dir("trim");
  const std::vector<std::uint32_t> words(256, 0x07230203u);  // 1 KiB each, plus a 48-byte header
  const std::uint64_t file_bytes = 48 + 1024;
  vk::SpirvDiskCache cache(dir.string(), file_bytes * 9 / 2);  // room for four and a half
  const auto now = fs::file_time_type::clock::now();
  for (int i = 0; i < 4; ++i) {
    REQUIRE(cache.store("source " + std::to_string(i), words));
    // Distinct times, oldest first, whatever the file system's clock resolution.
    fs::last_write_time(cache.path_for("source " + std::to_string(i)), now - std::chrono::seconds(40 - 10 * i));
  }
  CHECK(files_in(dir / "spirv").size() == 4);
  // A hit makes source 0 the most recently used.
  std::vector<std::uint32_t> loaded;
  REQUIRE(cache.load("source 0", loaded) == vk::DiskLookup::Hit);
  // The fifth file takes the folder over its limit: trimmed to 3/4 of it (three files), the least
  // recently used going first.
  REQUIRE(cache.store("source 4", words));
  CHECK(files_in(dir / "spirv").size() == 3);
  CHECK(fs::exists(cache.path_for("source 0")));
  CHECK_FALSE(fs::exists(cache.path_for("source 1")));
  CHECK_FALSE(fs::exists(cache.path_for("source 2")));
  CHECK(fs::exists(cache.path_for("source 3")));
  CHECK(fs::exists(cache.path_for("source 4")));
}

TEST_CASE("spirv disk cache: a folder that cannot be written is skipped with one warning") {
  auto context = test::make_context();
  const fs::path dir = fresh_dir("unwritable");
  std::ofstream(dir / "a_file") << "in the way";  // a file where the cache folder would go
  const fs::path blocked = dir / "a_file" / "cache";

  auto r = renderer_with_cache(*context, sample_kernel("default.json"), blocked);
  REQUIRE(r->render(1).ok());
  REQUIRE(r->set_program(sample_kernel("two_metal_balls.json")).ok());
  REQUIRE(r->render(1).ok());
  const vk::SpirvCacheStats s = r->stats().spirv_cache;
  CHECK(s.compiled == 2);
  CHECK(s.disk_writes == 0);
  const std::vector<std::string> warnings = r->take_warnings();
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0].find("SPIR-V disk cache") != std::string::npos);
  CHECK(warnings[0].find("a_file") != std::string::npos);
  CHECK(r->take_warnings().empty());  // once
  test::check_validation_clean(*context);
}

TEST_CASE("spirv disk cache: the folder is PROCSDF_CACHE_DIR - else XDG_CACHE_HOME - else HOME") {
  {
    ScopedEnv a("PROCSDF_CACHE_DIR", "/tmp/p");
    ScopedEnv b("XDG_CACHE_HOME", "/tmp/x");
    ScopedEnv c("HOME", "/tmp/h");
    CHECK(vk::default_cache_dir() == "/tmp/p");
  }
  {
    ScopedEnv a("PROCSDF_CACHE_DIR", "");
    ScopedEnv b("XDG_CACHE_HOME", "/tmp/x");
    CHECK(vk::default_cache_dir() == "/tmp/x/procsdf");
  }
  {
    ScopedEnv a("PROCSDF_CACHE_DIR", nullptr);
    ScopedEnv b("XDG_CACHE_HOME", nullptr);
    ScopedEnv c("HOME", "/tmp/h");
    CHECK(vk::default_cache_dir() == "/tmp/h/.cache/procsdf");
  }
  {
    ScopedEnv a("PROCSDF_CACHE_DIR", nullptr);
    ScopedEnv b("XDG_CACHE_HOME", nullptr);
    ScopedEnv c("HOME", nullptr);
    CHECK(vk::default_cache_dir().empty());
  }
}

TEST_CASE("spirv disk cache: the API uses PROCSDF_CACHE_DIR and disk_cache false turns it off") {
  const fs::path dir = fresh_dir("api");
  ScopedEnv env("PROCSDF_CACHE_DIR", dir.string().c_str());
  Scene scene = test::load_sample("default.json");
  scene.render.width = 16;
  scene.render.height = 12;

  RendererOptions off;
  off.disk_cache = false;
  Result<Renderer> memory_only = Renderer::create(scene, off);
  REQUIRE(memory_only.ok());
  CHECK(memory_only->backend().stats().spirv_cache.disk_writes == 0);
  CHECK(files_in(dir / "spirv").empty());

  Result<Renderer> first = Renderer::create(scene);
  REQUIRE(first.ok());
  CHECK(first->backend().stats().spirv_cache.disk_writes == 1);
  CHECK(files_in(dir / "spirv").size() == 1);
  Result<Renderer> second = Renderer::create(scene);
  REQUIRE(second.ok());
  CHECK(second->backend().stats().spirv_origin == vk::SpirvOrigin::DiskCache);
}

}  // namespace procsdf
