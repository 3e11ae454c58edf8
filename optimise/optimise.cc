#include "optimise/optimise.h"

#include "automata/integrator.h"

#include "geometry/disks.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <fstream>
#include <functional>
#include <sstream>
#include <span>
#include <type_traits>

#include <Eigen/Dense>

#include "automata/executor.h"
#include "automata/plan_io.h"
#include "optimise/backend.h"
#include "optimise/dual.h"

namespace mdle::optimise {

const char* to_string(Status s) {
  switch (s) {
    case Status::kOptimal: return "optimal";
    case Status::kLocallyOptimal: return "locally-optimal";
    case Status::kInfeasible: return "infeasible";
    case Status::kIterationLimit: return "iteration-limit";
    case Status::kTimeLimit: return "time-limit";
    case Status::kUncertified: return "uncertified";
    case Status::kBackendUnavailable: return "backend-unavailable";
  }
  return "?";
}

namespace {

using automata::Atom;
using automata::Model;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = std::numbers::pi;

double Wrap(double a) {  // to (-pi, pi]
  a = std::remainder(a, 2 * kPi);
  return a <= -kPi ? a + 2 * kPi : a;
}

std::string Num(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

/// How an atom's flow is computed.
enum class FlowKind {
  kUnicycleArc,  ///< unicycle, constant (v, omega): the arc formula
  kCarArc,       ///< car, constant v and zero steer rate: an arc at fixed phi
  kCarSteer,     ///< car, zero speed: phi moves, the position stays
  kIntegrate,    ///< anything else: fixed-step RK4 over the expression AST
};

/// What the optimiser knows of one atom of the alphabet.
struct AtomInfo {
  const Atom* atom = nullptr;
  FlowKind kind = FlowKind::kIntegrate;
  bool constant = false;       ///< every u_j is a constant
  std::vector<double> u;       ///< the constants (when constant)
  double alpha_max = 1.0;      ///< |alpha| bound from u_max and the speed bound (constant u)
  double speed_max = kInf;     ///< the largest |alpha v| it can reach
  std::vector<int> bounded;    ///< controls needing sampled bound constraints (non-constant u)
};

// Every control the constant 0 (a coast under drift, or a wait): alpha
// changes nothing and is held at 1.
bool Inert(const AtomInfo& a) {
  return a.constant && std::all_of(a.u.begin(), a.u.end(), [](double u) { return u == 0.0; });
}

/// The fixed data of a problem, shared by every word and start.
class Setup {
 public:
  Setup(const ScalingProblem& p, const OptimiseOptions& o)
      : problem(p), options(o), model(*p.model), slots(*p.model) {
    n = model.num_states();
    m = model.num_controls();
    unicycle = dynamic_cast<const automata::Unicycle*>(&model) != nullptr;
    if (const auto* car = dynamic_cast<const automata::Car*>(&model)) {
      is_car = true;
      wheelbase = car->wheelbase();
    }
    speed = model.speed_control();
    bounds.assign(m, kInf);
    for (int j = 0; j < m && j < static_cast<int>(p.u_max.size()); ++j) bounds[j] = p.u_max[j];
    if (p.speed_bound && speed >= 0) bounds[speed] = std::min(bounds[speed], *p.speed_bound);
    std::vector<double> zeros(slots.size, 0.0);
    for (const Atom& a : p.alphabet.atoms()) {
      AtomInfo info;
      info.atom = &a;
      info.constant = true;
      for (const auto& e : a.u) info.constant = info.constant && e.IsConstant();
      if (info.constant) {
        for (const auto& e : a.u) info.u.push_back(e.Evaluate<double>(zeros));
        double amax = kInf;
        for (int j = 0; j < m; ++j)
          if (info.u[j] != 0.0 && std::isfinite(bounds[j]))
            amax = std::min(amax, bounds[j] / std::abs(info.u[j]));
        // No bound on any control it drives: the atom as written is the fastest.
        info.alpha_max = std::isfinite(amax) ? amax : 1.0;
        // Only the built-ins move their position at most |v|: a declared
        // model gives no reach bound.
        info.speed_max = !(unicycle || is_car) ? kInf
                         : speed >= 0          ? info.alpha_max * std::abs(info.u[speed])
                                               : 0.0;
        if (unicycle) info.kind = FlowKind::kUnicycleArc;
        else if (is_car && info.u[1] == 0.0) info.kind = FlowKind::kCarArc;
        else if (is_car && info.u[0] == 0.0) info.kind = FlowKind::kCarSteer;
      } else {
        info.alpha_max = 1.0;
        for (int j = 0; j < m; ++j)
          if (std::isfinite(bounds[j])) info.bounded.push_back(j);
        info.speed_max = (unicycle || is_car) && speed >= 0 && std::isfinite(bounds[speed]) ? bounds[speed] : kInf;
        // Without u_max, |alpha| <= 1 keeps the controls as written at most.
      }
      atoms.push_back(std::move(info));
    }
  }

  const ScalingProblem& problem;
  const OptimiseOptions& options;
  const Model& model;
  automata::PlanSlots slots;
  int n = 0, m = 0, speed = -1;
  bool unicycle = false, is_car = false;
  double wheelbase = 0.5;
  std::vector<double> bounds;  ///< per control: min(u_max, speed bound)
  std::vector<AtomInfo> atoms;
};

// ------------------------------------------------------------ trajectories

/// The expression variables at (t, x) with the sensors read in double.
template <typename T>
void FillValues(const Setup& s, const T& t, std::span<const T> x, bool reversing,
                std::vector<T>& values) {
  values.resize(s.slots.size);
  values[s.slots.t] = t;
  for (int k = 0; k < s.n; ++k) values[s.slots.state + k] = x[k];
  automata::SensorValues sv;
  if (s.problem.sensing) {
    std::vector<double> xd(s.n);
    for (int k = 0; k < s.n; ++k) {
      if constexpr (std::is_same_v<T, double>) xd[k] = x[k];
      else xd[k] = x[k].v;
    }
    sv = s.problem.sensing(xd, reversing);
  }
  values[s.slots.eye] = T(sv.eye);
  values[s.slots.body] = T(sv.body);
  values[s.slots.tail] = T(sv.tail);
  values[s.slots.ofd] = T(sv.ofd);
}

inline double Val(double v) { return v; }
inline double Val(const Dual& v) { return v.v; }

/// The scaled control alpha u(t, y) of an atom at (t, x).
template <typename T>
void Control(const Setup& s, const AtomInfo& a, const T& alpha, const T& t, std::span<const T> x,
             std::vector<T>& values, std::span<T> u) {
  if (a.constant) {
    for (int j = 0; j < s.m; ++j) u[j] = alpha * T(a.u[j]);
    return;
  }
  // Reversing follows the sign of the commanded speed; read it in double first.
  bool reversing = false;
  if (s.speed >= 0) {
    FillValues<T>(s, t, x, false, values);
    reversing = Val(alpha) * Val(a.atom->u[s.speed].Evaluate<T>(values)) < 0.0;
  }
  FillValues<T>(s, t, x, reversing, values);
  for (int j = 0; j < s.m; ++j) u[j] = alpha * a.atom->u[j].Evaluate<T>(values);
}

/// The state `dur` seconds into the atom from x0; for kIntegrate, `steps` RK4
/// steps of dur / steps (so the state is a smooth function of dur). Node
/// states (steps + 1 of them, x0 first) go to `nodes` when given.
template <typename T>
void Flow(const Setup& s, const AtomInfo& a, std::span<const T> x0, const T& alpha, const T& dur,
          int steps, std::span<T> out, std::vector<std::vector<T>>* nodes = nullptr) {
  const int n = s.n;
  switch (a.kind) {
    case FlowKind::kUnicycleArc:
      automata::ArcFlow<T>(x0[0], x0[1], x0[2], alpha * T(a.u[0]), alpha * T(a.u[1]), dur, out.data());
      for (int k = 3; k < n; ++k) out[k] = x0[k];
      return;
    case FlowKind::kCarArc: {
      using std::tan;
      const T v = alpha * T(a.u[0]);
      automata::ArcFlow<T>(x0[0], x0[1], x0[2], v, v * tan(x0[3]) / T(s.wheelbase), dur, out.data());
      out[3] = x0[3];
      return;
    }
    case FlowKind::kCarSteer:
      for (int k = 0; k < n; ++k) out[k] = x0[k];
      out[3] = x0[3] + alpha * T(a.u[1]) * dur;
      return;
    case FlowKind::kIntegrate: break;
  }
  std::vector<T> x(x0.begin(), x0.end()), next(n), work, u(s.m), values;
  const T h = dur / T(static_cast<double>(steps));
  if (nodes) nodes->assign(1, x);
  auto field = [&](const T& t, std::span<const T> xs, std::span<T> dx) {
    Control<T>(s, a, alpha, t, xs, values, u);
    automata::EvaluateVectorField<T>(s.model, xs, u, dx);
  };
  for (int step = 0; step < steps; ++step) {
    automata::Rk4Step<T>(field, h * T(static_cast<double>(step)), std::span<const T>(x), h,
                         std::span<T>(next), work);
    std::swap(x, next);
    if (nodes) nodes->push_back(x);
  }
  std::copy(x.begin(), x.end(), out.begin());
}

/// The interrupt's margin at time t into the atom, from x0 (double).
double MarginAt(const Setup& s, const AtomInfo& a, std::span<const double> x0, double alpha,
                double t, int steps, bool* holds = nullptr) {
  std::vector<double> x(s.n), values, u(s.m);
  Flow<double>(s, a, x0, alpha, t, steps, x);
  bool reversing = false;
  if (s.speed >= 0) {
    Control<double>(s, a, alpha, t, x, values, u);
    reversing = u[s.speed] < 0.0;
  }
  FillValues<double>(s, t, x, reversing, values);
  if (holds) *holds = a.atom->interrupt->Holds(values);
  return a.atom->interrupt->Margin<double>(values);
}

/// Whether the interrupt holds at the start of the atom (the skip rule).
bool HoldsAtStart(const Setup& s, const AtomInfo& a, std::span<const double> x0, double alpha) {
  if (!a.atom->interrupt) return false;
  bool holds = false;
  MarginAt(s, a, x0, alpha, 0.0, 1, &holds);
  return holds;
}

/// The first time in (0, horizon] the interrupt fires, or nullopt.
std::optional<double> InterruptTime(const Setup& s, const AtomInfo& a, std::span<const double> x0,
                                    double alpha, double horizon, int steps) {
  if (!a.atom->interrupt || horizon <= 0.0) return std::nullopt;
  const int samples = 64;
  double t_prev = 0.0;
  double m_prev = MarginAt(s, a, x0, alpha, 0.0, steps);
  for (int k = 1; k <= samples; ++k) {
    const double t = horizon * k / samples;
    bool holds = false;
    const double mk = MarginAt(s, a, x0, alpha, t, steps, &holds);
    if (holds || mk >= 0.0) {
      return automata::LocateCrossing(t_prev, t, m_prev, mk, 1e-13 * std::max(1.0, t),
                                      [&](double mid) { return MarginAt(s, a, x0, alpha, mid, steps); });
    }
    t_prev = t;
    m_prev = mk;
  }
  return std::nullopt;
}

/// Max over the arc of |p(s) - c|^2 as up to three smooth pieces h = r^2 - d^2
/// (start point, end point, the arc's farthest point from c when it lies on
/// the swept arc, else the nearer end): the arc lies in the disk iff all >= 0.
template <typename T>
void ArcInDiskConstraints(const T* p0, const T& th0, const T& v, const T& w, const T& dur,
                          const T* p1, const geometry::Disk& disk, std::vector<T>& h) {
  using std::sqrt;
  const T cx(disk.center.x()), cy(disk.center.y()), r(disk.radius);
  const T d0 = (p0[0] - cx) * (p0[0] - cx) + (p0[1] - cy) * (p0[1] - cy);
  const T d1 = (p1[0] - cx) * (p1[0] - cx) + (p1[1] - cy) * (p1[1] - cy);
  h.push_back(r * r - d0);
  h.push_back(r * r - d1);
  const double sweep = Val(w) * Val(dur);
  if (std::abs(sweep) < 1e-6 || Val(w) == 0.0) {  // a segment: the ends bound it
    h.push_back(r * r - d1);
    return;
  }
  using std::cos;
  using std::sin;
  const T R = v / w;  // signed turning radius
  const T ox = p0[0] - R * sin(th0), oy = p0[1] + R * cos(th0);
  const double ex = Val(ox) - Val(cx), ey = Val(oy) - Val(cy);
  // Angle of p - O along the arc starts at th0 -/+ pi/2 (R > 0 / R < 0) and sweeps w dur.
  const double psi0 = Val(th0) + (Val(R) > 0 ? -kPi / 2 : kPi / 2);
  const double psi_star = std::atan2(ey, ex);
  double delta = (psi_star - psi0) * (sweep > 0 ? 1.0 : -1.0);
  delta = std::fmod(delta, 2 * kPi);
  if (delta < 0) delta += 2 * kPi;
  const bool on_arc = std::abs(sweep) >= 2 * kPi || delta <= std::abs(sweep);
  if (on_arc && (ex != 0.0 || ey != 0.0)) {
    using std::abs;
    const T far = sqrt((ox - cx) * (ox - cx) + (oy - cy) * (oy - cy)) + abs(R);
    h.push_back(r * r - far * far);
  } else {
    h.push_back(delta - std::abs(sweep) < 2 * kPi - delta ? r * r - d1 : r * r - d0);
  }
}

// ------------------------------------------------------------ the NLP

/// The scaling NLP of one word (and one disk assignment), variables
/// [alpha_0, beta_0, alpha_1, beta_1, ...].
class ScalingNlp final : public Nlp {
 public:
  ScalingNlp(const Setup& s, std::vector<int> word, std::vector<int> assignment, int steps)
      : s_(s), word_(std::move(word)), assign_(std::move(assignment)), steps_(steps) {
    const int N = static_cast<int>(word_.size());
    num_vars_ = 2 * N;
    meq_ = 2 + (s.problem.target.theta ? 1 : 0);
    mineq_ = 0;
    for (int i = 0; i < N; ++i) mineq_ += AtomConstraintCount(i);
  }

  int num_variables() const override { return num_vars_; }
  int num_equalities() const override { return meq_; }
  int num_inequalities() const override { return mineq_; }
  void Bounds(std::span<double> lo, std::span<double> hi) const override {
    for (std::size_t i = 0; i < word_.size(); ++i) {
      const AtomInfo& a = s_.atoms[word_[i]];
      const double amax = a.alpha_max;
      // Every control the constant 0 (a coast under drift, or a wait): alpha
      // changes nothing, so it is fixed (a free variable with a zero column
      // stalls SLSQP at its first step).
      const bool inert = Inert(a);
      lo[2 * i] = inert ? 1.0 : -amax;
      hi[2 * i] = inert ? 1.0 : amax;
      lo[2 * i + 1] = 0.0;
      hi[2 * i + 1] = s_.problem.beta_max;
    }
  }
  double Objective(std::span<const double> x, std::span<double> grad) override {
    Evaluate(x);
    if (!grad.empty()) std::copy(grad_.begin(), grad_.end(), grad.begin());
    return f_;
  }
  void Constraints(std::span<const double> x, std::span<double> c,
                   std::span<double> jac) override {
    Evaluate(x);
    std::copy(c_.begin(), c_.end(), c.begin());
    if (!jac.empty()) std::copy(jac_.begin(), jac_.end(), jac.begin());
  }

  /// Per-atom outcome at the last evaluation.
  const std::vector<double>& durations() const { return durations_; }
  const std::vector<bool>& skipped() const { return skipped_; }
  const std::vector<double>& final_state() const { return final_; }
  const std::vector<int>& word() const { return word_; }

 private:
  int AtomConstraintCount(int i) const {
    const AtomInfo& a = s_.atoms[word_[i]];
    int count = 0;
    if (!assign_.empty()) {
      switch (a.kind) {
        case FlowKind::kUnicycleArc:
        case FlowKind::kCarArc: count += 3; break;
        case FlowKind::kCarSteer: count += 1; break;
        case FlowKind::kIntegrate: count += steps_ + 1; break;
      }
    }
    if (a.kind == FlowKind::kIntegrate) count += (steps_ + 1) * static_cast<int>(a.bounded.size());
    return count;
  }

  void Evaluate(std::span<const double> x) {
    if (have_ && std::equal(x.begin(), x.end(), last_.begin())) return;
    last_.assign(x.begin(), x.end());
    have_ = true;
    const int n = s_.n, N = static_cast<int>(word_.size()), P = num_vars_;
    const int nd = n + 2;
    MDLE_DEMAND(nd <= Dual::kMaxDirections);
    // sens[k*P + p] = d x_k / d param_p at the current atom's start.
    std::vector<double> state(s_.problem.start), sens(static_cast<std::size_t>(n) * P, 0.0);
    f_ = 0.0;
    grad_.assign(P, 0.0);
    c_.assign(meq_ + mineq_, 0.0);
    jac_.assign(static_cast<std::size_t>(meq_ + mineq_) * P, 0.0);
    durations_.assign(N, 0.0);
    skipped_.assign(N, false);
    int row = meq_;
    // The global derivative of a local dual (directions: x, alpha_i, beta_i).
    auto global = [&](const Dual& o, int i, double* out) {
      for (int p = 0; p < P; ++p) out[p] = 0.0;
      for (int k = 0; k < std::min(o.n, n); ++k) {
        if (o.d[k] == 0.0) continue;
        for (int p = 0; p < P; ++p) out[p] += o.d[k] * sens[k * P + p];
      }
      if (o.n > n) out[2 * i] += o.d[n];
      if (o.n > n + 1) out[2 * i + 1] += o.d[n + 1];
    };
    std::vector<Dual> x0(n), xe(n), h;
    std::vector<double> new_sens(sens.size());
    for (int i = 0; i < N; ++i) {
      const AtomInfo& a = s_.atoms[word_[i]];
      const double alpha_v = x[2 * i], beta_v = x[2 * i + 1];
      for (int k = 0; k < n; ++k) x0[k] = Dual::Variable(state[k], k, nd);
      const Dual alpha = Dual::Variable(alpha_v, n, nd);
      const Dual beta = Dual::Variable(beta_v, n + 1, nd);
      Dual dur = beta * Dual(a.atom->T);
      bool skip = HoldsAtStart(s_, a, state, alpha_v);
      if (skip) {
        dur = Dual(0.0);
      } else if (a.atom->interrupt) {
        if (auto that = InterruptTime(s_, a, state, alpha_v, dur.v, steps_)) {
          // T-hat by the implicit function theorem: m(x(T-hat; x0, alpha), T-hat) = 0.
          const double th = *that;
          std::vector<Dual> xt(n), values, u(s_.m);
          Flow<Dual>(s_, a, x0, alpha, Dual(th), steps_, xt);
          FillValues<Dual>(s_, Dual(th), xt, false, values);
          if (s_.speed >= 0) {
            Control<Dual>(s_, a, alpha, Dual(th), xt, values, u);
            FillValues<Dual>(s_, Dual(th), xt, u[s_.speed].v < 0.0, values);
          }
          const Dual mth = a.atom->interrupt->Margin<Dual>(values);
          const double eps = 1e-6 * std::max(1.0, th);
          const double mdot = (MarginAt(s_, a, state, alpha_v, th + eps, steps_) -
                               MarginAt(s_, a, state, alpha_v, std::max(0.0, th - eps), steps_)) /
                              (th + eps - std::max(0.0, th - eps));
          Dual thd(th);
          if (std::isfinite(mdot) && std::abs(mdot) > 1e-12) {
            thd.n = mth.n;
            for (int k = 0; k < mth.n; ++k) thd.d[k] = -mth.d[k] / mdot;
          }
          dur = thd;
        }
      }
      skipped_[i] = skip;
      durations_[i] = dur.v;
      std::vector<std::vector<Dual>> nodes;
      const bool want_nodes = a.kind == FlowKind::kIntegrate &&
                              (!assign_.empty() || !a.bounded.empty());
      Flow<Dual>(s_, a, x0, alpha, dur, steps_, xe, want_nodes ? &nodes : nullptr);
      // Objective: sum of durations (the lambda |sigma| term is constant here).
      f_ += dur.v;
      {
        std::vector<double> g(P);
        global(dur, i, g.data());
        for (int p = 0; p < P; ++p) grad_[p] += g[p];
      }
      // Path constraints of this atom.
      h.clear();
      if (!assign_.empty()) {
        const geometry::Disk& disk = s_.problem.disks[assign_[i]];
        switch (a.kind) {
          case FlowKind::kUnicycleArc:
          case FlowKind::kCarArc: {
            using std::tan;
            const Dual v = alpha * Dual(a.u[0]);
            const Dual w = a.kind == FlowKind::kUnicycleArc
                               ? alpha * Dual(a.u[1])
                               : v * tan(x0[3]) / Dual(s_.wheelbase);
            ArcInDiskConstraints<Dual>(x0.data(), x0[2], v, w, dur, xe.data(), disk, h);
            break;
          }
          case FlowKind::kCarSteer: {
            const Dual dx = x0[0] - Dual(disk.center.x()), dy = x0[1] - Dual(disk.center.y());
            h.push_back(Dual(disk.radius * disk.radius) - dx * dx - dy * dy);
            break;
          }
          case FlowKind::kIntegrate: {
            const double r = std::max(0.0, disk.radius - s_.options.disk_margin);
            for (const auto& p : nodes) {
              const Dual dx = p[0] - Dual(disk.center.x()), dy = p[1] - Dual(disk.center.y());
              h.push_back(Dual(r * r) - dx * dx - dy * dy);
            }
            break;
          }
        }
      }
      if (want_nodes && !a.bounded.empty()) {
        std::vector<Dual> values, u(s_.m);
        const Dual hstep = dur / Dual(static_cast<double>(steps_));
        for (std::size_t k = 0; k < nodes.size(); ++k) {
          Control<Dual>(s_, a, alpha, hstep * Dual(static_cast<double>(k)), nodes[k], values, u);
          for (int j : a.bounded) {
            const Dual q = u[j] / Dual(s_.bounds[j]);
            h.push_back(Dual(1.0) - q * q);
          }
        }
      }
      MDLE_DEMAND(static_cast<int>(h.size()) == AtomConstraintCount(i));
      for (const Dual& hv : h) {
        c_[row] = hv.v;
        global(hv, i, &jac_[static_cast<std::size_t>(row) * P]);
        ++row;
      }
      for (int k = 0; k < n; ++k) {
        state[k] = xe[k].v;
        global(xe[k], i, &new_sens[static_cast<std::size_t>(k) * P]);
      }
      sens.swap(new_sens);
    }
    final_ = state;
    // Target: x, y (and the heading, wrapped to (-pi, pi]: smooth away from the far side).
    const Target& t = s_.problem.target;
    c_[0] = state[0] - t.x;
    c_[1] = state[1] - t.y;
    std::copy(sens.begin(), sens.begin() + P, jac_.begin());
    std::copy(sens.begin() + P, sens.begin() + 2 * P, jac_.begin() + P);
    if (t.theta) {
      c_[2] = Wrap(state[2] - *t.theta);
      std::copy(sens.begin() + 2 * P, sens.begin() + 3 * P, jac_.begin() + 2 * P);
    }
    MDLE_DEMAND(row == meq_ + mineq_);
  }

  const Setup& s_;
  std::vector<int> word_, assign_;
  int steps_;
  int num_vars_ = 0, meq_ = 0, mineq_ = 0;
  bool have_ = false;
  std::vector<double> last_;
  double f_ = 0.0;
  std::vector<double> grad_, c_, jac_, durations_, final_;
  std::vector<bool> skipped_;
};

// ------------------------------------------------------------ checking

/// One candidate answer for a word, checked by the executor.
struct Candidate {
  bool answer = false;      ///< a scaling the executor ran to the target
  bool check_failed = false;  ///< the executor disagreed with the NLP's model
  std::vector<int> word;
  std::vector<double> alpha, beta;
  std::vector<double> x;  ///< the NLP's answer (interleaved alpha, beta)
  double performance = kInf, duration = 0.0, miss = kInf;
  int length = 0, iterations = 0;
  std::vector<double> final_state;
  automata::Behaviour behaviour;
  std::string message;
  double kkt = kInf, violation = 0.0;  ///< measured at x (KktAt)
  bool proven = false;                  ///< Pi = 0 at the start, or a matched closed form
  bool written = false;                 ///< the plan as written
  int agreed = 0;                       ///< starts whose answer has this Pi
  [[nodiscard]] bool feasible() const { return answer; }
};

automata::Program MakeProgram(const ScalingProblem& p, const automata::Behaviour& b) {
  automata::Program prog;
  prog.model = p.model;
  prog.start = p.start;
  prog.lambda = p.lambda;
  prog.u_max = p.u_max;
  prog.alphabet = p.alphabet;
  prog.plan.behaviours.push_back(b);
  return prog;
}

bool InUnion(double x, double y, const std::vector<geometry::Disk>& disks, double slack) {
  for (const auto& d : disks)
    if (std::hypot(x - d.center.x(), y - d.center.y()) <= d.radius + slack) return true;
  return disks.empty();
}

double HeadingMiss(const Target& t, double theta) {
  return t.theta ? std::abs(Wrap(theta - *t.theta)) : 0.0;
}

/// Runs the scaled word with the executor and fills what actually happened.
// `model_final` is the NLP model's end state, the answer when validation is off.
void CheckByExecutor(const Setup& s, Candidate& c, const std::vector<double>& durations,
                     const std::vector<double>& model_final) {
  const ScalingProblem& p = s.problem;
  c.behaviour = {};
  for (std::size_t i = 0; i < c.word.size(); ++i) {
    if (durations[i] < s.options.drop_duration || c.beta[i] <= 0.0) continue;
    automata::BehaviourItem item;
    item.atom.atom = c.word[i];
    item.atom.alpha = c.alpha[i];
    item.atom.beta = c.beta[i];
    c.behaviour.items.push_back(item);
  }
  if (c.behaviour.items.empty()) {
    c.final_state = p.start;
    c.duration = 0.0;
    c.length = 0;
  } else if (s.options.validate) {
    automata::ExecuteOptions eo;
    eo.sensing = p.sensing;
    double total = 0.0;
    for (double d : durations) total += d;
    if (!p.disks.empty()) eo.sample_dt = std::max(total / 2000.0, 1e-4);
    automata::ExecutionResult r;
    try {
      r = automata::Execute(MakeProgram(p, c.behaviour), eo);
    } catch (const InputError& e) {
      // A scaling the executor cannot run (its integrator gives up): not
      // an answer, and not the user's input either.
      c.check_failed = true;
      c.message = std::string("the executor cannot run this scaling: ") + e.what();
      c.final_state = p.start;
      c.miss = kInf;
      return;
    }
    c.final_state = r.final_state;
    c.duration = r.duration;
    c.length = r.length;
    if (!p.disks.empty()) {
      for (const auto& sample : r.trajectory)
        if (!InUnion(sample.x[0], sample.x[1], p.disks, 1e-7)) {
          c.check_failed = true;
          c.message = "the executed trajectory leaves the disk union at t = " + Num(sample.t);
          break;
        }
    }
  } else {
    c.final_state = model_final;
    double total = 0.0;
    int count = 0;
    for (double d : durations) {
      total += d;
      count += d >= s.options.drop_duration ? 1 : 0;
    }
    c.duration = total;
    c.length = count;
  }
  c.performance = c.duration + p.lambda * c.length;
  c.miss = std::hypot(c.final_state[0] - p.target.x, c.final_state[1] - p.target.y);
  const double hmiss = HeadingMiss(p.target, c.final_state[2]);
  if (!c.check_failed && (c.miss > p.target.tolerance || hmiss > p.target.tolerance)) {
    c.check_failed = true;
    c.message = "the executor ends " + Num(c.miss) + " from the target" +
                (p.target.theta ? " (heading off by " + Num(hmiss) + ")" : "");
  }
}

// ------------------------------------------------------------ KKT

/// The largest violation of g = 0, h >= 0 and the bounds at x.
double Violation(Nlp& nlp, std::span<const double> x) {
  const int n = nlp.num_variables(), meq = nlp.num_equalities();
  const int m = meq + nlp.num_inequalities();
  std::vector<double> c(m), lo(n), hi(n);
  nlp.Constraints(x, c, {});
  nlp.Bounds(lo, hi);
  double v = 0.0;
  for (int r = 0; r < m; ++r) v = std::max(v, r < meq ? std::abs(c[r]) : std::max(0.0, -c[r]));
  for (int i = 0; i < n; ++i) v = std::max({v, lo[i] - x[i], x[i] - hi[i]});
  return std::isfinite(v) ? v : kInf;
}

/// The stationarity residual of the NLP at x (first-order KKT conditions),
/// measured here: the multipliers of the equalities, the active
/// inequalities (h <= 1e-7) and the active bounds are fitted to grad f by
/// least squares; an inequality or bound multiplier of the wrong sign is
/// dropped from the active set and the fit repeated. Returns
/// |grad f - A' mu|_inf / max(1, |grad f|_inf).
double KktResidual(Nlp& nlp, std::span<const double> x) {
  const int n = nlp.num_variables(), meq = nlp.num_equalities();
  const int m = meq + nlp.num_inequalities();
  std::vector<double> grad(n), c(m), jac(static_cast<std::size_t>(m) * n), lo(n), hi(n);
  nlp.Objective(x, grad);
  nlp.Constraints(x, c, jac);
  nlp.Bounds(lo, hi);
  for (double v : grad)
    if (!std::isfinite(v)) return kInf;
  for (double v : jac)
    if (!std::isfinite(v)) return kInf;
  // Rows of A: a constraint gradient, with the sign that makes its
  // multiplier >= 0 for inequalities and bounds (grad f = sum mu_r a_r).
  struct Row {
    std::vector<double> a;
    bool signed_ = false;
  };
  std::vector<Row> rows;
  for (int r = 0; r < m; ++r) {
    if (r >= meq && c[r] > 1e-7) continue;
    Row row;
    row.a.assign(jac.begin() + static_cast<long>(r) * n, jac.begin() + static_cast<long>(r + 1) * n);
    row.signed_ = r >= meq;
    rows.push_back(std::move(row));
  }
  for (int i = 0; i < n; ++i) {
    const double span = std::max(1.0, std::abs(x[i]));
    if (std::isfinite(lo[i]) && x[i] - lo[i] <= 1e-9 * span) {  // x_i >= lo_i active
      Row row;
      row.a.assign(n, 0.0);
      row.a[i] = 1.0;
      row.signed_ = true;
      rows.push_back(std::move(row));
    }
    if (std::isfinite(hi[i]) && hi[i] - x[i] <= 1e-9 * span) {  // -x_i >= -hi_i active
      Row row;
      row.a.assign(n, 0.0);
      row.a[i] = -1.0;
      row.signed_ = true;
      rows.push_back(std::move(row));
    }
  }
  double gnorm = 0.0;
  for (double v : grad) gnorm = std::max(gnorm, std::abs(v));
  const Eigen::Map<const Eigen::VectorXd> g(grad.data(), n);
  Eigen::VectorXd resid = g;
  for (int round = 0; round <= static_cast<int>(rows.size()); ++round) {
    const int k = static_cast<int>(rows.size());
    if (k == 0) {
      resid = g;
      break;
    }
    Eigen::MatrixXd A(n, k);
    for (int j = 0; j < k; ++j)
      for (int i = 0; i < n; ++i) A(i, j) = rows[j].a[i];
    const Eigen::VectorXd mu = A.completeOrthogonalDecomposition().solve(g);
    resid = g - A * mu;
    int worst = -1;
    double most = -1e-9 * std::max(1.0, gnorm);
    for (int j = 0; j < k; ++j)
      if (rows[j].signed_ && mu[j] < most) {
        most = mu[j];
        worst = j;
      }
    if (worst < 0) break;
    rows.erase(rows.begin() + worst);
  }
  return resid.lpNorm<Eigen::Infinity>() / std::max(1.0, gnorm);
}

/// min |g(x)|^2 over the inequalities and bounds of `inner`: for more
/// equality constraints than variables (a pose target reached by fewer
/// atoms than it needs), the least-squares sense of the equalities.
class LeastSquaresNlp final : public Nlp {
 public:
  explicit LeastSquaresNlp(Nlp& inner) : inner_(inner) {}
  int num_variables() const override { return inner_.num_variables(); }
  int num_equalities() const override { return 0; }
  int num_inequalities() const override { return inner_.num_inequalities(); }
  void Bounds(std::span<double> lo, std::span<double> hi) const override { inner_.Bounds(lo, hi); }
  double Objective(std::span<const double> x, std::span<double> grad) override {
    Fill(x);
    const int n = num_variables(), meq = inner_.num_equalities();
    double f = 0.0;
    if (!grad.empty()) std::fill(grad.begin(), grad.end(), 0.0);
    for (int r = 0; r < meq; ++r) {
      f += c_[r] * c_[r];
      if (!grad.empty())
        for (int i = 0; i < n; ++i) grad[i] += 2 * c_[r] * jac_[static_cast<std::size_t>(r) * n + i];
    }
    return f;
  }
  void Constraints(std::span<const double> x, std::span<double> c, std::span<double> jac) override {
    Fill(x);
    const int n = num_variables(), meq = inner_.num_equalities();
    std::copy(c_.begin() + meq, c_.end(), c.begin());
    if (!jac.empty())
      std::copy(jac_.begin() + static_cast<long>(meq) * n, jac_.end(), jac.begin());
  }

 private:
  void Fill(std::span<const double> x) {
    const int n = num_variables(), m = inner_.num_equalities() + inner_.num_inequalities();
    c_.resize(m);
    jac_.resize(static_cast<std::size_t>(m) * n);
    inner_.Constraints(x, c_, jac_);
  }
  Nlp& inner_;
  std::vector<double> c_, jac_;
};

/// `inner` with only some of its equality rows (all its inequalities).
class SubsetNlp final : public Nlp {
 public:
  SubsetNlp(Nlp& inner, std::vector<int> rows) : inner_(inner), rows_(std::move(rows)) {}
  int num_variables() const override { return inner_.num_variables(); }
  int num_equalities() const override { return static_cast<int>(rows_.size()); }
  int num_inequalities() const override { return inner_.num_inequalities(); }
  void Bounds(std::span<double> lo, std::span<double> hi) const override { inner_.Bounds(lo, hi); }
  double Objective(std::span<const double> x, std::span<double> grad) override {
    return inner_.Objective(x, grad);
  }
  void Constraints(std::span<const double> x, std::span<double> c, std::span<double> jac) override {
    const int n = num_variables(), meq = inner_.num_equalities();
    const int m = meq + inner_.num_inequalities();
    c_.resize(m);
    jac_.resize(static_cast<std::size_t>(m) * n);
    inner_.Constraints(x, c_, jac_);
    std::vector<int> keep = rows_;
    for (int r = meq; r < m; ++r) keep.push_back(r);
    for (std::size_t k = 0; k < keep.size(); ++k) {
      c[k] = c_[keep[k]];
      if (!jac.empty())
        std::copy(jac_.begin() + static_cast<long>(keep[k]) * n,
                  jac_.begin() + static_cast<long>(keep[k] + 1) * n, jac.begin() + static_cast<long>(k) * n);
    }
  }

 private:
  Nlp& inner_;
  std::vector<int> rows_;
  std::vector<double> c_, jac_;
};

/// Equality rows of `nlp` at x with linearly independent gradients (greedy
/// Gram-Schmidt, relative tolerance 1e-8), at most the number of variables.
std::vector<int> IndependentEqualities(Nlp& nlp, std::span<const double> x) {
  const int n = nlp.num_variables(), meq = nlp.num_equalities();
  const int m = meq + nlp.num_inequalities();
  std::vector<double> c(m), jac(static_cast<std::size_t>(m) * n);
  nlp.Constraints(x, c, jac);
  std::vector<Eigen::VectorXd> basis;
  std::vector<int> rows;
  for (int r = 0; r < meq && static_cast<int>(rows.size()) < n; ++r) {
    Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(&jac[static_cast<std::size_t>(r) * n], n);
    const double norm0 = v.norm();
    for (const auto& b : basis) v -= b.dot(v) * b;
    if (norm0 > 0 && v.norm() > 1e-8 * norm0) {
      basis.push_back(v / v.norm());
      rows.push_back(r);
    }
  }
  return rows;
}

// ------------------------------------------------------------ solving

/// How many of the answers end at Pi (1e-6 relative).
int Agreeing(const std::vector<double>& answers, double pi) {
  int n = 0;
  for (double a : answers) n += std::abs(a - pi) <= 1e-6 * std::max(1.0, pi) ? 1 : 0;
  return n;
}
constexpr int kStartsToSettle = 3;
constexpr int kSearchIterations = 80;

struct Solver {
  const Setup& s;
  Backend& backend;
  int iterations = 0;

  /// Whether the plan as written scales this word.
  bool HasWritten(const std::vector<int>& word) const {
    const ScalingProblem& p = s.problem;
    return !p.written_alpha.empty() && p.written_alpha.size() == word.size() &&
           p.written_beta.size() == word.size() && word == p.word;
  }

  /// The deterministic initial guesses for a word.
  std::vector<std::vector<double>> Guesses(const std::vector<int>& word) const {
    const int N = static_cast<int>(word.size());
    std::vector<std::vector<double>> out;
    for (const auto& g : s.options.initial_guesses) {
      if (static_cast<int>(g.size()) != 2 * N) continue;
      std::vector<double> x(2 * N);
      for (int i = 0; i < N; ++i) {
        x[2 * i] = g[i];
        x[2 * i + 1] = g[N + i];
      }
      out.push_back(x);
    }
    const ScalingProblem& p = s.problem;
    double vmax = 0.0;
    for (int w : word) vmax = std::max(vmax, s.atoms[w].speed_max);
    const double dist = std::hypot(p.target.x - p.start[0], p.target.y - p.start[1]);
    const double total = std::max(0.5, std::isfinite(vmax) && vmax > 0 ? dist / vmax : dist);
    std::mt19937 rng(20250101u + 7u * N);
    std::uniform_real_distribution<double> unit(-1.0, 1.0), scale(0.5, 1.5);
    // The plan as written first, when it scales this word.
    const ScalingProblem& wp = s.problem;
    if (HasWritten(word)) {
      std::vector<double> x(2 * N);
      for (int i = 0; i < N; ++i) {
        const double amax = s.atoms[word[i]].alpha_max;
        x[2 * i] = Inert(s.atoms[word[i]]) ? 1.0 : std::clamp(wp.written_alpha[i], -amax, amax);
        x[2 * i + 1] = std::clamp(wp.written_beta[i], 0.0, wp.beta_max);
      }
      out.insert(out.begin(), x);
    }
    const int generated = std::max(out.empty() ? 1 : 0, s.options.starts - static_cast<int>(out.size()));
    for (int k = 0; k < generated; ++k) {
      std::vector<double> x(2 * N);
      std::vector<int> seen(s.atoms.size(), 0);
      for (int i = 0; i < N; ++i) {
        const AtomInfo& a = s.atoms[word[i]];
        // 0: all forward; 1 and 2: repeats of an atom alternate in sign; then seeded.
        const double alternate = seen[word[i]]++ % 2 == 0 ? 1.0 : -1.0;
        double sign = k == 0 ? 1.0 : (k == 1 ? alternate : (k == 2 ? -alternate : unit(rng)));
        if (k >= 3 && std::abs(sign) < 0.2) sign = sign < 0 ? -0.2 : 0.2;
        x[2 * i] = Inert(a) ? 1.0 : 0.7 * a.alpha_max * sign;
        const double dur = total / N * (k == 0 ? 1.0 : scale(rng));
        x[2 * i + 1] = std::min(0.5 * p.beta_max, dur / a.atom->T);
      }
      out.push_back(x);
    }
    return out;
  }

  /// Best checked answer for one word and one disk assignment.
  Candidate SolveAssigned(const std::vector<int>& word, const std::vector<int>& assignment,
                          const std::vector<double>& warm = {}) {
    Candidate best;
    best.word = word;
    best.message = "none of the starts found a scaling that reaches the target";
    double closest = kInf;
    NlpOptions no;
    no.max_iterations = s.options.max_iterations;
    for (int w : word) no.cheap_gradients = no.cheap_gradients && s.atoms[w].kind != FlowKind::kIntegrate;
    std::vector<std::vector<double>> guesses = Guesses(word);
    // The first starts near an answer: the plan as written, the free answer.
    std::size_t warm_starts = HasWritten(word) ? 1 : 0;
    if (!warm.empty()) {
      guesses.insert(guesses.begin(), warm);
      ++warm_starts;
    }
    // Each disk assignment, and each word of a search, is one of many: fewer
    // iterations each (a start that needs more is rarely the one that wins).
    if (!assignment.empty()) no.max_iterations = std::min(no.max_iterations, 150);
    if (s.options.search_words > 0) no.max_iterations = std::min(no.max_iterations, kSearchIterations);
    std::vector<double> answers;  // Pi of every start's answer
    for (std::size_t g = 0; g < guesses.size(); ++g) {
      const std::vector<double>& guess = guesses[g];
      if (OutOfTime()) break;
      ++starts;
      no.warm_start = g < warm_starts;
      int steps = s.options.rk4_steps;
      std::vector<double> x0 = guess;
      for (int polish = 0; polish < 3; ++polish) {
        no.max_seconds = SecondsLeft();
        ScalingNlp nlp(s, word, assignment, steps);
        NlpSolution sol = SolveNlp(nlp, x0, no);
        iterations += sol.iterations;
        if (sol.status == NlpStatus::kMaxIterations) limit_hit = true;
        if (sol.status == NlpStatus::kTimeLimit) time_hit = true;
        if (sol.x.size() != x0.size()) break;
        // Re-evaluate at the answer for the per-atom durations.
        const double viol = Violation(nlp, sol.x);
        closest = std::min(closest, std::hypot(nlp.final_state()[0] - s.problem.target.x,
                                               nlp.final_state()[1] - s.problem.target.y));
        const bool model_feasible = viol <= std::min(1e-7, 0.1 * s.problem.target.tolerance);
        if (!model_feasible) break;
        Candidate cand = Checked(nlp, sol.x, sol.iterations);
        if (!cand.check_failed && cand.kkt > s.options.kkt_tolerance &&
            backend.has_conservative_mode() && !no.conservative) {
          // Not a KKT point: once more from the same start, the backend's surer way.
          NlpOptions careful = no;
          careful.conservative = true;
          careful.max_seconds = SecondsLeft();
          ScalingNlp again_nlp(s, word, assignment, steps);
          NlpSolution again = SolveNlp(again_nlp, x0, careful);
          iterations += again.iterations;
          if (again.x.size() == x0.size() &&
              Violation(again_nlp, again.x) <= std::min(1e-7, 0.1 * s.problem.target.tolerance)) {
            Candidate second = Checked(again_nlp, again.x, again.iterations);
            if (second.answer && (second.kkt <= s.options.kkt_tolerance ||
                                  second.performance < cand.performance - 1e-12))
              cand = second;
          }
        }
        if (cand.check_failed) {
          // The RK4 model and the executor disagree: refine the steps and polish.
          best.check_failed = true;
          if (!best.feasible()) best.x = sol.x;
          best.message = cand.message;
          bool integrates = false;
          for (int w : word) integrates = integrates || s.atoms[w].kind == FlowKind::kIntegrate;
          if (!integrates) break;
          steps *= 4;
          x0 = sol.x;
          continue;
        }
        answers.push_back(cand.performance);
        if (!best.feasible() || cand.performance < best.performance - 1e-12) best = cand;
        break;
      }
      Tick();
      // In a word search, three starts ending at the best Pi settle the word.
      if (s.options.search_words > 0 && best.feasible() &&
          Agreeing(answers, best.performance) >= kStartsToSettle)
        break;
    }
    if (best.feasible()) {
      best.agreed = Agreeing(answers, best.performance);
    } else if (!best.check_failed) {
      best.message = "none of the starts found a scaling that reaches the target (closest miss " +
                     Num(closest) + (s.problem.disks.empty() ? "" : " inside the disks") + ")";
    }
    return best;
  }

  /// The candidate at x: the executor's check, and the KKT residual measured here.
  Candidate Checked(ScalingNlp& nlp, const std::vector<double>& x, int iters) {
    Candidate cand;
    cand.word = nlp.word();
    cand.x = x;
    cand.iterations = iters;
    std::vector<double> c(nlp.num_equalities() + nlp.num_inequalities());
    nlp.Constraints(x, c, {});
    for (std::size_t i = 0; i < cand.word.size(); ++i) {
      cand.alpha.push_back(x[2 * i]);
      cand.beta.push_back(nlp.durations()[i] < s.options.drop_duration ? 0.0 : x[2 * i + 1]);
    }
    CheckByExecutor(s, cand, nlp.durations(), nlp.final_state());
    cand.answer = !cand.check_failed;
    cand.violation = Violation(nlp, x);
    cand.kkt = KktResidual(nlp, x);
    return cand;
  }

  /// A backend solve; with more equality constraints than variables, the
  /// least-squares problem min |g|^2 (the answer is checked by the executor
  /// against the tolerance like any other).
  NlpSolution SolveNlp(ScalingNlp& nlp, const std::vector<double>& x0, const NlpOptions& no) {
    if (nlp.num_equalities() <= nlp.num_variables()) {
      NlpSolution out = backend.Solve(nlp, x0, no);
      if (out.status == NlpStatus::kConverged) return out;
      // An equality whose gradient vanishes at the start (y when nothing
      // turns) makes SLSQP's subproblem singular at once: solve under the
      // independent ones; the executor and the full violation judge the answer.
      const std::vector<int> rows = IndependentEqualities(nlp, x0);
      if (static_cast<int>(rows.size()) == nlp.num_equalities()) return out;
      SubsetNlp sub(nlp, rows);
      NlpSolution again = backend.Solve(sub, x0, no);
      again.iterations += out.iterations;
      return again.x.size() == x0.size() && again.status == NlpStatus::kConverged ? again : out;
    }
    // Phase one: a point where the equalities hold in the least-squares
    // sense; then Pi is minimised under the equalities independent there.
    LeastSquaresNlp ls(nlp);
    NlpSolution first = backend.Solve(ls, x0, no);
    if (first.x.size() != x0.size()) return first;
    std::vector<double> c(nlp.num_equalities() + nlp.num_inequalities());
    nlp.Constraints(first.x, c, {});
    double worst = 0.0;
    for (int r = 0; r < nlp.num_equalities(); ++r) worst = std::max(worst, std::abs(c[r]));
    if (!(worst <= 1e-7)) return first;  // inconsistent: no point to minimise from
    SubsetNlp sub(nlp, IndependentEqualities(nlp, first.x));
    NlpSolution second = backend.Solve(sub, first.x, no);
    second.iterations += first.iterations;
    return second.x.size() == x0.size() ? second : first;
  }

  bool OutOfTime() {
    if (s.options.time_limit_s <= 0) return false;
    if (Elapsed() >= s.options.time_limit_s) time_hit = true;
    return time_hit;
  }
  double SecondsLeft() const {
    return s.options.time_limit_s > 0 ? std::max(1e-3, s.options.time_limit_s - Elapsed()) : 0.0;
  }
  double Elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  /// Progress about once a second after the first.
  void Tick() {
    if (!s.options.progress) return;
    const double e = Elapsed();
    if (e < next_tick) return;
    next_tick = std::floor(e) + 1.0;
    s.options.progress(OptimiseProgress{starts, words, best_pi, e});
  }

  int starts = 0, words = 0;
  bool limit_hit = false, time_hit = false;
  double best_pi = kInf;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  double next_tick = 1.0;

  /// Atom-to-disk assignments: walks in the overlap graph from a disk
  /// holding the start to one holding the target, one disk per atom.
  std::vector<std::vector<int>> Walks(std::size_t length) const {
    const auto& disks = s.problem.disks;
    const int D = static_cast<int>(disks.size());
    auto holds = [&](int d, double x, double y) {
      return std::hypot(x - disks[d].center.x(), y - disks[d].center.y()) <= disks[d].radius;
    };
    auto linked = [&](int a, int b) {
      return a == b || (disks[a].center - disks[b].center).norm() < disks[a].radius + disks[b].radius;
    };
    const Target& t = s.problem.target;
    // Hops to a target disk, for ordering and pruning.
    std::vector<int> hops(D, 1 << 20);
    std::vector<int> frontier;
    for (int d = 0; d < D; ++d)
      if (holds(d, t.x, t.y)) {
        hops[d] = 0;
        frontier.push_back(d);
      }
    for (std::size_t f = 0; f < frontier.size(); ++f)
      for (int e = 0; e < D; ++e)
        if (hops[e] > hops[frontier[f]] + 1 && linked(frontier[f], e)) {
          hops[e] = hops[frontier[f]] + 1;
          frontier.push_back(e);
        }
    std::vector<std::vector<int>> out;
    std::vector<int> walk;
    const int limit = std::max(1, s.options.max_disk_assignments);
    std::function<void()> extend = [&]() {
      if (static_cast<int>(out.size()) >= limit) return;
      const int placed = static_cast<int>(walk.size());
      if (placed == static_cast<int>(length)) {
        if (hops[walk.back()] == 0) out.push_back(walk);
        return;
      }
      std::vector<int> next;
      if (placed == 0) {
        for (int d = 0; d < D; ++d)
          if (holds(d, s.problem.start[0], s.problem.start[1])) next.push_back(d);
      } else {
        // Stay in the current disk or move on to one not visited before.
        for (int d = 0; d < D; ++d)
          if (d == walk.back() ||
              (linked(walk.back(), d) && std::find(walk.begin(), walk.end(), d) == walk.end()))
            next.push_back(d);
      }
      const int left = static_cast<int>(length) - placed - 1;
      std::stable_sort(next.begin(), next.end(), [&](int a, int b) { return hops[a] < hops[b]; });
      for (int d : next) {
        if (hops[d] > left) continue;
        walk.push_back(d);
        extend();
        walk.pop_back();
      }
    };
    if (length == 0) return {};
    extend();
    return out;
  }

  /// Atom-to-disk assignments of a word: the atoms that move get a walk; an
  /// atom that stays in place (zero speed) shares the disk of the next mover.
  std::vector<std::vector<int>> Assignments(const std::vector<int>& word) const {
    std::vector<int> movers;
    for (std::size_t i = 0; i < word.size(); ++i) {
      const AtomInfo& a = s.atoms[word[i]];
      const bool still = a.constant && s.speed >= 0 && a.u[s.speed] == 0.0;
      if (!still) movers.push_back(static_cast<int>(i));
    }
    std::vector<std::vector<int>> out;
    if (movers.empty()) return out;
    for (const auto& walk : Walks(movers.size())) {
      std::vector<int> assignment(word.size());
      std::size_t k = 0;
      for (std::size_t i = 0; i < word.size(); ++i) {
        while (k + 1 < movers.size() && movers[k] < static_cast<int>(i)) ++k;
        assignment[i] = walk[k];
      }
      out.push_back(assignment);
    }
    return out;
  }

  /// The best checked answer for one word, inside the disks when given.
  Candidate SolveWord(const std::vector<int>& word) {
    ++words;
    if (s.problem.disks.empty()) return Track(SolveAssigned(word, {}));
    // The free optimum, when the executor finds it inside the disks, is the answer.
    Candidate free = SolveAssigned(word, {});
    if (free.feasible()) return Track(free);
    Candidate best;
    best.word = word;
    best.message = "no atom-to-disk assignment of the word reaches the target inside the disks";
    // The free answer (leaving the union) warm-starts each assignment.
    std::vector<double> warm;
    if (free.check_failed && free.x.size() == 2 * word.size()) warm = free.x;
    for (const auto& assignment : Assignments(word)) {
      if (OutOfTime()) break;
      Candidate c = SolveAssigned(word, assignment, warm);
      if (c.feasible() && (!best.feasible() || c.performance < best.performance - 1e-12)) {
        best = c;
      } else if (!best.feasible() && c.check_failed) {
        best.message = c.message;
        best.check_failed = true;
      }
    }
    return Track(best);
  }

  Candidate Track(Candidate c) {
    if (c.feasible()) best_pi = std::min(best_pi, c.performance);
    return c;
  }
};

/// Better: an answer first, then the smaller Pi.
bool Better(const Candidate& a, const Candidate& b) {
  if (a.feasible() != b.feasible()) return a.feasible();
  if (!a.feasible()) return false;
  return a.performance < b.performance - 1e-9;
}

std::vector<int> WithoutZeros(const Candidate& c) {
  std::vector<int> w;
  for (std::size_t i = 0; i < c.word.size(); ++i)
    if (c.beta[i] > 0.0) w.push_back(c.word[i]);
  return w;
}

void CheckProblem(const ScalingProblem& p, const OptimiseOptions& o) {
  const SourceLocation where{"", 0, 0, "problem"};
  MDLE_THROW_UNLESS(p.model != nullptr, where.Field("model"), "no model");
  const int n = p.model->num_states();
  MDLE_THROW_UNLESS(static_cast<int>(p.start.size()) == n, where.Field("start"),
                    "start has " + std::to_string(p.start.size()) + " values, the model " +
                        std::to_string(n) + " states");
  for (double v : p.start) MDLE_THROW_UNLESS(std::isfinite(v), where.Field("start"), "not finite");
  automata::RequirePlanar(*p.model, "the target (x, y" + std::string(p.target.theta ? ", theta)" : ")"),
                          p.target.theta.has_value(), where.Field("model"));
  if (!p.disks.empty()) automata::RequirePlanar(*p.model, "the disks", false, where.Field("model"));
  MDLE_THROW_UNLESS(p.start_box.empty() || static_cast<int>(p.start_box.size()) == n,
                    where.Field("start_box"), "needs one half-width per state");
  MDLE_THROW_UNLESS(!p.alphabet.empty(), where.Field("alphabet"), "empty alphabet");
  for (int w : p.word)
    MDLE_THROW_UNLESS(w >= 0 && w < p.alphabet.size(), where.Field("word"),
                      "atom index " + std::to_string(w) + " out of range");
  MDLE_THROW_UNLESS(!p.word.empty() || o.search_words > 0, where.Field("word"),
                    "empty word (give a word or a word search)");
  MDLE_THROW_UNLESS(std::isfinite(p.target.x) && std::isfinite(p.target.y) &&
                        (!p.target.theta || std::isfinite(*p.target.theta)),
                    where.Field("target"), "target not finite");
  MDLE_THROW_UNLESS(p.target.tolerance > 0 && std::isfinite(p.target.tolerance),
                    where.Field("target.tolerance"), "tolerance must be positive");
  MDLE_THROW_UNLESS(p.beta_max > 0 && std::isfinite(p.beta_max), where.Field("beta_max"),
                    "beta_max must be positive and finite");
  MDLE_THROW_UNLESS(p.lambda >= 0 && std::isfinite(p.lambda), where.Field("lambda"),
                    "lambda must be >= 0");
  for (double u : p.u_max)
    MDLE_THROW_UNLESS(u > 0 && !std::isnan(u), where.Field("u_max"), "u_max entries must be > 0");
  MDLE_THROW_UNLESS(!p.speed_bound || *p.speed_bound > 0, where.Field("speed_bound"),
                    "the speed bound must be > 0");
  for (const auto& d : p.disks)
    MDLE_THROW_UNLESS(d.radius > 0 && std::isfinite(d.radius) && d.center.allFinite(),
                      where.Field("disks"), "a disk needs a finite centre and a positive radius");
  MDLE_THROW_UNLESS(o.search_words >= 0 && o.search_words <= 8, where.Field("search_words"),
                    "the word search length must be in 0..8");
  MDLE_THROW_UNLESS(o.rk4_steps >= 1 && o.rk4_steps <= 100000, where.Field("rk4_steps"),
                    "rk4_steps out of range");
  MDLE_THROW_UNLESS(p.model->num_states() + 2 <= Dual::kMaxDirections, where.Field("model"),
                    "too many states for the optimiser's derivatives");
}

/// A reason no word can reach the target, or empty.
/// The global optimum Pi of `word` where mdle knows it in closed form: the
/// unicycle without disks, a start box or interrupts, atoms of constant
/// controls that turn in place (v = 0) or drive straight (omega = 0), and
/// the words [turn, straight] to a position and [turn, straight, turn] to a
/// position (the last turn then drops) or a pose. Every scaling reaches
/// start + s (cos(theta0 + phi1), sin(theta0 + phi1)) with phi1 the first
/// turn and s the signed run, heading theta0 + phi1 + phi2; time is at
/// least |phi_i| / omega_max_i + |s| / v_max, with equality at the bounds.
/// So |s| = d, phi1 = b + k pi (k odd: reversing), phi2 the wrapped rest:
/// the least over k of that time plus lambda per atom that moves.
std::optional<double> ClosedFormOptimum(const Setup& s, const std::vector<int>& word) {
  const ScalingProblem& p = s.problem;
  if (!s.unicycle || !p.disks.empty() || !p.start_box.empty()) return std::nullopt;
  if (word.size() != 2 && word.size() != 3) return std::nullopt;
  std::vector<double> rate(word.size());  // omega_max of a turn, v_max of the straight
  for (std::size_t i = 0; i < word.size(); ++i) {
    const AtomInfo& a = s.atoms[word[i]];
    if (!a.constant || a.kind != FlowKind::kUnicycleArc || a.atom->interrupt || a.u.size() < 2)
      return std::nullopt;
    const bool turn = a.u[0] == 0.0 && a.u[1] != 0.0, straight = a.u[1] == 0.0 && a.u[0] != 0.0;
    if ((i == 1) != straight || (i != 1) != turn) return std::nullopt;
    rate[i] = a.alpha_max * std::abs(a.u[i == 1 ? 0 : 1]);
    if (!(rate[i] > 0) || !std::isfinite(rate[i])) return std::nullopt;
  }
  const double dx = p.target.x - p.start[0], dy = p.target.y - p.start[1];
  const double d = std::hypot(dx, dy);
  if (d <= p.target.tolerance) return std::nullopt;  // the start case is decided elsewhere
  const bool pose = p.target.theta.has_value();
  if (pose && word.size() != 3) return std::nullopt;
  const double b = std::atan2(dy, dx) - p.start[2];
  auto reachable = [&](std::size_t i, double amount) {
    return amount <= rate[i] * p.beta_max * s.atoms[word[i]].atom->T * (1 + 1e-12);
  };
  if (!reachable(1, d)) return std::nullopt;
  std::optional<double> best;
  for (int k = -3; k <= 3; ++k) {
    const double phi1 = std::remainder(b, 2 * kPi) + k * kPi;
    const double phi2 = pose ? Wrap(*p.target.theta - p.start[2] - phi1) : 0.0;
    if (!reachable(0, std::abs(phi1)) || (pose && !reachable(2, std::abs(phi2)))) continue;
    double T = std::abs(phi1) / rate[0] + d / rate[1];
    int moving = 1 + (std::abs(phi1) > 0 ? 1 : 0);
    if (pose) {
      T += std::abs(phi2) / rate[2];
      moving += std::abs(phi2) > 0 ? 1 : 0;
    }
    const double pi = T + p.lambda * moving;
    if (!best || pi < *best) best = pi;
  }
  return best;
}

/// Constant controls with zero speed, no interrupt: the position stays put.
bool StaysInPlace(const Setup& s, const AtomInfo& a) {
  return a.constant && !a.atom->interrupt && s.speed >= 0 && a.u[s.speed] == 0.0 &&
         (a.kind == FlowKind::kUnicycleArc || a.kind == FlowKind::kCarSteer);
}

/// The farthest an atom can move the position: its top speed for beta_max
/// T; a unicycle arc of constant controls, also its circle's diameter 2 |v / omega|.
double Reach(const Setup& s, const AtomInfo& a) {
  const double run = a.speed_max * s.problem.beta_max * a.atom->T;
  if (a.constant && a.kind == FlowKind::kUnicycleArc && a.u[0] != 0.0 && a.u[1] != 0.0)
    return std::min(run, 2.0 * std::abs(a.u[0] / a.u[1]));
  return run;
}

/// The executor checks the end within the tolerance: reach tests keep a margin.
double ReachSlack(const ScalingProblem& p, double dist) {
  return 2.0 * p.target.tolerance + 1e-9 * (1.0 + dist);
}

/// The distance of the target from the path the first atom of a word runs
/// on, for constant controls without an interrupt: its path is the same for
/// every scaling up to its length (alpha scales v and omega alike). The
/// built-in unicycle, and the car at its start steering angle, run on the
/// circle of radius v / omega tangent to the start heading, or on the line
/// along it.
struct Path {
  double off = 0.0;
  const char* shape = "line";
};
std::optional<Path> FirstPath(const Setup& s, const AtomInfo& a) {
  const ScalingProblem& p = s.problem;
  if (!a.constant || a.atom->interrupt || !p.start_box.empty() || StaysInPlace(s, a)) return std::nullopt;
  double curvature = 0.0;  // omega / v
  if (a.kind == FlowKind::kUnicycleArc && a.u[0] != 0.0) curvature = a.u[1] / a.u[0];
  else if (a.kind == FlowKind::kCarArc && a.u[0] != 0.0) curvature = std::tan(p.start[3]) / s.wheelbase;
  else return std::nullopt;
  const double th = p.start[2];
  const double dx = p.target.x - p.start[0], dy = p.target.y - p.start[1];
  if (curvature == 0.0) return Path{std::abs(-std::sin(th) * dx + std::cos(th) * dy), "line"};
  const double r = 1.0 / curvature;  // signed radius; centre on the left for r > 0
  return Path{std::abs(std::hypot(dx + r * std::sin(th), dy - r * std::cos(th)) - std::abs(r)),
              "circle"};
}

std::string Unreachable(const Setup& s, const std::vector<int>& word) {
  const ScalingProblem& p = s.problem;
  const double dist = std::hypot(p.target.x - p.start[0], p.target.y - p.start[1]);
  if (!p.disks.empty()) {
    if (!InUnion(p.start[0], p.start[1], p.disks, 0.0)) return "the start is outside every disk";
    if (!InUnion(p.target.x, p.target.y, p.disks, 0.0)) return "the target is outside every disk";
    // Connectivity of the overlap graph from the start's disks to the target's.
    const int D = static_cast<int>(p.disks.size());
    std::vector<bool> seen(D, false);
    std::vector<int> stack;
    for (int d = 0; d < D; ++d)
      if ((p.disks[d].center - geometry::Point(p.start[0], p.start[1])).norm() <= p.disks[d].radius) {
        seen[d] = true;
        stack.push_back(d);
      }
    while (!stack.empty()) {
      const int d = stack.back();
      stack.pop_back();
      for (int e = 0; e < D; ++e)
        if (!seen[e] && (p.disks[d].center - p.disks[e].center).norm() <
                            p.disks[d].radius + p.disks[e].radius) {
          seen[e] = true;
          stack.push_back(e);
        }
    }
    bool joined = false;
    for (int d = 0; d < D; ++d)
      joined = joined || (seen[d] && (p.disks[d].center - geometry::Point(p.target.x, p.target.y))
                                             .norm() <= p.disks[d].radius);
    if (!joined) return "the disk union has no way through from the start to the target";
  }
  if (!word.empty()) {
    // The first atom runs on its own line or circle from the start; every
    // later atom moves the position by at most its Reach.
    double later = 0.0;
    for (std::size_t i = 1; i < word.size(); ++i) later += Reach(s, s.atoms[word[i]]);
    const AtomInfo& first = s.atoms[word[0]];
    if (const auto path = FirstPath(s, first); path && path->off > later + ReachSlack(p, dist))
      return "the target is " + Num(path->off) + " from the " + path->shape + " atom '" +
             first.atom->name + "' runs on from the start, and the rest of the word moves at most " +
             Num(later);
    double reach = Reach(s, first) + later;
    if (dist > reach + ReachSlack(p, dist))
      return "the target is " + Num(dist) + " away, beyond reach: the word covers at most " +
             Num(reach) + " with beta_max " + Num(p.beta_max);
  }
  return {};
}

/// A word of the search with a lower bound on its Pi.
struct RankedWord {
  std::vector<int> word;
  double bound = 0.0;
};

/// A sound lower bound on the Pi of any scaling of `word` that reaches the
/// target: the straight-line distance at the word's top speed, plus lambda
/// per atom (an atom scaled to beta = 0 makes the word a shorter one, which
/// the search ranks on its own).
double WordLowerBound(const Setup& s, const std::vector<int>& word) {
  const ScalingProblem& p = s.problem;
  const double dist = std::hypot(p.target.x - p.start[0], p.target.y - p.start[1]);
  double vmax = 0.0;
  for (int w : word) vmax = std::max(vmax, s.atoms[w].speed_max);
  const double time = vmax > 0 && std::isfinite(vmax) ? dist / vmax : 0.0;
  return time + p.lambda * static_cast<double>(word.size());
}

/// Every admissible word of length 1..K (no atom twice in a row) that is
/// not provably unreachable, least bound first (shorter first on ties).
std::vector<RankedWord> RankWords(const Setup& s, int max_length) {
  const int A = s.problem.alphabet.size();
  std::vector<RankedWord> out;
  for (int len = 1; len <= max_length; ++len) {
    std::vector<int> word(len, 0);
    while (true) {
      bool admissible = true;
      for (int i = 1; i < len; ++i) admissible = admissible && word[i] != word[i - 1];
      if (admissible && Unreachable(s, word).empty()) out.push_back({word, WordLowerBound(s, word)});
      int k = len - 1;
      while (k >= 0 && ++word[k] == A) word[k--] = 0;
      if (k < 0) break;
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const RankedWord& a, const RankedWord& b) { return a.bound < b.bound; });
  return out;
}

ScalingResult ToResult(const Candidate& c, const std::string& backend) {
  ScalingResult r;
  r.backend = backend;
  r.word = c.word;
  r.alpha = c.alpha;
  r.beta = c.beta;
  r.message = c.message;
  r.miss = c.miss;
  r.answer = c.feasible();
  if (c.feasible()) {
    r.behaviour = c.behaviour;
    r.performance = c.performance;
    r.duration = c.duration;
    r.length = c.length;
    r.final_state = c.final_state;
    r.kkt_residual = c.kkt;
    r.constraint_violation = c.violation;
    r.from_written = c.written;
    r.starts_agreed = c.agreed;
  }
  return r;
}

}  // namespace

ScalingResult OptimiseScaling(const ScalingProblem& problem, const OptimiseOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  CheckProblem(problem, options);
  std::unique_ptr<Backend> backend = MakeBackend(options.backend);
  auto finish = [&](ScalingResult r) {
    r.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  if (!backend->is_available()) {
    ScalingResult r;
    r.status = Status::kBackendUnavailable;
    r.backend = backend->name();
    r.message = "the " + backend->name() + " backend is not built into this mdle";
    return finish(r);
  }
  const Setup setup(problem, options);
  Solver solver{setup, *backend};
  int words_tried = 0;

  // Already there: the empty behaviour, Pi = 0.
  const double dist0 = std::hypot(problem.target.x - problem.start[0],
                                  problem.target.y - problem.start[1]);
  Candidate best;
  bool proven_unreachable = false;
  // The plan as written, checked by the executor (nullopt: none, or outside the bounds).
  auto written = [&]() -> std::optional<Candidate> {
    if (problem.word.empty() || problem.written_alpha.size() != problem.word.size() ||
        problem.written_beta.size() != problem.word.size())
      return std::nullopt;
    ScalingNlp nlp(setup, problem.word, {}, options.rk4_steps);
    std::vector<double> x(2 * problem.word.size()), lo(x.size()), hi(x.size());
    nlp.Bounds(lo, hi);
    for (std::size_t i = 0; i < problem.word.size(); ++i) {
      x[2 * i] = problem.written_alpha[i];
      x[2 * i + 1] = problem.written_beta[i];
    }
    for (std::size_t i = 0; i < x.size(); ++i)
      if (!(x[i] >= lo[i] && x[i] <= hi[i])) return std::nullopt;
    Candidate w = solver.Checked(nlp, x, 0);
    w.written = true;
    return w;
  };
  if (dist0 <= problem.target.tolerance &&
      HeadingMiss(problem.target, problem.start[2]) <= problem.target.tolerance) {
    best.answer = true;
    best.proven = true;
    best.kkt = 0.0;
    best.word = {};
    best.performance = 0.0;
    best.final_state = problem.start;
    best.miss = dist0;
    best.message = "the start is already at the target";
  } else if (options.search_words > 0) {
    // Word choice (eq. 8): every admissible word up to length K, least
    // lower bound first; a word whose bound is no better than the best Pi
    // found cannot win and is not solved.
    std::string reason = Unreachable(setup, {});
    best.message = reason.empty() ? "no word of length <= " + std::to_string(options.search_words) +
                                        " reaches the target"
                                  : reason;
    proven_unreachable = !reason.empty();
    const std::vector<RankedWord> words =
        reason.empty() ? RankWords(setup, options.search_words) : std::vector<RankedWord>{};
    for (const RankedWord& w : words) {
      if (solver.OutOfTime()) break;
      if (best.feasible() && w.bound >= best.performance) break;  // sorted: none after can win
      ++words_tried;
      Candidate c = solver.SolveWord(w.word);
      if (Better(c, best)) best = c;
    }
  } else {
    const std::string reason = Unreachable(setup, problem.word);
    if (!reason.empty()) {
      best.word = problem.word;
      best.message = reason;
      proven_unreachable = true;
    } else {
      ++words_tried;
      best = solver.SolveWord(problem.word);
      // The discrete count: atoms driven to beta = 0 are dropped and the rest re-solved.
      if (best.feasible()) {
        const std::vector<int> reduced = WithoutZeros(best);
        if (reduced.size() < best.word.size() && !reduced.empty()) {
          ++words_tried;
          Candidate c = solver.SolveWord(reduced);
          if (Better(c, best)) best = c;
        }
      }
      // With lambda > 0 an atom must earn its keep: try the word without each one.
      bool improved = best.feasible() && options.try_dropping_atoms && problem.lambda > 0;
      while (improved && best.word.size() > 1 && !solver.OutOfTime()) {
        improved = false;
        const std::vector<int> current = best.word;
        for (std::size_t i = 0; i < current.size(); ++i) {
          std::vector<int> shorter = current;
          shorter.erase(shorter.begin() + static_cast<long>(i));
          if (!Unreachable(setup, shorter).empty()) continue;
          ++words_tried;
          Candidate c = solver.SolveWord(shorter);
          if (Better(c, best)) {
            best = c;
            improved = true;
            break;
          }
        }
      }
    }
  }

  // The plan as written is a candidate: the answer is never worse than it.
  if (!proven_unreachable) {
    if (std::optional<Candidate> w = written()) {
      if (w->feasible() && (!best.feasible() || w->performance < best.performance - 1e-9)) {
        w->agreed = 0;
        best = *w;
      }
    }
  }

  ScalingResult r = ToResult(best, backend->name());
  r.iterations = solver.iterations;
  r.words_tried = words_tried;
  r.starts = solver.starts;
  const double ctol = std::min(1e-7, 0.1 * problem.target.tolerance);
  if (best.feasible() && !best.proven && !solver.time_hit && options.search_words == 0) {
    // The word posed has a global optimum known in closed form: an answer
    // at it (the word itself, or with atoms dropped) is proven optimal.
    if (const auto known = ClosedFormOptimum(setup, problem.word)) {
      if (std::abs(best.performance - *known) <= 1e-7 * std::max(1.0, *known)) {
        best.proven = true;
        r.message = "the global optimum of this word, known in closed form";
      }
    }
  }
  if (best.feasible()) {
    if (best.proven) {
      r.status = Status::kOptimal;
    } else if (solver.time_hit) {
      r.status = Status::kTimeLimit;
      r.message = "the time limit ended the search; the best scaling found so far";
    } else if (best.kkt <= options.kkt_tolerance && best.violation <= ctol) {
      r.status = Status::kLocallyOptimal;
      if (r.message.empty() || best.written)
        r.message = best.written ? "the plan as written: a KKT point, no start did better"
                                 : "a KKT point (a local optimum)";
    } else {
      r.status = Status::kIterationLimit;
      r.message = "the best scaling found does not satisfy the KKT conditions (residual " +
                  Num(best.kkt) + ")" + (best.written ? "; it is the plan as written" : "");
    }
  } else {
    r.status = solver.time_hit ? Status::kTimeLimit
               : (solver.limit_hit && !proven_unreachable) ? Status::kIterationLimit
                                                           : Status::kInfeasible;
    if (r.status == Status::kTimeLimit) r.message = "the time limit ended the search before any answer";
    else if (r.status == Status::kIterationLimit)
      r.message = "the iteration limit ended every start before an answer (" + r.message + ")";
  }
  // A box of starts: the answer is for the centre; report how the corners fare.
  if (r.answer && !problem.start_box.empty() && !r.behaviour.items.empty() && options.validate) {
    std::vector<int> dims;
    for (int k = 0; k < static_cast<int>(problem.start_box.size()); ++k)
      if (problem.start_box[k] > 0) dims.push_back(k);
    if (dims.size() > 10) dims.resize(10);
    double worst = 0.0;
    const automata::Program prog = MakeProgram(problem, r.behaviour);
    for (int mask = 0; mask < (1 << dims.size()); ++mask) {
      automata::ExecuteOptions eo;
      eo.sensing = problem.sensing;
      eo.start = problem.start;
      for (std::size_t j = 0; j < dims.size(); ++j)
        eo.start[dims[j]] += ((mask >> j) & 1 ? 1.0 : -1.0) * problem.start_box[dims[j]];
      try {
        const auto e = automata::Execute(prog, eo);
        worst = std::max(worst, std::hypot(e.final_state[0] - problem.target.x,
                                           e.final_state[1] - problem.target.y));
      } catch (const InputError&) {
        worst = kInf;  // a corner the executor cannot run
      }
    }
    r.box_max_miss = worst;
  }
  return finish(r);
}

ScalingProblem ProblemFromProgram(const automata::Program& program, const Target& target) {
  ScalingProblem p;
  p.model = program.model;
  p.alphabet = program.alphabet;
  p.start = program.start;
  p.lambda = program.lambda;
  p.u_max = program.u_max;
  p.target = target;
  std::function<void(const automata::Behaviour&)> flatten = [&](const automata::Behaviour& b) {
    for (const auto& item : b.items) {
      if (item.is_atom()) {
        p.word.push_back(item.atom.atom);
        p.written_alpha.push_back(item.atom.alpha);
        p.written_beta.push_back(item.atom.beta);
      } else {
        flatten(*item.behaviour);
      }
    }
  };
  for (const auto& b : program.plan.behaviours) flatten(b);
  return p;
}

nlohmann::ordered_json ScalingResultToJson(const automata::Program& program, const ScalingResult& r,
                                           const std::string& certificate) {
  using Json = nlohmann::ordered_json;
  Json j;
  j["status"] = to_string(r.status);
  j["backend"] = r.backend;
  Json word = Json::array();
  for (int w : r.word) word.push_back(program.alphabet[w].name);
  j["word"] = word;
  j["alpha"] = r.alpha;
  j["beta"] = r.beta;
  j["performance"] = r.answer ? Json(r.performance) : Json();
  j["duration"] = r.answer ? Json(r.duration) : Json();
  j["length"] = r.length;
  Json fin = Json::object();
  const auto& names = program.model->state_names();
  for (std::size_t i = 0; i < names.size() && i < r.final_state.size(); ++i) fin[names[i]] = r.final_state[i];
  j["final"] = fin;
  j["iterations"] = r.iterations;
  j["starts"] = r.starts;
  j["starts_agreed"] = r.starts_agreed;
  j["kkt_residual"] = r.answer ? Json(r.kkt_residual) : Json();
  j["constraint_violation"] = r.answer ? Json(r.constraint_violation) : Json();
  j["from_written"] = r.from_written;
  j["certificate"] = certificate;
  j["solve_ms"] = r.solve_ms;
  j["message"] = r.message;
  return j;
}

automata::Program ScaledProgram(const automata::Program& program, const ScalingResult& result) {
  automata::Program out = program;
  out.plan = {};
  out.plan.behaviours.push_back(result.behaviour);
  return out;
}

ScalingResult ReachTarget(std::shared_ptr<const automata::Model> model,
                          const automata::Alphabet& alphabet, const std::vector<double>& start,
                          const Target& target, const std::vector<double>& u_max, double lambda,
                          std::optional<double> speed_bound,
                          const std::vector<geometry::Disk>& disks, int max_word_length,
                          const OptimiseOptions& options) {
  ScalingProblem p;
  p.model = std::move(model);
  p.alphabet = alphabet;
  p.start = start;
  p.target = target;
  p.u_max = u_max;
  p.lambda = lambda;
  p.speed_bound = speed_bound;
  p.disks = disks;
  OptimiseOptions o = options;
  o.search_words = std::max(1, max_word_length);
  return OptimiseScaling(p, o);
}

std::vector<geometry::Disk> LoadDisks(const std::string& path) {
  // One reader of mdle-disks/1 for the whole project (bounded, field-named errors).
  return geometry::LoadDisks(path).PlainDisks();
}

}  // namespace mdle::optimise
