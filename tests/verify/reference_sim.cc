#include "tests/verify/reference_sim.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <sstream>
#include <stdexcept>

#include "automata/expression.h"

namespace mdle::reference {

namespace {

using automata::Expression;
using automata::Op;
using State = std::array<double, 4>;  // x, y, theta (, phi)
constexpr double kInf = std::numeric_limits<double>::infinity();

// A smooth function of its variables: along a trajectory, a comparison of two
// of them can only hold over a short window where the trajectory grazes it.
bool Smooth(const Expression& e, int i) {
  const auto& n = e.nodes()[i];
  switch (n.op) {
    case Op::kConstant:
    case Op::kVariable: return true;
    case Op::kNeg:
    case Op::kSin:
    case Op::kCos:
    case Op::kExp:
    case Op::kSqrt: return Smooth(e, n.a);
    case Op::kAdd:
    case Op::kSub:
    case Op::kMul:
    case Op::kDiv:
    case Op::kPow:
    case Op::kHypot: return Smooth(e, n.a) && Smooth(e, n.b);
    default: return false;
  }
}

// A comparison of smooth functions, or an `||` of such.
bool HalfSpace(const Expression& e, int i) {
  const auto& n = e.nodes()[i];
  switch (n.op) {
    case Op::kLt:
    case Op::kLe:
    case Op::kGt:
    case Op::kGe: return Smooth(e, n.a) && Smooth(e, n.b);
    case Op::kOr: return HalfSpace(e, n.a) && HalfSpace(e, n.b);
    default: return false;
  }
}

// Conditions that may hold over a narrow window of time (abs(x - c) < w,
// `&&`, min, ...): checked at every sub-step, not only at step ends.
bool Windowy(const Expression& e) { return e.root() >= 0 && !HalfSpace(e, e.root()); }

State Hermite(const State& x0, const State& f0, const State& x1, const State& f1, double h, double s) {
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  State r{};
  for (int i = 0; i < 4; ++i) r[i] = h00 * x0[i] + h10 * h * f0[i] + h01 * x1[i] + h11 * h * f1[i];
  return r;
}

// Distance from p to the box (0 inside), 1-Lipschitz like OutsideBy.
double BoxDistance(const geometry::Box& b, const geometry::Point& p) {
  const double dx = std::max({b.xmin - p.x(), 0.0, p.x() - b.xmax});
  const double dy = std::max({b.ymin - p.y(), 0.0, p.y() - b.ymax});
  return std::sqrt(dx * dx + dy * dy);
}

class Machine {
 public:
  Machine(const automata::Program& p, const Disturbance& d, const std::vector<geometry::Disk>& disks,
          const SimOptions& o, Trace& out)
      : p_(p), d_(d), disks_(disks), o_(o), out_(out), slots_(*p.model) {
    const std::string name = p.model->name();
    if (p.model->is_declared()) {
      declare(p);
    } else if (name == "unicycle") {
      n_ = 3;
    } else if (name == "car") {
      n_ = 4;
      car_ = true;
      for (const auto& [key, value] : p.model->parameters()) {
        if (key == "wheelbase") wheelbase_ = value;
      }
    } else {
      throw std::runtime_error("reference simulator: no model '" + name + "'");
    }
    m_ = declared_ ? declared_->num_controls() : 2;
    values_.assign(slots_.size, kInf);  // sensors read +infinity: no world
    zeros_.assign(m_, 0.0);
  }

  // A declared model: its flows as written (over states, controls and
  // parameters), evaluated here; not the f(x) + B(x) U split the executor
  // and the certifier read.
  void declare(const automata::Program& p) {
    const auto* d = dynamic_cast<const automata::DeclaredModel*>(p.model.get());
    if (d == nullptr || d->num_states() > 4 || d->num_controls() > 2)
      throw std::runtime_error("reference simulator: declared models up to 4 states and 2 controls");
    declared_ = d;
    n_ = d->num_states();
    for (const auto& [key, value] : d->parameters()) params_.push_back(value);
  }

