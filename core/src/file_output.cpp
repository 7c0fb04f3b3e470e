// write_file_atomically and the checks commands make of their outputs before any work (see
// procsdf/file_output.h). POSIX calls throughout: the standard library's streams report neither
// why a write failed nor whether the data reached the file system.
#include "procsdf/file_output.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unordered_map>

namespace procsdf {
namespace fs = std::filesystem;
namespace {

std::string reason(int error) { return std::strerror(error); }

std::string folder_of(const fs::path& path) {
  const fs::path parent = path.parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

// Writes all of `bytes` to `fd`, through partial writes and interrupted calls; 0 or errno.
int write_all(int fd, std::string_view bytes) {
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    p += n;
    left -= std::size_t(n);
  }
  return 0;
}

// The process's umask, read without changing it (umask() itself sets it, which races with other
// threads creating files).
mode_t current_umask() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("Umask:", 0) == 0) return mode_t(std::strtoul(line.c_str() + 6, nullptr, 8));
  return 022;
}

// A file in `folder` made and removed again: whether the folder takes new files, or why not.
int probe_folder(const std::string& folder) {
  std::string name = folder + "/.procsdf-probe-XXXXXX";
  const int fd = ::mkstemp(name.data());
  if (fd < 0) return errno;
  ::close(fd);
  ::unlink(name.c_str());
  return 0;
}

// What a path leads to: whether something is there (through links) and what, and the path of the
// regular file a rename must replace (a link's target, so the link stays a link).
struct Target {
  bool exists = false;
  struct stat st {};
  fs::path file;
  bool is_folder() const { return exists && S_ISDIR(st.st_mode); }
  bool is_special() const { return exists && !S_ISDIR(st.st_mode) && !S_ISREG(st.st_mode); }  // a device, a pipe
};

Target resolve(const std::string& path) {
  Target t;
  t.exists = ::stat(path.c_str(), &t.st) == 0;  // follows links
  t.file = path;
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(t.file, ec))) {
    fs::path resolved = fs::weakly_canonical(t.file, ec);
    if (!ec) t.file = resolved;
  }
  return t;
}

}  // namespace

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

Status write_file_atomically(const std::string& path, std::string_view bytes, std::string_view what) {
  const std::string label(what);
  if (path.empty()) return make_error("cannot write " + label + ": the path is empty");
  const Target target = resolve(path);
  if (target.is_folder()) return make_error("cannot write " + label + ": it is a folder", path);

  if (target.is_special()) {
    // A device or a pipe: written where it is (a rename would replace /dev/null with a file).
    const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (fd < 0) return make_error("cannot write " + label + ": " + reason(errno), path);
    int error = write_all(fd, bytes);
    if (::close(fd) != 0 && error == 0) error = errno;
    if (error != 0) return make_error("cannot write " + label + ": " + reason(error), path);
    return Ok{};
  }

  std::string temp = (fs::path(folder_of(target.file)) / ("." + target.file.filename().string() + ".procsdf-XXXXXX")).string();
  const int fd = ::mkstemp(temp.data());
  if (fd < 0) return make_error("cannot write " + label + ": " + reason(errno), path);
  // mkstemp makes the file private; give it what a new file gets (or the old file's mode).
  ::fchmod(fd, target.exists ? (target.st.st_mode & 07777) : (0666 & ~current_umask()));
  int error = write_all(fd, bytes);
  if (error == 0 && ::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) error = errno;
  if (::close(fd) != 0 && error == 0) error = errno;
  if (error == 0 && ::rename(temp.c_str(), target.file.c_str()) != 0) error = errno;
  if (error != 0) {
    ::unlink(temp.c_str());
    return make_error("cannot write " + label + ": " + reason(error), path);
  }
  return Ok{};
}

Status check_output_path(const std::string& path, const std::vector<std::string>& extensions,
                         std::string_view what) {
  const std::string label(what);
  if (path.empty()) return make_error(label + ": the output path is empty");
  if (!extensions.empty()) {
    const std::string ext = lower_extension(path);
    if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) {
      std::string known;
      for (std::size_t i = 0; i < extensions.size(); ++i)
        known += (i == 0 ? "" : i + 1 == extensions.size() ? " or " : ", ") + extensions[i];
      return make_error("cannot write " + label + " as '" + (ext.empty() ? "(no extension)" : ext) +
                            "'; expected a path ending in " + known,
                        path);
    }
  }
  const Target target = resolve(path);
  if (target.is_folder()) return make_error("cannot write " + label + ": it is a folder", path);
  if (target.is_special()) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NONBLOCK);
    if (fd < 0 && errno != ENXIO) return make_error("cannot write " + label + ": " + reason(errno), path);
    if (fd >= 0) ::close(fd);
    return Ok{};
  }
  const std::string folder = folder_of(target.file);
  struct stat folder_stat {};
  if (::stat(folder.c_str(), &folder_stat) != 0)
    return make_error("cannot write " + label + ": its folder '" + folder + "' " +
                          (errno == ENOENT ? std::string("does not exist") : "cannot be read: " + reason(errno)),
                      path);
  if (!S_ISDIR(folder_stat.st_mode))
    return make_error("cannot write " + label + ": '" + folder + "' is not a folder", path);
  if (const int error = probe_folder(folder); error != 0)
    return make_error("cannot write " + label + " in '" + folder + "': " + reason(error), path);
  return Ok{};
}

namespace {

// What identifies a file: its device and inode where it exists, else its absolute path once `.`,
// `..` and the links of its existing part are resolved.
std::string file_key(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) return "inode " + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  std::error_code ec;
  return "path " + fs::weakly_canonical(fs::absolute(path, ec), ec).string();
}

}  // namespace

Status check_outputs_apart(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
  Diagnostics errors;
  std::error_code ec;
  // By key, so a sequence of many frames costs one look-up each, not a comparison with each other.
  std::unordered_map<std::string, const NamedPath*> inputs_by_key, outputs_by_key;
  for (const NamedPath& in : inputs)
    if (!in.path.empty() && fs::exists(in.path, ec)) inputs_by_key.emplace(file_key(in.path), &in);
  for (const NamedPath& out : outputs) {
    const std::string key = file_key(out.path);
    if (auto it = inputs_by_key.find(key); it != inputs_by_key.end())
      errors.push_back(make_error(out.what + " would replace " + it->second->what + " '" + it->second->path +
                                      "'; choose another output path (procsdf never writes over its inputs)",
                                  out.path));
    if (auto [it, fresh] = outputs_by_key.emplace(key, &out); !fresh)
      errors.push_back(make_error(out.what + " and " + it->second->what + " are the same file; give each its own path",
                                  out.path));
  }
  if (!errors.empty()) return errors;
  return Ok{};
}

}  // namespace procsdf
