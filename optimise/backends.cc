// Ipopt and NLopt behind optimise::Backend. With ipopt_linear_solver.cc the
// only file that sees their headers.
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <sstream>

#include "automata/error.h"
#include "optimise/backend.h"
#include "optimise/ipopt_linear_solver.h"

namespace mdle::optimise {

const char* to_string(NlpStatus s) {
  switch (s) {
    case NlpStatus::kConverged: return "converged";
    case NlpStatus::kInfeasible: return "infeasible";
    case NlpStatus::kMaxIterations: return "max_iterations";
    case NlpStatus::kTimeLimit: return "time_limit";
    case NlpStatus::kFailed: return "failed";
  }
  return "?";
}

namespace {

constexpr double kInf = 1e19;  // Ipopt's "no bound"

/// The largest violation of g = 0 and h >= 0 at x.
double MaxViolation(Nlp& nlp, std::span<const double> x) {
  const int meq = nlp.num_equalities(), m = meq + nlp.num_inequalities();
  std::vector<double> c(m);
  nlp.Constraints(x, c, {});
  double v = 0.0;
  for (int i = 0; i < m; ++i) {
    const double e = i < meq ? std::abs(c[i]) : std::max(0.0, -c[i]);
    v = std::max(v, std::isfinite(e) ? e : std::numeric_limits<double>::infinity());
  }
  return v;
}

// ---------------------------------------------------------------- Ipopt
class IpoptAdapter final : public Ipopt::TNLP {
 public:
  IpoptAdapter(Nlp& nlp, std::span<const double> x0) : nlp_(nlp), x0_(x0.begin(), x0.end()) {
    n_ = nlp.num_variables();
    meq_ = nlp.num_equalities();
    m_ = meq_ + nlp.num_inequalities();
    grad_.resize(n_);
    c_.resize(m_);
    jac_.resize(static_cast<std::size_t>(m_) * n_);
    lower_.resize(n_);
    upper_.resize(n_);
    nlp.Bounds(lower_, upper_);
  }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = n_;
    m = m_;
    nnz_jac = n_ * m_;
    nnz_h = n_ * (n_ + 1) / 2;  // dense lower triangle
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index,
                       Ipopt::Number* gl, Ipopt::Number* gu) override {
    nlp_.Bounds({xl, static_cast<std::size_t>(n_)}, {xu, static_cast<std::size_t>(n_)});
    for (int i = 0; i < n_; ++i) {
      xl[i] = std::max(xl[i], -kInf);
      xu[i] = std::min(xu[i], kInf);
    }
    for (int i = 0; i < m_; ++i) {
      gl[i] = 0.0;
      gu[i] = i < meq_ ? 0.0 : kInf;
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index, bool, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    std::copy(x0_.begin(), x0_.end(), x);
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = nlp_.Objective({x, static_cast<std::size_t>(n_)}, {});
    return std::isfinite(f);
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    nlp_.Objective({x, static_cast<std::size_t>(n_)}, {g, static_cast<std::size_t>(n_)});
    return std::all_of(g, g + n_, [](double v) { return std::isfinite(v); });
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    nlp_.Constraints({x, static_cast<std::size_t>(n_)}, {g, static_cast<std::size_t>(m_)}, {});
    return std::all_of(g, g + m_, [](double v) { return std::isfinite(v); });
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      for (int i = 0, k = 0; i < m_; ++i)
        for (int j = 0; j < n_; ++j, ++k) {
          rows[k] = i;
          cols[k] = j;
        }
      return true;
    }
    nlp_.Constraints({x, static_cast<std::size_t>(n_)}, c_, jac_);
    std::copy(jac_.begin(), jac_.end(), values);
    return std::all_of(jac_.begin(), jac_.end(), [](double v) { return std::isfinite(v); });
  }
  // The Hessian of the Lagrangian sigma f + sum y_i c_i by central
  // differences of its exact gradient (one-sided at a bound): 2n gradient
  // evaluations, accurate to about 1e-10 relative, so Newton steps instead
  // of quasi-Newton ones.
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number sigma, Ipopt::Index,
              const Ipopt::Number* y, bool, Ipopt::Index, Ipopt::Index* rows,
              Ipopt::Index* cols, Ipopt::Number* values) override {
    if (values == nullptr) {
      for (int i = 0, k = 0; i < n_; ++i)
        for (int j = 0; j <= i; ++j, ++k) {
          rows[k] = i;
          cols[k] = j;
        }
      return true;
    }
    std::vector<double> xp(x, x + n_), gp(n_), gm(n_);
    std::vector<double> columns(static_cast<std::size_t>(n_) * n_);
    for (int k = 0; k < n_; ++k) {
      const double h = 1e-6 * std::max(1.0, std::abs(x[k]));
      const double hi = x[k] + h <= upper_[k] ? h : 0.0;
      const double lo = x[k] - h >= lower_[k] ? h : 0.0;
      if (hi + lo == 0.0) continue;  // fixed variable: Ipopt removes it
      xp[k] = x[k] + hi;
      LagrangianGradient(xp, sigma, y, gp);
      xp[k] = x[k] - lo;
      LagrangianGradient(xp, sigma, y, gm);
      xp[k] = x[k];
      for (int i = 0; i < n_; ++i) columns[static_cast<std::size_t>(k) * n_ + i] = (gp[i] - gm[i]) / (hi + lo);
    }
    for (int i = 0, k = 0; i < n_; ++i)
      for (int j = 0; j <= i; ++j, ++k)
        values[k] = 0.5 * (columns[static_cast<std::size_t>(i) * n_ + j] +
                           columns[static_cast<std::size_t>(j) * n_ + i]);
    return std::all_of(values, values + n_ * (n_ + 1) / 2, [](double v) { return std::isfinite(v); });
  }
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    x_.assign(x, x + n_);
    objective_ = obj;
  }

  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  std::vector<double> x_;
  double objective_ = 0.0;

 private:
  // g = sigma grad f + J' y at x.
  void LagrangianGradient(const std::vector<double>& x, double sigma, const double* y,
                          std::vector<double>& g) {
    nlp_.Objective(x, grad_);
    nlp_.Constraints(x, c_, jac_);
    for (int j = 0; j < n_; ++j) g[j] = sigma * grad_[j];
    for (int i = 0; i < m_; ++i)
      for (int j = 0; j < n_; ++j) g[j] += y[i] * jac_[static_cast<std::size_t>(i) * n_ + j];
  }

  Nlp& nlp_;
  std::vector<double> x0_;
  int n_ = 0, m_ = 0, meq_ = 0;
  std::vector<double> grad_, c_, jac_, lower_, upper_;
};