  void Run(const std::vector<double>& start) {
    if (static_cast<int>(start.size()) != n_) throw std::runtime_error("reference simulator: bad start size");
    std::copy(start.begin(), start.end(), x_.begin());
    last_point_ = geometry::Point(x_[0], x_[1]);
    Observe(0.0, x_);
    Record(0.0, x_);
    const automata::Plan& plan = p_.plan;
    if (plan.interrupt || plan.T) {
      frames_.push_back({plan.interrupt ? &*plan.interrupt : nullptr, plan.T.value_or(kInf), 0.0,
                         plan.interrupt && Windowy(*plan.interrupt)});
      plan_frame_ = 0;
    }
    for (const auto& b : plan.behaviours) {
      RunBehaviour(b);
      if (ended_ >= 0) break;  // only the plan's own frame is left to end
    }
    out_.end_state.assign(x_.begin(), x_.begin() + n_);
    out_.end_time = now_;
  }

 private:
  // The end of a behaviour or of the plan: its interrupt (t since it started) and timer.
  struct Frame {
    const Expression* interrupt = nullptr;
    double T = kInf;
    double start = 0;  // plan time it started
    bool windowy = false;
  };
  static constexpr int kNone = -2, kAtom = -1;

  // dx/dt under the running atom: sat(alpha U(tau, x)) + d.
  void Field(double tau, const State& x, const double* d, State& dx) {
    values_[slots_.t] = tau;
    for (int i = 0; i < n_; ++i) values_[slots_.state + i] = x[i];
    const std::span<const double> v(values_);
    double u[2];
    for (int j = 0; j < m_; ++j) {
      double a = alpha_ * atom_->u[j].Evaluate<double>(v);
      if (!p_.u_max.empty()) a = std::clamp(a, -p_.u_max[j], p_.u_max[j]);
      u[j] = a + d[j];
    }
    if (declared_ != nullptr) {
      double w[4 + 2 + 16];
      const int k = static_cast<int>(params_.size());
      if (k > 16) throw std::runtime_error("reference simulator: too many parameters");
      for (int i = 0; i < n_; ++i) w[i] = x[i];
      for (int j = 0; j < m_; ++j) w[n_ + j] = u[j];
      for (int i = 0; i < k; ++i) w[n_ + m_ + i] = params_[i];
      const std::span<const double> all(w, static_cast<std::size_t>(n_ + m_ + k));
      for (int i = 0; i < 4; ++i) dx[i] = i < n_ ? declared_->written_flow()[i].Evaluate<double>(all) : 0.0;
      return;
    }
    dx[0] = u[0] * std::cos(x[2]);
    dx[1] = u[0] * std::sin(x[2]);
    if (car_) {
      dx[2] = u[0] * std::tan(x[3]) / wheelbase_;
      dx[3] = u[1];
    } else {
      dx[2] = u[1];
      dx[3] = 0;
    }
  }

  // One classical RK4 step of size h from (tau, x), k1 = f(tau, x).
  State Step(double tau, const State& x, const State& k1, double h, const double* d) {
    State k2, k3, k4, y;
    for (int i = 0; i < 4; ++i) y[i] = x[i] + 0.5 * h * k1[i];
    Field(tau + 0.5 * h, y, d, k2);
    for (int i = 0; i < 4; ++i) y[i] = x[i] + 0.5 * h * k2[i];
    Field(tau + 0.5 * h, y, d, k3);
    for (int i = 0; i < 4; ++i) y[i] = x[i] + h * k3[i];
    Field(tau + h, y, d, k4);
    State r;
    for (int i = 0; i < 4; ++i) r[i] = x[i] + h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    return r;
  }

  bool HoldsAt(const Expression& e, double t, const State& x) {
    values_[slots_.t] = t;
    for (int i = 0; i < n_; ++i) values_[slots_.state + i] = x[i];
    return e.Holds(values_);
  }

