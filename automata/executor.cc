#include "automata/executor.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>

#include "automata/integrator.h"
#include "automata/interval.h"

namespace mdle::automata {

const char* to_string(EndedBy e) {
  switch (e) {
    case EndedBy::kTimer: return "timer";
    case EndedBy::kInterrupt: return "interrupt";
    case EndedBy::kBehaviour: return "behaviour";
    case EndedBy::kPlan: return "plan";
    case EndedBy::kSkipped: return "skipped";
  }
  return "?";
}

namespace internal {
std::optional<std::pair<double, double>> AtomScalingFactor(const Atom& a, const Atom& b);
}  // namespace internal

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Interrupt sampling: at most this much change of any state component, and
/// at most this much time, between two checks of the conditions.
constexpr double kStateStep = 0.05;
constexpr double kMaxSampleTime = 0.1;
/// Fewest checks inside one integrator step.
constexpr int kMinChecksPerStep = 4;
/// Interval search over one check interval (FirstHit): at most this many
/// enclosures (and leaves) that may hold, and at most this many ternary
/// searches for a window narrower than the resolution, before it falls back
/// to the sample spacing
/// (only conditions whose enclosure never tightens, e.g. `x - x > 0`, or a
/// trajectory lying on the boundary, as `y > 0` along y = 0, get there); an
/// atom stops enclosing after kMaxExhausted such intervals.
constexpr int kMaxBoxes = 4096;
constexpr int kMaxLeaves = 32;
constexpr int kMaxExhausted = 4;
/// Run-wide bounds, so a long plan of long atoms can neither run for hours nor
/// fill memory: all atoms' steps together at most kRunStepFactor x
/// max_steps_per_atom, and at most kMaxSamples trajectory samples (~100 bytes each).
constexpr std::int64_t kRunStepFactor = 10;
constexpr std::size_t kMaxSamples = 2'000'000;

/// Times closer than this (relative to the plan clock) are one instant.
double Eps(double now) { return 1e-12 * std::max(1.0, std::abs(now)); }

/// What the runner knows of each alphabet atom, computed once.
}  // namespace

struct AtomRecord {
  int n = 0;
  int m = 0;
  std::vector<double> t0, h, coef;  // per accepted step: start, length, 5 n coefficients
  /// Per accepted step, the controls the integrator applied at its stages
  /// theta = 0, 1/5, 3/10, 4/5, 8/9, 1 (6 m values; the step's result reads
  /// exactly these), which Retrace replays.
  std::vector<double> u;
  /// The recorded state at atom time tau (clamped to the recorded span).
  void State(double tau, double* out) const {
    const std::size_t k =
        t0.empty() ? 0 : static_cast<std::size_t>(std::max<std::ptrdiff_t>(
                             0, std::upper_bound(t0.begin(), t0.end(), tau) - t0.begin() - 1));
    const double* r = coef.data() + 5 * n * k;
    const double th = h[k] > 0 ? std::clamp((tau - t0[k]) / h[k], 0.0, 1.0) : 1.0;
    const double th1 = 1.0 - th;
    for (int i = 0; i < n; ++i)
      out[i] = r[i] + th * (r[n + i] + th1 * (r[2 * n + i] + th * (r[3 * n + i] + th1 * r[4 * n + i])));
  }
};

namespace {

// A retrace signal that replays an atom's recorded forward steps: the executor
// then inverts each recorded step (InvertDormandPrinceStep) instead of
// integrating, so the retrace ends where the forward atom began, to rounding.
class StepMirror {
 public:
  virtual ~StepMirror() = default;
  [[nodiscard]] virtual const AtomRecord& Record() const = 0;
  [[nodiscard]] virtual std::size_t Steps() const = 0;  ///< recorded steps inside the atom
  [[nodiscard]] virtual double Duration() const = 0;
};

struct AtomInfo {
  bool constant = true;        ///< every control reads no variable
  bool controls_sense = false; ///< some control reads a sensor
  bool speed_senses = false;   ///< the speed control reads a sensor
  bool interrupt_senses = false;
  std::vector<double> u_const; ///< the unscaled constant controls
};

/// An active condition: an atom's, a behaviour's or the plan's interrupt.
struct Condition {
  const Expression* e = nullptr;
  double t_offset = 0.0;  ///< its own t = t_offset + (time since the atom started)
  int level = 0;          ///< frame index (0 = plan) or the atom level
  /// Checked over whole time intervals by interval enclosure (FirstHit);
  /// false for conditions that read sensors while a SensingFunction is set:
  /// readings exist only at points, so those are checked at the sample spacing.
  bool enclose = true;
};

/// The plan and the behaviours around the running atom.
struct Frame {
  const Expression* interrupt = nullptr;
  double T = kInf;
  double start = 0.0;  ///< plan time it started
  bool senses = false;
};

class Runner {
 public:
  Runner(const Program& program, const ExecuteOptions& options)
      : program_(program),
        options_(options),
        model_(*program.model),
        slots_(model_),
        n_(model_.num_states()),
        m_(model_.num_controls()),
        speed_(model_.speed_control()) {
    if (speed_ >= m_) speed_ = -1;
    values_.assign(slots_.size, 0.0);
    SetSensors(SensorValues{});
    x_.assign(n_, 0.0);
    x0_.assign(n_, 0.0);
    xt_.assign(n_, 0.0);
    u_.assign(m_, 0.0);
    u_const_.assign(m_, 0.0);
    dp_.Resize(n_);
    for (const Atom& a : program_.alphabet.atoms()) {
      AtomInfo info;
      for (int j = 0; j < m_ && j < static_cast<int>(a.u.size()); ++j) {
        if (!a.u[j].IsConstant()) info.constant = false;
        if (slots_.UsesSensors(a.u[j])) {
          info.controls_sense = true;
          if (j == speed_) info.speed_senses = true;
        }
      }
      if (info.constant) {
        const std::span<const double> none;
        for (const auto& e : a.u) info.u_const.push_back(e.Evaluate<double>(none));
      }
      info.interrupt_senses = a.interrupt && slots_.UsesSensors(*a.interrupt);
      infos_.push_back(std::move(info));
    }
  }

  ExecutionResult Run() {
    const std::vector<double>& start = options_.start.empty() ? program_.start : options_.start;
    MDLE_THROW_UNLESS(static_cast<int>(start.size()) == n_, SourceLocation{}.Field("start"),
                      "the start state has " + std::to_string(start.size()) + " entries; model " +
                          model_.name() + " has " + std::to_string(n_));
    for (double v : start)
      MDLE_THROW_UNLESS(std::isfinite(v), SourceLocation{}.Field("start"),
                        "the start state must be finite");
    x_ = start;
    now_ = 0.0;
    const Plan& plan = program_.plan;
    frames_.push_back(MakeFrame(plan.interrupt, plan.T));
    for (std::size_t i = 0; i < plan.behaviours.size(); ++i) {
      const Behaviour& b = plan.behaviours[i];
      frames_.push_back(MakeFrame(b.interrupt, b.T));
      const int fired = RunItems(b.items, static_cast<int>(i));
      frames_.pop_back();
      if (fired == 0) break;  // the plan ended
    }
    result_.final_state = x_;
    for (const auto& a : result_.atoms)
      if (a.ended_by != EndedBy::kSkipped && a.duration > 0) ++result_.length;
    result_.performance = result_.duration + program_.lambda * result_.length;  // Pi = T + lambda |pi|
    return std::move(result_);
  }