/// One application per thread for every solve (word search, multi-start,
/// the planner's partial plans): options registered and the journal set up
/// once; each OptimizeTNLP builds the algorithm from the options.
Ipopt::SmartPtr<Ipopt::IpoptApplication> ThreadApplication() {
  thread_local Ipopt::SmartPtr<Ipopt::IpoptApplication> app = [] {
    Ipopt::SmartPtr<Ipopt::IpoptApplication> a = IpoptApplicationFactory();
    Ipopt::OptionsList& o = *a->Options();
    o.SetIntegerValue("print_level", 0);
    o.SetStringValue("sb", "yes");
    o.SetNumericValue("acceptable_tol", 1e-7);
    o.SetNumericValue("bound_relax_factor", 0.0);
    // The dense solver ignores MA27's pivot tolerance: no point raising it.
    o.SetNumericValue("ma27_pivtol", 1e-8);
    o.SetNumericValue("ma27_pivtolmax", 1e-8);
    o.SetStringValue("linear_system_scaling", "none");  // MC19 is HSL's: absent here
    if (a->Initialize() != Ipopt::Solve_Succeeded) a = nullptr;
    return a;
  }();
  return app;
}

class IpoptBackend final : public Backend {
 public:
  std::string name() const override { return "ipopt"; }
  bool is_available() const override { return true; }
  bool uses_derivatives() const override { return true; }
  bool has_conservative_mode() const override { return true; }

