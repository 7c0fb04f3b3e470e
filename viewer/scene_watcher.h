// Notices edits to a scene file and the custom files it names, by polling their modification time
// and size: portable, needs no inotify, and an editor that replaces the file (write to a temporary,
// rename) is seen as well as one that writes in place.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace procsdf::cli {

class SceneWatcher {
 public:
  explicit SceneWatcher(std::filesystem::path scene_file);

  // The custom files of the scene as last loaded; relative paths are taken from the scene file's
  // directory. Their current state becomes the baseline.
  void set_custom_files(const std::vector<std::string>& custom);

  // True when any watched file has changed (or appeared, or gone) since the last call.
  bool poll();

  const std::filesystem::path& scene_file() const { return files_.front().path; }

 private:
  struct Watched {
    std::filesystem::path path;
    std::filesystem::file_time_type mtime{};
    std::uintmax_t size = 0;
    bool exists = false;
  };
  static Watched stat(std::filesystem::path path);
  std::vector<Watched> files_;  // [0] is the scene file
};

}  // namespace procsdf::cli
