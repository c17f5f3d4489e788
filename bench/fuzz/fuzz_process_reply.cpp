// libFuzzer driver: spot::fuzz::ProcessReplyText (fuzz_entries.hpp).
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  spot::fuzz::ProcessReplyText(data, size);
  return 0;
}