  NlpSolution Solve(Nlp& nlp, std::span<const double> x0, const NlpOptions& options) override {
    NlpSolution out;
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = ThreadApplication();
    if (Ipopt::IsNull(app)) {
      out.message = "Ipopt failed to initialise";
      return out;
    }
    // Exact Hessian (central differences of exact gradients, IpoptAdapter::eval_h)
    // with the monotone barrier from mu = 1: the fewest iterations on the
    // bench words of 1 to 6 atoms, every one locally optimal. Conservative:
    // the limited-memory quasi-Newton Hessian and the adaptive barrier, slower
    // but surer where a constraint gradient vanishes (docs/PERFORMANCE.md).
    // Integrated flows (NlpOptions::cheap_gradients false): each gradient is
    // a run of the integrator in dual numbers, and the exact Hessian's 2n of
    // them per iteration cost more than the iterations they save
    // (trailer_align: 7 s with limited memory, 50 s exact).
    Ipopt::OptionsList& o = *app->Options();
    const bool quasi = options.conservative || !options.cheap_gradients;
    o.SetStringValue("hessian_approximation", quasi ? "limited-memory" : "exact");
    o.SetStringValue("mu_strategy", quasi ? "adaptive" : "monotone");
    // From a start near the answer (the plan as written, the free answer for
    // a disk assignment): a small barrier, and the start kept near its bounds.
    const bool warm = options.warm_start && !options.conservative;
    o.SetNumericValue("mu_init", warm ? 1e-3 : quasi ? 0.1 : 1.0);
    o.SetNumericValue("bound_push", warm ? 1e-3 : 1e-2);
    o.SetNumericValue("bound_frac", warm ? 1e-3 : 1e-2);
    app->Options()->SetIntegerValue("max_iter", options.max_iterations);
    app->Options()->SetNumericValue("tol", options.tolerance);
    app->Options()->SetNumericValue("constr_viol_tol", options.constraint_tolerance);
    app->Options()->SetNumericValue("max_cpu_time", options.max_seconds > 0 ? options.max_seconds : 1e6);
    // KKT dimension: variables, constraints and the inequalities' slacks.
    const int kkt = nlp.num_variables() + nlp.num_equalities() + 2 * nlp.num_inequalities();
    const bool dense = InstallDenseLinearSolver() && kkt <= kDenseKktMaxDimension;
    app->Options()->SetStringValue("linear_solver", dense ? "ma27" : "mumps");
    Ipopt::SmartPtr<IpoptAdapter> tnlp = new IpoptAdapter(nlp, x0);
    const Ipopt::ApplicationReturnStatus rc = app->OptimizeTNLP(tnlp);
    if (Ipopt::IsValid(app->Statistics())) out.iterations = app->Statistics()->IterationCount();
    out.x = tnlp->x_.empty() ? std::vector<double>(x0.begin(), x0.end()) : tnlp->x_;
    out.objective = tnlp->objective_;
    switch (rc) {
      case Ipopt::Solve_Succeeded:
      case Ipopt::Solved_To_Acceptable_Level:
        out.status = NlpStatus::kConverged;
        break;
      case Ipopt::Infeasible_Problem_Detected:
        out.status = NlpStatus::kInfeasible;
        break;
      case Ipopt::Maximum_Iterations_Exceeded:
        out.status = NlpStatus::kMaxIterations;
        break;
      case Ipopt::Maximum_CpuTime_Exceeded:
        out.status = NlpStatus::kTimeLimit;
        break;
      default:
        out.status = NlpStatus::kFailed;
        break;
    }
    out.message = "Ipopt return code " + std::to_string(static_cast<int>(rc));
    return out;
  }
};

// ---------------------------------------------------------------- NLopt
struct NloptContext {
  Nlp* nlp = nullptr;
  int n = 0, meq = 0, mineq = 0;
  int evaluations = 0;
  std::vector<double> c, jac;
};

double NloptObjective(unsigned n, const double* x, double* grad, void* data) {
  auto* ctx = static_cast<NloptContext*>(data);
  ++ctx->evaluations;
  return ctx->nlp->Objective({x, n}, grad ? std::span<double>(grad, n) : std::span<double>());
}

void Fill(NloptContext* ctx, const double* x, bool jac) {
  const int m = ctx->meq + ctx->mineq;
  ctx->c.resize(m);
  ctx->jac.resize(static_cast<std::size_t>(m) * ctx->n);
  ctx->nlp->Constraints({x, static_cast<std::size_t>(ctx->n)}, ctx->c,
                        jac ? std::span<double>(ctx->jac) : std::span<double>());
}

// NLopt wants equalities g = 0 and inequalities fc <= 0: fc = -h.
void NloptEqualities(unsigned m, double* result, unsigned n, const double* x, double* grad,
                     void* data) {
  auto* ctx = static_cast<NloptContext*>(data);
  Fill(ctx, x, grad != nullptr);
  for (unsigned i = 0; i < m; ++i) {
    result[i] = ctx->c[i];
    if (grad)
      for (unsigned j = 0; j < n; ++j) grad[i * n + j] = ctx->jac[i * n + j];
  }
}

void NloptInequalities(unsigned m, double* result, unsigned n, const double* x, double* grad,
                       void* data) {
  auto* ctx = static_cast<NloptContext*>(data);
  Fill(ctx, x, grad != nullptr);
  for (unsigned i = 0; i < m; ++i) {
    const unsigned r = ctx->meq + i;
    result[i] = -ctx->c[r];
    if (grad)
      for (unsigned j = 0; j < n; ++j) grad[i * n + j] = -ctx->jac[r * n + j];
  }
}

