// Long and large renders (issue 7): each dispatch's work is capped and the cap adapts to measured
// dispatch times, yet the pixels stay bit for bit those of an unsplit render (the kernel adds each
// pixel's samples one at a time, in order); a pass cut short by cancellation is completed by the
// next render; an image beyond the device's limits is refused before any allocation; and the
// command-line pieces of an interrupted render (one-shot signal handlers, PNG text metadata).
// Nothing here asserts a time: the adaptation test only needs a dispatch to last more than 1 ns.
#include <doctest/doctest.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "interrupt.h"
#include "procsdf/image.h"
#include "procsdf/procsdf.h"
#include "test_support.h"

namespace procsdf {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

bool same_bits(const ImageRGBA32F& a, const ImageRGBA32F& b) {
  return a.width == b.width && a.height == b.height && a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)) == 0;
}

// The default sample scene, small: a diffuse ball on a floor, under the sky.
CompiledScene small_default(int width, int height) {
  Scene scene = test::load_sample("default.json");
  scene.render.width = width;
  scene.render.height = height;
  Result<CompiledScene> compiled = compile_scene(scene);
  INFO(compiled.error_text());
  REQUIRE(compiled.ok());
  return std::move(compiled).value();
}

std::unique_ptr<vk::Renderer> make_renderer(vk::VulkanContext& context, const CompiledScene& kernel, int width,
                                            int height, vk::RendererOptions options = {}) {
  auto made = vk::Renderer::create(context, kernel, width, height, options);
  INFO(made.error_text());
  REQUIRE(made.ok());
  return std::move(made).value();
}

// The raw accumulation (sums and counts) after `samples` samples in passes of `per_pass`.
ImageRGBA32F accumulate(vk::Renderer& r, std::uint32_t samples, std::uint32_t per_pass) {
  vk::RenderCallbacks callbacks;
  callbacks.samples_per_pass = per_pass;
  Status s = r.render(samples, callbacks);
  INFO(s.error_text());
  REQUIRE(s.ok());
  Result<ImageRGBA32F> raw = r.read_accumulation();
  REQUIRE(raw.ok());
  return std::move(raw).value();
}

std::string file_bytes(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

}  // namespace

TEST_CASE("long renders: the per-dispatch cap holds and the split leaves every pixel's bits unchanged") {
  auto context = test::make_context();
  const int w = 75, h = 50;  // tiles of 32: uneven edge tiles
  const CompiledScene kernel = small_default(w, h);

  vk::RendererOptions whole;
  whole.tile_size = 32;
  whole.target_dispatch_ms = 0;  // no adaptation: the dispatches are exactly the planned ones
  whole.max_samples_per_dispatch = 12;
  auto reference = make_renderer(*context, kernel, w, h, whole);
  const ImageRGBA32F expected = accumulate(*reference, 12, 12);
  const vk::RenderStats unsplit = reference->stats();
  CHECK(unsplit.dispatches == 3u * 2u);  // one per tile: 32*32*12 is under the default cap
  CHECK(unsplit.max_dispatch_samples == 32u * 32u * 12u);

  // Caps that split samples only (a tile at 4 of its 12 samples), rows into strips, and pixels
  // below one row (the smallest cap, one workgroup at one sample).
  for (const std::uint64_t cap : {std::uint64_t(32 * 32 * 4), std::uint64_t(700), vk::kMinDispatchSamples}) {
    CAPTURE(cap);
    vk::RendererOptions capped = whole;
    capped.max_dispatch_samples = cap;
    auto r = make_renderer(*context, kernel, w, h, capped);
    const ImageRGBA32F image = accumulate(*r, 12, 12);
    const vk::RenderStats stats = r->stats();
    CHECK(stats.max_dispatch_samples <= cap);
    CHECK(stats.dispatches * cap >= std::uint64_t(w) * h * 12);  // enough dispatches for the work
    CHECK(stats.dispatch_cap == cap);
    CHECK(same_bits(image, expected));
    // Every pixel took exactly its 12 samples, once each.
    bool counts = true;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) counts = counts && image.at(x, y)[3] == 12.0f;
    CHECK(counts);
  }
  // On a CPU device a dispatch takes one sample of each pixel by default (lavapipe's loop
  // limit, kernels/render_kernel.glsl); the bits are the same.
  vk::RendererOptions automatic = whole;
  automatic.max_samples_per_dispatch = 0;
  auto one = make_renderer(*context, kernel, w, h, automatic);
  CHECK(same_bits(accumulate(*one, 12, 12), expected));
  REQUIRE(context->device().is_cpu);
  CHECK(one->stats().dispatches == 3u * 2u * 12u);
  CHECK(one->stats().max_dispatch_samples == 32u * 32u);
  test::check_validation_clean(*context);
}

