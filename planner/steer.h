#pragma once
/// @file Partial plans: choosing atoms of the alphabet and their (alpha, beta)
/// that steer the robot to a control point inside its obstacle-free disk
/// with the least Pi = T + lambda |pi| (paper section 3.3, steps 2-4 of the
/// planner outline). Closed forms first; the optimiser plugs in behind the
/// same interface (Steerer).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "automata/plan.h"
#include "geometry/types.h"
#include "planner/alphabet.h"

namespace mdle::planner {

using geometry::Point;

/// What a partial plan must do.
struct SteerRequest {
  std::vector<double> state;        ///< the model's state now
  Point target = Point::Zero();     ///< the control point x_f
  geometry::Disk disk;              ///< the robot's centre must stay in it
  double speed = 1.0;               ///< g(fa, fr): bound on |v|
  double lambda = 0.1;              ///< Pi = T + lambda |pi|
  bool allow_reverse = true;        ///< may drive backwards (alpha < 0)
  /// Interrupt distance put on the moving behaviours: `eye < stop` forward,
  /// `tail < stop` backwards (0: none).
  double stop = 0.0;
};

/// One move of a closed form: an atom scaled by alpha for `duration` seconds.
struct Move {
  int atom = -1;
  double alpha = 1.0;
  double duration = 0.0;
};

/// A partial plan: behaviours of scaled atoms of the alphabet, with what the
/// closed form predicts.
struct PartialPlan {
  std::vector<automata::Behaviour> behaviours;
  std::vector<Move> moves;
  std::vector<double> predicted_end;  ///< state after the behaviours
  double duration = 0.0;              ///< predicted T(pi)
  int length = 0;                     ///< predicted |pi|
  double performance = 0.0;           ///< Pi = T + lambda |pi|
  double path_length = 0.0;           ///< of the robot's centre
  std::string form;                   ///< "turn-straight", "arc-straight", ...
};

/// Chooses a partial plan; one implementation per backend.
class Steerer {
 public:
  virtual ~Steerer() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  /// The best behaviour reaching `q.target` inside `q.disk`, or nullopt.
  [[nodiscard]] virtual std::optional<PartialPlan> Steer(const PlannerAlphabet& alphabet,
                                                         const SteerRequest& q) const = 0;
};

/// The closed forms: unicycle turn-in-place then straight (forward or
/// reverse), arc then straight (Dubins-like CS, per arc atom); car single arc
/// at the steering that hits the point, and arc at the steering limit then
/// straight, forward or reverse; when none fits the disk, three-point turns
/// (arcs at opposite steering limits, forward then reverse or the other way,
/// up to three times) before one of those. Each candidate is checked to stay
/// in the disk; the least Pi wins.
class ClosedFormSteerer final : public Steerer {
 public:
  std::string name() const override { return "closed-form"; }
  std::optional<PartialPlan> Steer(const PlannerAlphabet& alphabet,
                                   const SteerRequest& q) const override;
  /// Every candidate that reaches the target in the disk (for tests).
  [[nodiscard]] std::vector<PartialPlan> Candidates(const PlannerAlphabet& alphabet,
                                                    const SteerRequest& q) const;
};

/// The steerer for a backend name: "closed-form", or an optimiser backend
/// ("ipopt", "nlopt") when the optimise library is built with it; an
/// unavailable optimiser falls back to the closed forms (`fell_back` set).
/// @throws InputError naming `where` for an unknown name.
std::unique_ptr<Steerer> MakeSteerer(const std::string& backend, const SourceLocation& where,
                                     bool* fell_back = nullptr);

/// The exact state after holding the atom's scaled constant controls for
/// `duration` (unicycle arcs and turns, car drive at fixed steering and steer
/// standing).
std::vector<double> Flow(const PlannerAlphabet& alphabet, const std::vector<double>& x,
                         const Move& m);

/// Turns moves into the partial plan's behaviours: standing moves (turn,
/// steer) in a behaviour without interrupt, moving ones in behaviours with
/// the `eye < stop` / `tail < stop` interrupt; fills the predictions.
PartialPlan MakePartialPlan(const PlannerAlphabet& alphabet, const std::vector<double>& x0,
                            std::vector<Move> moves, double lambda, double stop,
                            std::string form);

/// Whether the centre's path under `plan` from `x0` stays in `disk`, checked
/// on samples with at most `step` metres between them.
bool StaysInDisk(const PlannerAlphabet& alphabet, const std::vector<double>& x0,
                 const PartialPlan& plan, const geometry::Disk& disk, double step = 0.02);

/// Angle wrapped to (-pi, pi].
double WrapAngle(double a);

}  // namespace mdle::planner
