// libFuzzer driver: spot::fuzz::YamlAliasText (fuzz_entries.hpp).
#include <cstddef>
#include <cstdint>

#include "fuzz_entries.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  spot::fuzz::YamlAliasText(data, size);
  return 0;
}
