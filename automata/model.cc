#include "automata/model.h"

#include <charconv>
#include <cmath>
#include <random>

namespace mdle::automata {

const std::vector<Expression>& Model::drift() const {
  static const std::vector<Expression> kNone;
  return kNone;
}

void Model::Derivative(std::span<const double> x, std::span<const double> u,
                       std::span<double> dxdt) const {
  EvaluateVectorField<double>(*this, x, u, dxdt);
}

bool Model::ConstantControlFlow(std::span<const double>, std::span<const double>, double,
                                std::span<double>) const {
  return false;
}

namespace {

std::vector<Expression> ParseAll(const std::vector<std::string>& texts,
                                 const std::vector<std::string>& states) {
  const VariableTable table(states);
  std::vector<Expression> out;
  for (const auto& t : texts) out.push_back(Expression::Parse(t, table));
  return out;
}

// Planar arc from (x, y, theta) at speed v and turn rate w for time t, exact
// in closed form; the straight line is the limit w -> 0 (series near 0).
void Arc(double x, double y, double th, double v, double w, double t, double* out) {
  const double dth = w * t;
  double sx, sy;  // integral of (cos, sin)(th + w s) ds over [0, t], divided by t
  if (std::abs(dth) < 1e-4) {
    // sin(a+d)-sin(a) over d, by the series of sinc and (1-cos)/d.
    const double d2 = dth * dth;
    const double sinc = 1.0 - d2 / 6.0 + d2 * d2 / 120.0;          // sin(d)/d
    const double cosc = dth / 2.0 - dth * d2 / 24.0 + dth * d2 * d2 / 720.0;  // (1-cos d)/d
    sx = std::cos(th) * sinc - std::sin(th) * cosc;
    sy = std::sin(th) * sinc + std::cos(th) * cosc;
  } else {
    sx = (std::sin(th + dth) - std::sin(th)) / dth;
    sy = (std::cos(th) - std::cos(th + dth)) / dth;
  }
  out[0] = x + v * t * sx;
  out[1] = y + v * t * sy;
  out[2] = th + dth;
}

}  // namespace

Unicycle::Unicycle()
    : states_{"x", "y", "theta"},
      controls_{"v", "omega"},
      b_(ParseAll({"cos(theta)", "0", "sin(theta)", "0", "0", "1"}, states_)) {}

void Unicycle::Derivative(std::span<const double> x, std::span<const double> u,
                          std::span<double> dxdt) const {
  dxdt[0] = u[0] * std::cos(x[2]);
  dxdt[1] = u[0] * std::sin(x[2]);
  dxdt[2] = u[1];
}

bool Unicycle::ConstantControlFlow(std::span<const double> x0, std::span<const double> u,
                                   double t, std::span<double> xt) const {
  Arc(x0[0], x0[1], x0[2], u[0], u[1], t, xt.data());
  return true;
}

Car::Car(double wheelbase)
    : wheelbase_(wheelbase),
      states_{"x", "y", "theta", "phi"},
      controls_{"v", "steer"},
      b_(ParseAll({"cos(theta)", "0", "sin(theta)", "0", "tan(phi) / " + FormatNumber(wheelbase), "0",
                   "0", "1"},
                  states_)) {}

void Car::Derivative(std::span<const double> x, std::span<const double> u,
                     std::span<double> dxdt) const {
  dxdt[0] = u[0] * std::cos(x[2]);
  dxdt[1] = u[0] * std::sin(x[2]);
  dxdt[2] = u[0] * std::tan(x[3]) / wheelbase_;
  dxdt[3] = u[1];
}

bool Car::ConstantControlFlow(std::span<const double> x0, std::span<const double> u, double t,
                              std::span<double> xt) const {
  if (u[0] == 0.0) {  // steering standing still
    std::copy(x0.begin(), x0.end(), xt.begin());
    xt[3] = x0[3] + u[1] * t;
    return true;
  }
  if (u[1] != 0.0) return false;  // a turning wheel while driving gives Fresnel integrals
  Arc(x0[0], x0[1], x0[2], u[0], u[0] * std::tan(x0[3]) / wheelbase_, t, xt.data());
  xt[3] = x0[3];
  return true;
}

std::vector<std::string> BuiltinModelNames() { return {"unicycle", "car"}; }

std::shared_ptr<const Model> MakeModel(const std::string& name,
                                       const std::vector<std::pair<std::string, double>>& params,
                                       const SourceLocation& where) {
  if (name == "unicycle") {
    for (const auto& [key, value] : params)
      throw InputError(where.Field(key), "the unicycle has no parameter '" + key + "'");
    return std::make_shared<Unicycle>();
  }
  if (name == "car") {
    double wheelbase = 0.5;
    for (const auto& [key, value] : params) {
      MDLE_THROW_UNLESS(key == "wheelbase", where.Field(key),
                        "the car has no parameter '" + key + "' (it has: wheelbase)");
      MDLE_THROW_UNLESS(std::isfinite(value) && value > 0, where.Field(key),
                        "wheelbase must be a positive finite number");
      wheelbase = value;
    }
    return std::make_shared<Car>(wheelbase);
  }
  throw InputError(where, "unknown model '" + name + "' (known: unicycle, car)");
}

std::vector<std::string> CheckModelConformance(const Model& model) {
  std::vector<std::string> failures;
  const int n = model.num_states(), m = model.num_controls();
  auto fail = [&](const std::string& s) { failures.push_back(model.name() + ": " + s); };
  if (n <= 0) fail("no state");
  if (m <= 0) fail("no control");
  if (static_cast<int>(model.input_matrix().size()) != n * m) fail("B(x) is not n x m");
  if (!model.drift().empty() && static_cast<int>(model.drift().size()) != n)
    fail("f(x) does not have n entries");
  if (n < 3 || model.state_names()[0] != "x" || model.state_names()[1] != "y" ||
      model.state_names()[2] != "theta")
    fail("state must start with x, y, theta (sensing and pictures read them)");
  if (!failures.empty()) return failures;
  const VariableTable table(model.state_names());
  for (const auto& e : model.input_matrix())
    if (e.variables().size() > table.size()) fail("B(x) reads more than the state");

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-1.5, 1.5);
  std::vector<double> x(n), u(m), f1(n), f2(n), zero(m, 0.0);
  for (int trial = 0; trial < 50; ++trial) {
    for (auto& xi : x) xi = d(rng);
    for (auto& ui : u) ui = d(rng);
    model.Derivative(x, u, f1);
    EvaluateVectorField<double>(model, x, u, f2);
    for (int i = 0; i < n; ++i)
      if (!(std::abs(f1[i] - f2[i]) <= 1e-12 * (1 + std::abs(f2[i])))) {
        fail("Derivative disagrees with B(x) at component " + std::to_string(i));
        return failures;
      }
    if (model.is_drift_free()) {
      model.Derivative(x, zero, f1);
      for (int i = 0; i < n; ++i)
        if (f1[i] != 0.0) {
          fail("drift-free but moves under zero control");
          return failures;
        }
    }
    // Exact flow against RK4 with a fine fixed step.
    std::vector<double> exact(n);
    const double t = 0.7;
    if (model.ConstantControlFlow(x, u, t, exact)) {
      std::vector<double> s = x, k1(n), k2(n), k3(n), k4(n), tmp(n);
      const int steps = 2000;
      const double h = t / steps;
      for (int k = 0; k < steps; ++k) {
        model.Derivative(s, u, k1);
        for (int i = 0; i < n; ++i) tmp[i] = s[i] + h / 2 * k1[i];
        model.Derivative(tmp, u, k2);
        for (int i = 0; i < n; ++i) tmp[i] = s[i] + h / 2 * k2[i];
        model.Derivative(tmp, u, k3);
        for (int i = 0; i < n; ++i) tmp[i] = s[i] + h * k3[i];
        model.Derivative(tmp, u, k4);
        for (int i = 0; i < n; ++i) s[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
      }
      for (int i = 0; i < n; ++i)
        if (!(std::abs(s[i] - exact[i]) <= 1e-9)) {
          fail("ConstantControlFlow disagrees with integration at component " + std::to_string(i));
          return failures;
        }
    }
  }
  return failures;
}

}  // namespace mdle::automata