TEST_CASE("long renders: a dispatch over the target time lowers the cap and the later ones keep under it") {
  auto context = test::make_context();
  const int w = 64, h = 48;
  const CompiledScene kernel = small_default(w, h);

  vk::RendererOptions options;
  options.tile_size = 64;
  options.target_dispatch_ms = 1e-6;  // 1 ns: every dispatch is over it
  auto r = make_renderer(*context, kernel, w, h, options);
  REQUIRE(r->stats().dispatch_cap == vk::kDefaultMaxDispatchSamples);
  (void)accumulate(*r, 2, 2);
  if (r->stats().gpu_ms <= 0) {
    MESSAGE("this queue has no timestamps: the cap cannot adapt");
    return;
  }
  const std::uint64_t lowered = r->stats().dispatch_cap;
  CHECK(lowered < 64u * 48u * 2u);  // below the first dispatch's work
  CHECK(lowered >= vk::kMinDispatchSamples);

  r->reset_accumulation();
  const ImageRGBA32F adapted = accumulate(*r, 6, 3);
  const vk::RenderStats stats = r->stats();
  CHECK(stats.max_dispatch_samples <= lowered);
  CHECK(stats.dispatches > 2u);
  CHECK(stats.max_dispatch_ms > 0);

  options.target_dispatch_ms = 0;
  auto fixed = make_renderer(*context, kernel, w, h, options);
  CHECK(same_bits(adapted, accumulate(*fixed, 6, 3)));
  test::check_validation_clean(*context);
}

TEST_CASE("long renders: cancelling between submissions leaves a half pass that the next render completes") {
  auto context = test::make_context();
  const int w = 64, h = 64;
  const CompiledScene kernel = small_default(w, h);
  vk::RendererOptions options;
  options.tile_size = 16;  // 16 tiles; the first submission of a render takes one
  auto r = make_renderer(*context, kernel, w, h, options);

  vk::RenderCallbacks cancel;
  int asked = 0;
  cancel.cancelled = [&] { return ++asked >= 1; };
  REQUIRE(r->render(4, cancel).ok());
  CHECK(r->samples_done() == 0);  // whole passes only
  Result<ImageRGBA32F> raw = r->read_accumulation();
  REQUIRE(raw.ok());
  CHECK(raw->at(0, 0)[3] == 1.0f);    // the first tile took its sample
  CHECK(raw->at(63, 63)[3] == 0.0f);  // the last did not

  // The next render finishes that pass, then adds its own: as if never cut.
  const ImageRGBA32F resumed = accumulate(*r, 2, 1);
  CHECK(r->samples_done() == 3);
  auto straight = make_renderer(*context, kernel, w, h, options);
  CHECK(same_bits(resumed, accumulate(*straight, 3, 1)));
  test::check_validation_clean(*context);
}

