// Reading a whole input file (scene, field, sweep) into memory, with one error for every reader.
#pragma once
#include <filesystem>
#include <string>

namespace porelab {

// The file's bytes.  Throws Error "cannot open <what> '<path>': <reason>" when it cannot be read
// (missing, a directory, no permission).
std::string read_text_file(const std::filesystem::path& path, const std::string& what);

}  // namespace porelab