 private:
  Frame MakeFrame(const std::optional<Expression>& interrupt, const std::optional<double>& T) {
    Frame f;
    f.interrupt = interrupt ? &*interrupt : nullptr;
    f.T = T ? *T : kInf;
    f.start = now_;
    f.senses = interrupt && slots_.UsesSensors(*interrupt);
    return f;
  }

  // Runs the items of the innermost frame. Returns -1 when they all ran, else
  // the index of the frame that ended (it and every frame inside it end).
  int RunItems(const std::vector<BehaviourItem>& items, int top) {
    const int self = static_cast<int>(frames_.size()) - 1;
    for (const BehaviourItem& item : items) {
      const int fired = CheckBoundary();
      if (fired >= 0) return fired;
      int ended;
      if (item.is_atom()) {
        ended = RunAtom(item.atom, top);
      } else {
        frames_.push_back(MakeFrame(item.behaviour->interrupt, item.behaviour->T));
        ended = RunItems(item.behaviour->items, top);
        frames_.pop_back();
        if (ended == self + 1) ended = -1;  // the nested behaviour ended; go on
      }
      if (ended >= 0) return ended;
    }
    // The behaviour is over; its own end needs no signal.
    return -1;
  }

  // Between atoms: whether a frame's timer has run out or its interrupt
  // holds (outermost first, as it ends the most). The behaviour skip rule is
  // this check at a behaviour's first item.
  int CheckBoundary() {
    if (now_ >= options_.max_time - Eps(now_)) {
      result_.time_limit_hit = true;
      return 0;
    }
    bool loaded = false;
    for (int i = 0; i < static_cast<int>(frames_.size()); ++i) {
      const Frame& f = frames_[i];
      const double elapsed = now_ - f.start;
      if (elapsed >= f.T - Eps(now_)) return i;
      if (f.interrupt == nullptr) continue;
      if (!loaded) {
        LoadState(0.0, x_.data());
        loaded = true;
        sensed_ = false;
      }
      if (f.senses && !sensed_) {
        Sense(x_.data(), reversing_);
        sensed_ = true;
      }
      values_[slots_.t] = elapsed;
      if (f.interrupt->Holds(values_)) return i;
    }
    return -1;
  }

  void SetSensors(const SensorValues& s) {
    values_[slots_.eye] = s.eye;
    values_[slots_.body] = s.body;
    values_[slots_.tail] = s.tail;
    values_[slots_.ofd] = s.ofd;
  }

  void Sense(const double* x, bool reversing) {
    if (!options_.sensing) return;  // +infinity, set once
    SetSensors(options_.sensing(std::span<const double>(x, n_), reversing));
  }

  void LoadState(double tau, const double* x) {
    values_[slots_.t] = tau;
    std::copy(x, x + n_, values_.begin() + slots_.state);
  }

  double Saturate(double v, int j) const {
    if (program_.u_max.empty()) return v;
    const double c = program_.u_max[j];
    return std::clamp(v, -c, c);
  }

  // Whether the robot drives backwards at (tau, x): sign of alpha u_speed.
  // Expects values_ loaded with (tau, x); may sense.
  // A retrace (sense_as_forward) reads what the forward atom read at the
  // same place: the tail sensors where it drove backwards, i.e. where the
  // retrace drives forwards.
  bool Backwards(double speed) const { return options_.sense_as_forward ? speed > 0 : speed < 0; }
  bool Reversing(const double* x) {
    if (speed_ < 0) return false;
    if (info_->constant) return Backwards(u_const_[speed_]);
    if (info_->speed_senses) {
      Sense(x, false);
      const bool rev = Backwards(alpha_ * atom_->u[speed_].Evaluate<double>(values_));
      if (rev) Sense(x, true);
      return rev;
    }
    return Backwards(alpha_ * atom_->u[speed_].Evaluate<double>(values_));
  }

  // u = sat(alpha U(t, y)) at (tau, x); a recorded signal instead when the atom has one.
  void Controls(double tau, const double* x, double* u) {
    if (atom_->signal) {
      atom_->signal->AtIn(piece_, tau, std::span<double>(u, m_));
      return;
    }
    if (info_->constant) {
      std::copy(u_const_.begin(), u_const_.end(), u);
      return;
    }
    LoadState(tau, x);
    if (info_->controls_sense) reversing_ = Reversing(x);
    for (int j = 0; j < m_; ++j) u[j] = Saturate(alpha_ * atom_->u[j].Evaluate<double>(values_), j);
  }

  // The innermost condition holding at (tau, x) as an index into conds_, or -1.
  int Fired(double tau, const double* x) {
    LoadState(tau, x);
    if (conds_sense_) Sense(x, Reversing(x));
    for (int c = 0; c < static_cast<int>(conds_.size()); ++c) {
      values_[slots_.t] = conds_[c].t_offset + tau;
      if (conds_[c].e->Holds(values_)) return c;
    }
    return -1;
  }

  // Fired over the enclosed conditions only: no sensing (those read no
  // sensor, or every sensor reads +infinity). The interval search uses it;
  // sensor-reading conditions are sampled by its callers.
  int FiredEnclosed(double tau, const double* x) {
    LoadState(tau, x);
    for (int c = 0; c < static_cast<int>(conds_.size()); ++c) {
      if (!conds_[c].enclose) continue;
      values_[slots_.t] = conds_[c].t_offset + tau;
      if (conds_[c].e->Holds(values_)) return c;
    }
    return -1;
  }

  double MarginOf(int c, double tau, const double* x) {
    LoadState(tau, x);
    if (conds_sense_ && !conds_[c].enclose) Sense(x, Reversing(x));
    values_[slots_.t] = conds_[c].t_offset + tau;
    return conds_[c].e->Margin<double>(values_);
  }

  // Locates the first time in (lo, hi] a condition holds, given none holds at
  // lo and condition `c_hi` at hi: a safeguarded Illinois (regula falsi) step
  // on the margin of the condition holding at hi, Holds deciding each side,
  // bisection whenever the margin does not shrink the bracket fast enough.
  // Returns the time (within interrupt_tol after the crossing) and sets *which.
  template <class StateAt>
  double Locate(double lo, double hi, int c_hi, StateAt&& state_at, int* which) {
    const double tol = options_.interrupt_tol > 0 ? options_.interrupt_tol * 0.5 : 5e-10;
    state_at(lo, xt_.data());
    double m_lo = MarginOf(c_hi, lo, xt_.data());
    state_at(hi, xt_.data());
    double m_hi = MarginOf(c_hi, hi, xt_.data());
    int side = 0, stalled = 0;
    double last_width = hi - lo;
    for (int iter = 0; iter < 400 && hi - lo > tol; ++iter) {
      const double w = hi - lo;
      double t;
      const bool secant = stalled < 2 && std::isfinite(m_lo) && std::isfinite(m_hi) && m_lo <= 0 &&
                          m_hi >= 0 && m_hi > m_lo;
      if (secant) {
        t = lo + w * (-m_lo) / (m_hi - m_lo);
      } else {
        t = lo + 0.5 * w;
        stalled = 0;
      }
      const double guard = std::min(0.05 * tol, 0.25 * w);
      t = std::clamp(t, lo + guard, hi - guard);
      if (!(t > lo && t < hi)) break;  // no double left between them
      state_at(t, xt_.data());
      const int c = Fired(t, xt_.data());
      if (c >= 0) {
        hi = t;
        if (c != c_hi) {
          c_hi = c;
          m_hi = MarginOf(c_hi, hi, xt_.data());
          state_at(lo, xt_.data());
          m_lo = MarginOf(c_hi, lo, xt_.data());
          side = 0;
        } else {
          m_hi = MarginOf(c_hi, t, xt_.data());
          if (side == 1) m_lo *= 0.5;  // Illinois
          side = 1;
        }
      } else {
        lo = t;
        m_lo = MarginOf(c_hi, t, xt_.data());
        if (side == -1) m_hi *= 0.5;
        side = -1;
      }
      if (hi - lo > 0.5 * last_width) {
        ++stalled;
      } else {
        stalled = 0;
        last_width = hi - lo;
      }
    }
    *which = c_hi;
    return hi;
  }