TEST_CASE("long renders: an image beyond maxImageDimension2D is refused before allocation") {
  auto context = test::make_context();
  const vk::DeviceLimits& limits = context->limits();
  REQUIRE(limits.max_image_dimension_2d > 0);
  REQUIRE(limits.max_image_dimension_2d < 100000);
  const CompiledScene kernel = small_default(32, 24);

  auto too_wide = vk::Renderer::create(*context, kernel, 100000, 10);
  REQUIRE_FALSE(too_wide.ok());
  const std::string text = too_wide.error_text();
  CHECK(contains(text, "100000x10 accumulation image is too large"));
  CHECK(contains(text, std::to_string(limits.max_image_dimension_2d) + " pixels a side (maxImageDimension2D)"));
  CHECK(contains(text, "render the image in parts"));

  // The largest square the device allows, where its memory cannot hold it with its read-back copy
  // (lavapipe: 2 x 4 GiB against a 2 GiB heap), is refused before allocation too.
  const int side = static_cast<int>(limits.max_image_dimension_2d);
  if (!vk::check_image_fits(side, side, 16, limits, "", "", true).ok()) {
    auto huge = vk::Renderer::create(*context, kernel, side, side);
    REQUIRE_FALSE(huge.ok());
    CHECK(contains(huge.error_text(), "accumulation image and its read-back copy need"));
  }

  // A renderer refuses to grow past it too, and keeps working at its old size.
  auto r = make_renderer(*context, kernel, 32, 24);
  Status grown = r->resize(10, 100000);
  REQUIRE_FALSE(grown.ok());
  CHECK(contains(grown.error_text(), "10x100000"));
  CHECK(r->render(1).ok());
  CHECK(r->width() == 32);
  // A crop of a huge image is what may be allocated: only its pixels are.
  vk::RendererOptions crop;
  crop.crop = PixelRect{50000, 0, 50064, 10};
  CHECK(vk::Renderer::create(*context, kernel, 100000, 10, crop).ok());
  test::check_validation_clean(*context);
}

TEST_CASE("long renders: an image that would not fit device memory is refused with the sizes") {
  vk::DeviceLimits limits;
  limits.max_image_dimension_2d = 16384;
  limits.device_memory_bytes = std::uint64_t(1) << 30;  // 1 GiB
  limits.host_visible_bytes = std::uint64_t(256) << 20;
  const auto fits = [&](int w, int h, bool read_back) {
    return vk::check_image_fits(w, h, 16, limits, "test device", "accumulation image", read_back);
  };
  CHECK(fits(4096, 4096, false).ok());  // 256 MiB
  Status heap = fits(16384, 16384, false);
  REQUIRE_FALSE(heap.ok());
  CHECK(contains(heap.error_text(), "16384x16384 accumulation image needs 4096 MiB"));
  CHECK(contains(heap.error_text(), "1024 MiB of test device's largest memory heap"));
  // Separate heaps: the read-back copy must fit the host-visible one.
  CHECK(fits(4096, 4096, true).ok());
  Status host = fits(4096, 8192, true);
  REQUIRE_FALSE(host.ok());
  CHECK(contains(host.error_text(), "and its read-back copy need 512 MiB each"));
  CHECK(contains(host.error_text(), "256 MiB of test device's largest host-visible memory heap"));
  // One heap for both (lavapipe, integrated GPUs): together they must fit it.
  limits.one_heap = true;
  limits.host_visible_bytes = limits.device_memory_bytes;
  CHECK(fits(4096, 8192, true).ok());  // 2 x 512 MiB
  Status both = fits(8192, 8192, true);
  REQUIRE_FALSE(both.ok());
  CHECK(contains(both.error_text(), "8192x8192 accumulation image and its read-back copy need 2048 MiB"));
  CHECK(fits(8192, 8192, false).ok());  // the image alone would fit
  limits.max_allocation_bytes = std::uint64_t(128) << 20;
  Status one = fits(4096, 4096, false);
  REQUIRE_FALSE(one.ok());
  CHECK(contains(one.error_text(), "more than one allocation may hold on test device (128 MiB"));
  CHECK_FALSE(vk::check_image_fits(0, 10, 16, limits, "test device", "image").ok());
}

TEST_CASE("long renders: the interrupt handler only records the first signal and stays installed") {
  cli::install_interrupt_handlers();
  CHECK(cli::interrupt_signal() == 0);
  std::raise(SIGINT);  // handled: the process goes on
  std::raise(SIGTERM);  // within a second of the first: the same request, and the first stays
  CHECK(cli::interrupt_signal() == SIGINT);
  CHECK(cli::interrupted_exit_status() == 130);
  // The handlers stay, so a second signal is the handler's to judge (test_file_output.cpp).
  struct sigaction now {};
  REQUIRE(sigaction(SIGINT, nullptr, &now) == 0);
  const bool int_installed = now.sa_handler != SIG_DFL;
  CHECK(int_installed);
  REQUIRE(sigaction(SIGTERM, nullptr, &now) == 0);
  const bool term_installed = now.sa_handler != SIG_DFL;
  CHECK(term_installed);
  signal(SIGINT, SIG_DFL);
  signal(SIGTERM, SIG_DFL);
}

