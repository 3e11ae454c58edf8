#pragma once
/// @file Optimal scaling factors (alpha_i, beta_i) of a behaviour, and the
/// choice of the word itself, minimising Pi = T + lambda |pi| (eqs. 7, 8).
///
/// @par
/// Manikonda, Krishnaprasad, Hendler, "A Motion Description Language and a
/// Hybrid Architecture for Motion Planning with Nonholonomic Robots", 1995:
/// eq. 7 (Pi(pi) = T(pi) + lambda |pi|) and eq. 8 (the optimal plan over the
/// words of the alphabet with their scalings).
///
/// The whole use (examples/optimise_scaling.cc, run as a test):
/// @code
/// const automata::Program program = automata::LoadProgram("examples/turn_straight.mdle");
/// optimise::ScalingProblem problem = optimise::ProblemFromProgram(program, {.x = 3, .y = 4});
/// problem.disks = {{{0, 0}, 3.0}, {{3, 4}, 3.0}};  // stay inside their union
/// const optimise::ScalingResult r = optimise::OptimiseScaling(problem, {.backend = "ipopt"});
/// if (!r.ok()) return 1;  // r.status says why: infeasible, iteration-limit, ...
/// for (std::size_t i = 0; i < r.word.size(); ++i)  // the word and its scalings
///   std::printf("%s: alpha %g, beta %g\n", program.alphabet[r.word[i]].name.c_str(),
///               r.alpha[i], r.beta[i]);
/// const verify::Certificate cert =
///     verify::Certify(optimise::ScaledProgram(program, r), problem.disks);
/// @endcode
/// `locally-optimal` means the KKT conditions hold at the answer as mdle
/// measures them (ScalingResult::kkt_residual), not a global optimum;
/// `optimal` is kept for what mdle proves.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "automata/plan.h"
#include "automata/sensing.h"
#include "geometry/types.h"

