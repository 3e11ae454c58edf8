// libFuzzer: the mdle-case/1 loader never crashes; a case it accepts
// writes back to JSON that loads to the same case.
#include <cstddef>
#include <cstdint>
#include <string>

#include "automata/error.h"
#include "geometry/world.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mdle::geometry;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Case c = ParseCase(ParseJsonText(text, "fuzz.json"), "fuzz.json");
    const Case again = ParseCase(ToJson(c), "again.json");
    if (ToJson(again) != ToJson(c)) __builtin_trap();
  } catch (const mdle::InputError&) {
  }
  return 0;
}