  // --- Interval search for the first time a condition holds ---------------
  //
  // An atom ends at the first time its condition (or an enclosing one) holds
  // along the continuous trajectory. Sampling alone misses a condition that
  // holds only for a short window (`abs(x - 0.52) < 0.001`, `x == 0.977`), so
  // each check interval is searched with enclosures: the state over a time
  // interval [a, b] is enclosed (`enclose`), every enclosed condition is
  // evaluated over it in interval arithmetic (time slot = the interval of
  // times), and [a, b] is dropped when all are certainly false, else bisected
  // (earliest half first) down to the resolution interrupt_tol. A leaf whose
  // end holds is handed to Locate; a leaf that may hold but whose end does not
  // is searched for a window narrower than the resolution (Narrow).

  // Whether some enclosed condition may hold over local times [a, b] with the
  // state in `box`. Sets maybe_[c] per condition.
  bool MayHold(double a, double b, const interval::IBox& box) {
    using interval::Interval;
    std::copy(box.begin(), box.end(), ivalues_.begin() + slots_.state);
    const Interval tau(a, b);
    bool any = false;
    maybe_.assign(conds_.size(), 0);
    for (std::size_t c = 0; c < conds_.size(); ++c) {
      if (!conds_[c].enclose) continue;
      ivalues_[slots_.t] = Interval(conds_[c].t_offset) + tau;
      const Interval v = conds_[c].e->Evaluate<Interval>(ivalues_);
      if (interval::TruthOf(v) != interval::Truth::kFalse) {
        maybe_[c] = 1;
        any = true;
      }
    }
    return any;
  }

  // The first time in (lo, hi] an enclosed condition holds, given none holds
  // at lo; sets *which. Returns -1 when none does, or -2 when the search ran
  // out of its budget (the caller then falls back to sampling).
  template <class StateAt, class Enclose>
  double FirstHit(double lo, double hi, StateAt&& state_at, Enclose&& enclose, int* which) {
    if (!any_enclosed_ || exhausted_ >= kMaxExhausted || !(hi > lo)) return -1;
    const double res = options_.interrupt_tol > 0 ? options_.interrupt_tol : 1e-9;
    stack_.clear();
    stack_.emplace_back(lo, hi);
    int boxes = 0, leaves = 0;
    while (!stack_.empty()) {
      const auto [a, b] = stack_.back();
      stack_.pop_back();
      enclose(a, b, ibox_);
      if (!MayHold(a, b, ibox_)) continue;
      const double mid = a + 0.5 * (b - a);
      if (b - a > res && mid > a && mid < b) {
        if (++boxes > kMaxBoxes) break;
        stack_.emplace_back(mid, b);
        stack_.emplace_back(a, mid);
        continue;
      }
      // A leaf: its end holds (a crossing in (a, b]), or a narrow window.
      state_at(b, xt_.data());
      const int c = FiredEnclosed(b, xt_.data());
      if (c >= 0) return Locate(a, b, c, state_at, which);
      if (++boxes > kMaxBoxes || leaves > kMaxLeaves) break;
      const double t = Narrow(a, b, state_at, which, &leaves);
      if (t >= 0) return t;
    }
    if (stack_.empty() && boxes <= kMaxBoxes && leaves <= kMaxLeaves) return -1;
    ++exhausted_;
    return -2;
  }

  // A leaf [a, b], no wider than the resolution, where enclosed conditions
  // (maybe_) may hold but none holds at a or b: a window narrower than the
  // resolution, or only overestimation. At this scale the trajectory is the
  // chord between its states at a and b (it leaves the chord by about
  // curvature x resolution^2, ~1e-19 at the default 1e-9 s, below rounding),
  // so each condition is evaluated over the hull of those two states (time:
  // the interval [a, b]); certainly false there means no window. Otherwise
  // the time of its largest margin over [a, b] (ternary search down to the
  // last few doubles, then every double there): if the condition holds there,
  // Locate the first crossing before it; if not, it still fires there: the
  // trajectory meets the condition's boundary inside [a, b] though no double
  // time satisfies it (e.g. `x == c` stepped over between two consecutive
  // doubles t). So at this resolution strict and non-strict comparisons are
  // not told apart. Returns -1 for no window; counts ternary searches in
  // *searches.
  template <class StateAt>
  double Narrow(double a, double b, StateAt&& state_at, int* which, int* searches) {
    using interval::Interval;
    std::vector<char>& maybe = maybe_narrow_;
    maybe = maybe_;
    interval::IBox& hull = ibox_;
    hull.resize(n_);
    state_at(a, xt_.data());
    for (int i = 0; i < n_; ++i) hull[i] = Interval(xt_[i]);
    state_at(b, xt_.data());
    for (int i = 0; i < n_; ++i) hull[i] = Interval::Hull(hull[i], Interval(xt_[i]));
    if (!MayHold(a, b, hull)) return -1;
    for (std::size_t c = 0; c < maybe.size(); ++c) maybe[c] = maybe[c] && maybe_[c];
    double best = -1;
    int best_c = -1;
    for (int c = 0; c < static_cast<int>(conds_.size()); ++c) {
      if (!maybe[c]) continue;
      if (++*searches > kMaxLeaves) break;
      auto margin = [&](double t) {
        state_at(t, xt_.data());
        const double m = MarginOf(c, t, xt_.data());
        return std::isnan(m) ? -kInf : m;
      };
      double lo = a, hi = b;
      for (int iter = 0; iter < 200; ++iter) {
        const double ulp = interval::NextUp(hi) - hi;
        if (!(hi - lo > 8 * ulp)) break;
        const double m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
        if (margin(m1) < margin(m2)) lo = m1; else hi = m2;
      }
      double t_best = lo, m_best = -kInf;
      // At most 64 doubles: near t = 0 the spacing of doubles is denormal and
      // the ternary search may stop far more than 8 of them apart.
      int count = 0;
      for (double t = lo; t <= hi && count < 64; t = interval::NextUp(t), ++count) {
        const double m = margin(t);
        if (m > m_best) {
          m_best = m;
          t_best = t;
        }
      }
      state_at(t_best, xt_.data());
      const int fired = FiredEnclosed(t_best, xt_.data());
      if (fired >= 0) return Locate(a, t_best, fired, state_at, which);
      if (best < 0 || t_best < best) {
        best = t_best;
        best_c = c;
      }
    }
    if (best >= 0) *which = best_c;
    return best;
  }