class NloptBackend final : public Backend {
 public:
  explicit NloptBackend(bool cobyla) : cobyla_(cobyla) {}
  std::string name() const override { return cobyla_ ? "nlopt-cobyla" : "nlopt"; }
  bool is_available() const override { return true; }
  bool uses_derivatives() const override { return !cobyla_; }

  NlpSolution Solve(Nlp& nlp, std::span<const double> x0, const NlpOptions& options) override {
    NloptContext ctx;
    ctx.nlp = &nlp;
    ctx.n = nlp.num_variables();
    ctx.meq = nlp.num_equalities();
    ctx.mineq = nlp.num_inequalities();
    nlopt::opt opt(cobyla_ ? nlopt::LN_COBYLA : nlopt::LD_SLSQP, ctx.n);
    std::vector<double> lo(ctx.n), hi(ctx.n);
    nlp.Bounds(lo, hi);
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_min_objective(&NloptObjective, &ctx);
    const double ctol = options.constraint_tolerance;
    if (ctx.meq > 0)
      opt.add_equality_mconstraint(&NloptEqualities, &ctx, std::vector<double>(ctx.meq, ctol));
    if (ctx.mineq > 0)
      opt.add_inequality_mconstraint(&NloptInequalities, &ctx,
                                     std::vector<double>(ctx.mineq, ctol));
    opt.set_xtol_rel(cobyla_ ? 1e-12 : options.tolerance);
    if (options.max_seconds > 0) opt.set_maxtime(options.max_seconds);
    opt.set_ftol_rel(cobyla_ ? 1e-14 : 0.0);
    // SLSQP counts an iteration per objective evaluation here; COBYLA needs many more.
    opt.set_maxeval(cobyla_ ? options.max_iterations * 200 : options.max_iterations * 4);
    if (cobyla_) {
      std::vector<double> step(ctx.n);
      for (int i = 0; i < ctx.n; ++i) {
        const double w = std::isfinite(hi[i] - lo[i]) ? hi[i] - lo[i] : 2.0;
        step[i] = std::max(1e-3, 0.1 * w);
      }
      opt.set_initial_step(step);
    }
    NlpSolution out;
    std::vector<double> x(x0.begin(), x0.end());
    for (int i = 0; i < ctx.n; ++i) x[i] = std::clamp(x[i], lo[i], hi[i]);
    double f = 0.0;
    nlopt::result rc = nlopt::FAILURE;
    try {
      rc = opt.optimize(x, f);
    } catch (const nlopt::roundoff_limited&) {
      rc = nlopt::ROUNDOFF_LIMITED;
      f = opt.last_optimum_value();
    } catch (const nlopt::forced_stop&) {
      rc = nlopt::FORCED_STOP;
    } catch (const std::invalid_argument& e) {
      out.message = std::string("NLopt: ") + e.what();
      rc = nlopt::INVALID_ARGS;
    } catch (const std::runtime_error& e) {
      out.message = std::string("NLopt: ") + e.what();
      rc = nlopt::FAILURE;
    }
    out.x = x;
    out.objective = f;
    out.iterations = ctx.evaluations;
    const double viol = MaxViolation(nlp, x);
    const bool feasible = viol <= std::max(1e3 * ctol, 1e-8);
    if (rc == nlopt::MAXEVAL_REACHED)
      out.status = NlpStatus::kMaxIterations;
    else if (rc == nlopt::MAXTIME_REACHED)
      out.status = NlpStatus::kTimeLimit;
    else if (rc > 0 || rc == nlopt::ROUNDOFF_LIMITED)
      out.status = feasible ? NlpStatus::kConverged : NlpStatus::kInfeasible;
    else
      out.status = feasible && rc != nlopt::INVALID_ARGS ? NlpStatus::kConverged
                                                         : NlpStatus::kFailed;
    if (out.message.empty()) out.message = "NLopt result " + std::to_string(static_cast<int>(rc));
    return out;
  }

 private:
  bool cobyla_;
};

