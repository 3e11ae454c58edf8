#pragma once
/// @file Nonlinear programming backends behind one interface (Ipopt, NLopt).
///
/// The scaling problem is handed to a backend as a dense smooth NLP:
///   min f(x)  s.t.  g(x) = 0,  h(x) >= 0,  lower <= x <= upper,
/// with exact first derivatives (forward-mode duals). No Ipopt or NLopt type
/// appears here.

#include <memory>
#include <span>
#include <string>
#include <vector>

namespace mdle::optimise {

/// A dense NLP. Implementations cache: the backends ask for f, grad f, c and
/// its Jacobian at the same x separately.
class Nlp {
 public:
  virtual ~Nlp() = default;
  [[nodiscard]] virtual int num_variables() const = 0;
  [[nodiscard]] virtual int num_equalities() const = 0;    ///< g(x) = 0
  [[nodiscard]] virtual int num_inequalities() const = 0;  ///< h(x) >= 0
  virtual void Bounds(std::span<double> lower, std::span<double> upper) const = 0;
  /// f(x); fills `grad` (size n) unless empty.
  virtual double Objective(std::span<const double> x, std::span<double> grad) = 0;
  /// c = [g; h]; fills the row-major Jacobian (size (meq + mineq) x n) unless empty.
  virtual void Constraints(std::span<const double> x, std::span<double> c,
                           std::span<double> jacobian) = 0;
};

struct NlpOptions {
  int max_iterations = 300;
  double tolerance = 1e-10;             ///< optimality / relative step
  double constraint_tolerance = 1e-10;  ///< on |g| and on max(0, -h)
  double max_seconds = 0.0;             ///< wall-clock limit of the solve; 0: none
  /// A second try after the first answer failed mdle's KKT check: a backend
  /// with a slower, more robust setting uses it (Backend::has_conservative_mode).
  bool conservative = false;
  /// x0 is believed near the answer: an interior-point backend starts with a
  /// small barrier instead of pushing x0 far from its bounds.
  bool warm_start = false;
  /// Gradients are cheap (closed-form flows): a backend may build an exact
  /// Hessian from their differences. False (flows integrated step by step,
  /// where each gradient is a dual-number run of the integrator): a
  /// quasi-Newton Hessian, far fewer gradient evaluations per iteration.
  bool cheap_gradients = true;
};

enum class NlpStatus { kConverged, kInfeasible, kMaxIterations, kTimeLimit, kFailed };
[[nodiscard]] const char* to_string(NlpStatus s);

struct NlpSolution {
  NlpStatus status = NlpStatus::kFailed;
  std::vector<double> x;
  double objective = 0.0;
  int iterations = 0;  ///< backend iterations (NLopt: evaluations)
  std::string message;
};

/// One optimiser (OMPL/Drake style: every backend behind one interface).
class Backend {
 public:
  virtual ~Backend() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  /// Whether this build has it; Solve on an unavailable backend reports kFailed.
  [[nodiscard]] virtual bool is_available() const = 0;
  /// Whether it uses the derivatives (COBYLA does not).
  [[nodiscard]] virtual bool uses_derivatives() const = 0;
  /// Whether NlpOptions::conservative changes anything.
  [[nodiscard]] virtual bool has_conservative_mode() const { return false; }
  virtual NlpSolution Solve(Nlp& nlp, std::span<const double> x0, const NlpOptions& options) = 0;
};

/// "ipopt" (TNLP, Hessian by differences of exact gradients), "nlopt" (SLSQP with
/// exact gradients), "nlopt-cobyla" (derivative-free).
/// @throws InputError for any other name.
std::unique_ptr<Backend> MakeBackend(const std::string& name);

/// The backend names MakeBackend accepts.
std::vector<std::string> BackendNames();

/// The conformance check every backend passes in the tests: solves small NLPs
/// with known optima (bounds, an equality, an inequality, an infeasible one).
/// @returns failures, empty when it conforms.
std::vector<std::string> CheckBackendConformance(Backend& backend);

}  // namespace mdle::optimise
