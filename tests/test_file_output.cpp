// A user's files are never lost or damaged: atomic writes and their failures (a full disk, a
// read-only folder, a file-size limit mid-write), the checks of outputs before any work, outputs
// over inputs, the interrupt handler's treatment of repeated signals and of signals during a
// write, and the merge's refusal of parts that do not belong together. Nothing here needs a
// device: parts are made from synthetic images.
#include <doctest/doctest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "interrupt.h"
#include "procsdf/file_output.h"
#include "procsdf/image.h"
#include "procsdf/image_parts.h"

namespace procsdf {
namespace {
namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("procsdf_test_files_" + name);
  std::error_code ec;
  fs::permissions(dir, fs::perms::all, ec);
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  return dir;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// The names in a folder other than `keep`: where a temporary file would be left behind.
std::vector<std::string> others_in(const fs::path& dir, const std::string& keep) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename() != keep) out.push_back(e.path().filename().string());
  return out;
}

// Runs `body` in a child process and returns its wait status.
template <class F>
int in_child(F body) {
  const pid_t pid = fork();
  if (pid == 0) {
    body();
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}

}  // namespace

TEST_CASE("files: an atomic write creates and replaces files and keeps links and leaves no temporary file") {
  const fs::path dir = fresh_dir("atomic");
  const std::string path = (dir / "a.txt").string();
  REQUIRE(write_file_atomically(path, "first", "the test file").ok());
  CHECK(bytes_of(path) == "first");
  REQUIRE(write_file_atomically(path, "second, longer", "the test file").ok());
  CHECK(bytes_of(path) == "second, longer");
  CHECK(others_in(dir, "a.txt").empty());
  // A link to the file: the file is replaced and the link stays a link.
  fs::create_symlink("a.txt", dir / "link.txt");
  REQUIRE(write_file_atomically((dir / "link.txt").string(), "through the link", "the test file").ok());
  CHECK(fs::is_symlink(fs::symlink_status(dir / "link.txt")));
  CHECK(bytes_of(path) == "through the link");
  // A device is written in place, never renamed over.
  CHECK(write_file_atomically("/dev/null", "nothing", "the test file").ok());
  CHECK(fs::is_character_file("/dev/null"));
  // A new file gets the mode a new file gets (the umask's), not mkstemp's 0600.
  struct stat st {};
  REQUIRE(stat(path.c_str(), &st) == 0);
  const mode_t mask = umask(022);
  umask(mask);
  CHECK((st.st_mode & 0777) == (0666 & ~mask));
}

TEST_CASE("files: a failed write says why and leaves the old file as it was") {
  const fs::path dir = fresh_dir("failed");
  // A full disk: a link to /dev/full.
  fs::create_symlink("/dev/full", dir / "full.png");
  Status full = write_file_atomically((dir / "full.png").string(), std::string(100000, 'x'), "the image");
  REQUIRE_FALSE(full.ok());
  CHECK(contains(full.error_text(), "cannot write the image: No space left on device"));
  // A folder.
  fs::create_directories(dir / "folder.png");
  Status folder = write_file_atomically((dir / "folder.png").string(), "x", "the image");
  REQUIRE_FALSE(folder.ok());
  CHECK(contains(folder.error_text(), "it is a folder"));
  // A write cut short (here by the file-size limit, as a full disk would) leaves the old file and
  // no temporary one.
  const std::string good = (dir / "good.txt").string();
  REQUIRE(write_file_atomically(good, "the good file", "the test file").ok());
  const int status = in_child([&] {
    signal(SIGXFSZ, SIG_IGN);
    rlimit limit{4096, 4096};
    setrlimit(RLIMIT_FSIZE, &limit);
    Status s = write_file_atomically(good, std::string(1 << 20, 'y'), "the test file");
    _exit(!s.ok() && contains(s.error_text(), "File too large") ? 0 : 1);
  });
  CHECK((WIFEXITED(status) && WEXITSTATUS(status) == 0));
  CHECK(bytes_of(good) == "the good file");
  std::vector<std::string> left = others_in(dir, "good.txt");
  std::erase(left, "full.png");
  std::erase(left, "folder.png");
  CHECK(left.empty());
}