  // A box around every enclosure DenseEnclose gives over times inside the
  // last accepted step [t0, t1], and so around its dense output there and
  // its end state y(): the same Horner scheme in intervals,
  //   p = r1 + th (r2 + th1 (r3 + th (r4 + th1 r5))),  th1 = 1 - th,
  // with th and th1 in [0, 1], where each product [0, 1] [lo, hi] is just
  // [min(0, lo), max(0, hi)], so it costs a few double additions instead of
  // sixteen directed interval products per component. Its bounds are computed
  // in round-to-nearest and padded by 1e-11 of the terms' magnitudes, far
  // more than the rounding of both computations (~1e-15 relative, with
  // DenseEnclose's own widening) and the excess of DenseEnclose's th over
  // [0, 1] (below 1e-12, checked). Returns false (use DenseEnclose) when th
  // may exceed that.
  bool StepBox(double t1, interval::IBox& box) {
    using interval::Interval;
    const double t0 = dp_.dense_t0(), h = dp_.dense_h();
    if (!(h > 0)) return false;
    // DenseEnclose's upper bound of th over [a, b] inside the step, at b = t1.
    const double th_hi = interval::DivUp(interval::AddUp(t1, -t0), h);
    if (!(th_hi <= 1.0 + 1e-12)) return false;
    coef_.resize(5 * n_);
    dp_.DenseCoefficients(coef_.data());
    box.resize(n_);
    for (int i = 0; i < n_; ++i) {
      const double r1 = coef_[i], r2 = coef_[n_ + i], r3 = coef_[2 * n_ + i], r4 = coef_[3 * n_ + i],
                   r5 = coef_[4 * n_ + i];
      double lo = r4 + std::min(0.0, r5), hi = r4 + std::max(0.0, r5);
      lo = r3 + std::min(0.0, lo), hi = r3 + std::max(0.0, hi);
      lo = r2 + std::min(0.0, lo), hi = r2 + std::max(0.0, hi);
      lo = r1 + std::min(0.0, lo), hi = r1 + std::max(0.0, hi);
      const double scale = std::abs(r1) + std::abs(r2) + std::abs(r3) + std::abs(r4) + std::abs(r5);
      const double pad = 1e-11 * scale + 1e-300;
      box[i] = Interval(lo - pad, hi + pad);  // NaN (overflow) gives the whole line
    }
    return true;
  }

  // An enclosure of the exact constant-control flow over local times [a, b]:
  // the a priori enclosure of a Picard step. With Xa a box around x(a) (the
  // closed form's double value widened by a bound on its rounding), any box X
  // with Xa + [0, b - a] F(X) inside X contains the flow over [a, b], and then
  // so does Xa + [0, b - a] F(X) itself (F: the model's vector field over
  // intervals, at the constant controls).
  template <class StateAt>
  void EncloseFlow(double a, double b, StateAt&& state_at, interval::IBox& out) {
    using interval::Interval;
    xa_.resize(n_);
    xb_.resize(n_);
    state_at(a, xa_.data());
    state_at(b, xb_.data());
    box_a_.resize(n_);
    x0box_.resize(n_);
    fbox_.resize(n_);
    out.resize(n_);
    for (int i = 0; i < n_; ++i) {
      // The closed form's rounding (sin differences over small angles lose
      // digits): generously 1e-11 of the magnitudes involved.
      const double eps = 1e-11 * (1.0 + std::abs(xa_[i]) + std::abs(x0_[i]) + rate_ * b);
      box_a_[i] = Interval(interval::AddDown(xa_[i], -eps), interval::AddUp(xa_[i], eps));
      const double lo = std::min(xa_[i], xb_[i]), hi = std::max(xa_[i], xb_[i]);
      const double pad = 0.1 * (hi - lo) + 2 * eps;
      x0box_[i] = Interval(interval::AddDown(lo, -pad), interval::AddUp(hi, pad));
    }
    const Interval h(0.0, (Interval(b) - Interval(a)).hi());
    for (int iter = 0; iter < 8; ++iter) {
      EvaluateVectorField<Interval>(model_, x0box_, iu_, fbox_);
      bool inside = true;
      for (int i = 0; i < n_; ++i) {
        out[i] = box_a_[i] + h * fbox_[i];
        if (!x0box_[i].contains(out[i])) inside = false;
      }
      if (inside) return;
      for (int i = 0; i < n_; ++i) {
        const Interval u = Interval::Hull(x0box_[i], out[i]);
        const double pad = 0.5 * (u.hi() - u.lo());
        x0box_[i] = Interval(interval::AddDown(u.lo(), -pad), interval::AddUp(u.hi(), pad));
      }
    }
    for (int i = 0; i < n_; ++i) out[i] = Interval::Entire();
  }

  // Sets up the running atom: controls, the conditions to watch.
  void SetupAtom(const ScaledAtom& s) {
    atom_ = &program_.alphabet[s.atom];
    info_ = &infos_[s.atom];
    alpha_ = s.alpha;
    atom_level_ = static_cast<int>(frames_.size());
    if (info_->constant)
      for (int j = 0; j < m_; ++j) u_const_[j] = Saturate(alpha_ * info_->u_const[j], j);
    conds_.clear();
    conds_sense_ = false;
    if (atom_->interrupt) {
      conds_.push_back({&*atom_->interrupt, 0.0, atom_level_, !info_->interrupt_senses});
      conds_sense_ = info_->interrupt_senses;
    }
    for (int i = static_cast<int>(frames_.size()) - 1; i >= 0; --i) {
      const Frame& f = frames_[i];
      if (f.interrupt == nullptr) continue;
      conds_.push_back({f.interrupt, now_ - f.start, i, !f.senses});
      conds_sense_ = conds_sense_ || f.senses;
    }
    if (!options_.sensing) {
      // Every sensor reads +infinity: a constant, so enclosable too.
      conds_sense_ = false;
      for (Condition& c : conds_) c.enclose = true;
    }
    any_enclosed_ = false;
    all_enclosed_ = true;
    step_filter_ = true;
    for (const Condition& c : conds_) {
      any_enclosed_ = any_enclosed_ || c.enclose;
      all_enclosed_ = all_enclosed_ && c.enclose;
      if (c.enclose && !c.e->IntervalIsIsotone()) step_filter_ = false;
    }
    step_filter_ = step_filter_ && any_enclosed_;
    exhausted_ = 0;
    // Sensor slots of the interval values: the readings of the last sense
    // (only read by conditions that are enclosed, i.e. +infinity constants).
    ivalues_.assign(slots_.size, interval::Interval(0.0));
    for (int k = slots_.eye; k < slots_.size; ++k) ivalues_[k] = ToInterval(values_[k]);
  }

  static interval::Interval ToInterval(double v) {
    return std::isnan(v) ? interval::Interval::Entire() : interval::Interval(v);
  }

  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(atom_->where, "atom '" + atom_->name + "' (started at t = " + FormatNumber(now_) +
                                       "): " + what);
  }

  // Why a state may stop being finite, for the message.
  [[nodiscard]] std::string Hint() const {
    if (info_->controls_sense && !options_.sensing)
      return " (its controls read sensors, which read +infinity without a world)";
    return "";
  }

  void CountStep(std::int64_t* steps) {
    if (++*steps > options_.max_steps_per_atom)
      Fail("more than " + std::to_string(options_.max_steps_per_atom) +
           " integration steps or samples (max_steps_per_atom)");
    const std::int64_t per_atom = std::max<std::int64_t>(options_.max_steps_per_atom, 1);
    const std::int64_t run_limit = per_atom > std::numeric_limits<std::int64_t>::max() / kRunStepFactor
                                       ? std::numeric_limits<std::int64_t>::max()
                                       : per_atom * kRunStepFactor;
    if (++run_steps_ > run_limit)
      Fail("more than " + std::to_string(run_limit) +
           " integration steps or samples in the whole run (" + std::to_string(kRunStepFactor) +
           " x max_steps_per_atom)");
  }

