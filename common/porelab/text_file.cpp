#include "porelab/text_file.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "porelab/types.h"

namespace porelab {

std::string read_text_file(const std::filesystem::path& path, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw Error(fmt::format("cannot open {} '{}': it is a directory", what, path.string()));
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("cannot open {} '{}': {}", what, path.string(), errno ? std::strerror(errno) : "cannot read it"));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace porelab
