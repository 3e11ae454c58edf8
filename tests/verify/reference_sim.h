#pragma once
/// @file A second, deliberately simple interpreter of MDLe plans, for the
/// soundness tests (test-only). It shares no code with automata/executor.cc or
/// verify/: it reads the Program's data, evaluates its expressions with
/// Expression::Evaluate / Holds, writes the unicycle and car vector fields out
/// itself and integrates them with fixed-step RK4, checking every condition at
/// every step (and at sub-steps for conditions with narrow windows) and
/// bisecting on its own re-integration of the step to the first crossing.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "automata/plan.h"
#include "geometry/types.h"

namespace mdle::reference {

/// A piecewise-constant disturbance added to the saturated controls:
/// values[k] (one entry per control) on plan time [breaks[k], breaks[k+1]),
/// the last piece forever. No pieces: no disturbance.
struct Disturbance {
  std::vector<double> breaks;               ///< breaks[0] == 0, increasing
  std::vector<std::vector<double>> values;  ///< one per break
  /// The same value for all time.
  static Disturbance Constant(std::vector<double> value);
  [[nodiscard]] bool empty() const { return values.empty(); }
  /// "none", "const (a, b)" or "[0: (a, b), 0.3: (c, d), ...]".
  [[nodiscard]] std::string ToString() const;
};

struct SimOptions {
  double dt = 1e-2;           ///< RK4 step, seconds
  int substeps = 100;         ///< checks per step of conditions with narrow windows (abs, &&, min, ...)
  double locate_tol = 1e-13;  ///< width of the bisected bracket of a crossing, seconds
  bool record = false;        ///< keep (plan time, state) at every step end
  std::optional<geometry::Box> probe;  ///< report the least distance of (x, y) to this box
  double exit_threshold = 1e-9;          ///< Trace::exit_* is the first sample outside by more
  bool thin = true;  ///< skip looks at the disks deeper than 1e-3 inside (see Trace::worst_outside)
  long max_steps = 20'000'000;
};

/// One scaled atom as it ran.
struct AtomRun {
  int atom = -1;
  double alpha = 1, beta = 1;
  double t0 = 0;        ///< plan time it started
  double duration = 0;  ///< seconds it ran
  std::string ended_by;  ///< "timer", "interrupt", "behaviour", "plan" or "skipped"
};

struct Trace {
  std::vector<AtomRun> atoms;
  std::vector<double> end_state;
  double end_time = 0;  ///< plan time at the end
  /// Over the samples: the largest OutsideBy (-inf without disks), where and
  /// when. Every sample within 1e-3 of the union's boundary or outside counts;
  /// deeper inside they are thinned unless !thin (OutsideBy is 1-Lipschitz).
  double worst_outside = -std::numeric_limits<double>::infinity();
  double worst_time = 0;
  geometry::Point worst_point = geometry::Point::Zero();
  /// The first sample outside by more than SimOptions::exit_threshold (NaN: none).
  double exit_time = std::numeric_limits<double>::quiet_NaN();
  geometry::Point exit_point = geometry::Point::Zero();
  double probe_distance = std::numeric_limits<double>::infinity();
  std::vector<double> sample_times;                ///< record: plan times
  std::vector<std::vector<double>> sample_states;  ///< record: states
};

/// How far p lies outside the union of the disks: min over disks of
/// |p - c| - r (negative inside; -inf for no disks).
double OutsideBy(const std::vector<geometry::Disk>& disks, const geometry::Point& p);

/// Runs the program from `start` (sensors read +infinity) under the
/// disturbance, watching (x, y) against the disks.
/// @throws std::runtime_error for a model other than unicycle and car, a start
///   of the wrong size, or more than max_steps steps.
Trace Simulate(const automata::Program& program, const std::vector<double>& start,
               const Disturbance& disturbance, const std::vector<geometry::Disk>& disks,
               const SimOptions& options = {});

}  // namespace mdle::reference
