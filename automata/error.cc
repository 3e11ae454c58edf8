#include "automata/error.h"

namespace mdle {

std::string SourceLocation::ToString() const {
  std::string out = file;
  if (line > 0) {
    if (!out.empty()) out.push_back(':');
    out.append(std::to_string(line));
    if (column > 0) {
      out.push_back(':');
      out.append(std::to_string(column));
    }
  }
  if (!field.empty()) {
    if (!out.empty()) out.append(": ");
    out.append(field);
  }
  return out;
}

SourceLocation SourceLocation::Field(const std::string& part) const {
  SourceLocation out = *this;
  if (out.field.empty() || (!part.empty() && part.front() == '['))
    out.field += part;
  else
    out.field += "." + part;
  return out;
}

static std::string Compose(const SourceLocation& where, const std::string& message) {
  const std::string at = where.ToString();
  return at.empty() ? message : at + ": " + message;
}

InputError::InputError(SourceLocation where, const std::string& message)
    : std::runtime_error(Compose(where, message)), where_(std::move(where)), message_(message) {}

namespace internal {
void DemandFailed(const char* condition, const char* file, int line) {
  throw InternalError(std::string("internal error: ") + condition + " failed at " + file + ":" +
                      std::to_string(line));
}
}  // namespace internal

}  // namespace mdle