TEST_CASE("files: a read-only folder is refused before the work and at the write") {
  const fs::path dir = fresh_dir("readonly");
  fs::create_directories(dir / "ro");
  fs::permissions(dir / "ro", fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                  fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  const std::string path = (dir / "ro" / "out.png").string();
  // Root may write anywhere, so the check runs as an unprivileged user where the test is root.
  const int status = in_child([&] {
    if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) _exit(3);
    Status checked = check_output_path(path, image_extensions(), "the image");
    Status written = write_file_atomically(path, "x", "the image");
    const bool ok = !checked.ok() && contains(checked.error_text(), "Permission denied") && !written.ok() &&
                    contains(written.error_text(), "Permission denied");
    _exit(ok ? 0 : 1);
  });
  CHECK((WIFEXITED(status) && WEXITSTATUS(status) == 0));
  CHECK_FALSE(fs::exists(path));
  fs::permissions(dir / "ro", fs::perms::all);
}

TEST_CASE("files: outputs are checked before the work") {
  const fs::path dir = fresh_dir("check");
  const std::vector<std::string>& images = image_extensions();
  CHECK(check_output_path((dir / "a.png").string(), images, "the image").ok());
  CHECK(check_output_path((dir / "a.HDR").string(), images, "the image").ok());
  Status jpg = check_output_path((dir / "a.jpg").string(), images, "the image");
  REQUIRE_FALSE(jpg.ok());
  CHECK(contains(jpg.error_text(), "cannot write the image as '.jpg'; expected a path ending in .png, .hdr or .pfm"));
  Status none = check_output_path((dir / "a").string(), images, "the image");
  REQUIRE_FALSE(none.ok());
  CHECK(contains(none.error_text(), "(no extension)"));
  Status missing = check_output_path((dir / "no" / "such" / "a.png").string(), images, "the image");
  REQUIRE_FALSE(missing.ok());
  CHECK(contains(missing.error_text(), "does not exist"));
  CHECK_FALSE(fs::exists(dir / "no"));  // and no folder is made
  fs::create_directories(dir / "d.png");
  CHECK_FALSE(check_output_path((dir / "d.png").string(), images, "the image").ok());
  std::ofstream(dir / "file") << "x";
  Status under_file = check_output_path((dir / "file" / "a.png").string(), images, "the image");
  REQUIRE_FALSE(under_file.ok());
  CHECK(contains(under_file.error_text(), "is not a folder"));
  CHECK(check_output_path("/dev/null", {}, "the shader").ok());
  CHECK(others_in(dir, "").size() == 2);  // the probe left nothing: only d.png and file
}

TEST_CASE("files: an output is never one of the inputs by any name") {
  const fs::path dir = fresh_dir("apart");
  const std::string scene = (dir / "scene.json").string();
  std::ofstream(scene) << "{}";
  fs::create_symlink("scene.json", dir / "link.png");
  fs::create_hard_link(scene, dir / "hard.json");
  fs::create_directories(dir / "sub");
  const std::vector<NamedPath> inputs = {{scene, "the scene"}, {(dir / "absent.glsl").string(), "the custom file"}};
  for (const std::string& out : {scene, (dir / "link.png").string(), (dir / "hard.json").string(),
                                 (dir / "sub" / ".." / "scene.json").string()}) {
    CAPTURE(out);
    Status s = check_outputs_apart({{out, "the image"}}, inputs);
    REQUIRE_FALSE(s.ok());
    CHECK(contains(s.error_text(), "the image would replace the scene '" + scene + "'"));
  }
  CHECK(check_outputs_apart({{(dir / "out.png").string(), "the image"}}, inputs).ok());
  // A file that does not exist yet is no input, but two outputs may not be one file.
  CHECK(check_outputs_apart({{(dir / "absent.glsl").string(), "the shader"}}, inputs).ok());
  // A long sequence's frames are checked by key, one look-up each (pairwise, 20,000 frames would
  // take minutes), and a repeat among them is still found.
  std::vector<NamedPath> frames;
  for (int f = 0; f < 20000; ++f) frames.push_back({(dir / ("frame-" + std::to_string(f) + ".png")).string(), "a frame"});
  CHECK(check_outputs_apart(frames, inputs).ok());
  frames.push_back(frames[123]);
  CHECK_FALSE(check_outputs_apart(frames, inputs).ok());
  Status twice = check_outputs_apart({{(dir / "o.png").string(), "the image"}, {(dir / "./o.png").string(), "the shader"}}, {});
  REQUIRE_FALSE(twice.ok());
  CHECK(contains(twice.error_text(), "the shader and the image are the same file"));
}

