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

}  // namespace

TEST(FuzzCorpus, BvhInputsNeverCrash) {
  const auto files = corpus("bvh");
  ASSERT_GE(files.size(), 3u);
  for (const auto& f : files) {
    const std::string data = read(f);
    motion_align::fuzz::bvh_one(reinterpret_cast<const std::uint8_t*>(data.data()), data.size());
  }
}

TEST(FuzzCorpus, AlignInputsNeverCrash) {
  const auto files = corpus("align");
  ASSERT_GE(files.size(), 1u);
  for (const auto& f : files) {
    const std::string data = read(f);
    motion_align::fuzz::align_one(reinterpret_cast<const std::uint8_t*>(data.data()), data.size());
  }
}