  // The outermost frame whose interrupt holds at atom time tau, else kAtom if
  // the atom's does, else kNone.
  int Holding(double tau, const State& x, bool windowy_only) {
    for (int k = 0; k < static_cast<int>(frames_.size()); ++k) {
      const Frame& f = frames_[k];
      if (f.interrupt && (!windowy_only || f.windowy) &&
          HoldsAt(*f.interrupt, (atom_t0_ - f.start) + tau, x)) {
        return k;
      }
    }
    if (atom_->interrupt && (!windowy_only || atom_windowy_) && HoldsAt(*atom_->interrupt, tau, x)) {
      return kAtom;
    }
    return kNone;
  }

  // The disturbance at plan time t, and where its piece ends.
  const double* DisturbanceAt(double t, double* next_break) const {
    if (d_.empty()) {
      *next_break = kInf;
      return zeros_.data();
    }
    // A time within 1e-12 s below a break counts as at it (no sliver steps).
    const auto it = std::upper_bound(d_.breaks.begin(), d_.breaks.end(), t + 1e-12);
    const std::size_t k = it == d_.breaks.begin() ? 0 : static_cast<std::size_t>(it - d_.breaks.begin()) - 1;
    *next_break = k + 1 < d_.breaks.size() ? d_.breaks[k + 1] : kInf;
    return d_.values[k].data();
  }

  void Observe(double t, const State& x) {
    const geometry::Point p(x[0], x[1]);
    if (!disks_.empty()) {
      // OutsideBy is 1-Lipschitz: deeper than 1e-3 inside, skip the disks
      // until the way travelled since the last look could have used that up.
      travelled_ += 1.01 * (p - last_point_).norm();
      last_point_ = p;
      if (o_.thin && travelled_ < skip_) return;
      const double ob = OutsideBy(disks_, p);
      travelled_ = 0;
      skip_ = -ob - 1e-3;
      last_outside_ = ob;
      if (ob > out_.worst_outside) {
        out_.worst_outside = ob;
        out_.worst_time = t;
        out_.worst_point = p;
      }
      if (ob > o_.exit_threshold && std::isnan(out_.exit_time)) {
        out_.exit_time = t;
        out_.exit_point = p;
      }
    }
    if (o_.probe) {
      last_probe_ = BoxDistance(*o_.probe, p);
      out_.probe_distance = std::min(out_.probe_distance, last_probe_);
    }
  }

  void Record(double t, const State& x) {
    if (!o_.record) return;
    out_.sample_times.push_back(t);
    out_.sample_states.emplace_back(x.begin(), x.begin() + n_);
  }

  // Watches the way from (ta, xa) to (tb, xb) (atom times): the end point, and
  // sub-steps of the cubic Hermite interpolant where the way comes close to
  // the boundary of the union or to the probe (both distances are 1-Lipschitz
  // in (x, y), and the way is about as long as its chord).
  void ObserveSpan(double ta, const State& xa, const State& fa, double tb, const State& xb, const double* d) {
    const double before_outside = last_outside_, before_probe = last_probe_;
    const geometry::Point pb(xb[0], xb[1]);
    const bool deep = o_.thin && travelled_ + 2 * (pb - last_point_).norm() < skip_;
    const double ob = disks_.empty() || deep ? -kInf : OutsideBy(disks_, pb);
    const double pd = o_.probe ? BoxDistance(*o_.probe, pb) : kInf;
    const double slack = 2 * (pb - geometry::Point(xa[0], xa[1])).norm() + 1e-7;
    const bool near_boundary = std::max(before_outside, ob) > -slack && std::min(before_outside, ob) < slack;
    if (near_boundary || std::min(before_probe, pd) < slack) {
      State fb;
      Field(tb, xb, d, fb);
      const int s_count = std::max(1, o_.substeps);
      for (int s = 1; s < s_count; ++s) {
        const double frac = static_cast<double>(s) / s_count;
        Observe(atom_t0_ + ta + frac * (tb - ta), Hermite(xa, fa, xb, fb, tb - ta, frac));
      }
    }
    Observe(atom_t0_ + tb, xb);
  }

