// libFuzzer: the .mdle text and mdle-plan/1 JSON readers never crash; what
// they accept formats and reads back to the same program.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "automata/error.h"
#include "automata/plan_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace mdle::automata;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const Program p = LooksLikeJson(text) ? ParseProgramJson(text, "fuzz.json")
                                          : ParseProgramText(text, "fuzz.mdle");
    const std::string formatted = FormatProgram(p);
    const Program q = ParseProgramText(formatted, "formatted.mdle");
    if (FormatProgram(q) != formatted) __builtin_trap();
    if (ProgramToJson(q) != ProgramToJson(p)) __builtin_trap();
  } catch (const mdle::InputError&) {
  }
  return 0;
}