TEST_CASE("signals: one request delivered twice is one and a later signal waits for a write to end") {
  // Each case in a child of its own: the handlers and the first signal are per process.
  auto sleep_ms = [](long ms) {
    timespec t{ms / 1000, (ms % 1000) * 1000000};
    while (nanosleep(&t, &t) != 0) {
    }
  };
  // Two signals at once (timeout -s INT: the child, then its group): the process goes on.
  int status = in_child([&] {
    cli::install_interrupt_handlers();
    kill(getpid(), SIGINT);
    kill(getpid(), SIGINT);
    kill(getpid(), SIGTERM);
    sleep_ms(50);
    _exit(cli::interrupt_signal() == SIGINT && cli::interrupted_exit_status() == 130 ? 0 : 1);
  });
  CHECK((WIFEXITED(status) && WEXITSTATUS(status) == 0));
  // A second signal over a second later ends the process at once, by that signal.
  status = in_child([&] {
    cli::install_interrupt_handlers();
    kill(getpid(), SIGINT);
    sleep_ms(1200);
    kill(getpid(), SIGINT);
    sleep_ms(1000);
    _exit(0);
  });
  CHECK((WIFSIGNALED(status) && WTERMSIG(status) == SIGINT));
  // ...but not while a file is written: the write completes, then the process ends.
  const fs::path dir = fresh_dir("signals");
  const std::string path = (dir / "written.txt").string();
  status = in_child([&] {
    cli::install_interrupt_handlers();
    kill(getpid(), SIGTERM);
    sleep_ms(1200);
    {
      cli::WritingFiles writing;
      kill(getpid(), SIGINT);
      sleep_ms(50);
      if (!write_file_atomically(path, "complete", "the test file").ok()) _exit(1);
    }
    _exit(2);  // not reached: the deferred signal ends the process as the guard goes
  });
  CHECK((WIFSIGNALED(status) && WTERMSIG(status) == SIGINT));
  CHECK(bytes_of(path) == "complete");
  // Work that cannot stop (a long compile) does not hold up an interrupt.
  status = in_child([&] {
    cli::install_interrupt_handlers();
    std::thread([] {
      timespec t{0, 100 * 1000000};
      nanosleep(&t, nullptr);
      kill(getpid(), SIGINT);
    }).detach();
    const bool finished = cli::run_until_interrupted([] {
      timespec t{30, 0};
      nanosleep(&t, nullptr);
    });
    _exit(finished ? 1 : 0);
  });
  CHECK((WIFEXITED(status) && WEXITSTATUS(status) == 0));
  CHECK(cli::run_until_interrupted([] {}));
}