  void CountSample() const {
    if (result_.trajectory.size() >= kMaxSamples)
      Fail("more than " + std::to_string(kMaxSamples) + " trajectory samples (one every " +
           FormatNumber(options_.sample_dt) + " s)");
  }

  // Samples the grid k * sample_dt strictly inside the atom up to local time
  // `hi` (inclusive or not).
  template <class StateAt>
  void EmitGrid(double hi, bool inclusive, int executed, StateAt&& state_at) {
    if (options_.sample_dt <= 0) return;
    for (;;) {
      const double g = static_cast<double>(next_grid_) * options_.sample_dt;
      const double local = g - now_;
      if (local <= Eps(now_)) {
        ++next_grid_;
        continue;
      }
      if (inclusive ? local > hi : local >= hi - Eps(now_)) return;
      TrajectorySample sample;
      sample.t = g;
      sample.x.resize(n_);
      state_at(local, sample.x.data());
      sample.executed = executed;
      CountSample();
      result_.trajectory.push_back(std::move(sample));
      ++next_grid_;
    }
  }

  void EmitSwitch(double t, const std::vector<double>& x, int executed) {
    if (options_.sample_dt <= 0) return;
    CountSample();
    result_.trajectory.push_back(TrajectorySample{t, x, executed});
  }

  // Runs one scaled atom. Returns -1 when the running item is done (by its
  // timer, interrupt, or skipped), else the frame that ended it.
  int RunAtom(const ScaledAtom& s, int top) {
    SetupAtom(s);
    ExecutedAtom ea;
    ea.behaviour = top;
    ea.atom = s.atom;
    ea.name = atom_->name;
    ea.alpha = s.alpha;
    ea.beta = s.beta;
    ea.t_start = now_;
    ea.x_start = x_;
    const int executed = static_cast<int>(result_.atoms.size());

    // Skip rule: the atom's own interrupt holds at its start.
    if (atom_->interrupt) {
      LoadState(0.0, x_.data());
      if (info_->interrupt_senses) Sense(x_.data(), Reversing(x_.data()));
      if (atom_->interrupt->Holds(values_)) {
        ea.ended_by = EndedBy::kSkipped;
        ea.duration = 0.0;
        ea.x_end = x_;
        ++result_.skipped;
        result_.atoms.push_back(std::move(ea));
        return -1;
      }
    }

    // Horizon: the atom's timer beta T, the enclosing timers, the time limit.
    double horizon = s.beta * atom_->T;
    int horizon_level = atom_level_;
    bool limit = false;
    for (int i = static_cast<int>(frames_.size()) - 1; i >= 0; --i) {
      const double rem = frames_[i].start + frames_[i].T - now_;
      if (rem < horizon - Eps(now_)) {
        horizon = rem;
        horizon_level = i;
      }
    }
    if (options_.max_time - now_ < horizon - Eps(now_)) {
      horizon = options_.max_time - now_;
      horizon_level = 0;
      limit = true;
    }
    horizon = std::max(horizon, 0.0);

    EmitSwitch(now_, x_, executed);
    std::copy(x_.begin(), x_.end(), x0_.begin());
    double tau_end = horizon;
    int cond = -1;
    if (info_->constant) {
      for (int j = 0; j < m_; ++j)
        if (!std::isfinite(u_const_[j]))
          Fail("control " + model_.control_names()[j] + " is not finite");
    }
    const bool closed = info_->constant && !atom_->signal && model_.ConstantControlFlow(x0_, u_const_, 0.0, xt_);
    if (closed) {
      tau_end = RunClosedForm(horizon, &cond, executed);
    } else {
      if (options_.record && !info_->constant) {
        record_ = std::make_shared<AtomRecord>();
        record_->n = n_;
        record_->m = m_;
      }
      tau_end = RunNumerical(horizon, &cond, executed);
      ea.record = std::move(record_);
      record_.reset();
    }
    for (double v : x_)
      if (!std::isfinite(v)) Fail("the state stops being finite" + Hint());

    ea.duration = tau_end;
    int level;
    if (cond >= 0) {
      level = conds_[cond].level;
      ea.ended_by = level == atom_level_ ? EndedBy::kInterrupt : level == 0 ? EndedBy::kPlan
                                                                            : EndedBy::kBehaviour;
    } else {
      level = horizon_level;
      ea.ended_by = level == atom_level_ ? EndedBy::kTimer : level == 0 ? EndedBy::kPlan
                                                                        : EndedBy::kBehaviour;
      if (limit) result_.time_limit_hit = true;
    }
    ea.x_end = x_;
    result_.atoms.push_back(std::move(ea));
    result_.duration += tau_end;  // T(pi) = sum min(T-hat, beta T)  (eq. 6)
    now_ += tau_end;
    EmitSwitch(now_, x_, executed);
    return level == atom_level_ ? -1 : level;
  }

  // Constant controls with an exact flow: x(tau) = Phi(x0, u, tau).
  double RunClosedForm(double horizon, int* cond, int executed) {
    auto state_at = [this](double tau, double* out) {
      model_.ConstantControlFlow(x0_, u_const_, tau, std::span<double>(out, n_));
    };
    double tau_end = horizon;
    if (!conds_.empty()) {
      // Sample the arc at a spacing tied to its speed, then locate.
      model_.Derivative(x0_, u_const_, xt_);
      double rate = 0;
      for (double d : xt_) rate += d * d;
      rate = std::sqrt(rate);
      const double spacing = rate > 0 ? std::min(kMaxSampleTime, kStateStep / rate) : kMaxSampleTime;
      rate_ = rate;
      iu_.resize(m_);
      for (int j = 0; j < m_; ++j) iu_[j] = interval::Interval(u_const_[j]);
      auto enclose = [&](double a, double b, interval::IBox& box) {
        EncloseFlow(a, b, state_at, box);
      };
      std::int64_t steps = 0;
      double prev = 0.0;
      for (std::int64_t k = 1;; ++k) {
        CountStep(&steps);
        double next = std::min(static_cast<double>(k) * spacing, horizon);
        if (horizon - next < 1e-3 * spacing) next = horizon;
        // Every condition over the whole of [prev, next], then (for the
        // sensing ones, and after a search out of budget) at the sample.
        int hit_c = -1;
        const double hit = FirstHit(prev, next, state_at, enclose, &hit_c);
        if (hit >= 0) {
          tau_end = hit;
          *cond = hit_c;
          break;
        }
        state_at(next, xt_.data());
        const int c = Fired(next, xt_.data());
        if (c >= 0) {
          tau_end = Locate(prev, next, c, state_at, cond);
          break;
        }
        if (next >= horizon) break;
        prev = next;
      }
    }
    EmitGrid(tau_end, false, executed, state_at);
    state_at(tau_end, x_.data());
    return tau_end;
  }

