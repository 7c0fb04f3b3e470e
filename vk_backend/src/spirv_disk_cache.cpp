// The SPIR-V disk cache's file format, lookup and atomic writes (see spirv_disk_cache.h).
//
// A file is a 48-byte header, then the SPIR-V words:
//   magic "PSDFSPV" + format byte, key hash, key check hash, key length, payload bytes, payload
//   hash, all little-endian as written (the cache never leaves the machine that wrote it).
// The key is compiler_identity() + '\n' + source; the file name is its hash in hex.
#include "procsdf/vk/spirv_disk_cache.h"

#include "procsdf/file_output.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "procsdf/vk/shader_compiler.h"

namespace procsdf::vk {
namespace {

namespace fs = std::filesystem;

constexpr char kMagic[8] = {'P', 'S', 'D', 'F', 'S', 'P', 'V', 1};  // the last byte: format 1
constexpr std::uint32_t kSpirvMagic = 0x07230203;

struct Header {
  char magic[8];
  std::uint64_t key_hash;     // also the file name: a file renamed by hand is caught
  std::uint64_t key_check;    // a second hash of the key, so a key-hash collision is caught
  std::uint64_t key_bytes;
  std::uint64_t payload_bytes;
  std::uint64_t payload_hash;
};
static_assert(sizeof(Header) == 48);

// FNV-1a over bytes from a given offset basis; two bases give two different hashes of a key.
std::uint64_t fnv1a(const void* data, std::size_t size, std::uint64_t basis) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = basis;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 1099511628211ull;
  }
  return h;
}
constexpr std::uint64_t kBasis = 1469598103934665603ull;
constexpr std::uint64_t kCheckBasis = 0x9e3779b97f4a7c15ull;

std::string key_of(const std::string& source) { return compiler_identity() + "\n" + source; }

std::string hex(std::uint64_t v) {
  static const char digits[] = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) out[static_cast<std::size_t>(i)] = digits[v & 15];
  return out;
}

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

}  // namespace

std::string default_cache_dir() {
  if (std::string dir = env("PROCSDF_CACHE_DIR"); !dir.empty()) return dir;
  if (std::string xdg = env("XDG_CACHE_HOME"); !xdg.empty()) return xdg + "/procsdf";
  if (std::string home = env("HOME"); !home.empty()) return home + "/.cache/procsdf";
  return {};
}

SpirvDiskCache::SpirvDiskCache(std::string root, std::uint64_t max_bytes)
    : folder_(root.empty() ? std::string() : (fs::path(root) / "spirv").string()), max_bytes_(max_bytes) {}

std::string SpirvDiskCache::path_for(const std::string& source) const {
  if (!enabled()) return {};
  const std::string key = key_of(source);
  return (fs::path(folder_) / (hex(fnv1a(key.data(), key.size(), kBasis)) + ".spv")).string();
}

DiskLookup SpirvDiskCache::load(const std::string& source, std::vector<std::uint32_t>& spirv) const {
  if (!enabled()) return DiskLookup::Miss;
  const std::string key = key_of(source);
  const std::uint64_t key_hash = fnv1a(key.data(), key.size(), kBasis);
  std::ifstream in(fs::path(folder_) / (hex(key_hash) + ".spv"), std::ios::binary | std::ios::ate);
  if (!in) return DiskLookup::Miss;
  const std::streamoff size = in.tellg();
  Header h{};
  if (size < static_cast<std::streamoff>(sizeof h)) return DiskLookup::Rejected;
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(&h), sizeof h)) return DiskLookup::Rejected;
  if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0 || h.key_hash != key_hash ||
      h.key_check != fnv1a(key.data(), key.size(), kCheckBasis) || h.key_bytes != key.size() ||
      h.payload_bytes != static_cast<std::uint64_t>(size) - sizeof h || h.payload_bytes == 0 ||
      h.payload_bytes % sizeof(std::uint32_t) != 0) {
    return DiskLookup::Rejected;
  }
  std::vector<std::uint32_t> words(h.payload_bytes / sizeof(std::uint32_t));
  if (!in.read(reinterpret_cast<char*>(words.data()), static_cast<std::streamsize>(h.payload_bytes)) ||
      fnv1a(words.data(), h.payload_bytes, kBasis) != h.payload_hash || words[0] != kSpirvMagic) {
    return DiskLookup::Rejected;
  }
  spirv = std::move(words);
  // Recently used, for trim(); a read-only cache folder just keeps the old time.
  std::error_code ec;
  fs::last_write_time(fs::path(folder_) / (hex(key_hash) + ".spv"), fs::file_time_type::clock::now(), ec);
  return DiskLookup::Hit;
}

