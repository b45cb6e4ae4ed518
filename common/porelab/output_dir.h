// Output directories and files that survive faults (POSIX).
//   OutputDir claims DIR for one run: it creates DIR, takes DIR/.porelab.lock (created with
//   O_CREAT | O_EXCL | O_NOFOLLOW and held with flock, so a lock left by a killed run is taken
//   over, one held by a running one refuses the second run) before any other file is touched,
//   refuses a DIR that already holds outputs unless `overwrite`, and then removes the outputs of
//   the earlier run (all but `keep`).
//   write_file_atomic writes a whole file through a private temporary in the same directory
//   (mkstemp), fsync and rename: a reader sees the old or the new file, never a part.
//   TempPath makes a private file beside a target (mkstemp: a name no one can predict, so no link
//   planted in advance can redirect the write; mode 0666 less the umask, as the target would
//   get; removed unless committed).
// Every failing call throws Error naming the file and the system's reason ("No space left on
// device").
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace porelab {

class OutputDir {
 public:
  OutputDir(std::filesystem::path dir, const std::vector<std::string>& outputs, bool overwrite,
            const std::vector<std::filesystem::path>& keep = {});
  ~OutputDir();  // releases and removes the lock
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;
  const std::filesystem::path& path() const { return dir_; }

 private:
  std::filesystem::path dir_;
  int lock_fd_ = -1;
};

void write_file_atomic(const std::filesystem::path& path, const std::string& text);

// The date-time "YYYY-MM-DDThh:mm:ssZ" (UTC) of now, as outputs record it.
std::string utc_now();

// fsync of a file or a directory by name (a directory after a rename in it).
void sync_path(const std::filesystem::path& path);

class TempPath {
 public:
  explicit TempPath(const std::filesystem::path& target);  // target.XXXXXX, created empty, mode 0600
  ~TempPath();                                              // removes the file unless committed
  TempPath(const TempPath&) = delete;
  TempPath& operator=(const TempPath&) = delete;
  const std::filesystem::path& path() const { return path_; }
  // fsync, then rename over the target and fsync its directory.
  void commit();

 private:
  std::filesystem::path path_, target_;
  bool committed_ = false;
};

}  // namespace porelab
