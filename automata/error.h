#pragma once
/// @file Errors and checks shared by every mdle library.
///
/// Three levels, as in Drake: MDLE_THROW_UNLESS for bad user input (throws
/// InputError naming where), MDLE_DEMAND for internal invariants (always on),
/// MDLE_ASSERT for debug-only checks.

#include <cassert>
#include <stdexcept>
#include <string>

namespace mdle {

/// Where in a user's input something is: a file with line and column (text),
/// or a file with a field path (JSON, e.g. `alphabet.turn.T`).
struct SourceLocation {
  std::string file;   ///< file name as the user gave it; may be empty
  int line = 0;       ///< 1-based; 0 when unknown
  int column = 0;     ///< 1-based; 0 when unknown
  std::string field;  ///< JSON field path; may be empty

  /// "file:line:col", "file: field" or whatever part is known.
  [[nodiscard]] std::string ToString() const;
  /// The same location with a field path appended (`a.b` + `c` = `a.b.c`;
  /// a part starting with '[' is appended without a dot).
  [[nodiscard]] SourceLocation Field(const std::string& part) const;
};

/// The one error type for bad input. The CLI prints what() and exits with 2.
class InputError : public std::runtime_error {
 public:
  InputError(SourceLocation where, const std::string& message);
  [[nodiscard]] const SourceLocation& where() const { return where_; }
  /// The message without the location.
  [[nodiscard]] const std::string& message() const { return message_; }

 private:
  SourceLocation where_;
  std::string message_;
};

/// An internal invariant failed: a bug in mdle, never the user's fault.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace internal {
[[noreturn]] void DemandFailed(const char* condition, const char* file, int line);
}  // namespace internal

}  // namespace mdle

/// Throws mdle::InputError(where, message) unless `condition` holds.
#define MDLE_THROW_UNLESS(condition, where, message)       \
  do {                                                     \
    if (!(condition)) throw ::mdle::InputError((where), (message)); \
  } while (0)

/// Internal invariant, checked in every build.
#define MDLE_DEMAND(condition)                                            \
  do {                                                                    \
    if (!(condition)) ::mdle::internal::DemandFailed(#condition, __FILE__, __LINE__); \
  } while (0)

/// Debug-only check.
#define MDLE_ASSERT(condition) assert(condition)
