// libFuzzer target: align() with decoded motions and options (see targets.hpp).
#include "targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  motion_align::fuzz::align_one(data, size);
  return 0;
}
