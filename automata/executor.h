#pragma once
/// @file The executor: runs a plan on its kinetic state machine (eq. 5).

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "automata/plan.h"
#include "automata/sensing.h"

namespace mdle::automata {

/// How an executed atom ended.
enum class EndedBy {
  kTimer,      ///< ran its full beta T
  kInterrupt,  ///< its own interrupt xi fired at T-hat < beta T
  kBehaviour,  ///< an enclosing behaviour's interrupt or timer ended it
  kPlan,       ///< the plan's interrupt or timer (or the run's time limit) ended it
  kSkipped,    ///< its interrupt held when it started: ran for zero time
};
[[nodiscard]] const char* to_string(EndedBy e);

/// One scaled atom as it actually ran.
struct ExecutedAtom {
  int behaviour = 0;        ///< index of the top-level behaviour
  int atom = -1;            ///< index into the alphabet
  std::string name;
  double alpha = 1.0, beta = 1.0;
  double t_start = 0.0;     ///< plan time when it started
  double duration = 0.0;    ///< min(T-hat, beta T) (0 when skipped)
  EndedBy ended_by = EndedBy::kTimer;
  std::vector<double> x_start, x_end;
};

/// A point of the trajectory.
struct TrajectorySample {
  double t = 0.0;
  std::vector<double> x;
  int executed = -1;  ///< index into ExecutionResult::atoms of the atom running
};

struct ExecuteOptions {
  /// Sensor readings along the way; null: every sensor reads +infinity.
  SensingFunction sensing;
  /// Sample the trajectory every `sample_dt` seconds and at every switch
  /// (0: no samples).
  double sample_dt = 0.0;
  double rel_tol = 1e-10;      ///< integrator tolerances
  double abs_tol = 1e-12;
  double interrupt_tol = 1e-9; ///< interrupt times are located to this, seconds
  /// Resource limits: a clear error past either, never a hang.
  std::int64_t max_steps_per_atom = 10'000'000;
  double max_time = std::numeric_limits<double>::infinity();  ///< simulated seconds; ends as kPlan
  /// Start from here instead of the program's start (empty: program's).
  std::vector<double> start;
};

/// What ran.
struct ExecutionResult {
  std::vector<double> final_state;
  std::vector<ExecutedAtom> atoms;  ///< in order, skipped atoms included
  int skipped = 0;
  int length = 0;        ///< |pi|: atoms executed for t > 0
  double duration = 0;   ///< T(pi) = sum of min(T-hat_i, beta_i T_i)  (eq. 6)
  double performance = 0;///< Pi = T + lambda |pi|  (eq. 7)
  bool time_limit_hit = false;
  std::vector<TrajectorySample> trajectory;
};

/// Runs the plan: dx/dt = f(x) + B(x) alpha U(t, y) per atom with an adaptive
/// integrator with dense output (closed form where controls are constant and
/// the model offers it), interrupts located on the continuous trajectory to
/// `interrupt_tol`, the skip rule, and behaviour/plan-level preemption.
///
/// An atom ends at the first time a condition holds along the trajectory,
/// however briefly: over every check interval the state is enclosed (the
/// exact flow by a Picard step for closed forms, the dense-output polynomial
/// in interval arithmetic otherwise), each condition is evaluated over it in
/// interval arithmetic, and intervals where it may hold are bisected to
/// `interrupt_tol`, so windows such as `abs(x - 0.52) < 0.001` or `x == 0.977`
/// are found. Within one `interrupt_tol` a condition fires where the
/// trajectory meets its boundary even if no double time satisfies it exactly
/// (`x == c` stepped over between consecutive doubles), so there strict and
/// non-strict comparisons are not told apart. Conditions that read sensors
/// (with a SensingFunction) are checked at the sample spacing (about 0.05 of
/// state change), since readings exist only at points; so are conditions
/// whose interval enclosure never tightens (`x - x > 0`, or `y > 0` driven
/// exactly along y = 0) once a bounded search gives up.
/// @throws InputError if an atom exceeds max_steps_per_atom or the state
///   stops being finite (naming the atom).
ExecutionResult Execute(const Program& program, const ExecuteOptions& options = {});

/// The retrace of an execution (paper 3.3, remark): the executed atoms in
/// reverse order with -alpha, each for exactly its executed duration, no
/// interrupts; it returns a drift-free model to the start.
/// @throws InputError if the model has drift.
Program Retrace(const Program& program, const ExecutionResult& executed);

/// The executed plan as a program: one behaviour of the atoms that ran for
/// t > 0, with beta set so each runs its executed duration, interrupts kept
/// (the paper's pi-hat: only what executed for t > 0).
Program ExecutedProgram(const Program& program, const ExecutionResult& executed);

}  // namespace mdle::automata