TEST_CASE("long renders: PNG text metadata is added after the header with a valid chunk") {
  const fs::path dir = fs::temp_directory_path() / "procsdf_test_png_text";
  fs::remove_all(dir);
  fs::create_directories(dir);
  ImageRGBA32F image;
  image.width = 3;
  image.height = 2;
  image.pixels.assign(3 * 2 * 4, 0.5f);
  const std::string path = (dir / "a.png").string();
  REQUIRE(save_image(image, path, OutputSettings{}).ok());
  const std::string before = file_bytes(path);
  OutputSettings with_text;
  with_text.png_text.push_back({"procsdf samples", "12 of 100 (interrupted)"});
  Status added = save_image(image, path, with_text);
  INFO(added.error_text());
  REQUIRE(added.ok());
  const std::string after = file_bytes(path);
  // The chunk: length 38, "tEXt", keyword NUL text, CRC; right after the 33 bytes of signature
  // and IHDR, the rest unchanged.
  const std::string body = std::string("tEXt") + "procsdf samples" + '\0' + "12 of 100 (interrupted)";
  REQUIRE(after.size() == before.size() + 4 + body.size() + 4);
  CHECK(after.compare(0, 33, before, 0, 33) == 0);
  CHECK(after.compare(33 + 4, body.size(), body) == 0);
  CHECK(after.compare(33 + 4 + body.size() + 4, std::string::npos, before, 33, std::string::npos) == 0);
  // CRC-32 of type and data, as zlib's crc32 gives it for this text (computed independently).
  std::uint32_t crc = 0xffffffffu;
  for (unsigned char c : body) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  crc ^= 0xffffffffu;
  const auto* stored = reinterpret_cast<const unsigned char*>(after.data() + 33 + 4 + body.size());
  CHECK(((std::uint32_t(stored[0]) << 24) | (stored[1] << 16) | (stored[2] << 8) | stored[3]) == crc);

  std::string png = before;
  CHECK_FALSE(insert_png_text(png, " leading space", "x").ok());
  CHECK(png == before);
  std::string not_png = "not a png";
  CHECK_FALSE(insert_png_text(not_png, "k", "x").ok());
  // A bad keyword fails the save, and the file already there stays as it was.
  OutputSettings bad;
  bad.png_text.push_back({"", "x"});
  CHECK_FALSE(save_image(image, path, bad).ok());
  CHECK(file_bytes(path) == after);
}

// lavapipe ends every loop of an invocation once its loops have run 65,535 iterations in all
// (kernels/render_kernel.glsl). A field that loops 20,000 times per evaluation passes that within
// one path, and the renderer's counter says so; one that loops 100 times stays within it.
TEST_CASE("long renders: loops past the device's loop limit are counted and a light field stays within it") {
  auto context = test::make_context();
  for (const int iterations : {100, 20000}) {
    CAPTURE(iterations);
    const std::string text = R"({"procsdf": 1, "custom": ["looping_sphere.glsl"],
      "camera": {"position": [0, 0, 4], "target": [0, 0, 0], "fov_y": 40},
      "render": {"width": 32, "height": 24, "samples": 2, "max_bounces": 1},
      "materials": {"m": {"type": "diffuse"}},
      "nodes": {"ball": {"type": "LoopingSphere", "iterations": )" + std::to_string(iterations) + R"(},
                "ball_obj": {"type": "object", "input": "ball", "material": "m"}},
      "objects": ["ball_obj"]})";
    Result<Scene> scene =
        load_scene_from_string(text, test::source_path("tests/data/perf/loop_limit/looping_sphere.json"));
    INFO(scene.error_text());
    REQUIRE(scene.ok());
    auto renderer = test::make_renderer(*context, *scene);
    REQUIRE(renderer->render(2).ok());
    const std::uint32_t cut = renderer->stats().counters[shader_interface::kCounterLoopLimited];
    if (iterations == 100) {
      CHECK(cut == 0);
    } else if (context->device().name.find("llvmpipe") != std::string::npos) {
      CHECK(cut > 0);
    }
  }
  test::check_validation_clean(*context);
}

}  // namespace procsdf