namespace {

// A w x h image of values that use the whole range an HDR file holds (and more than 8 bits).
ImageRGBA32F synthetic_image(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  ImageRGBA32F image;
  image.width = w;
  image.height = h;
  image.pixels.resize(std::size_t(w) * h * 4);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = (i % 4 == 3) ? 1.0f : std::exp2(24.0f * u(rng) - 12.0f) * u(rng);
  return image;
}

ImageRGBA32F crop_of(const ImageRGBA32F& full, const PixelRect& r) {
  ImageRGBA32F out;
  out.width = r.width();
  out.height = r.height();
  for (int y = r.y0; y < r.y1; ++y)
    for (int x = r.x0; x < r.x1; ++x) out.pixels.insert(out.pixels.end(), full.at(x, y), full.at(x, y) + 4);
  return out;
}

PartPlacement placement_of(int w, int h, const PixelRect& r) {
  PartPlacement p;
  p.image_width = w;
  p.image_height = h;
  p.rect = r;
  p.scene_hash = "0123456789abcdef";
  p.seed = 7;
  p.samples = p.samples_done = 16;
  p.device = "test device";
  return p;
}

// Writes the four bands of `full` as parts of `ext` with sidecars (`edit` changes part 2's;
// `as_tiles`: the sidecars say which band of four each is, as --tile writes them).
std::vector<std::string> write_parts(const fs::path& dir, const ImageRGBA32F& full, const std::string& ext,
                                     const std::function<void(PartPlacement&)>& edit = {}, bool as_tiles = false) {
  std::vector<std::string> parts;
  for (int i = 0; i < 4; ++i) {
    Result<PixelRect> r = tile_rect(i, 4, full.width, full.height);
    REQUIRE(r.ok());
    const std::string path = (dir / ("part" + std::to_string(i) + ext)).string();
    REQUIRE(save_image(crop_of(full, *r), path, {}).ok());
    PartPlacement p = placement_of(full.width, full.height, *r);
    if (as_tiles) {
      p.tile_index = i;
      p.tile_count = 4;
    }
    if (edit && i == 2) edit(p);
    REQUIRE(write_part_sidecar(path, p).ok());
    parts.push_back(path);
  }
  return parts;
}

}  // namespace

// PFM keeps the renderer's floats exactly (HDR keeps 8 bits of mantissa): decoding a written PFM
// gives back every float's bits, rows in order; and PFM parts merge into the full PFM byte for byte.
TEST_CASE("images: a PFM holds the image's floats exactly - and its parts merge into the full PFM byte for byte") {
  const fs::path dir = fresh_dir("pfm_parts");
  const ImageRGBA32F full = synthetic_image(37, 23, 9);
  REQUIRE(save_image(full, (dir / "full.pfm").string(), {}).ok());
  const std::string bytes = bytes_of(dir / "full.pfm");
  CHECK(bytes.rfind("PF\n37 23\n-1.0\n", 0) == 0);
  int w = 0, h = 0;
  Result<std::vector<float>> rgb = decode_pfm_rgb(bytes, w, h);
  REQUIRE_MESSAGE(rgb.ok(), rgb.error_text());
  REQUIRE(w == 37);
  REQUIRE(h == 23);
  std::size_t differing = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        if (std::memcmp(&(*rgb)[(std::size_t(y) * w + x) * 3 + c], &full.at(x, y)[c], 4) != 0) ++differing;
  CHECK(differing == 0);

  const std::vector<std::string> parts = write_parts(dir, full, ".pfm");
  Status merged = merge_parts(parts, (dir / "merged.pfm").string());
  INFO(merged.error_text());
  REQUIRE(merged.ok());
  CHECK(bytes_of(dir / "merged.pfm") == bytes);

  // Damaged files are errors that say what is wrong, never a read past the bytes.
  CHECK(contains(decode_pfm_rgb("Pf\n2 2\n-1.0\n", w, h).error_text(), "greyscale"));
  CHECK(contains(decode_pfm_rgb("P6\n2 2\n255\n", w, h).error_text(), "not a PFM"));
  CHECK(contains(decode_pfm_rgb("PF\n0 2\n-1.0\n", w, h).error_text(), "expected a size of 1 to"));
  CHECK(contains(decode_pfm_rgb("PF\n2 2\n-1.0\n" + std::string(47, '\0'), w, h).error_text(), "needs 48"));
  CHECK(contains(decode_pfm_rgb(bytes.substr(0, bytes.size() / 2), w, h).error_text(), "bytes of pixels"));
  // A big-endian file (positive scale) reads the same floats.
  std::string big = "PF\n1 1\n1.0\n";
  for (float f : {1.5f, -2.0f, 0.25f}) {
    std::uint32_t word;
    std::memcpy(&word, &f, 4);
    for (int k = 3; k >= 0; --k) big += char((word >> (8 * k)) & 0xff);
  }
  Result<std::vector<float>> one = decode_pfm_rgb(big, w, h);
  REQUIRE(one.ok());
  CHECK(*one == std::vector<float>{1.5f, -2.0f, 0.25f});
}