  void RunBehaviour(const automata::Behaviour& b) {
    const bool framed = b.interrupt.has_value() || b.T.has_value();
    int mine = -1;
    if (framed) {
      frames_.push_back({b.interrupt ? &*b.interrupt : nullptr, b.T.value_or(kInf), now_,
                         b.interrupt && Windowy(*b.interrupt)});
      mine = static_cast<int>(frames_.size()) - 1;
    }
    for (const auto& item : b.items) {
      if (item.is_atom()) {
        RunAtom(item.atom);
      } else {
        RunBehaviour(*item.behaviour);
      }
      if (ended_ >= 0) break;
    }
    if (framed) {
      frames_.pop_back();
      if (ended_ == mine) ended_ = -1;  // it ended; its parent goes on with the next item
    }
  }

  void RunAtom(const automata::ScaledAtom& sa) {
    const automata::Atom& a = p_.alphabet[sa.atom];
    const double p0 = now_;
    // On entry, outermost first, timer before interrupt: an ended frame ends here.
    for (int k = 0; k < static_cast<int>(frames_.size()); ++k) {
      const double elapsed = p0 - frames_[k].start;
      if (elapsed >= frames_[k].T ||
          (frames_[k].interrupt && HoldsAt(*frames_[k].interrupt, elapsed, x_))) {
        ended_ = k;
        return;
      }
    }
    atom_ = &a;
    alpha_ = sa.alpha;
    atom_t0_ = p0;
    atom_windowy_ = a.interrupt && Windowy(*a.interrupt);
    AtomRun run{sa.atom, sa.alpha, sa.beta, p0, 0.0, ""};
    if (a.interrupt && HoldsAt(*a.interrupt, 0.0, x_)) {  // the skip rule
      run.ended_by = "skipped";
      out_.atoms.push_back(run);
      return;
    }
    // The first timer to run out, in atom time (the outermost on a tie).
    double horizon = sa.beta * a.T;
    int by_timer = kAtom;
    for (int k = static_cast<int>(frames_.size()) - 1; k >= 0; --k) {
      const double rest = frames_[k].T - (p0 - frames_[k].start);
      if (rest <= horizon) {
        horizon = rest;
        by_timer = k;
      }
    }
    bool conditions = a.interrupt.has_value(), windowy = atom_windowy_;
    for (const Frame& f : frames_) {
      conditions = conditions || f.interrupt != nullptr;
      windowy = windowy || f.windowy;
    }
    const int subs = std::max(1, o_.substeps);
    double tau = 0;
    State x = x_;
    int hit = kNone;
    bool located = false;  // ended by a located crossing, not a timer
    while (tau < horizon && hit == kNone) {
      if (++steps_ > o_.max_steps) throw std::runtime_error("reference simulator: too many steps");
      double next_break;
      const double* d = DisturbanceAt(p0 + tau, &next_break);
      double tau1 = tau + o_.dt;
      if (p0 + tau1 > next_break) tau1 = next_break - p0;
      if (tau1 >= horizon) tau1 = horizon;  // land on the timer exactly
      const double h = tau1 - tau;
      State f0;
      Field(tau, x, d, f0);
      const State x1 = Step(tau, x, f0, h, d);
      auto sub_time = [&](int s) { return s == subs ? tau1 : tau + h * s / subs; };
      // Where along the step something may hold first (0: nowhere).
      int first = 0;
      if (windowy) {
        State f1;
        Field(tau1, x1, d, f1);
        for (int s = 1; s < subs && first == 0; ++s) {
          const State xs = Hermite(x, f0, x1, f1, h, static_cast<double>(s) / subs);
          if (Holding(sub_time(s), xs, true) != kNone) first = s;
        }
      }
      if (first == 0 && conditions && Holding(tau1, x1, false) != kNone) first = subs;
      if (first != 0) {
        // Confirm on re-integration, then bisect the bracket to the first crossing.
        int s_hit = 0;
        State x_hit{};
        for (int s = 1; s <= subs && s_hit == 0; ++s) {
          const State xs = s == subs ? x1 : Step(tau, x, f0, sub_time(s) - tau, d);
          if (Holding(sub_time(s), xs, false) != kNone) {
            s_hit = s;
            x_hit = xs;
          }
        }
        if (s_hit != 0) {
          double lo = sub_time(s_hit - 1), hi = sub_time(s_hit);
          while (hi - lo > o_.locate_tol) {
            const double mid = 0.5 * (lo + hi);
            if (mid <= lo || mid >= hi) break;
            const State xm = Step(tau, x, f0, mid - tau, d);
            if (Holding(mid, xm, false) != kNone) {
              hi = mid;
              x_hit = xm;
            } else {
              lo = mid;
            }
          }
          hit = Holding(hi, x_hit, false);
          located = true;
          ObserveSpan(tau, x, f0, hi, x_hit, d);
          Record(p0 + hi, x_hit);
          tau = hi;
          x = x_hit;
          break;
        }
      }
      ObserveSpan(tau, x, f0, tau1, x1, d);
      Record(p0 + tau1, x1);
      tau = tau1;
      x = x1;
    }
    if (hit == kNone) hit = by_timer;
    if (hit == kAtom) {
      run.ended_by = located ? "interrupt" : "timer";
    } else {
      ended_ = hit;
      run.ended_by = hit == plan_frame_ ? "plan" : "behaviour";
    }
    run.duration = tau;
    out_.atoms.push_back(run);
    x_ = x;
    now_ = p0 + tau;
  }

