#include "dualblock/io/atomic_write.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

namespace dualblock {

namespace fs = std::filesystem;

namespace {

std::string random_suffix() {
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  return fmt::format("{:012x}", rng() & 0xffffffffffffULL);
}

fs::path folder_of(const fs::path& path) { return path.parent_path().empty() ? fs::path(".") : path.parent_path(); }

// A hidden name in the folder of `path`: ".NAME.RANDOM.tmp".
fs::path temp_name_beside(const fs::path& path, const char* tail) {
  return folder_of(path) / fmt::format(".{}.{}{}", path.filename().string(), random_suffix(), tail);
}

Status write_all(int fd, std::string_view content) {
  std::size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      return input_error(std::strerror(errno));
    }
    written += static_cast<std::size_t>(n);
  }
  return Ok{};
}

// The folder's entry of a rename survives a crash once the folder is synced (best effort: some
// file systems refuse to sync a folder).
void sync_folder(const fs::path& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

Status write_file_atomically(const fs::path& path, std::string_view content) {
  const auto fail = [&](const std::string& reason) { return input_error(path.string() + ": cannot write: " + reason); };
  fs::path tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 16 && fd < 0; ++attempt) {
    tmp = temp_name_beside(path, ".tmp");
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0 && errno != EEXIST) return fail(std::strerror(errno));
  }
  if (fd < 0) return fail("no free temporary name");
  if (auto ok = write_all(fd, content); !ok) {
    ::close(fd);
    ::unlink(tmp.c_str());
    return fail(ok.error().message);
  }
  if (::fsync(fd) != 0) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    ::unlink(tmp.c_str());
    return fail(reason);
  }
  if (::close(fd) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(tmp.c_str());
    return fail(reason);
  }
  // rename replaces a link at `path` itself, never the file it points to.
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(tmp.c_str());
    return fail(reason);
  }
  sync_folder(folder_of(path));
  return Ok{};
}

Expected<PrivateTempDir> PrivateTempDir::create_beside(const fs::path& path) {
  for (int attempt = 0; attempt < 16; ++attempt) {
    const fs::path dir = temp_name_beside(path, ".tmpdir");
    if (::mkdir(dir.c_str(), 0700) == 0) return PrivateTempDir(dir);
    if (errno != EEXIST) return input_error(path.string() + ": cannot write: " + std::strerror(errno));
  }
  return input_error(path.string() + ": cannot write: no free temporary name");
}

PrivateTempDir::~PrivateTempDir() {
  if (dir_.empty()) return;
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

Status sync_and_rename(const fs::path& file, const fs::path& target) {
  const auto fail = [&](const std::string& reason) { return input_error(target.string() + ": cannot write: " + reason); };
  const int fd = ::open(file.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return fail(std::strerror(errno));
  if (::fsync(fd) != 0) {
    const std::string reason = std::strerror(errno);
    ::close(fd);
    return fail(reason);
  }
  ::close(fd);
  if (std::rename(file.c_str(), target.c_str()) != 0) return fail(std::strerror(errno));
  sync_folder(folder_of(target));
  return Ok{};
}

Status append_line_synced(const fs::path& path, std::string_view line) {
  const auto fail = [&](const std::string& reason) { return input_error(path.string() + ": cannot append: " + reason); };
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return fail(std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return fail("not a regular file");
  }
  const off_t before = st.st_size;
  std::string text(line);
  text += '\n';
  Status ok = write_all(fd, text);
  if (ok && ::fsync(fd) != 0) ok = input_error(std::strerror(errno));
  if (!ok) {
    // Back to the last complete line: the next append must not be glued to a partial one.
    const bool restored = ::ftruncate(fd, before) == 0 && ::fsync(fd) == 0;
    ::close(fd);
    return fail(ok.error().message + (restored ? " (the journal is unchanged)" : " (and it could not be truncated back)"));
  }
  if (::close(fd) != 0) return fail(std::strerror(errno));
  return Ok{};
}

}  // namespace dualblock
