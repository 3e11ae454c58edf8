#pragma once
/// @file The planner's view of an alphabet: which atoms turn in place, go
/// straight, follow arcs, steer or drive (read off their controls), the
/// and the built-in alphabets for the unicycle and
/// the car (the same atoms as cases/plans/<model>_alphabet.mdle).

#include <string>
#include <vector>

#include "automata/plan.h"
#include "geometry/robot.h"

namespace mdle::planner {

/// What an atom does under constant scaling, for the closed forms.
enum class AtomRole {
  kTurn,      ///< unicycle: v = 0, omega != 0 (turn in place)
  kStraight,  ///< unicycle: v != 0, omega = 0; car: v != 0, steer rate = 0 (drive)
  kArc,       ///< unicycle: v != 0, omega != 0 (fixed curvature omega / v)
  kSteer,     ///< car: v = 0, steer rate != 0 (turn the front wheels standing)
  kFeedback,  ///< controls read the sensors or the state (closed loop)
  kOther,     ///< nothing the closed forms can use
};
[[nodiscard]] const char* to_string(AtomRole r);

/// One atom of the alphabet with its role and base controls u0 (constant atoms).
struct RoleAtom {
  int index = -1;            ///< into the alphabet
  AtomRole role = AtomRole::kOther;
  std::vector<double> u0;    ///< constant controls (empty for feedback atoms)
  double T = 0.0;            ///< its timer
  double curvature = 0.0;    ///< kArc: omega0 / v0
};

/// Bounds on the scaled controls the planner may use.
struct ControlLimits {
  double v_max = 1.0;
  double omega_max = 1.5;         ///< unicycle
  double steer_max = 0.6;         ///< car: |phi| <= steer_max
  double steer_rate_max = 1.0;    ///< car: |phi'|
  double wheelbase = 0.5;         ///< car
};

/// The alphabet, classified, with the program (model, u_max, lambda) it
/// belongs to.
class PlannerAlphabet {
 public:
  /// Classifies `program`'s alphabet for `robot`.
  /// @throws InputError naming `where` if the program's model is not the
  ///   robot's, or the alphabet cannot move the model (no closed form reaches
  ///   points around the robot).
  PlannerAlphabet(automata::Program program, const geometry::Robot& robot,
                  const SourceLocation& where);

  [[nodiscard]] const automata::Program& program() const { return program_; }
  [[nodiscard]] const automata::Model& model() const { return *program_.model; }
  [[nodiscard]] bool is_car() const { return is_car_; }
  [[nodiscard]] const ControlLimits& limits() const { return limits_; }
  [[nodiscard]] const std::vector<RoleAtom>& atoms() const { return atoms_; }
  /// The atoms with `role`.
  [[nodiscard]] std::vector<const RoleAtom*> WithRole(AtomRole role) const;

 private:
  automata::Program program_;
  bool is_car_ = false;
  ControlLimits limits_;
  std::vector<RoleAtom> atoms_;
};

/// The built-in alphabet for `robot` (its model, limits and lambda): unicycle
/// `turn` (0, 1), `straight` (1, 0), `arc_left` (1, 1), `arc_right` (1, -1),
/// reverse by alpha < 0; car `steer` (0, 1), `drive` (1, 0). Atoms carry no
/// interrupt: the planner puts its safety interrupts on the behaviours.
[[nodiscard]] automata::Program BuiltinAlphabet(const geometry::Robot& robot, double lambda);


}  // namespace mdle::planner
