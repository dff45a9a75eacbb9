#pragma once
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string_view>

#include "dualblock/core/error.h"

namespace dualblock {

// Writes `content` to a temporary file created exclusively beside `path` (O_CREAT|O_EXCL|O_NOFOLLOW,
// a fresh random name: an existing file or symbolic link there is never opened), fsyncs it, renames
// it over `path` and fsyncs the folder: a reader never sees a half-written file, and a failure
// (full disk, read-only folder) leaves neither `path` changed nor a temporary file. Errors name the path.
Status write_file_atomically(const std::filesystem::path& path, std::string_view content);

// An export killed before its rename (kill -9, power loss) leaves its temporary behind. This removes,
// from `folder` only, the regular files named as write_file_atomically names them (".NAME.<12 hex
// digits>.tmp") and the private folders of PrivateTempDir (".NAME.<12 hex digits>.tmpdir", holding
// regular files only) that belong to this user and were last modified before `older_than`. It never
// follows a symbolic link and leaves every other name, type and owner alone. Best effort: returns
// how many entries it removed (0 for a folder it cannot read). Cost: one pass over the folder.
std::size_t remove_stale_temporaries(const std::filesystem::path& folder,
                                     std::chrono::system_clock::time_point older_than);
// The same with `older_than` this process's start: no writer of this process can own those (none
// when the start time is unknown). Run by every export on its folder and by `serve` and `run` at start.
std::size_t remove_stale_temporaries(const std::filesystem::path& folder);

// When this process started (from /proc; rounded down to the clock tick), if known.
std::optional<std::chrono::system_clock::time_point> process_start_time();

// A private folder (mode 0700, fresh random name) beside `path` for a writer that needs a file name
// (CGNS/HDF5): nobody else can place a link in it. Removed with what it holds by the destructor.
class PrivateTempDir {
 public:
  static Expected<PrivateTempDir> create_beside(const std::filesystem::path& path);
  PrivateTempDir(PrivateTempDir&& other) noexcept : dir_(std::move(other.dir_)) { other.dir_.clear(); }
  PrivateTempDir& operator=(PrivateTempDir&&) = delete;
  PrivateTempDir(const PrivateTempDir&) = delete;
  ~PrivateTempDir();
  const std::filesystem::path& path() const { return dir_; }

 private:
  explicit PrivateTempDir(std::filesystem::path dir) : dir_(std::move(dir)) {}
  std::filesystem::path dir_;
};

// fsyncs `file`, renames it over `target` and fsyncs the folder. Errors name `target`.
Status sync_and_rename(const std::filesystem::path& file, const std::filesystem::path& target);

// Appends `line` and a newline to `path` (created if missing) in one write, then fsyncs: once it
// returns Ok the line survives a crash. When the write or the sync fails (a full disk), the file is
// truncated back to its length before the call, so no partial line is ever left for the next one to
// be glued to. Errors name the path.
Status append_line_synced(const std::filesystem::path& path, std::string_view line);

}  // namespace dualblock
