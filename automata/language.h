#pragma once
/// @file Internals shared by the two program readers (plan_io.cc for
/// `mdle-plan/1` JSON, language.cc for `.mdle` text). Public API: plan_io.h.

#include <cstdint>
#include <string>
#include <string_view>

#include "automata/plan.h"

namespace mdle::automata::internal {

/// Deepest nesting of behaviours (a plan's behaviour is depth 1).
inline constexpr int kMaxNesting = 64;
/// Most scaled atoms a plan may hold, nested and repeated ones included.
inline constexpr std::int64_t kMaxAtoms = 1000000;

/// Words of the text language that cannot name an atom or a behaviour.
bool IsReservedWord(std::string_view word);

/// [A-Za-z_][A-Za-z0-9_]*, not a reserved word: a name both forms can carry.
bool IsValidName(std::string_view name);

/// Structural equality: same items (atom, alpha, beta or nested behaviour),
/// interrupt, timer and name; locations are ignored.
bool SameBehaviour(const Behaviour& a, const Behaviour& b);

/// Every named behaviour of a plan has a valid name distinct from the atom
/// names, and all behaviours sharing a name are the same (so the text
/// language can define it once and refer to it).
/// @throws InputError at the behaviour that breaks the rule.
void CheckBehaviourNames(const Program& program);

/// Shortest text that reads back as the same double (expression.h).
using ::mdle::automata::FormatNumber;

}  // namespace mdle::automata::internal
