#include "dualblock/io/atomic_write.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <dirent.h>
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

// Whether `name` is ".NAME.<12 hex digits>SUFFIX", as temp_name_beside makes them.
bool is_temporary_name(std::string_view name, std::string_view suffix) {
  if (name.size() < 15 + suffix.size() || name.front() != '.' || !name.ends_with(suffix)) return false;
  name.remove_suffix(suffix.size());
  const std::string_view hex = name.substr(name.size() - 12);
  const bool digits = std::all_of(hex.begin(), hex.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
  return digits && name[name.size() - 13] == '.';
}

std::chrono::system_clock::time_point modified(const struct stat& st) {
  return std::chrono::system_clock::time_point(std::chrono::duration_cast<std::chrono::system_clock::duration>(
      std::chrono::seconds(st.st_mtim.tv_sec) + std::chrono::nanoseconds(st.st_mtim.tv_nsec)));
}

// An entry of `parent` that is a regular file of `owner`, not a link, modified before `older_than`.
bool is_old_file_of(int parent, const char* name, uid_t owner, std::chrono::system_clock::time_point older_than) {
  struct stat st {};
  return ::fstatat(parent, name, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISREG(st.st_mode) && st.st_uid == owner &&
         modified(st) < older_than;
}

// The names in the folder open at `dir` (which the listing then owns), without "." and "..".
std::vector<std::string> list_and_close(int dir) {
  std::vector<std::string> names;
  DIR* listing = ::fdopendir(dir);
  if (listing == nullptr) {
    ::close(dir);
    return names;
  }
  while (const dirent* e = ::readdir(listing))
    if (std::string_view n = e->d_name; n != "." && n != "..") names.emplace_back(n);
  ::closedir(listing);
  return names;
}

// A stale PrivateTempDir: a real folder of `owner`, private (no group or other bits), holding only
// old regular files of `owner`. Anything else in it and it is left alone.
bool remove_stale_private_folder(int parent, const std::string& name, uid_t owner,
                                 std::chrono::system_clock::time_point older_than) {
  struct stat st {};
  if (::fstatat(parent, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0 || !S_ISDIR(st.st_mode) || st.st_uid != owner ||
      (st.st_mode & 077) != 0 || !(modified(st) < older_than))
    return false;
  const int dir = ::openat(parent, name.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (dir < 0) return false;
  const int keep = ::dup(dir);  // the listing closes `dir`; the removals need the folder still
  const std::vector<std::string> inside = list_and_close(dir);
  if (keep < 0) return false;
  bool only_old_files = true;
  for (const auto& n : inside) only_old_files = only_old_files && is_old_file_of(keep, n.c_str(), owner, older_than);
  if (only_old_files)
    for (const auto& n : inside) ::unlinkat(keep, n.c_str(), 0);
  ::close(keep);
  return only_old_files && ::unlinkat(parent, name.c_str(), AT_REMOVEDIR) == 0;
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

std::optional<std::chrono::system_clock::time_point> process_start_time() {
  using namespace std::chrono;
  std::ifstream self("/proc/self/stat");
  const std::string stat((std::istreambuf_iterator<char>(self)), std::istreambuf_iterator<char>());
  // The command name (field 2) is in parentheses and may hold spaces: fields count from its end.
  const std::size_t close = stat.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::istringstream fields(stat.substr(close + 1));
  std::string skipped;
  for (int field = 3; field < 22; ++field)
    if (!(fields >> skipped)) return std::nullopt;
  unsigned long long ticks = 0;  // field 22: clock ticks from boot to the start
  if (!(fields >> ticks)) return std::nullopt;
  std::ifstream proc("/proc/stat");
  long long boot = -1;  // whole seconds, rounded down: the start comes out early, never late
  for (std::string key; proc >> key;) {
    if (key == "btime") {
      proc >> boot;
      break;
    }
    proc.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  const long hz = ::sysconf(_SC_CLK_TCK);
  if (boot < 0 || hz <= 0) return std::nullopt;
  const auto start = system_clock::time_point(seconds(boot)) +
                     duration_cast<system_clock::duration>(microseconds(ticks / hz * 1000000 + ticks % hz * 1000000 / hz));
  return std::min(start, system_clock::now());
}

std::size_t remove_stale_temporaries(const fs::path& folder, std::chrono::system_clock::time_point older_than) {
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir < 0) return 0;
  const int keep = ::dup(dir);
  const std::vector<std::string> names = list_and_close(dir);
  if (keep < 0) return 0;
  const uid_t me = ::geteuid();
  std::size_t removed = 0;
  for (const auto& name : names) {
    // unlinkat removes a link itself, never what it points to, should the entry change meanwhile.
    if (is_temporary_name(name, ".tmp") && is_old_file_of(keep, name.c_str(), me, older_than) &&
        ::unlinkat(keep, name.c_str(), 0) == 0)
      ++removed;
    else if (is_temporary_name(name, ".tmpdir") && remove_stale_private_folder(keep, name, me, older_than))
      ++removed;
  }
  ::close(keep);
  return removed;
}

std::size_t remove_stale_temporaries(const fs::path& folder) {
  const auto start = process_start_time();
  return start ? remove_stale_temporaries(folder, *start) : 0;
}

Status write_file_atomically(const fs::path& path, std::string_view content) {
  remove_stale_temporaries(folder_of(path));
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
  remove_stale_temporaries(folder_of(path));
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
