// libFuzzer entry point for one loader, chosen at compile time by RT_FUZZ_LOADER (see
// CMakeLists.txt), and a tiny render of what it loaded (fuzz_input.h). InputError is the expected
// end of bad input; any other exception escapes, terminates the process and is reported by
// libFuzzer as a crash, like a signal or a sanitizer finding.
#include <cstddef>
#include <cstdint>

#include "fuzz_input.h"
#include "input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    rt::fuzz::loadBytes(RT_FUZZ_LOADER, {data, size});
  } catch (const rt::InputError&) {}
  return 0;
}
