// libFuzzer: the mdle-disks/1 loader never crashes and round-trips.
#include <cstddef>
#include <cstdint>
#include <string>

#include "automata/error.h"
#include "geometry/disks.h"
#include "geometry/world.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mdle::geometry;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const DiskNetwork n = ParseDisks(ParseJsonText(text, "fuzz.json"), "fuzz.json");
    if (ToJson(ParseDisks(ToJson(n), "again.json")) != ToJson(n)) __builtin_trap();
  } catch (const mdle::InputError&) {
  }
  return 0;
}