void SpirvDiskCache::trim() {
  struct Entry {
    fs::file_time_type time;
    std::uint64_t bytes;
    fs::path path;
  };
  std::vector<Entry> entries;
  std::uint64_t total = 0;
  std::error_code ec;
  const auto stale = fs::file_time_type::clock::now() - std::chrono::hours(1);
  for (fs::directory_iterator it(folder_, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    const fs::file_time_type time = fs::last_write_time(p, ec);
    if (ec) continue;
    const std::string name = p.filename().string();
    if (name.find(".procsdf-") != std::string::npos || name.find(".tmp-") != std::string::npos) {
      if (time < stale) fs::remove(p, ec);  // left by a writer that died before its rename
      continue;
    }
    if (p.extension() != ".spv") continue;
    const std::uint64_t bytes = fs::file_size(p, ec);
    if (ec) continue;
    entries.push_back({time, bytes, p});
    total += bytes;
  }
  if (total <= max_bytes_) return;
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.time < b.time; });
  for (const Entry& e : entries) {
    if (total <= max_bytes_ / 4 * 3) break;
    if (fs::remove(e.path, ec)) total -= e.bytes;
  }
}

bool SpirvDiskCache::store(const std::string& source, const std::vector<std::uint32_t>& spirv) {
  if (!enabled() || spirv.empty()) return false;
  {
    std::lock_guard lock(mutex_);
    if (write_failed_) return false;
  }
  const std::string key = key_of(source);
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.key_hash = fnv1a(key.data(), key.size(), kBasis);
  h.key_check = fnv1a(key.data(), key.size(), kCheckBasis);
  h.key_bytes = key.size();
  h.payload_bytes = spirv.size() * sizeof(std::uint32_t);
  h.payload_hash = fnv1a(spirv.data(), h.payload_bytes, kBasis);

  const fs::path final_path = fs::path(folder_) / (hex(h.key_hash) + ".spv");
  // write_file_atomically: writers of the same key (two processes, or a worker thread) each
  // rename a complete file of their own, and the last rename wins with identical bytes.
  std::string bytes(sizeof h + h.payload_bytes, '\0');
  std::memcpy(bytes.data(), &h, sizeof h);
  std::memcpy(bytes.data() + sizeof h, spirv.data(), h.payload_bytes);
  std::string failure;
  std::error_code ec;
  fs::create_directories(folder_, ec);
  if (ec) {
    failure = "cannot create the folder: " + ec.message();
  } else if (Status written = write_file_atomically(final_path.string(), bytes, "a cached shader"); !written) {
    failure = written.errors().front().message;
  }
  if (failure.empty()) {
    trim();
    return true;
  }

  std::lock_guard lock(mutex_);
  if (!write_failed_) {
    write_failed_ = true;
    warning_ = "SPIR-V disk cache " + folder_ + ": " + failure +
               "; shaders are not cached on disk (set PROCSDF_CACHE_DIR, or --no-cache)";
  }
  return false;
}

std::optional<std::string> SpirvDiskCache::take_warning() {
  std::lock_guard lock(mutex_);
  if (!write_failed_ || warned_) return std::nullopt;
  warned_ = true;
  return warning_;
}

}  // namespace procsdf::vk
