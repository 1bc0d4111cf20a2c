#include "drivers/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace coagflow::io {
namespace {

[[noreturn]] void os_fail(const std::string& what, const std::string& path) {
  throw std::runtime_error(what + " '" + path + "': " + std::strerror(errno));
}

void write_all(int fd, const char* data, std::size_t size, const std::string& path) {
  while (size > 0) {
    const ssize_t n = ::write(fd, data, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      os_fail("cannot write", path);
    }
    data += n;
    size -= static_cast<std::size_t>(n);
  }
}

}  // namespace

std::string parent_folder(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

void fsync_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) os_fail("cannot open for fsync", path);
  const int rc = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  // Some file systems refuse fsync on folders (EINVAL); the rename is still atomic there.
  if (rc != 0 && saved != EINVAL) {
    errno = saved;
    os_fail("cannot fsync", path);
  }
}

void replace_file_atomically(const std::string& path, const std::string& tmp_path,
                             const std::function<void(const std::string&)>& write_tmp,
                             const std::function<void(const std::string&)>& before_rename) {
  try {
    write_tmp(tmp_path);
    fsync_path(tmp_path);
    if (before_rename) before_rename(tmp_path);
    if (std::rename(tmp_path.c_str(), path.c_str()) != 0) os_fail("cannot rename '" + tmp_path + "' to", path);
  } catch (...) {
    std::remove(tmp_path.c_str());
    throw;
  }
  // Make the rename itself durable; the new file is already complete on disk.
  fsync_path(parent_folder(path));
}

void write_text_atomic(const std::string& path, const std::string& content) {
  // A unique temporary (mkstemp) in the target's folder: rename needs the same
  // file system, and two writers of different files never collide.
  const std::string folder = parent_folder(path);
  const std::string base = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  std::vector<char> templ(folder.begin(), folder.end());
  const std::string suffix = "/." + base + ".tmp.XXXXXX";
  templ.insert(templ.end(), suffix.begin(), suffix.end());
  templ.push_back('\0');
  const int fd = ::mkstemp(templ.data());
  if (fd < 0) os_fail("cannot create a temporary file next to", path);
  const std::string tmp(templ.data());
  ::close(fd);
  replace_file_atomically(path, tmp, [&](const std::string& tmp_path) {
    const int out = ::open(tmp_path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
    if (out < 0) os_fail("cannot open", tmp_path);
    try {
      // mkstemp makes the file private (0600); run-folder files are for everyone to read.
      if (::fchmod(out, 0644) != 0) os_fail("cannot set the mode of", tmp_path);
      write_all(out, content.data(), content.size(), tmp_path);
    } catch (...) {
      ::close(out);
      throw;
    }
    if (::close(out) != 0) os_fail("cannot close", tmp_path);
  });
}

}  // namespace coagflow::io
