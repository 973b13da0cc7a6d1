// Replays the committed fuzz corpus (fuzz/corpus): every input the fuzzers found interesting
// stays a regression test, in every build (the sanitizer build included).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "targets.hpp"

namespace {

std::vector<std::string> corpus(const std::string& name) {
  std::vector<std::string> out;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(MOTION_ALIGN_FUZZ_CORPUS "/") + name)) {
    if (entry.is_regular_file()) out.push_back(entry.path().string());
  }
  return out;
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs every committed input of corpus `name` through the target `one`.
void replay(const std::string& name, void (*one)(const std::uint8_t*, std::size_t),
            std::size_t at_least) {
  const auto files = corpus(name);
  ASSERT_GE(files.size(), at_least);
  for (const auto& f : files) {
    const std::string data = read(f);
    one(reinterpret_cast<const std::uint8_t*>(data.data()), data.size());
  }
}

}  // namespace

TEST(FuzzCorpus, BvhInputsNeverCrash) {
  replay("bvh", motion_align::fuzz::bvh_one, 3);
}

TEST(FuzzCorpus, AlignInputsNeverCrash) {
  replay("align", motion_align::fuzz::align_one, 1);
}

TEST(FuzzCorpus, RigInputsNeverCrash) {
  replay("rig", motion_align::fuzz::rig_one, 1);
}
