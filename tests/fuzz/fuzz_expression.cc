// libFuzzer: the expression parser, printer and evaluator never crash, and
// printing then parsing gives the same text.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "automata/error.h"
#include "automata/expression.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using mdle::automata::Expression;
  using mdle::automata::VariableTable;
  static const VariableTable table({"t", "x", "y", "theta", "eye", "body", "tail", "ofd"});
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const Expression e = Expression::Parse(text, table);
    const std::string printed = e.ToString();
    const Expression again = Expression::Parse(printed, table);
    if (again.ToString() != printed) __builtin_trap();
    const std::vector<double> values = {0.5, 1, -2, 0.3, 1e300, 0, -0.0, 2};
    (void)e.Evaluate<double>(values);
    (void)e.Margin<double>(values);
  } catch (const mdle::InputError&) {
  }
  return 0;
}
