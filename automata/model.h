#pragma once
/// @file Kinetic state machines: robot models dx/dt = f(x) + B(x) U.

#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "automata/expression.h"

namespace mdle::automata {

/// A robot model (the paper's kinetic state machine, eq. 4):
/// dx/dt = f(x) + B(x) U, y = h(x). Drift-free models have f = 0.
///
/// B(x) is given once as expressions over the state names, so every scalar
/// type (double, derivatives, intervals) evaluates the same definition. A
/// model may add a fast double path and an exact constant-control flow.
/// Every implementation runs CheckModelConformance in the tests.
class Model {
 public:
  virtual ~Model() = default;

  [[nodiscard]] virtual std::string name() const = 0;
  [[nodiscard]] virtual const std::vector<std::string>& state_names() const = 0;
  [[nodiscard]] virtual const std::vector<std::string>& control_names() const = 0;
  /// Named parameters (e.g. {"wheelbase", 0.5}), as written in mdle-plan/1.
  [[nodiscard]] virtual std::vector<std::pair<std::string, double>> parameters() const { return {}; }

  /// B(x) row-major (n x m), expressions over VariableTable(state_names()).
  [[nodiscard]] virtual const std::vector<Expression>& input_matrix() const = 0;
  /// f(x), n expressions; empty when drift-free.
  [[nodiscard]] virtual const std::vector<Expression>& drift() const;
  [[nodiscard]] bool is_drift_free() const { return drift().empty(); }

  [[nodiscard]] int num_states() const { return static_cast<int>(state_names().size()); }
  [[nodiscard]] int num_controls() const { return static_cast<int>(control_names().size()); }

  /// dx/dt at (x, u) in double. The default evaluates the expressions.
  virtual void Derivative(std::span<const double> x, std::span<const double> u,
                          std::span<double> dxdt) const;

  /// The exact state after holding the constant control `u` for time `t`
  /// from `x0`, when the model has a closed form (unicycle arcs, car at fixed
  /// steering angle with zero steer rate). Returns false otherwise.
  virtual bool ConstantControlFlow(std::span<const double> x0, std::span<const double> u,
                                   double t, std::span<double> xt) const;

  /// Index of the control that drives the robot forward (speed), or -1.
  /// The executor uses its sign for "reversing" (tail sensors).
  [[nodiscard]] virtual int speed_control() const { return 0; }
};

/// dx/dt = f(x) + B(x) u over any scalar, from the model's expressions.
template <typename T>
void EvaluateVectorField(const Model& model, std::span<const T> x, std::span<const T> u,
                         std::span<T> dxdt) {
  const int n = model.num_states(), m = model.num_controls();
  const auto& b = model.input_matrix();
  const auto& f = model.drift();
  for (int i = 0; i < n; ++i) {
    T acc = f.empty() ? ScalarTraits<T>::Constant(0.0) : f[i].template Evaluate<T>(x);
    for (int j = 0; j < m; ++j) {
      acc = acc + b[i * m + j].template Evaluate<T>(x) * u[j];
    }
    dxdt[i] = acc;
  }
}

/// The unicycle: x' = v cos(theta), y' = v sin(theta), theta' = omega.
class Unicycle final : public Model {
 public:
  Unicycle();
  std::string name() const override { return "unicycle"; }
  const std::vector<std::string>& state_names() const override { return states_; }
  const std::vector<std::string>& control_names() const override { return controls_; }
  const std::vector<Expression>& input_matrix() const override { return b_; }
  void Derivative(std::span<const double> x, std::span<const double> u,
                  std::span<double> dxdt) const override;
  bool ConstantControlFlow(std::span<const double> x0, std::span<const double> u, double t,
                           std::span<double> xt) const override;

 private:
  std::vector<std::string> states_, controls_;
  std::vector<Expression> b_;
};

/// The front-wheel-drive kinematic car: x' = v cos(theta), y' = v sin(theta),
/// theta' = v tan(phi) / L, phi' = steer rate.
class Car final : public Model {
 public:
  explicit Car(double wheelbase = 0.5);
  std::string name() const override { return "car"; }
  const std::vector<std::string>& state_names() const override { return states_; }
  const std::vector<std::string>& control_names() const override { return controls_; }
  std::vector<std::pair<std::string, double>> parameters() const override {
    return {{"wheelbase", wheelbase_}};
  }
  const std::vector<Expression>& input_matrix() const override { return b_; }
  void Derivative(std::span<const double> x, std::span<const double> u,
                  std::span<double> dxdt) const override;
  bool ConstantControlFlow(std::span<const double> x0, std::span<const double> u, double t,
                           std::span<double> xt) const override;
  [[nodiscard]] double wheelbase() const { return wheelbase_; }

 private:
  double wheelbase_;
  std::vector<std::string> states_, controls_;
  std::vector<Expression> b_;
};

/// Builds a built-in model by name with parameters (unknown ones rejected).
/// @throws InputError naming `where` for an unknown model or parameter, or a
///   non-positive or non-finite wheelbase.
std::shared_ptr<const Model> MakeModel(const std::string& name,
                                       const std::vector<std::pair<std::string, double>>& params,
                                       const SourceLocation& where = {});

/// The names of the built-in models.
std::vector<std::string> BuiltinModelNames();

/// The conformance check every model passes (OMPL's sanityChecks in spirit):
/// consistent names and sizes, the double path agrees with the expressions,
/// a drift-free model does not move under zero control, and the exact
/// constant-control flow (where offered) agrees with numerical integration.
/// @returns a list of failures, empty when the model conforms.
std::vector<std::string> CheckModelConformance(const Model& model);

}  // namespace mdle::automata
