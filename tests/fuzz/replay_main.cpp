// Replays fuzz inputs without libFuzzer: the default (gcc) build links each fuzz target with this
// main(), which calls LLVMFuzzerTestOneInput once per file of the directories (or files) named on
// the command line.  A directory that does not exist holds no inputs (git keeps no empty folders).
// A crash or sanitizer report fails the run as it would under libFuzzer; a thrown rejection does
// not (the targets catch it).  Prints the inputs replayed and the time taken.
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

std::vector<uint8_t> read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> inputs;
  for (int a = 1; a < argc; ++a) {
    const fs::path arg(argv[a]);
    if (fs::is_directory(arg)) {
      std::vector<fs::path> files;
      for (const auto& entry : fs::directory_iterator(arg))
        if (entry.is_regular_file()) files.push_back(entry.path());
      std::sort(files.begin(), files.end());  // a stable order, so a failure names the same file every run
      inputs.insert(inputs.end(), files.begin(), files.end());
    } else if (fs::is_regular_file(arg)) {
      inputs.push_back(arg);
    } else {
      std::printf("replay: %s does not exist: no inputs there\n", arg.c_str());
    }
  }
  const auto start = std::chrono::steady_clock::now();
  for (const fs::path& input : inputs) {
    std::printf("replay: %s\n", input.c_str());
    std::fflush(stdout);  // the last name printed is the input that crashed
    const std::vector<uint8_t> bytes = read_bytes(input);
    LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("replay: %zu inputs in %.3f s\n", inputs.size(), seconds);
  return 0;
}
