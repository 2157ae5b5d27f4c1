// Runs a fuzz target's LLVMFuzzerTestOneInput over files, without libFuzzer:
// the build that is not a fuzzing build replays the seed corpus (and every
// input that once broke a target) as a ctest.
//   fuzz_NAME FILE_OR_DIR...
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

int RunFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "cannot read %s\n", path.c_str());
    return 1;
  }
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  // A copy of exactly the file's size, so that a read past the end is seen
  // by AddressSanitizer in the sanitizer build.
  std::vector<std::uint8_t> copy(bytes.begin(), bytes.end());
  static const std::uint8_t kEmpty = 0;  // as libFuzzer, never a null pointer
  LLVMFuzzerTestOneInput(copy.empty() ? &kEmpty : copy.data(), copy.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE_OR_DIR...\n", argv[0]);
    return 2;
  }
  int inputs = 0;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path p(argv[i]);
    std::vector<std::filesystem::path> files;
    if (std::filesystem::is_directory(p)) {
      for (const auto& e : std::filesystem::directory_iterator(p)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
      std::sort(files.begin(), files.end());
    } else {
      files.push_back(p);
    }
    for (const auto& f : files) {
      if (RunFile(f) != 0) return 1;
      ++inputs;
    }
  }
  if (inputs == 0) {
    std::fprintf(stderr, "no inputs in the given paths\n");
    return 1;
  }
  std::printf("%d inputs ran without a broken contract\n", inputs);
  return 0;
}
