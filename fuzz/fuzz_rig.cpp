// libFuzzer target: joint mapping, normalisation and align across rigs (see targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  motion_align::fuzz::rig_one(data, size);
  return 0;
}