  // A retrace of recorded forward steps, with nothing to watch: each step
  // inverted, last first. False (nothing emitted) when the record does not
  // fit or an inversion does not settle; the caller then integrates.
  bool RunMirror(const StepMirror& mirror, double horizon, int executed) {
    const AtomRecord& r = mirror.Record();
    const std::size_t steps = mirror.Steps();
    if (steps == 0 || r.n != n_ || r.m != m_ || r.h.size() < steps ||
        r.u.size() < 6 * static_cast<std::size_t>(m_) * steps)
      return false;
    double span = 0;
    for (std::size_t k = 0; k < steps; ++k) span += r.h[k];
    if (!(std::abs(span - horizon) <= 1e-9 * std::max(1.0, horizon))) return false;
    std::vector<double> z(x0_), y(n_);
    std::int64_t counted = 0;
    for (std::size_t j = 0; j < steps; ++j) {
      CountStep(&counted);
      const std::size_t k = steps - 1 - j;
      const double* u = r.u.data() + 6 * static_cast<std::size_t>(m_) * k;
      auto f = [&](int stage, const double* x, double* dxdt) {
        model_.Derivative(std::span<const double>(x, n_), std::span<const double>(u + stage * m_, m_),
                          std::span<double>(dxdt, n_));
      };
      if (!InvertDormandPrinceStep(f, n_, r.h[k], z.data(), y.data())) return false;
      z.swap(y);
    }
    // The samples lie on the recorded forward path, reversed in time.
    const double d = mirror.Duration();
    EmitGrid(horizon, false, executed, [&](double s, double* out) { r.State(d - s, out); });
    std::copy(z.begin(), z.end(), x_.begin());
    return true;
  }

  // Adaptive Dormand–Prince with dense output; conditions checked at a few
  // dense points in each step and located on the dense output.
  double RunNumerical(double horizon, int* cond, int executed) {
    if (const auto* mirror = dynamic_cast<const StepMirror*>(atom_->signal.get());
        mirror != nullptr && conds_.empty() && !record_ && RunMirror(*mirror, horizon, executed))
      return horizon;
    auto f = [this](double tau, const double* x, double* dxdt) {
      Controls(tau, x, u_.data());
      if (record_) stage_u_.insert(stage_u_.end(), u_.begin(), u_.end());
      model_.Derivative(std::span<const double>(x, n_), u_, std::span<double>(dxdt, n_));
    };
    if (horizon <= 0) return 0.0;
    const double rtol = options_.rel_tol, atol = options_.abs_tol;
    // A recorded signal's jumps: every step ends at each, and restarts (no FSAL across).
    std::vector<double> breaks;
    if (atom_->signal) breaks = atom_->signal->Breaks();
    std::size_t next_break = 0;
    piece_ = 0;
    stage_u_.clear();
    dp_.Start(f, 0.0, x0_.data());
    std::vector<double> k1_u(stage_u_);  // the controls of the current k1
    // An interrupt inside a recorded step: the step is taken again, ending at
    // the hit, so the record holds only whole steps (a retrace inverts them)
    // and the atom ends at that step's result (within the tolerance of the
    // dense output it was located on).
    // Appends the accepted step to the record: its dense output and the
    // controls of its stages (k1's, then k2..k6 of the last attempt).
    auto push_record = [&](const std::vector<double>& first_u) {
      record_->t0.push_back(dp_.dense_t0());
      record_->h.push_back(dp_.dense_h());
      record_->coef.resize(record_->coef.size() + 5 * static_cast<std::size_t>(n_));
      dp_.DenseCoefficients(record_->coef.data() + record_->coef.size() - 5 * static_cast<std::size_t>(n_));
      record_->u.insert(record_->u.end(), first_u.begin(), first_u.end());
      record_->u.insert(record_->u.end(), stage_u_.begin(), stage_u_.begin() + 5 * m_);
    };
    auto clip_record = [&](double tau, double hit) {
      if (!record_ || record_->t0.empty()) return;
      const std::size_t nn = static_cast<std::size_t>(n_), mm = static_cast<std::size_t>(m_);
      const std::vector<double> y0(record_->coef.end() - 5 * nn, record_->coef.end() - 4 * nn);
      record_->t0.pop_back();
      record_->h.pop_back();
      record_->coef.resize(record_->coef.size() - 5 * nn);
      record_->u.resize(record_->u.size() - 6 * mm);
      if (!(hit > tau)) return;  // at the step's start: the earlier steps end there
      stage_u_.clear();
      dp_.Start(f, tau, y0.data());
      const std::vector<double> start_u(stage_u_);
      stage_u_.clear();
      (void)dp_.Attempt(f, hit - tau, rtol, atol, hit);
      dp_.Accept();
      push_record(start_u);
      std::copy(dp_.y(), dp_.y() + n_, x_.begin());
    };
    double h = last_h_ > 0 ? std::min(last_h_, horizon) : dp_.InitialStep(f, rtol, atol, horizon);
    std::int64_t steps = 0;
    auto dense = [this](double tau, double* out) { dp_.Dense(tau, out); };
    for (;;) {
      CountStep(&steps);
      const double tau = dp_.t();
      bool last = false;
      double t_break = std::numeric_limits<double>::quiet_NaN();
      while (next_break < breaks.size() && breaks[next_break] <= tau) ++next_break;
      if (next_break < breaks.size() && breaks[next_break] < horizon &&
          tau + h >= breaks[next_break] - 1e-3 * h) {
        t_break = breaks[next_break];
        h = t_break - tau;
      } else if (tau + h >= horizon - 1e-3 * h) {
        h = horizon - tau;
        last = true;
      }
      stage_u_.clear();
      const double err = dp_.Attempt(f, h, rtol, atol, t_break);
      if (!(err <= 1.0)) {
        h *= std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -0.2)) : 0.2;
        if (h < 1e-14 * std::max(1.0, std::abs(tau)))
          Fail("the integrator's step size underflows at atom time " + FormatNumber(tau) +
               " (the state may stop being finite)" + Hint());
        continue;
      }
      const double* y1 = dp_.y_trial();
      for (int i = 0; i < n_; ++i)
        if (!std::isfinite(y1[i])) Fail("the state stops being finite at atom time " + FormatNumber(tau) + Hint());
      // Speed for the check spacing, from the derivative at the step start.
      double rate = 0;
      for (int i = 0; i < n_; ++i) rate += dp_.k1()[i] * dp_.k1()[i];
      rate = std::sqrt(rate);
      dp_.Accept();
      if (record_) {
        // Stages: k1 (the last step's k7, or Start's), then k2..k6 (k7 is the next k1).
        push_record(k1_u);
        k1_u.assign(stage_u_.begin() + 5 * m_, stage_u_.begin() + 6 * m_);
      }
      const double t1 = last ? horizon : !std::isnan(t_break) ? t_break : tau + h;
      dp_.SetTime(t1);
      if (!std::isnan(t_break)) {
        // Past a jump of the signal: k1 anew from the next piece.
        ++piece_;
        ++next_break;
        stage_u_.clear();
        std::copy(dp_.y(), dp_.y() + n_, xt_.begin());
        dp_.Start(f, t1, xt_.data());
        if (record_) k1_u = stage_u_;
      }
      if (!conds_.empty()) {
        const double spacing = rate > 0 ? std::min(kMaxSampleTime, kStateStep / rate) : kMaxSampleTime;
        const int checks = static_cast<int>(
            std::clamp(std::ceil(h / spacing), static_cast<double>(kMinChecksPerStep), 1000.0));
        auto enclose = [this](double a, double b, interval::IBox& box) {
          box.resize(n_);
          dp_.DenseEnclose(a, b, box.data());
        };
        // One enclosure of the whole step first. When it proves that no
        // enclosed condition can hold over [tau, t1], none can over a check
        // interval inside it either (DenseEnclose and the conditions'
        // interval evaluation are inclusion-isotone, step_filter_), so
        // FirstHit would drop each check interval at its first box: skip it.
        // StepBox is a cheap superset of that enclosure.
        bool clear = false;
        if (step_filter_ && exhausted_ < kMaxExhausted) {
          if (!StepBox(t1, ibox_)) enclose(tau, t1, ibox_);
          clear = !MayHold(tau, t1, ibox_);
        }
        // The samples below cannot fire either when every condition is
        // enclosed: the box holds every dense-output point and the step's
        // end state, and the double evaluation of an isotone condition at a
        // point of the box lies inside its interval evaluation over it.
        const int last_check = clear && all_enclosed_ ? 0 : checks;
        double prev = tau;
        for (int k = 1; k <= last_check; ++k) {
          const double s = k == checks ? t1 : tau + h * k / checks;
          int hit_c = -1;
          double hit = clear ? -1 : FirstHit(prev, s, dense, enclose, &hit_c);
          if (hit >= 0) {
            *cond = hit_c;
            EmitGrid(hit, false, executed, dense);
            dp_.Dense(hit, x_.data());
            clip_record(tau, hit);
            last_h_ = h;
            return hit;
          }
          dp_.Dense(s, xt_.data());
          if (k == checks) std::copy(dp_.y(), dp_.y() + n_, xt_.begin());
          const int c = Fired(s, xt_.data());
          if (c >= 0) {
            hit = Locate(prev, s, c, dense, cond);
            EmitGrid(hit, false, executed, dense);
            dp_.Dense(hit, x_.data());
            clip_record(tau, hit);
            last_h_ = h;
            return hit;
          }
          prev = s;
        }
      }
      EmitGrid(t1, !last, executed, dense);
      if (last) {
        std::copy(dp_.y(), dp_.y() + n_, x_.begin());
        last_h_ = h;
        return horizon;
      }
      const double fac = err > 0 ? 0.9 * std::pow(err, -0.2) : 5.0;
      h *= std::clamp(fac, 0.2, 5.0);
    }
  }

  const Program& program_;
  const ExecuteOptions& options_;
  const Model& model_;
  const PlanSlots slots_;
  const int n_, m_;
  int speed_;
  std::shared_ptr<AtomRecord> record_;  // the running atom's dense output (options_.record)
  std::vector<double> stage_u_;         // the controls of the current attempt's stages (record_)
  int piece_ = 0;                       // the piece of a recorded signal being integrated
  std::vector<AtomInfo> infos_;

  ExecutionResult result_;
  std::vector<Frame> frames_;
  std::vector<double> values_, x_, x0_, xt_, u_, u_const_;
  double now_ = 0.0;
  bool reversing_ = false, sensed_ = false;
  std::int64_t next_grid_ = 0;
  std::int64_t run_steps_ = 0;  ///< integration steps and samples of every atom so far
  double last_h_ = 0.0;
  DormandPrince dp_;

  // The running atom.
  const Atom* atom_ = nullptr;
  const AtomInfo* info_ = nullptr;
  double alpha_ = 1.0;
  int atom_level_ = 0;
  std::vector<Condition> conds_;
  bool conds_sense_ = false;

  // Interval search state (FirstHit), buffers allocated once.
  bool any_enclosed_ = false;  ///< some condition of the atom is enclosed
  /// Every enclosed condition's interval evaluation is isotone, so one
  /// enclosure of a whole integrator step may rule it out (RunNumerical).
  bool step_filter_ = false;
  bool all_enclosed_ = false;  ///< no condition is left to sampling alone
  std::vector<double> coef_;   ///< StepBox: the step's dense-output coefficients
  int exhausted_ = 0;          ///< check intervals whose search ran out of budget
  double rate_ = 0.0;          ///< closed form: speed |dx/dt| at the start
  std::vector<interval::Interval> ivalues_, iu_;
  interval::IBox ibox_, box_a_, x0box_, fbox_;
  std::vector<double> xa_, xb_;
  std::vector<char> maybe_, maybe_narrow_;
  std::vector<std::pair<double, double>> stack_;
};

