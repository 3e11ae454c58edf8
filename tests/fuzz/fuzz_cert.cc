// libFuzzer: re-checking an arbitrary mdle-cert/2 document never crashes
// (and never throws anything but InputError).
#include <cstddef>
#include <cstdint>
#include <string>

#include "automata/error.h"
#include "geometry/world.h"
#include "verify/certify.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)mdle::verify::Recheck(mdle::geometry::ParseJsonText(text, "fuzz.json"), "fuzz.json");
  } catch (const mdle::InputError&) {
  }
  return 0;
}