// A merge short of --tile parts names the missing bands, so only they are rendered again; a
// sidecar's band must be its crop.
TEST_CASE("parts: a merge short of tiles names the missing ones - and a sidecar's tile must be its crop") {
  const fs::path dir = fresh_dir("missing_tiles");
  const ImageRGBA32F full = synthetic_image(37, 23, 3);
  const std::vector<std::string> parts = write_parts(dir, full, ".png", {}, /*as_tiles=*/true);
  Result<PartPlacement> read = read_part_sidecar(parts[2]);
  REQUIRE_MESSAGE(read.ok(), read.error_text());
  CHECK(read->tile_index == 2);
  CHECK(read->tile_count == 4);
  Status short_of_two = merge_parts({parts[0], parts[3]}, (dir / "merged.png").string());
  REQUIRE_FALSE(short_of_two.ok());
  CHECK(contains(short_of_two.error_text(), "2 of the 4 tiles are missing: 1/4, 2/4; render each again"));
  CHECK_FALSE(fs::exists(dir / "merged.png"));
  REQUIRE(merge_parts(parts, (dir / "merged.png").string()).ok());

  // A band that is not the sidecar's crop, and a band past the count, are refused.
  PartPlacement wrong = placement_of(full.width, full.height, tile_rect(1, 4, full.width, full.height).value());
  wrong.tile_index = 2;
  wrong.tile_count = 4;
  REQUIRE(write_part_sidecar(parts[1], wrong).ok());
  CHECK(contains(read_part_sidecar(parts[1]).error_text(), "is not tile 2/4 of the 37x23 image"));
  wrong.tile_index = 4;
  REQUIRE(write_part_sidecar(parts[1], wrong).ok());
  CHECK(contains(read_part_sidecar(parts[1]).error_text(), "\"tile\" must be [I, N] with 0 <= I < N"));
}

TEST_CASE("parts: linear HDR parts merge into the full image's HDR file byte for byte") {
  const fs::path dir = fresh_dir("hdr_parts");
  const ImageRGBA32F full = synthetic_image(37, 23, 5);
  REQUIRE(save_image(full, (dir / "full.hdr").string(), {}).ok());
  REQUIRE(save_image(full, (dir / "full.png").string(), {}).ok());
  const std::vector<std::string> hdr = write_parts(dir, full, ".hdr");
  Status merged = merge_parts(hdr, (dir / "merged.hdr").string());
  INFO(merged.error_text());
  REQUIRE(merged.ok());
  CHECK(bytes_of(dir / "merged.hdr") == bytes_of(dir / "full.hdr"));
  const std::vector<std::string> png = write_parts(dir, full, ".png");
  REQUIRE(merge_parts(png, (dir / "merged.png").string()).ok());
  CHECK(bytes_of(dir / "merged.png") == bytes_of(dir / "full.png"));
  // The output's format is the one its name says, from parts of that format only.
  Status cross = merge_parts(png, (dir / "cross.hdr").string());
  REQUIRE_FALSE(cross.ok());
  CHECK(contains(cross.error_text(), "a '.hdr' merges from '.hdr' parts only"));
  Status jpg = merge_parts(png, (dir / "x.jpg").string());
  REQUIRE_FALSE(jpg.ok());
  CHECK(contains(jpg.error_text(), "expected a path ending in .png, .hdr or .pfm"));
  CHECK_FALSE(fs::exists(dir / "cross.hdr"));
  CHECK_FALSE(fs::exists(dir / "x.jpg"));
}

