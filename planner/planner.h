#pragma once
/// @file The reactive planner of paper section 3 (Fig. 3): read sensors ->
/// update world -> generate a partial plan -> execute it (sensors interrupt
/// atoms in the low-level loop) -> update the plan with what actually ran;
/// boundary tracing with retrace below r_crit, cycle breaking on the disk
/// network, and the world-model update over repeat runs.
///
/// @par Reference
/// Manikonda, Krishnaprasad, Hendler (1995), sections 3.1-3.4.

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "automata/executor.h"
#include "automata/plan.h"
#include "geometry/robot.h"
#include "geometry/sensor_source.h"
#include "planner/alphabet.h"
#include "planner/field.h"
#include "planner/steer.h"
#include "geometry/world_model.h"

namespace mdle::planner {

// The world model is geometry's (geometry/world_model.h); the planner keeps its policy.
using geometry::Disk;
using geometry::DiskNode;
using geometry::DiskRoute;
using geometry::Point;
using geometry::WorldModel;

/// How the radius of a free disk comes from the readings (`planner.free_disk`).
enum class FreeDiskRule {
  kPaper,  ///< rho = the least active reading, capped at r_max (paper section 3.1)
  kSound,  ///< obstacle-free by proof from the readings, under world.min_obstacle_width
};
[[nodiscard]] const char* to_string(FreeDiskRule r);

/// The planner's settings; FromCase reads them from the case's `planner` object.
struct PlannerOptions {
  double lambda = 0.1;         ///< Pi = T + lambda |pi|, seconds
  double max_time = 600.0;     ///< simulated seconds per run
  std::string optimiser = "closed-form";  ///< "closed-form", "ipopt", "nlopt"
  FieldWeights weights;
  ControlPointMode control_point = ControlPointMode::kFieldLine;
  double disk_margin = 0.05;   ///< paths stay in B(C, rho - robot radius - disk_margin)
  double stop_margin = 0.02;   ///< behaviours end on eye/tail < robot radius + stop_margin
  double f_s = 2.0;            ///< initial permitted trace distance f_s (m)
  double gamma = 2.0;          ///< f_s <- gamma f_s after a retrace, gamma > 1
  double trace_step = 0.3;     ///< longest trace partial plan (m)
  int cycle_visits = 4;        ///< visits of one disk that reveal a cycle
  int max_partial_plans = 20000;
  double max_wall_ms = 60000;  ///< wall-clock cap per run
  double sample_dt = 0.05;     ///< trajectory output sampling (s); switches always sampled
  bool learn = true;           ///< runs after the first use the world model (section 3.4)
  FreeDiskRule free_disk = FreeDiskRule::kPaper;
  double min_obstacle_width = 0;  ///< the case's declared world.min_obstacle_width (kSound)
  std::string strategy = "map";  ///< `planner.strategy` ("paper" by default under kSound)
  std::string learning = "graph";  ///< `planner.learning`
  /// Called after each partial plan (progress display); may be null.
  std::function<void(int run, int partial_plans, double t, double goal_distance)> progress;

