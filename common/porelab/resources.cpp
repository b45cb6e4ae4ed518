#include "porelab/resources.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "porelab/types.h"

namespace porelab {
namespace {

// One number from a file (cgroup memory.max / memory.current); NaN when absent or "max".
double read_number(const char* path) {
  std::ifstream in(path);
  std::string s;
  if (!(in >> s) || s == "max") return NAN;
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  return end != s.c_str() ? x : NAN;
}

double meminfo_available() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb;
  std::string unit;
  while (in >> key >> kb) {
    std::getline(in, unit);
    if (key == "MemAvailable:") return kb * 1024.0;
  }
  return NAN;
}

}  // namespace

double available_memory_bytes() {
  double avail = std::numeric_limits<double>::infinity();
  const double m = meminfo_available();
  if (std::isfinite(m)) avail = m;
  double limit = read_number("/sys/fs/cgroup/memory.max"), used = read_number("/sys/fs/cgroup/memory.current");
  if (!std::isfinite(limit)) {
    limit = read_number("/sys/fs/cgroup/memory/memory.limit_in_bytes");
    used = read_number("/sys/fs/cgroup/memory/memory.usage_in_bytes");
  }
  if (std::isfinite(limit) && limit < 1e18) avail = std::min(avail, limit - (std::isfinite(used) ? used : 0.0));
  if (const char* env = std::getenv("PORELAB_MEMORY_LIMIT")) {
    std::string s(env);
    char* end = nullptr;
    double x = std::strtod(s.c_str(), &end);
    std::string unit = end ? std::string(end) : "";
    unit.erase(0, unit.find_first_not_of(' '));
    if (unit == "KiB" || unit == "kB") x *= 1024.0;
    else if (unit == "MiB" || unit == "MB") x *= 1024.0 * 1024.0;
    else if (unit == "GiB" || unit == "GB") x *= 1024.0 * 1024.0 * 1024.0;
    else if (!unit.empty() && unit != "B")
      throw Error(fmt::format("PORELAB_MEMORY_LIMIT = '{}': expected bytes or a number with B, KiB, MiB or GiB", s));
    if (end != s.c_str() && x > 0) avail = std::min(avail, x);
  }
  return std::max(0.0, avail);
}

double require_file_size(const std::string& path, double limit_bytes, const std::string& what) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return 0.0;
  if (static_cast<double>(size) > limit_bytes)
    throw Error(fmt::format("{} '{}' is {:.1f} MiB; {}s are limited to {:.0f} MiB", what, path, static_cast<double>(size) / 1048576.0, what,
                            limit_bytes / 1048576.0));
  return static_cast<double>(size);
}

void require_memory(double bytes, const std::string& what, const std::string& detail) {
  const double avail = available_memory_bytes();
  if (!(bytes <= 0.8 * avail))
    throw Error(fmt::format("{} needs about {:.3g} GiB of memory{}; {:.3g} GiB are available to this process", what, bytes / 1073741824.0,
                            detail.empty() ? "" : " (" + detail + ")", avail / 1073741824.0));
}

void tune_allocator() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace porelab