  const automata::Program& p_;
  const Disturbance& d_;
  const std::vector<geometry::Disk>& disks_;
  const SimOptions& o_;
  Trace& out_;
  automata::PlanSlots slots_;
  int n_ = 3, m_ = 2;
  bool car_ = false;
  double wheelbase_ = 0.5;
  const automata::DeclaredModel* declared_ = nullptr;
  std::vector<double> params_;
  std::vector<double> values_, zeros_;
  std::vector<Frame> frames_;
  int plan_frame_ = -1;
  int ended_ = -1;  // the frame that ended and is being unwound, -1: none
  State x_{};
  double now_ = 0;
  const automata::Atom* atom_ = nullptr;
  double alpha_ = 1, atom_t0_ = 0;
  bool atom_windowy_ = false;
  double last_outside_ = -kInf, last_probe_ = kInf;
  geometry::Point last_point_ = geometry::Point::Zero();
  double travelled_ = 0, skip_ = -1;  // path since the last look at the disks, and how much needs none
  long steps_ = 0;
};

}  // namespace

Disturbance Disturbance::Constant(std::vector<double> value) {
  Disturbance d;
  d.breaks = {0.0};
  d.values = {std::move(value)};
  return d;
}

std::string Disturbance::ToString() const {
  if (values.empty()) return "none";
  std::ostringstream s;
  s.precision(17);
  auto tuple = [&](const std::vector<double>& v) {
    s << '(';
    for (std::size_t j = 0; j < v.size(); ++j) s << (j ? ", " : "") << v[j];
    s << ')';
  };
  if (values.size() == 1) {
    s << "const ";
    tuple(values[0]);
    return s.str();
  }
  s << '[';
  for (std::size_t k = 0; k < values.size(); ++k) {
    s << (k ? ", " : "") << breaks[k] << ": ";
    tuple(values[k]);
  }
  s << ']';
  return s.str();
}

double OutsideBy(const std::vector<geometry::Disk>& disks, const geometry::Point& p) {
  double best = kInf;
  for (const auto& d : disks) {
    const double dx = p.x() - d.center.x(), dy = p.y() - d.center.y();
    best = std::min(best, std::sqrt(dx * dx + dy * dy) - d.radius);
  }
  return disks.empty() ? -kInf : best;
}

Trace Simulate(const automata::Program& program, const std::vector<double>& start,
               const Disturbance& disturbance, const std::vector<geometry::Disk>& disks,
               const SimOptions& options) {
  Trace out;
  Machine(program, disturbance, disks, options, out).Run(start);
  return out;
}

}  // namespace mdle::reference
