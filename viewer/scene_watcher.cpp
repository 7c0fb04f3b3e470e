// mtime + size polling of the scene file and its custom files.
#include "scene_watcher.h"

namespace procsdf::cli {

SceneWatcher::SceneWatcher(std::filesystem::path scene_file) {
  files_.push_back(stat(std::move(scene_file)));
}

SceneWatcher::Watched SceneWatcher::stat(std::filesystem::path path) {
  Watched w;
  w.path = std::move(path);
  std::error_code ec;
  w.mtime = std::filesystem::last_write_time(w.path, ec);
  w.exists = !ec;
  if (w.exists) {
    w.size = std::filesystem::file_size(w.path, ec);
    if (ec) w.size = 0;
  }
  return w;
}

void SceneWatcher::set_custom_files(const std::vector<std::string>& custom) {
  files_.resize(1);
  const std::filesystem::path dir = files_.front().path.parent_path();
  for (const std::string& c : custom) {
    const std::filesystem::path p(c);
    files_.push_back(stat(p.is_absolute() ? p : dir / p));
  }
}

bool SceneWatcher::poll() {
  bool changed = false;
  for (Watched& w : files_) {
    Watched now = stat(w.path);
    if (now.exists != w.exists || now.mtime != w.mtime || now.size != w.size) changed = true;
    w = std::move(now);
  }
  return changed;
}

}  // namespace procsdf::cli