TEST_CASE("parts: merge refuses parts that do not belong together and an output over a part") {
  const fs::path dir = fresh_dir("mismatch");
  const ImageRGBA32F full = synthetic_image(16, 12, 9);
  struct Case {
    const char* what;
    std::function<void(PartPlacement&)> edit;
  };
  const Case cases[] = {
      {"scene (hash) fedcba9876543210, the first part's 0123456789abcdef", [](PartPlacement& p) { p.scene_hash = "fedcba9876543210"; }},
      {"frame 4, the first part's none", [](PartPlacement& p) { p.frame = 4; }},
      {"seed 8, the first part's 7", [](PartPlacement& p) { p.seed = 8; }},
      {"samples 32, the first part's 16", [](PartPlacement& p) { p.samples = p.samples_done = 32; }},
      {"exposure 1, the first part's 0", [](PartPlacement& p) { p.exposure = 1; }},
      {"tone map filmic, the first part's clamp", [](PartPlacement& p) { p.tonemap = "filmic"; }},
      {"view normals, the first part's beauty", [](PartPlacement& p) { p.view = "normals"; }},
      {"device 'other device', the first part's 'test device'", [](PartPlacement& p) { p.device = "other device"; }},
      {"interrupted after 3 of 16 samples", [](PartPlacement& p) { p.samples_done = 3; }},
  };
  for (const Case& c : cases) {
    CAPTURE(c.what);
    const std::vector<std::string> parts = write_parts(dir, full, ".png", c.edit);
    Status merged = merge_parts(parts, (dir / "merged.png").string());
    REQUIRE_FALSE(merged.ok());
    CHECK(contains(merged.error_text(), c.what));
    CHECK(contains(merged.error_text(), "part2.png"));
    CHECK_FALSE(fs::exists(dir / "merged.png"));
  }
  // Unlike devices merge when asked to.
  MergeOptions mixed;
  mixed.allow_mixed_devices = true;
  CHECK(merge_parts(write_parts(dir, full, ".png", cases[7].edit), (dir / "merged.png").string(), mixed).ok());
  // The output may be neither a part nor a sidecar, and they stay as they were.
  const std::vector<std::string> parts = write_parts(dir, full, ".png");
  const std::string before = bytes_of(parts[0]);
  Status over = merge_parts(parts, parts[0]);
  REQUIRE_FALSE(over.ok());
  CHECK(contains(over.error_text(), "the merged image would replace part 1"));
  CHECK(bytes_of(parts[0]) == before);
}

TEST_CASE("parts: a sidecar's sizes are bounded before anything is allocated") {
  const fs::path dir = fresh_dir("sidecar_bounds");
  const std::string part = (dir / "p.png").string();
  ImageRGBA32F tiny = synthetic_image(2, 2, 1);
  REQUIRE(save_image(tiny, part, {}).ok());
  auto with_sidecar = [&](const std::string& json) {
    std::ofstream(part + ".json") << json;
    return read_part_sidecar(part);
  };
  const std::string rest = R"("scene_hash": "0", "seed": 1, "samples": 1, "samples_done": 1, "frame": null,
                               "exposure": 0, "tonemap": "clamp", "view": "beauty", "device": "d"})";
  Result<PartPlacement> huge = with_sidecar(R"({"image_size": [100000, 100000], "crop": [0, 0, 2, 2], )" + rest);
  REQUIRE_FALSE(huge.ok());
  CHECK(contains(huge.error_text(), "\"image_size\" must be two integers in [1, 16384]"));
  CHECK_FALSE(with_sidecar(R"({"image_size": [4, 4], "crop": [0, 0, 2, 99999999999], )" + rest).ok());
  CHECK_FALSE(with_sidecar(R"({"image_size": [4, 4], "crop": [0, 0, 2, 2], "seed": -1})").ok());
  CHECK_FALSE(with_sidecar(R"({"image_size": [4, 4], "crop": [0, 0, 2, 2]})").ok());  // an older sidecar
  CHECK_FALSE(with_sidecar("[1, 2]").ok());
  CHECK_FALSE(with_sidecar(std::string(100000, ' ')).ok());
  CHECK(with_sidecar(R"({"image_size": [4, 4], "crop": [0, 0, 2, 2], )" + rest).ok());
  // A part whose pixels are not what its sidecar says is refused without decoding it.
  std::ofstream(part + ".json") << R"({"image_size": [4, 4], "crop": [0, 0, 3, 3], )" + rest;
  Status merged = merge_parts({part}, (dir / "m.png").string());
  REQUIRE_FALSE(merged.ok());
  CHECK(contains(merged.error_text(), "the part is 2x2; its sidecar says crop 0,0,3,3"));
}

}  // namespace procsdf
