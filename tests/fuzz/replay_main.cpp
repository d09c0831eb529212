// Replays files through a fuzz harness without libFuzzer, in the normal (e.g. gcc) build:
//   dupin_fuzz_replay_<target> PATH...
// Every regular file directly in a PATH that is a directory (sorted by name), and every PATH that is a
// file, is fed to dupinFuzzOne(). A missing directory contributes no file (a target without findings
// has no regressions folder). Fails if no input was found or an exception escapes the harness; a
// crash or a failed property aborts the process.
#include "fuzz_harness.h"

#include <algorithm>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    const fs::path path(argv[i]);
    std::error_code ec;
    if (fs::is_directory(path, ec)) {
      std::vector<fs::path> files;
      for (const fs::directory_entry& entry : fs::directory_iterator(path))
        if (entry.is_regular_file()) files.push_back(entry.path());
      std::sort(files.begin(), files.end());
      inputs.insert(inputs.end(), files.begin(), files.end());
    } else if (fs::is_regular_file(path, ec)) {
      inputs.push_back(path);
    } else if (fs::exists(path, ec)) {
      std::cerr << path.string() << ": neither a file nor a directory\n";
      return 1;
    }
  }
  if (inputs.empty()) {
    std::cerr << "no inputs found\n";
    return 1;
  }
  for (const fs::path& path : inputs) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      std::cerr << path.string() << ": cannot open\n";
      return 1;
    }
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // Named first, so that a crash or a failed property can be traced to its input.
    std::cout << path.string() << " (" << bytes.size() << " bytes)" << std::endl;
    try {
      dupinFuzzOne(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      std::cerr << path.string() << ": exception escaped the harness: " << e.what() << "\n";
      return 1;
    }
  }
  std::cout << "replayed " << inputs.size() << " inputs\n";
  return 0;
}
