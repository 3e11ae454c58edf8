#pragma once
/// @file A run of a program as JSON: what `mdle exec --json` prints and what
/// the Python bindings return (one builder for both).

#include <vector>

#include <nlohmann/json.hpp>

#include "automata/executor.h"
#include "automata/plan.h"

namespace mdle::automata {

/// {"x": .., "y": .., ...}: a state named by the program's model.
nlohmann::ordered_json StateToJson(const Program& program, const std::vector<double>& x);

/// The atoms that ran for t > 0, in order: {"behaviour", "atom", "alpha",
/// "beta", "duration", "ended_by"} each (skipped atoms are only counted).
nlohmann::ordered_json ExecutedAtomsToJson(const ExecutionResult& result);

/// {"final", "executed", "skipped", "length", "duration", "performance"
/// [, "time_limit_hit"]}: the run's figures (|pi|, T(pi), Pi = T + lambda |pi|).
nlohmann::ordered_json ExecutionToJson(const Program& program, const ExecutionResult& result);

}  // namespace mdle::automata