// The text of `e` with t replaced by (d - t): the time-reversed control.
Expression TimeReversed(const Expression& e, double d, const VariableTable& table) {
  const std::string text = e.ToString();
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.') {
      std::size_t j = i;
      while (j < text.size() && (std::isalnum(static_cast<unsigned char>(text[j])) ||
                                 text[j] == '_' || text[j] == '.'))
        ++j;
      const std::string word = text.substr(i, j - i);
      out += word == "t" ? "(" + FormatNumber(d) + " - t)" : word;
      i = j;
    } else {
      out += c;
      ++i;
    }
  }
  return Expression::Parse(out, table);
}

}  // namespace

ExecutionResult Execute(const Program& program, const ExecuteOptions& options) {
  Validate(program);
  if (options.sensing)
    RequirePlanar(*program.model, "sensing in a world", true,
                  SourceLocation{program.file, 0, 0, ""}.Field("model"));
  Runner runner(program, options);
  return runner.Run();
}

namespace {

// The controls a forward atom applied, read back along its recorded path
// and negated: u_r(s) = -sat(alpha U(d - s, x(d - s), y(d - s))).
class RecordedSignal final : public ControlSignal {
 public:
  RecordedSignal(const Program& program, const Atom& atom, const ExecutedAtom& ea, SensingFunction sensing)
      : atom_(atom),
        alpha_(ea.alpha),
        duration_(ea.duration),
        u_max_(program.u_max),
        record_(ea.record),
        slots_(*program.model),
        sensing_(std::move(sensing)),
        speed_(program.model->speed_control() < program.model->num_controls() ? program.model->speed_control()
                                                                              : -1) {
    for (const auto& e : atom_.u) reads_ = reads_ || slots_.UsesSensors(e);
    std::size_t steps = 0;
    while (steps < record_->t0.size() && record_->t0[steps] < duration_) ++steps;
    for (std::size_t j = 1; j < steps; ++j) breaks_.push_back(duration_ - record_->t0[steps - j]);
  }

  // The forward steps' boundaries, reversed: a retrace step never spans a
  // forward step (inside which the recorded path is one polynomial).
  [[nodiscard]] std::vector<double> Breaks() const override { return breaks_; }

  void At(double s, std::span<double> u) const override {
    const double tau = std::clamp(duration_ - s, 0.0, duration_);
    std::vector<double> values(slots_.size, std::numeric_limits<double>::infinity());
    values[slots_.t] = tau;
    record_->State(tau, values.data() + slots_.state);
    auto sense = [&](bool reversing) {
      if (!sensing_) return;
      const SensorValues y = sensing_(std::span<const double>(values.data() + slots_.state, slots_.num_states),
                                      reversing);
      values[slots_.eye] = y.eye;
      values[slots_.body] = y.body;
      values[slots_.tail] = y.tail;
      values[slots_.ofd] = y.ofd;
    };
    if (reads_) {
      // As the executor does: the tail rays read only while reversing.
      sense(false);
      if (speed_ >= 0 && alpha_ * atom_.u[speed_].Evaluate<double>(values) < 0) sense(true);
    }
    for (std::size_t j = 0; j < atom_.u.size() && j < u.size(); ++j) {
      double v = alpha_ * atom_.u[j].Evaluate<double>(values);
      if (!u_max_.empty()) v = std::clamp(v, -u_max_[j], u_max_[j]);
      u[j] = -v;
    }
  }

