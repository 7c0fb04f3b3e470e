// The SPIR-V disk cache: compiled shaders kept across processes, so a structure compiled once (by
// any earlier run, the viewer's or a render's) skips glslang. glslang is quick for a shader, but
// the first shader of a process also pays for glslang's built-in tables (docs/PERFORMANCE.md): a
// cache hit never initialises glslang at all.
//
// A file holds one shader, named by a hash of the key: the generated source plus the compiler's
// identity (glslang's version and every compile option, compiler_identity()), so another glslang
// or other options never reuse a file. Its header repeats the key's hashes and holds the
// payload's size and hash: a truncated, corrupt or foreign file is rejected (and rewritten by the
// recompile that follows) rather than trusted. Files are written to a temporary name and renamed,
// so a reader never sees half a file, even with several processes at once. A folder that cannot
// be written is skipped after one warning; the cache is an optimisation, never a reason to fail.
// The folder is kept under a size (256 MiB by default, about 3000 shaders): a write that takes
// it over removes the least recently used files (a hit refreshes a file's time).
//
// No Vulkan here; Renderer uses it between its in-memory cache and glslang.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace procsdf::vk {

// This user's cache folder: $PROCSDF_CACHE_DIR, else $XDG_CACHE_HOME/procsdf, else
// $HOME/.cache/procsdf (the first that is set and not empty); "" when none is.
std::string default_cache_dir();

enum class DiskLookup {
  Hit,       // `spirv` holds the stored shader
  Miss,      // no file for this key (or no cache)
  Rejected,  // a file was there but failed its checks (truncated, corrupt, another key)
};

class SpirvDiskCache {
 public:
  // Shaders go into `root`/spirv/. An empty root disables the cache (every lookup misses and
  // nothing is written).
  explicit SpirvDiskCache(std::string root, std::uint64_t max_bytes = kDefaultMaxBytes);
  static constexpr std::uint64_t kDefaultMaxBytes = std::uint64_t(256) << 20;
  SpirvDiskCache(const SpirvDiskCache&) = delete;
  SpirvDiskCache& operator=(const SpirvDiskCache&) = delete;

  bool enabled() const { return !folder_.empty(); }
  const std::string& folder() const { return folder_; }  // root/spirv, or ""
  // The file that holds (or would hold) the shader compiled from `source`.
  std::string path_for(const std::string& source) const;

  // The stored shader for `source`, checked against its header. Thread-safe.
  DiskLookup load(const std::string& source, std::vector<std::uint32_t>& spirv) const;
  // Stores `spirv` for `source` (temporary file + rename), then trims the folder to 3/4 of its
  // size limit, oldest first, if the write took it over. Returns false when it could not store;
  // the first failure records a warning and turns writing off for this object. Thread-safe.
  bool store(const std::string& source, const std::vector<std::uint32_t>& spirv);
  // The warning of a failed write, once (later calls return nothing).
  std::optional<std::string> take_warning();

 private:
  void trim();

  std::string folder_;
  std::uint64_t max_bytes_;
  std::mutex mutex_;
  bool write_failed_ = false;
  bool warned_ = false;
  std::string warning_;
};

}  // namespace procsdf::vk