namespace mdle::optimise {

/// Where the scaled behaviour must end: position, optional heading, tolerance.
struct Target {
  double x = 0.0, y = 0.0;
  std::optional<double> theta;  ///< radians; compared modulo 2 pi
  double tolerance = 1e-6;      ///< on |(x, y) - target| and on |theta - target| (wrapped)
};

/// One scaling problem: choose alpha_i (sign free, |alpha_i u_i| <= u_max
/// componentwise) and beta_i in [0, beta_max] for every atom of `word`
/// minimising sum beta_i T_i + lambda |sigma| subject to reaching `target`.
/// An atom scaled to beta = 0 is not executed and does not count in |sigma|.
struct ScalingProblem {
  std::shared_ptr<const automata::Model> model;
  automata::Alphabet alphabet;
  std::vector<double> start;        ///< initial state (centre of the box when start_box is set)
  std::vector<double> start_box;    ///< half-widths per state of a box of starts; empty: a point
  std::vector<int> word;            ///< atom indices into the alphabet
  Target target;
  std::vector<double> u_max;        ///< bound on each |alpha u_j|; empty: unbounded
  std::optional<double> speed_bound;  ///< g(fa, fr): bound on |alpha v| (the model's speed control)
  /// Union of disks the whole trajectory must stay inside; empty: no path constraint.
  std::vector<geometry::Disk> disks;
  double beta_max = 100.0;
  double lambda = 0.1;              ///< seconds per executed atom  (eq. 7)
  /// Sensor readings along the way (interrupts over eye/body/tail/ofd); null: +infinity.
  automata::SensingFunction sensing;
  /// The scalings of the plan as written, one (alpha, beta) per atom of
  /// `word` (ProblemFromProgram fills them); empty: none. The plan as
  /// written is always a start, and the answer is never worse than it when
  /// it reaches the target.
  std::vector<double> written_alpha, written_beta;
};

/// What OptimiseOptions::progress is told, about once a second.
struct OptimiseProgress {
  int starts_done = 0;
  int words_tried = 0;
  double best_performance = 0;  ///< infinity while no answer
  double elapsed_s = 0;
};

/// How an optimisation ended (an expected outcome, never an exception).
/// Every answer (optimal, locally-optimal, iteration-limit and time-limit
/// with an answer) has been run by the executor and reaches the target.
enum class Status {
  /// Proven: the start is at the target (Pi = 0), or the word is one whose
  /// global optimum mdle knows in closed form and the answer matches it.
  kOptimal,
  /// The KKT conditions hold at the answer, measured by mdle (kkt_residual,
  /// constraint_violation), not taken from the solver: a local optimum.
  kLocallyOptimal,
  /// No start reached the target. Proven only where the message says so (out
  /// of reach under beta_max and u_max, disks that do not join); otherwise
  /// "none of the starts found a scaling".
  kInfeasible,
  /// The iteration limit ended the search, or the best answer found does not
  /// satisfy the KKT conditions; `answer` says whether there is one.
  kIterationLimit,
  /// The time limit ended the search; `answer` says whether there is one.
  kTimeLimit,
  /// An answer, but the written plan is not certified inside the disks (the
  /// command's --disks check; the library never sets it).
  kUncertified,
  kBackendUnavailable,  ///< the requested backend is not built in
};
[[nodiscard]] const char* to_string(Status s);

struct OptimiseOptions {
  std::string backend = "ipopt";  ///< "ipopt", "nlopt" (SLSQP) or "nlopt-cobyla"
  int max_iterations = 300;       ///< per start
  /// Starts per word: the plan as written (when given) and the guesses,
  /// then generated deterministic ones up to this many; the best answer is
  /// kept. In a word search a word's starts stop once three end at its best Pi.
  int starts = 8;
  /// Wall-clock limit of the whole call (seconds); 0: none.
  double time_limit_s = 0.0;
  /// Called about once a second when the call runs longer than a second.
  std::function<void(const OptimiseProgress&)> progress;
  /// The KKT residual (relative, infinity norm) below which an answer is
  /// locally optimal.
  double kkt_tolerance = 1e-6;
  /// Guesses tried before the generated ones, each [alpha_1..alpha_n, beta_1..beta_n].
  std::vector<std::vector<double>> initial_guesses;
  /// Word choice (eq. 8): 0 optimises `word` only; K > 0 optimises every
  /// admissible word of length 1..K of the alphabet and returns the best.
  /// Words are taken by a sound lower bound on their Pi (distance over the
  /// word's top speed, plus lambda per atom), least first, and the search
  /// stops at the first whose bound is no better than the best Pi found.
  /// A word whose only moving atom comes first (the rest turn in place) and
  /// whose path misses the target is proven out of reach and not solved;
  /// each start of a search runs at most 80 iterations.
  int search_words = 0;
  /// Atoms whose beta T falls below this (seconds) are dropped and the rest re-solved.
  double drop_duration = 1e-7;
  /// Also try removing each atom in turn when lambda > 0 (|pi| counts).
  bool try_dropping_atoms = true;
  int rk4_steps = 64;            ///< fixed RK4 steps per atom without a closed form
  double disk_margin = 1e-4;     ///< sampled (non-closed-form) disk constraints keep this margin
  int max_disk_assignments = 64; ///< atom-to-disk assignments tried per word
  bool validate = true;          ///< run automata::Execute on the answer and check it
};

/// The outcome. alpha/beta have one entry per atom of `word` (beta 0 for a
/// dropped atom); `behaviour` holds only the executed atoms.
struct ScalingResult {
  Status status = Status::kInfeasible;
  std::string backend;
  std::vector<int> word;            ///< the word optimised (the best one with search_words)
  std::vector<double> alpha, beta;
  automata::Behaviour behaviour;    ///< the scaled atoms with beta > 0
  double performance = 0.0;         ///< Pi = T + lambda |pi|  (eq. 7), as executed
  double duration = 0.0;            ///< T(pi)
  int length = 0;                   ///< |pi|: atoms executed for t > 0
  std::vector<double> final_state;  ///< as executed
  double miss = 0.0;                ///< distance of the final position from the target
  /// With a start box: the largest miss over the box's corners (executed).
  std::optional<double> box_max_miss;
  int iterations = 0;               ///< backend iterations, summed over starts and words
  double solve_ms = 0.0;            ///< wall time of the whole call
  int words_tried = 0;
  bool answer = false;              ///< alpha, beta, behaviour hold a checked answer
  int starts = 0;                   ///< starts run, over every word
  int starts_agreed = 0;            ///< starts of the chosen word ending at its Pi (1e-6)
  /// At the answer, measured by mdle: the stationarity residual
  /// |grad f - J' lambda|_inf / max(1, |grad f|_inf) with the multipliers of
  /// the active constraints fitted by least squares (inequality and bound
  /// multipliers kept >= 0), and the largest violation of the constraints.
  double kkt_residual = 0.0, constraint_violation = 0.0;
  bool from_written = false;        ///< the answer is the plan as written
  std::string message;
  /// Optimal or locally optimal.
  [[nodiscard]] bool ok() const {
    return status == Status::kOptimal || status == Status::kLocallyOptimal;
  }
};

/// Optimises the scaling of `problem.word` (or, with options.search_words,
/// the word too).
/// @throws InputError for an unknown backend name or a malformed problem
///   (sizes, indices, non-finite numbers, empty word without a search).
ScalingResult OptimiseScaling(const ScalingProblem& problem, const OptimiseOptions& options = {});

/// A problem from a program: its model, alphabet, start, lambda, u_max; the
/// word is the plan's atoms flattened (behaviour interrupts and timers are dropped).
ScalingProblem ProblemFromProgram(const automata::Program& program, const Target& target);

/// The program with its plan replaced by the optimised behaviour.
automata::Program ScaledProgram(const automata::Program& program, const ScalingResult& result);

/// The result as `mdle optimise --json` prints it (and the Python binding
/// returns it): status, backend, word (atom names), alpha, beta,
/// performance, duration, length, final, iterations, starts, starts_agreed,
/// kkt_residual, constraint_violation, from_written, certificate, solve_ms,
/// message. `certificate` is the verdict of the optimised plan inside the
/// disks, as the caller certified it ("none" when no disks were given).
[[nodiscard]] nlohmann::ordered_json ScalingResultToJson(const automata::Program& program,
                                                         const ScalingResult& result,
                                                         const std::string& certificate);

/// The planner's call: the best word of length <= max_word_length of
/// `alphabet` with its scaling, from `start` to the point (x, y) (or pose),
/// with the speed bound g(fa, fr) and inside `disks` (empty: free).
ScalingResult ReachTarget(std::shared_ptr<const automata::Model> model,
                          const automata::Alphabet& alphabet, const std::vector<double>& start,
                          const Target& target, const std::vector<double>& u_max, double lambda,
                          std::optional<double> speed_bound,
                          const std::vector<geometry::Disk>& disks, int max_word_length = 2,
                          const OptimiseOptions& options = {});

/// Reads an `mdle-disks/1` document (disks only; links are not needed here).
/// @throws InputError naming the file and field.
std::vector<geometry::Disk> LoadDisks(const std::string& path);

}  // namespace mdle::optimise