 private:
  Atom atom_;
  double alpha_, duration_;
  std::vector<double> u_max_;
  std::shared_ptr<const AtomRecord> record_;
  PlanSlots slots_;
  SensingFunction sensing_;
  int speed_;
  bool reads_ = false;  // some control reads a sensor
  std::vector<double> breaks_;
};

// For controls that read sensors (whose readings can jump along the path):
// the controls a forward atom applied, reversed in time and negated:
// u_r(s) = -u(d - s), where u is, over each accepted forward step, the
// polynomial through the controls its stages applied (what the forward step
// actually integrated; re-sensing along the recorded path instead reads other
// values wherever a reading jumps). The pieces are the forward steps, in
// reverse; the executor ends a step at each of their boundaries, so a jump
// between forward steps is never inside a retrace step. As a StepMirror the
// executor does not integrate this signal at all but inverts each recorded
// step (RunMirror), which returns to the forward steps' starts to rounding;
// integrating it is the fallback, within 2.7e-7 m on the sensor_interrupts
// plan in paper_fig6 from (1, 5) (the stage controls were read at the stages'
// low-order states, so the forward step is only approximately a step of
// dx/dt = B(x) u(t)).
class StageSignal final : public ControlSignal, public StepMirror {
 public:
  explicit StageSignal(const ExecutedAtom& ea) : duration_(ea.duration), record_(ea.record) {
    const AtomRecord& r = *record_;
    while (steps_ < r.t0.size() && r.t0[steps_] < duration_) ++steps_;
    for (std::size_t j = 1; j < steps_; ++j) breaks_.push_back(duration_ - r.t0[steps_ - j]);
  }

  [[nodiscard]] const AtomRecord& Record() const override { return *record_; }
  [[nodiscard]] std::size_t Steps() const override { return steps_; }
  [[nodiscard]] double Duration() const override { return duration_; }

  [[nodiscard]] std::vector<double> Breaks() const override { return breaks_; }

  void At(double s, std::span<double> u) const override {
    const int piece = static_cast<int>(std::upper_bound(breaks_.begin(), breaks_.end(), s) - breaks_.begin());
    AtIn(piece, s, u);
  }

  void AtIn(int piece, double s, std::span<double> u) const override {
    const AtomRecord& r = *record_;
    const int m = r.m;
    if (steps_ == 0) {
      std::fill(u.begin(), u.end(), 0.0);
      return;
    }
    const std::size_t k = steps_ - 1 - static_cast<std::size_t>(std::clamp<int>(piece, 0, static_cast<int>(steps_) - 1));
    const double tau = duration_ - s;
    const double th = r.h[k] > 0 ? std::clamp((tau - r.t0[k]) / r.h[k], 0.0, 1.0) : 0.0;
    static constexpr double c[6] = {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0};
    double w[6];
    for (int i = 0; i < 6; ++i) {
      double l = 1.0;
      for (int q = 0; q < 6; ++q)
        if (q != i) l *= (th - c[q]) / (c[i] - c[q]);
      w[i] = l;
    }
    const double* v = r.u.data() + 6 * static_cast<std::size_t>(m) * k;
    for (int j = 0; j < m && j < static_cast<int>(u.size()); ++j) {
      double x = 0.0;
      for (int i = 0; i < 6; ++i) x += w[i] * v[i * m + j];
      u[j] = -x;
    }
  }

 private:
  double duration_;
  std::shared_ptr<const AtomRecord> record_;
  std::size_t steps_ = 0;
  std::vector<double> breaks_;
};

}  // namespace

ExecuteOptions ForRetrace(ExecuteOptions forward) {
  forward.record = true;
  forward.rel_tol = 1e-13;
  forward.abs_tol = 1e-15;
  return forward;
}

ExecuteOptions RetraceOptions(const ExecuteOptions& forward) {
  ExecuteOptions o = ForRetrace({});
  o.record = false;
  o.sensing = forward.sensing;
  o.sample_dt = forward.sample_dt;
  o.max_steps_per_atom = forward.max_steps_per_atom;
  o.sense_as_forward = true;
  return o;
}

Program Retrace(const Program& program, const ExecutionResult& executed, const SensingFunction& sensing) {
  const SourceLocation model_field = SourceLocation{program.file, 0, 0, ""}.Field("model");
  MDLE_THROW_UNLESS(program.model != nullptr, model_field, "no model");
  MDLE_THROW_UNLESS(program.model->is_drift_free(), model_field,
                    "retrace needs a driftless control-affine model (dx/dt = B(x) U); " + program.model->name() + " is " + to_string(program.model->classification()));
  Program out;
  out.model = program.model;
  out.start = executed.final_state;
  out.lambda = program.lambda;
  out.u_max = program.u_max;
  out.file = program.file;
  const PlanSlots slots(*program.model);
  Behaviour back;
  for (auto it = executed.atoms.rbegin(); it != executed.atoms.rend(); ++it) {
    if (it->ended_by == EndedBy::kSkipped || !(it->duration > 0)) continue;
    const Atom& a = program.alphabet[it->atom];
    Atom r;
    r.name = a.name;
    r.T = a.T;
    r.where = a.where;
    bool constant = true;
    for (const Expression& e : a.u) constant = constant && e.IsConstant();
    if (it->record && !constant) {
      // Replay what it applied (alpha shown as -alpha; the signal carries it).
      r.u = a.u;
      bool senses = false;
      for (const Expression& e : a.u) senses = senses || slots.UsesSensors(e);
      if (senses && sensing && it->record->u.size() == 6 * it->record->t0.size() * static_cast<std::size_t>(it->record->m))
        r.signal = std::make_shared<StageSignal>(*it);
      else
        r.signal = std::make_shared<RecordedSignal>(program, a, *it, sensing);
      ScaledAtom sa;
      sa.alpha = -it->alpha;
      sa.beta = it->duration / a.T;
      for (int k = 2; out.alphabet.Find(r.name) >= 0; ++k) r.name = a.name + "_" + std::to_string(k);
      sa.atom = out.alphabet.Add(std::move(r));
      back.items.push_back(BehaviourItem{sa, nullptr});
      continue;
    }
    // Open-loop t-dependent controls are reversed in time too: -alpha u(d - t).
    for (const Expression& e : a.u)
      r.u.push_back(e.Uses(slots.t) ? TimeReversed(e, it->duration, slots.table) : e);
    ScaledAtom sa;
    sa.alpha = -it->alpha;
    sa.beta = it->duration / a.T;
    for (int k = 0; k < out.alphabet.size(); ++k) {
      if (const auto f = internal::AtomScalingFactor(out.alphabet[k], r)) {
        sa.atom = k;
        sa.alpha *= f->first;
        sa.beta *= f->second;
        break;
      }
    }
    if (sa.atom < 0) {
      for (int k = 2; out.alphabet.Find(r.name) >= 0; ++k) r.name = a.name + "_" + std::to_string(k);
      sa.atom = out.alphabet.Add(std::move(r));
    }
    back.items.push_back(BehaviourItem{sa, nullptr});
  }
  if (!back.items.empty()) out.plan.behaviours.push_back(std::move(back));
  return out;
}

Program ExecutedProgram(const Program& program, const ExecutionResult& executed) {
  Program out;
  out.model = program.model;
  out.start = executed.atoms.empty() ? program.start : executed.atoms.front().x_start;
  out.lambda = program.lambda;
  out.u_max = program.u_max;
  out.alphabet = program.alphabet;
  out.file = program.file;
  Behaviour b;
  for (const ExecutedAtom& a : executed.atoms) {
    if (a.ended_by == EndedBy::kSkipped || !(a.duration > 0)) continue;
    ScaledAtom sa;
    sa.atom = a.atom;
    sa.alpha = a.alpha;
    sa.beta = a.duration / program.alphabet[a.atom].T;  // runs its executed duration
    b.items.push_back(BehaviourItem{sa, nullptr});
  }
  if (!b.items.empty()) out.plan.behaviours.push_back(std::move(b));
  return out;
}

}  // namespace mdle::automata