// ---------------------------------------------------------------- conformance
/// A small NLP from lambdas, for the conformance check.
class TestNlp final : public Nlp {
 public:
  int n = 2, meq = 0, mineq = 0;
  std::vector<double> lo{-10, -10}, hi{10, 10};
  std::function<double(std::span<const double>, std::span<double>)> f;
  std::function<void(std::span<const double>, std::span<double>, std::span<double>)> c;
  int num_variables() const override { return n; }
  int num_equalities() const override { return meq; }
  int num_inequalities() const override { return mineq; }
  void Bounds(std::span<double> l, std::span<double> u) const override {
    std::copy(lo.begin(), lo.end(), l.begin());
    std::copy(hi.begin(), hi.end(), u.begin());
  }
  double Objective(std::span<const double> x, std::span<double> g) override { return f(x, g); }
  void Constraints(std::span<const double> x, std::span<double> cv, std::span<double> j) override {
    if (c) c(x, cv, j);
  }
};

}  // namespace

std::vector<std::string> BackendNames() { return {"ipopt", "nlopt", "nlopt-cobyla"}; }

std::unique_ptr<Backend> MakeBackend(const std::string& name) {
  if (name == "ipopt") return std::make_unique<IpoptBackend>();
  if (name == "nlopt" || name == "nlopt-slsqp") return std::make_unique<NloptBackend>(false);
  if (name == "nlopt-cobyla") return std::make_unique<NloptBackend>(true);
  throw InputError(SourceLocation{"", 0, 0, "backend"},
                   "unknown optimiser backend '" + name + "' (known: ipopt, nlopt, nlopt-cobyla)");
}

std::vector<std::string> CheckBackendConformance(Backend& backend) {
  std::vector<std::string> failures;
  auto fail = [&](const std::string& s) { failures.push_back(backend.name() + ": " + s); };
  if (!backend.is_available()) {
    fail("not available");
    return failures;
  }
  const double tol = backend.uses_derivatives() ? 1e-6 : 1e-4;
  NlpOptions options;
  options.max_iterations = 200;
  // (1) min (x-1)^2 + (y+2)^2 with y >= -1 as a bound: (1, -1).
  {
    TestNlp p;
    p.lo = {-10, -1};
    p.f = [](std::span<const double> x, std::span<double> g) {
      if (!g.empty()) {
        g[0] = 2 * (x[0] - 1);
        g[1] = 2 * (x[1] + 2);
      }
      return (x[0] - 1) * (x[0] - 1) + (x[1] + 2) * (x[1] + 2);
    };
    const double x0[] = {3, 3};
    NlpSolution s = backend.Solve(p, x0, options);
    if (s.status != NlpStatus::kConverged || std::abs(s.x[0] - 1) > tol ||
        std::abs(s.x[1] + 1) > tol)
      fail("bound-constrained quadratic not solved");
  }
  // (2) min x + y s.t. x^2 + y^2 = 2 (equality), and x >= -0.5 (inequality): (-0.5, -sqrt(1.75)).
  {
    TestNlp p;
    p.meq = 1;
    p.mineq = 1;
    p.f = [](std::span<const double> x, std::span<double> g) {
      if (!g.empty()) g[0] = g[1] = 1.0;
      return x[0] + x[1];
    };
    p.c = [](std::span<const double> x, std::span<double> c, std::span<double> j) {
      c[0] = x[0] * x[0] + x[1] * x[1] - 2;
      c[1] = x[0] + 0.5;
      if (!j.empty()) {
        j[0] = 2 * x[0];
        j[1] = 2 * x[1];
        j[2] = 1;
        j[3] = 0;
      }
    };
    const double x0[] = {0.5, -0.5};
    NlpSolution s = backend.Solve(p, x0, options);
    if (s.status != NlpStatus::kConverged || std::abs(s.x[0] + 0.5) > tol ||
        std::abs(s.x[1] + std::sqrt(1.75)) > tol)
      fail("equality + inequality problem not solved");
  }
  // (3) x^2 + y^2 = 1 with x, y in [2, 3]: infeasible, must not report converged.
  {
    TestNlp p;
    p.meq = 1;
    p.lo = {2, 2};
    p.hi = {3, 3};
    p.f = [](std::span<const double>, std::span<double> g) {
      if (!g.empty()) g[0] = g[1] = 0.0;
      return 0.0;
    };
    p.c = [](std::span<const double> x, std::span<double> c, std::span<double> j) {
      c[0] = x[0] * x[0] + x[1] * x[1] - 1;
      if (!j.empty()) {
        j[0] = 2 * x[0];
        j[1] = 2 * x[1];
      }
    };
    const double x0[] = {2.5, 2.5};
    NlpSolution s = backend.Solve(p, x0, options);
    if (s.status == NlpStatus::kConverged) fail("infeasible problem reported converged");
  }
  return failures;
}

}  // namespace mdle::optimise