  /// Reads `planner.{lambda, max_time, optimiser, k, f_s, gamma, weights{eye, body,
  /// tail, robot, goal}, control_point ("field-line"|"ray"), disk_margin}`.
  /// @throws InputError naming the field (lambda < 0, gamma <= 1, ...).
  static PlannerOptions FromCase(const geometry::Task& c, const std::string& file);
};

/// How a run ended (an expected outcome).
enum class RunStatus {
  kReached,        ///< the goal region was entered
  kNoPath,         ///< proven: no path keeps the robot's radius from the obstacle points seen
                   ///< (HitMap::ProvenNoPath; exact readings)
  kTimeLimit,      ///< max_time simulated seconds ran out
  kStuck,          ///< no partial plan could move the robot, nor backing out along the retrace;
                   ///< or every way is closed (strategy map) or the trace closed on itself
                   ///< (paper, tangent) but no-path is not proven: no claim
  kIterationLimit, ///< max_partial_plans or the wall-clock cap
};
[[nodiscard]] const char* to_string(RunStatus s);

/// One partial plan as generated and as it ran.
struct PartialPlanRecord {
  std::string mode;   ///< "field", "trace", "retrace", "learned", "goal"
  Disk disk;          ///< the free disk it was generated in
  Point target = Point::Zero();
  std::string form;   ///< the closed form chosen
  double predicted_duration = 0, executed_duration = 0;
  int predicted_length = 0, executed_length = 0, skipped = 0;
};

/// A run's figures (the `mdle run --json` fields).
struct RunFigures {
  RunStatus status = RunStatus::kStuck;
  bool reached = false;
  double path_length = 0;   ///< of the robot's centre
  double duration = 0;      ///< T(pi), simulated seconds
  int plan_length = 0;      ///< |pi|: atoms executed for t > 0
  double performance = 0;   ///< Pi = T + lambda |pi|
  int partial_plans = 0;
  int disks = 0;            ///< live disks of the world model after the run
  // Ground truth, filled in by the world's side (planner/simulate.h), never
  // known to the planner:
  double min_clearance = 0; ///< least distance robot body - obstacles (exact check)
  int collisions = 0;
  int unsafe_disks = 0;     ///< free disks used that hold an obstacle point (exact)
  double max_intrusion = 0; ///< largest radius - true clearance of the centre over them, m
  // What ran:
  std::string free_disk = "paper", strategy = "map", learning = "graph";
  double wall_ms = 0;
  /// wall_ms less the time the robot spent driving the partial plans and
  /// reading its sensors (simulated in the same process): the planner's own
  /// time, decisions and learning.
  double planner_ms = 0;
  int traces = 0, retraces = 0, cycles = 0;
  // Section 3.4 on a repeat run:
  int contained_dropped = 0, pairs_merged = 0, looked_ahead = 0, learned_hops = 0;
  double ratio = 1.0;       ///< path_length / the first run's
  /// What a repeat run followed: "route" (the learned route), "first-run"
  /// (the best earlier run's executed plan, certified) or "none".
  std::string candidate = "none";
};

/// Everything a run produced.
struct RunResult {
  RunFigures figures;
  std::vector<std::array<double, 4>> trajectory;  ///< [t, x, y, theta]
  automata::Program executed;                     ///< the concatenated executed atoms
  std::vector<Disk> certificate_disks;            ///< centre-safe disks B(C, rho - r - margin)
  int run_index = 0;                              ///< 0 for the first run
  std::vector<Disk> free_disks;                   ///< the disks B(C, rho) taken as obstacle-free
  std::vector<std::array<double, 4>> dense;       ///< every executor sample (for the clearance check)
  std::vector<int> unsafe_disks;                  ///< ground truth: indices into free_disks not free
  std::vector<PartialPlanRecord> partial_plans;
};

/// The planner for one case.
class ReactivePlanner {
 public:
  /// @throws InputError (bad options, an alphabet that cannot move the model).
  ReactivePlanner(geometry::Task task, PlannerAlphabet alphabet, PlannerOptions options);

  /// One run from the task's start, reading only `sensors`. `model` holds the
  /// disks of earlier runs (run_index of them) and gets this run's; with
  /// options.learn and a non-empty model the run first follows the shortened
  /// route (section 3.4).
  /// `best`: the best earlier run (least Pi among those that reached), the
  /// learned run's fallback candidate; may be null.
  RunResult Run(WorldModel& model, int run_index, geometry::SensorSource& sensors,
                const RunResult* best = nullptr) const;

  /// `runs` runs, each starting with the world model of the ones before.
  std::vector<RunResult> RunRepeated(int runs, geometry::SensorSource& sensors,
                                     WorldModel* model_out = nullptr) const;

  [[nodiscard]] const geometry::Task& task() const { return case_; }
  [[nodiscard]] const PlannerAlphabet& alphabet() const { return alphabet_; }
  [[nodiscard]] const PlannerOptions& options() const { return options_; }
  [[nodiscard]] bool optimiser_fell_back() const { return fell_back_; }

 private:
  geometry::Task case_;
  PlannerAlphabet alphabet_;
  PlannerOptions options_;
  std::shared_ptr<const Steerer> steerer_;
  bool fell_back_ = false;
};

/// The alphabet a case asks for: `planner.alphabet` (a program file, relative
/// to the case file) when given, else the built-in one for the robot.
/// @throws InputError (unreadable file, wrong model, cannot move the model).
PlannerAlphabet AlphabetForCase(const geometry::Task& c, const std::string& case_file,
                                double lambda);

/// A run's figures as JSON (no trajectory), in the `mdle run --json` order.
nlohmann::ordered_json FiguresToJson(const RunFigures& f, bool with_ratio);

}  // namespace mdle::planner
