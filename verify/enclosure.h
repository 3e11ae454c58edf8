#pragma once
/// @file Enclosures of an atom's trajectories from a box of start states:
/// closed-form arcs for constant-control unicycle and car atoms, validated
/// integration (interval Picard-Lindelof a-priori enclosure, then a
/// second-order Taylor step in mean-value form) for every other atom.
///
/// Sensor variables (eye, body, tail, ofd): +infinity without a world (what
/// the executor reads); with a world any reading in [0, +infinity] (sound and
/// coarse: a control that reads a sensor is then only enclosed first-order).

#include <vector>

#include "automata/plan.h"
#include "verify/interval.h"

namespace mdle::verify {

/// What the enclosures assume a sensor reads.
enum class SensorRange { kInfinite, kAny };

/// One scaled atom's flow dx/dt = f(x) + B(x) sat(alpha U(t, y)).
class AtomFlow {
 public:
  /// `disturbance`: per control (model order), the applied control is
  /// sat(alpha U) + d(t) with |d_j(t)| <= disturbance[j] (empty: none). A
  /// disturbed atom has no closed form; Advance then bounds the deviation
  /// from the undisturbed flow by Gronwall's inequality.
  /// @pre the atom index is valid for the program's alphabet
  AtomFlow(const automata::Program& program, int atom, double alpha, SensorRange sensors,
           std::vector<double> disturbance = {});

  /// Controls constant and the model has a closed form (unicycle; car with
  /// zero steer rate): Enclose applies.
  [[nodiscard]] bool closed_form() const { return closed_; }
  [[nodiscard]] int num_states() const { return n_; }

  /// Closed form: a box holding x(t) for every t in [t0, t1] and every start
  /// state in `start`. @pre closed_form(), 0 <= t0 <= t1
  [[nodiscard]] IBox Enclose(const IBox& start, double t0, double t1) const;

  /// One validated step from the box X at atom time t0 to t1.
  struct Step {
    bool ok = false;  ///< an a-priori enclosure was found
    IBox apriori;     ///< holds x(s) for all s in [t0, t1]
    IBox next;        ///< holds x(t1)
  };
  [[nodiscard]] Step Advance(const IBox& X, double t0, double t1) const;

  /// The controls sat(alpha U) over a box at atom times T (intervals).
  void Controls(const IBox& x, const Interval& t, std::vector<Interval>& u) const;
  /// dx/dt over a box at atom times T.
  void Field(const IBox& x, const Interval& t, IBox& dxdt) const;

 private:
  template <typename J>
  void JetField(const std::vector<J>& x, const J& t, std::vector<J>& dxdt, bool disturbed) const;

  const automata::Program* program_;
  const automata::Atom* atom_;
  double alpha_;
  automata::PlanSlots slots_;
  int n_ = 0, m_ = 0;
  bool closed_ = false;
  int kind_ = 0;                  // 1 unicycle, 2 car
  double wheelbase_ = 0;
  bool sensors_vary_ = false;     // a control reads a sensor with a non-point range
  Interval sensor_value_;
  std::vector<Interval> u_const_; // closed form: sat(alpha u)
  std::vector<Interval> dist_;    // per control [-b, b] (empty: none)
};

}  // namespace mdle::verify
