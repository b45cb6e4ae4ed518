// Helpers shared by the libFuzzer targets (tests/fuzz/fuzz_*.cpp): the input as text, the input
// written to a private temporary file, and the line between an expected rejection and a finding.
//
// A reader that rejects bad input throws (porelab::Error, upscale::TableError, or another
// std::exception whose message the command-line tools print with exit code 2); that is the
// behaviour under test, so `reject_quietly` swallows it.  What a target reports is everything
// else: a crash, an abort, a hang, a sanitizer report, or an exception that is not a
// std::exception (which std::terminate turns into an abort).
#pragma once
#include <stdlib.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <utility>

namespace porelab_fuzz {

inline std::string as_text(const uint8_t* data, size_t size) { return std::string(reinterpret_cast<const char*>(data), size); }

// Runs `read`; an exception derived from std::exception is the reader rejecting the input.
template <class Read>
void reject_quietly(Read&& read) {
  try {
    std::forward<Read>(read)();
  } catch (const std::exception& e) {
    // Set PORELAB_FUZZ_SHOW_ERRORS=1 to see why each input is rejected (e.g. to check the seeds).
    static const bool show = std::getenv("PORELAB_FUZZ_SHOW_ERRORS") != nullptr;
    if (show) std::fprintf(stderr, "rejected: %s\n", e.what());
  }
}

[[noreturn]] inline void fatal(const char* what) {
  std::fprintf(stderr, "fuzz target: %s: %s\n", what, std::strerror(errno));
  std::abort();
}

// The input written to a file that only this process can name: a fresh directory from mkdtemp
// holding one file from mkstemp, renamed to end in `suffix` (".csv", ".h5": readers dispatch on
// the extension) when a suffix is given.  Both are removed by the destructor.
class TempFile {
 public:
  TempFile(const uint8_t* data, size_t size, const std::string& suffix = "") {
    std::string dir_template = (std::filesystem::temp_directory_path() / "porelab_fuzz_XXXXXX").string();
    if (!mkdtemp(dir_template.data())) fatal("mkdtemp");
    dir_ = dir_template;
    std::string file_template = dir_ + "/input_XXXXXX";
    const int fd = mkstemp(file_template.data());
    if (fd < 0) fatal("mkstemp");
    for (size_t done = 0; done < size;) {
      const ssize_t n = write(fd, data + done, size - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) fatal("write");
      done += static_cast<size_t>(n);
    }
    if (close(fd) != 0) fatal("close");
    path_ = file_template + suffix;
    if (!suffix.empty() && std::rename(file_template.c_str(), path_.c_str()) != 0) fatal("rename");
  }
  ~TempFile() {
    std::remove(path_.c_str());
    rmdir(dir_.c_str());
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string dir_, path_;
};

}  // namespace porelab_fuzz
