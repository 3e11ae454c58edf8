// The certifier's search. The plan is flattened into its atoms, each with the
// behaviours and plan (frames) that can end it. A set of trajectories is a
// list of symbolic states: a state box, the elapsed time of every frame, and
// whether the trajectory is passing through the end of a frame. Each atom is
// enclosed from each such state over time pieces, bisecting time where a
// piece does not fit in the disks. On every piece the certifier encloses the
// margin of every condition that can end the atom: where it is certainly
// negative the atom goes on, where it may be >= 0 the piece may hold the
// switching state (refined in time, then passed on as the next atom's start
// set), and where a condition certainly holds over the whole piece every
// trajectory has ended before it: the atom's enclosure stops there. Nothing
// here relies on a floating-point run of the plan; the executor only guides
// which component of the initial box to split.
#include "verify/certify.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "geometry/predicates.h"
#include "verify/enclosure.h"
#include "verify/search.h"

namespace mdle::verify {

const char* to_string(Timing t) { return t == Timing::kExecuted ? "executed" : "any"; }

Timing ParseTiming(std::string_view text, const SourceLocation& where) {
  if (text == "executed") return Timing::kExecuted;
  if (text == "any") return Timing::kAny;
  throw InputError(where, "timing must be 'executed' or 'any', not '" + std::string(text) + "'");
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kCertified: return "certified";
    case Verdict::kViolated: return "violated";
    case Verdict::kUnknown: return "unknown";
  }
  return "unknown";
}

bool InitialSet::is_point() const {
  for (double h : half_widths)
    if (h != 0.0) return false;
  return true;
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Pieces that may hold a switching state are bisected in time down to this
/// width (seconds), for a tight switching set.
constexpr double kRefineWidth = 1.0 / 1024;
constexpr int kMaxRefineDepth = 10;

using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------
// The flattened plan.

struct FrameDef {
  const automata::Expression* interrupt = nullptr;
  double T = kInf;
  int first = 0, last = -1;
};

struct FlatAtom {
  int atom = -1;
  std::string name;
  double alpha = 1, beta = 1;
  double bt = 0;            ///< beta * T, the timer (a double, as the executor's)
  std::vector<int> frames;  ///< outermost first
};

struct Flat {
  std::vector<FrameDef> frames;
  std::vector<FlatAtom> atoms;
  bool plan_frame = false;  ///< frame 0 is the plan's
};

void FlattenBehaviour(const automata::Program& p, const automata::Behaviour& b,
                      std::vector<int> frames, Flat& out) {
  int id = -1;
  if (b.interrupt || b.T) {
    FrameDef f;
    f.interrupt = b.interrupt ? &*b.interrupt : nullptr;
    if (b.T) f.T = *b.T;
    f.first = static_cast<int>(out.atoms.size());
    id = static_cast<int>(out.frames.size());
    out.frames.push_back(f);
    frames.push_back(id);
  }
  for (const auto& item : b.items) {
    if (!item.is_atom()) {
      FlattenBehaviour(p, *item.behaviour, frames, out);
      continue;
    }
    FlatAtom a;
    a.atom = item.atom.atom;
    a.name = p.alphabet[a.atom].name;
    a.alpha = item.atom.alpha;
    a.beta = item.atom.beta;
    a.bt = item.atom.beta * p.alphabet[a.atom].T;
    a.frames = frames;
    out.atoms.push_back(std::move(a));
  }
  if (id >= 0) out.frames[id].last = static_cast<int>(out.atoms.size()) - 1;
}

Flat FlattenPlan(const automata::Program& p) {
  Flat flat;
  std::vector<int> frames;
  int plan_id = -1;
  if (p.plan.interrupt || p.plan.T) {
    FrameDef f;
    f.interrupt = p.plan.interrupt ? &*p.plan.interrupt : nullptr;
    if (p.plan.T) f.T = *p.plan.T;
    plan_id = 0;
    flat.plan_frame = true;
    flat.frames.push_back(f);
    frames.push_back(0);
  }
  for (const auto& b : p.plan.behaviours) FlattenBehaviour(p, b, frames, flat);
  if (plan_id >= 0) flat.frames[0].last = static_cast<int>(flat.atoms.size()) - 1;
  return flat;
}

// ---------------------------------------------------------------------------
// Symbolic states.

struct Sym {
  IBox x;
  std::vector<Interval> clock;  ///< per frame id
  Interval elapsed;             ///< plan time
  int ended = -1;               ///< frame being passed through, or -1
  bool certain = false;         ///< holds the one trajectory of a point start, mode decided
};

bool InFrame(const FlatAtom& a, int f) {
  return std::find(a.frames.begin(), a.frames.end(), f) != a.frames.end();
}

// Normalises a state entering atom k: leaves a frame it has passed through,
// starts the clocks of the frames that begin at k.
void Enter(const Flat& flat, int k, Sym& s) {
  const FlatAtom& a = flat.atoms[k];
  if (s.ended >= 0 && !InFrame(a, s.ended)) s.ended = -1;
  for (int f : a.frames)
    if (flat.frames[f].first == k) s.clock[f] = Interval(0.0);
}

Sym HullSym(const Sym& a, const Sym& b) {
  Sym r = a;
  r.x = Hull(a.x, b.x);
  for (std::size_t i = 0; i < r.clock.size(); ++i) r.clock[i] = Interval::Hull(a.clock[i], b.clock[i]);
  r.elapsed = Interval::Hull(a.elapsed, b.elapsed);
  r.certain = false;
  return r;
}

// Hulls of consecutive states of one mode: at most `max` states per mode.
// From a certain start (one trajectory) with one mode, one hull: it holds
// that trajectory's state, so the result stays certain.
std::vector<Sym> MergeSyms(std::vector<Sym> syms, int max, bool certain) {
  std::vector<Sym> out;
  std::vector<int> modes;
  for (const auto& s : syms)
    if (std::find(modes.begin(), modes.end(), s.ended) == modes.end()) modes.push_back(s.ended);
  if (certain && modes.size() == 1) max = 1;
  for (int mode : modes) {
    std::vector<Sym> group;
    for (auto& s : syms)
      if (s.ended == mode) group.push_back(std::move(s));
    const std::size_t g = (group.size() + max - 1) / max;
    for (std::size_t i = 0; i < group.size(); i += g) {
      Sym b = group[i];
      for (std::size_t q = i + 1; q < std::min(group.size(), i + g); ++q) b = HullSym(b, group[q]);
      out.push_back(std::move(b));
    }
  }
  for (auto& s : out) s.certain = certain && out.size() == 1;
  return out;
}

// ---------------------------------------------------------------------------
// Covering boxes by disks.

struct Cover {
  bool ok = false;
  std::vector<int> disks;
  double margin = kInf;
};

void CoverBox(const geometry::DiskUnion& u, const geometry::Box& b, int depth, Cover& out) {
  const auto cand = u.Candidates(b);
  int best = -1;
  double best_m = 0.0;
  for (int i : cand) {
    const double m = internal::MarginLower(b, u.disks()[i]);
    if (m > best_m) {
      best_m = m;
      best = i;
    }
  }
  if (best < 0) {
    for (int i : cand)
      if (internal::BoxInDisk(b, u.disks()[i])) {
        best = i;
        best_m = 0.0;
        break;
      }
  }
  if (best >= 0) {
    if (std::find(out.disks.begin(), out.disks.end(), best) == out.disks.end()) out.disks.push_back(best);
    out.margin = std::min(out.margin, best_m);
    return;
  }
  if (depth <= 0 || cand.empty()) {
    out.ok = false;
    return;
  }
  geometry::Box a = b, c = b;
  if (b.width() >= b.height()) {
    const double m = b.center().x();
    a.xmax = m;
    c.xmin = m;
  } else {
    const double m = b.center().y();
    a.ymax = m;
    c.ymin = m;
  }
  CoverBox(u, a, depth - 1, out);
  if (!out.ok) return;
  CoverBox(u, c, depth - 1, out);
}

Cover CoverXY(const geometry::DiskUnion& u, const IBox& box) {
  Cover c;
  c.ok = true;
  const geometry::Box b = internal::XYBox(box);
  if (!(std::isfinite(b.xmin) && std::isfinite(b.xmax) && std::isfinite(b.ymin) && std::isfinite(b.ymax))) {
    c.ok = false;
    return c;
  }
  CoverBox(u, b, 6, c);
  if (c.ok) std::sort(c.disks.begin(), c.disks.end());
  return c;
}

double XYWidth(const IBox& b) { return std::max(b[0].width(), b[1].width()); }

// ---------------------------------------------------------------------------
// What may end an atom over a piece.

struct Flags {
  std::vector<char> may;  ///< [0]: the atom's own interrupt; [1 + i]: frame i of the atom (outermost first)
  bool any = false;       ///< some entry of may
  bool must = false;      ///< a condition certainly holds over the whole piece: every trajectory ended by t0
  bool refinable = false; ///< a finer piece could decide a `may`
  std::vector<char> timer;  ///< may[i] holds (also) because a frame's timer may run out
};

class Conditions {
 public:
  Conditions(const automata::Program& p, const Flat& flat, int k, const Interval& sensor_value)
      : program_(p), flat_(flat), atom_(flat.atoms[k]), slots_(*p.model),
        values_(slots_.size, sensor_value), n_(p.model->num_states()) {}

  // Over the box B of atom times [t0, t1], with the frame clocks at the atom's start.
  Flags Evaluate(const IBox& B, double t0, double t1, const std::vector<Interval>& clock) {
    Flags f;
    f.may.assign(1 + atom_.frames.size(), 0);
    f.timer.assign(1 + atom_.frames.size(), 0);
    const Interval t(t0, t1);
    for (int i = 0; i < n_; ++i) values_[slots_.state + i] = B[i];
    auto condition = [&](const automata::Expression& e, const Interval& at, int slot) {
      values_[slots_.t] = at;
      const Interval m = e.Margin<Interval>(values_);
      if (!(m.hi() < 0.0)) {
        f.may[slot] = 1;
        if (std::isfinite(m.hi()) && std::isfinite(m.lo())) f.refinable = true;
      }
      if (m.lo() > 0.0) f.must = true;
    };
    const auto& atom = program_.alphabet[atom_.atom];
    if (atom.interrupt) condition(*atom.interrupt, t, 0);
    for (std::size_t i = 0; i < atom_.frames.size(); ++i) {
      const FrameDef& fr = flat_.frames[atom_.frames[i]];
      const Interval& c = clock[atom_.frames[i]];
      if (fr.interrupt) condition(*fr.interrupt, c + t, static_cast<int>(i) + 1);
      if (std::isfinite(fr.T)) {
        // The frame's timer runs out at atom time T - clock.
        const Interval tau = Interval(fr.T) - c;
        if (!(tau.hi() < t0) && !(tau.lo() > t1)) {
          f.may[i + 1] = 1;
          f.timer[i + 1] = 1;
          if (tau.width() < t1 - t0) f.refinable = true;
        }
        if (tau.hi() <= t0) f.must = true;
      }
    }
    for (char m : f.may) f.any = f.any || m;
    return f;
  }

  // Shrinks B to the states that can end the atom by condition `slot`
  // (0: its own interrupt; 1 + i: frame i's) over atom times [t0, t1]: the
  // condition's margin is continuous along a trajectory, < 0 or <= 0 before
  // its first crossing and >= 0 at it, so at an end time > 0 it is exactly 0
  // (at 0, a skip, >= 0). Slices of each state variable where the margin is
  // certainly excluded are cut from both ends. False: no state can end here.
  bool Contract(IBox& B, double t0, double t1, const std::vector<Interval>& clock, int slot) {
    const automata::Expression* e = nullptr;
    Interval t(t0, t1);
    if (slot == 0) {
      e = program_.alphabet[atom_.atom].interrupt ? &*program_.alphabet[atom_.atom].interrupt : nullptr;
    } else {
      const int f = atom_.frames[slot - 1];
      e = flat_.frames[f].interrupt;
      t = clock[f] + t;
    }
    // Only a continuous margin pins the switching state (else: no cut).
    if (e == nullptr || !e->MarginIsContinuous()) return true;
    const bool zero = t0 > 0.0;
    auto excluded = [&](const IBox& box) {
      for (int i = 0; i < n_; ++i) values_[slots_.state + i] = box[i];
      values_[slots_.t] = t;
      const Interval m = e->Margin<Interval>(values_);
      return m.hi() < 0.0 || (zero && m.lo() > 0.0);
    };
    if (excluded(B)) return false;
    constexpr int kSlices = 16;
    for (int round = 0; round < 2; ++round) {
      for (int i = 0; i < n_; ++i) {
        const double lo = B[i].lo(), hi = B[i].hi();
        if (!(hi > lo) || !std::isfinite(hi - lo)) continue;
        IBox slice = B;
        auto bound = [&](int k) { return k == 0 ? lo : k == kSlices ? hi : lo + (hi - lo) * k / kSlices; };
        int first = 0, last = kSlices - 1;
        while (first <= last) {
          slice[i] = Interval(bound(first), bound(first + 1));
          if (!excluded(slice)) break;
          ++first;
        }
        if (first > last) return false;
        while (last > first) {
          slice[i] = Interval(bound(last), bound(last + 1));
          if (!excluded(slice)) break;
          --last;
        }
        B[i] = Interval(bound(first), bound(last + 1));
      }
    }
    return true;
  }

 private:
  const automata::Program& program_;
  const Flat& flat_;
  const FlatAtom& atom_;
  const automata::PlanSlots slots_;
  std::vector<Interval> values_;
  int n_;
};

enum class Outcome { kOk, kViolated, kUnknown };

struct Context {
  const automata::Program* program = nullptr;
  const geometry::DiskUnion* disks = nullptr;
  const CertifyOptions* options = nullptr;
  const Flat* flat = nullptr;
  const std::vector<AtomFlow>* flows = nullptr;
  Interval sensor_value;
  double max_length = 0.5;
  Clock::time_point deadline;
  int max_start_boxes = 8;
};

// One atom from one symbolic start state.
class AtomSearch {
 public:
  AtomSearch(const Context& ctx, Certificate& cert, int k, int j, const Sym& s, bool witness_allowed)
      : ctx_(ctx), cert_(cert), k_(k), j_(j), s_(s), atom_(ctx.flat->atoms[k]),
        flow_((*ctx.flows)[k]), conds_(*ctx.program, *ctx.flat, k, ctx.sensor_value),
        witness_allowed_(witness_allowed) {}

  Outcome Run(std::vector<Sym>& ends) {
    const double bt = atom_.bt;
    Outcome o = AtStart();
    if (o != Outcome::kOk || stopped_) {
    } else if (flow_.closed_form()) {
      o = ClosedForm();
    } else {
      o = Integrate();
    }
    if (o != Outcome::kOk) return o;
    if (!stopped_) {
      // The atom's timer: every trajectory not ended before is at beta T.
      Sym e = s_;
      e.x = timer_box_;
      for (int f : atom_.frames) e.clock[f] = s_.clock[f] + Interval(bt);
      e.elapsed = s_.elapsed + Interval(bt);
      AddEnd(std::move(e), bt, bt, "timer");
    }
    for (auto& e : ends_) ends.push_back(std::move(e));
    return Outcome::kOk;
  }

  [[nodiscard]] double t_lo() const { return t_lo_; }
  [[nodiscard]] double t_hi() const { return t_hi_; }
  [[nodiscard]] const std::vector<std::string>& kinds() const { return kinds_; }

 private:
  // A condition that certainly holds for the whole start set at time 0: the
  // atom is skipped (ends where it starts) by every trajectory.
  Outcome AtStart() {
    const Flags f = conds_.Evaluate(s_.x, 0.0, 0.0, s_.clock);
    if (!f.must) return Outcome::kOk;
    const Cover c = CoverXY(*ctx_.disks, s_.x);
    if (!c.ok) return Unknown(s_.x, 0.0, 0.0, "the start set does not fit in the disks");
    Record(s_.x, 0.0, 0.0, c);
    Sift(s_.x, 0.0, 0.0, f);
    return Outcome::kOk;
  }

  // No switching may happen over [a, t] (t > a): the enclosure there says so.
  bool RunsThrough(double a, double t) {
    if (t > atom_.bt || a > first_may_) return false;
    if (t <= a) return true;
    const Flags f = conds_.Evaluate(flow_.Enclose(s_.x, a, t), a, t, s_.clock);
    return !f.any;
  }

  Outcome ClosedForm() {
    const double D = atom_.bt;
    std::vector<Interval> u;
    flow_.Controls(s_.x, Interval(0.0, D), u);
    const double speed = u[0].mag();
    const double sweep = flow_.Enclose(s_.x, 0.0, D)[2].width() - s_.x[2].width();
    const double pieces = std::max({1.0, std::ceil(sweep / (std::numbers::pi / 8)),
                                    std::ceil(speed * D / ctx_.max_length)});
    const int n = static_cast<int>(std::min(pieces, 1024.0));
    double t0 = 0.0;
    for (int i = 1; i <= n && !stopped_; ++i) {
      const double t1 = i == n ? D : D * i / n;
      if (const Outcome o = Visit(t0, t1, 0, 0); o != Outcome::kOk) return o;
      t0 = t1;
    }
    if (!stopped_) timer_box_ = flow_.Enclose(s_.x, D, D);
    return Outcome::kOk;
  }

  // Closed form over [a, b]: fit in the disks (bisecting), then sift.
  Outcome Visit(double a, double b, int depth, int refine) {
    if (stopped_) return Outcome::kOk;
    const IBox box = b <= 0.0 ? s_.x : flow_.Enclose(s_.x, a, b);
    const Cover c = CoverXY(*ctx_.disks, box);
    const double m = a + 0.5 * (b - a);
    if (!c.ok) {
      if (witness_allowed_) {
        for (double t : {a, m, b})
          if (RunsThrough(a, t) && Witness(flow_.Enclose(s_.x, t, t), t)) return Outcome::kViolated;
      }
      if (const auto o = Limits(box, a, b); o != Outcome::kOk) return o;
      if (depth >= ctx_.options->max_depth || !(a < m && m < b)) {
        // Stuck at the boundary: a point start may still leave for certain later on.
        if (witness_allowed_) {
          for (int q = 1; q <= 64; ++q) {
            const double t = a + (atom_.bt - a) * q / 64;
            if (!RunsThrough(a, t)) break;
            if (Witness(flow_.Enclose(s_.x, t, t), t)) return Outcome::kViolated;
          }
        }
        return Unknown(box, a, b, "the enclosure does not fit in the disks at the finest time subdivision");
      }
      if (const Outcome o = Visit(a, m, depth + 1, refine); o != Outcome::kOk) return o;
      return Visit(m, b, depth + 1, refine);
    }
    const Flags f = conds_.Evaluate(box, a, b, s_.clock);
    if (f.any && !f.must && f.refinable && refine < kMaxRefineDepth && b - a > kRefineWidth &&
        a < m && m < b) {
      if (const Outcome o = Visit(a, m, depth + 1, refine + 1); o != Outcome::kOk) return o;
      return Visit(m, b, depth + 1, refine + 1);
    }
    Record(box, a, b, c);
    Sift(box, a, b, f);
    return Outcome::kOk;
  }

  Outcome Integrate() {
    const CertifyOptions& o = *ctx_.options;
    const double bt = atom_.bt;
    IBox X = s_.x;
    double t = 0.0;
    double h = std::min(o.max_step, bt);
    while (t < bt && !stopped_) {
      double t1 = std::min(t + h, bt);
      if (bt - t1 < 1e-3 * h) t1 = bt;
      const auto step = flow_.Advance(X, t, t1);
      const Cover c = step.ok ? CoverXY(*ctx_.disks, step.apriori) : Cover{};
      if (!c.ok) {
        if (step.ok && witness_allowed_ && t <= first_may_) {
          if (Witness(X, t)) return Outcome::kViolated;
          if (!conds_.Evaluate(step.apriori, t, t1, s_.clock).any && Witness(step.next, t1))
            return Outcome::kViolated;
        }
        if (const auto out = Limits(step.ok ? step.apriori : X, t, t1); out != Outcome::kOk) return out;
        if (t1 - t <= o.min_step) {
          if (witness_allowed_ && WitnessAhead()) return Outcome::kViolated;
          return Unknown(step.ok ? step.apriori : X, t, t1,
                         step.ok ? "the validated enclosure does not fit in the disks at the smallest step"
                                 : "no a-priori enclosure at the smallest step");
        }
        h = 0.5 * (t1 - t);
        continue;
      }
      const Flags f = conds_.Evaluate(step.apriori, t, t1, s_.clock);
      if (f.any && !f.must && f.refinable && t1 - t > kRefineWidth && t1 - t > 2 * o.min_step) {
        h = 0.5 * (t1 - t);  // a tighter switching set
        continue;
      }
      Record(step.apriori, t, t1, c);
      Sift(step.apriori, t, t1, f);
      X = step.next;
      t = t1;
      h = std::min(o.max_step, (f.any ? 1.0 : 2.0) * h);
    }
    if (!stopped_) timer_box_ = X;
    return Outcome::kOk;
  }

  void Record(const IBox& box, double a, double b, const Cover& c) {
    Piece p;
    p.atom = k_;
    p.start = j_;
    p.t0 = a;
    p.t1 = b;
    p.lo = internal::Lows(box);
    p.hi = internal::Highs(box);
    p.disks = c.disks;
    p.margin = std::max(0.0, c.margin);
    cert_.pieces.push_back(std::move(p));
  }

  // The switching states a piece may hold; stops the atom after a piece
  // where a condition certainly holds.
  void Sift(const IBox& box, double a, double b, const Flags& f) {
    if (f.any) first_may_ = std::min(first_may_, a);
    // After a certain piece at a > 0 every trajectory ended at or before a,
    // in an earlier piece that may hold its switching state (the condition's
    // margin there reaches the value at a, > 0): this one adds nothing.
    if (f.any && !(f.must && a > 0.0)) {
      const bool skip = f.must && a == 0.0;
      for (std::size_t i = 0; i < f.may.size(); ++i) {
        if (!f.may[i]) continue;
        Sym e = s_;
        e.x = box;
        if (!f.timer[i] && !conds_.Contract(e.x, a, b, s_.clock, static_cast<int>(i))) continue;
        for (int fr : atom_.frames) e.clock[fr] = s_.clock[fr] + Interval(a, b);
        e.elapsed = s_.elapsed + Interval(a, b);
        std::string kind;
        if (i == 0) {
          kind = skip ? "skipped" : "interrupt";
        } else {
          e.ended = atom_.frames[i - 1];
          kind = e.ended == 0 && ctx_.flat->plan_frame ? "plan" : "behaviour";
        }
        AddEnd(std::move(e), a, b, kind);
      }
    }
    if (f.must) stopped_ = true;
  }

  void AddEnd(Sym e, double a, double b, const std::string& kind) {
    t_lo_ = std::min(t_lo_, a);
    t_hi_ = std::max(t_hi_, b);
    if (std::find(kinds_.begin(), kinds_.end(), kind) == kinds_.end()) kinds_.push_back(kind);
    ends_.push_back(std::move(e));
  }

  Outcome Limits(const IBox& box, double a, double b) {
    if (static_cast<int>(cert_.pieces.size()) >= ctx_.options->max_pieces)
      return Unknown(box, a, b, "the piece budget (max_pieces) ran out");
    if (++ticks_ % 64 == 0 && Clock::now() > ctx_.deadline)
      return Unknown(box, a, b, "the time budget (budget_ms) ran out");
    return Outcome::kOk;
  }

  bool Witness(const IBox& at, double t) {
    const geometry::Box b = internal::XYBox(at);
    if (!internal::BoxOutsideUnion(b, *ctx_.disks)) return false;
    verify::Witness w;
    w.atom = k_;
    w.name = atom_.name;
    w.t = t;
    w.point = b.center();
    w.lo = internal::Lows(at);
    w.hi = internal::Highs(at);
    const Interval pt = s_.elapsed + Interval(t);
    w.plan_t_lo = pt.lo();
    w.plan_t_hi = pt.hi();
    cert_.witness = w;
    return true;
  }

  // Point start, stuck where the tube leaves the disks: integrate again with
  // fine steps, without asking for cover, while no switching may happen,
  // looking for a step end proven outside every disk.
  bool WitnessAhead() {
    const double h_max = ctx_.options->max_step / 16;
    const double limit = std::min(first_may_, atom_.bt);
    int budget = static_cast<int>(std::min(4096.0, 2.0 * limit / h_max + 64));
    IBox X = s_.x;
    double t = 0.0, h = h_max;
    while (t < limit && budget-- > 0) {
      const double t1 = std::min(t + h, limit);
      const auto step = flow_.Advance(X, t, t1);
      if (!step.ok) {
        h *= 0.5;
        if (h < ctx_.options->min_step) return false;
        continue;
      }
      const Flags f = conds_.Evaluate(step.apriori, t, t1, s_.clock);
      if (f.any) return false;
      if (Witness(step.next, t1)) return true;
      X = step.next;
      t = t1;
      if (!(XYWidth(X) < 1e-2)) return false;
      h = std::min(h_max, 2.0 * h);
    }
    return false;
  }

  Outcome Unknown(const IBox& box, double t0, double t1, const std::string& reason) {
    verify::Unknown u;
    u.atom = k_;
    u.name = atom_.name;
    u.t0 = t0;
    u.t1 = t1;
    u.lo = internal::Lows(box);
    u.hi = internal::Highs(box);
    u.width = XYWidth(box);
    u.reason = reason;
    cert_.unknown = u;
    return Outcome::kUnknown;
  }

  const Context& ctx_;
  Certificate& cert_;
  int k_, j_;
  const Sym& s_;
  const FlatAtom& atom_;
  const AtomFlow& flow_;
  Conditions conds_;
  bool witness_allowed_;
  bool stopped_ = false;
  double first_may_ = kInf;
  IBox timer_box_;
  std::vector<Sym> ends_;
  double t_lo_ = kInf, t_hi_ = -kInf;
  std::vector<std::string> kinds_;
  std::int64_t ticks_ = 0;
};

AtomRow::Start StartOf(const Sym& s, const FlatAtom& a) {
  AtomRow::Start st;
  st.lo = internal::Lows(s.x);
  st.hi = internal::Highs(s.x);
  for (int f : a.frames) {
    st.clock_lo.push_back(s.clock[f].lo());
    st.clock_hi.push_back(s.clock[f].hi());
  }
  st.ended = s.ended;
  return st;
}

// The atom sequence from one part of the initial set. Fills `out`'s pieces,
// atoms, verdict, witness and unknown.
void CertifyPart(const Context& ctx, const IBox& initial, bool point, Certificate& out) {
  const Flat& flat = *ctx.flat;
  Sym s0;
  s0.x = initial;
  s0.clock.assign(flat.frames.size(), Interval(0.0));
  s0.elapsed = Interval(0.0);
  s0.certain = point;
  std::vector<Sym> starts{s0};
  out.verdict = Verdict::kCertified;
  for (int k = 0; k < static_cast<int>(flat.atoms.size()); ++k) {
    const FlatAtom& fa = flat.atoms[k];
    for (auto& s : starts) Enter(flat, k, s);
    AtomRow row;
    row.atom = k;
    row.name = fa.name;
    row.alpha = fa.alpha;
    row.beta = fa.beta;
    row.duration = fa.bt;
    row.frames = fa.frames;
    row.anytime = ctx.options->timing == Timing::kAny;
    for (const auto& s : starts) row.starts.push_back(StartOf(s, fa));
    const std::size_t first = out.pieces.size();
    std::vector<Sym> next;
    Outcome outcome = Outcome::kOk;
    double t_lo = kInf, t_hi = -kInf;
    std::vector<std::string> kinds;
    const bool one = starts.size() == 1;
    for (int j = 0; j < static_cast<int>(starts.size()) && outcome == Outcome::kOk; ++j) {
      const Sym& s = starts[j];
      if (s.ended >= 0) {  // passing through the end of a frame: skipped
        next.push_back(s);
        continue;
      }
      AtomSearch search(ctx, out, k, j, s, one && s.certain);
      outcome = search.Run(next);
      t_lo = std::min(t_lo, search.t_lo());
      t_hi = std::max(t_hi, search.t_hi());
      for (const auto& kind : search.kinds())
        if (std::find(kinds.begin(), kinds.end(), kind) == kinds.end()) kinds.push_back(kind);
      if (outcome == Outcome::kViolated && out.witness) {
        out.witness->start = internal::Lows(initial);
      }
    }
    row.t_lo = std::isfinite(t_lo) ? t_lo : 0.0;
    row.t_hi = std::isfinite(t_hi) ? t_hi : 0.0;
    for (std::size_t i = 0; i < kinds.size(); ++i) row.ended_by += (i ? "|" : "") + kinds[i];
    if (row.ended_by.empty()) row.ended_by = "skipped";
    row.pieces = static_cast<int>(out.pieces.size() - first);
    row.margin = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = first; i < out.pieces.size(); ++i) {
      const Piece& p = out.pieces[i];
      row.margin = std::isnan(row.margin) ? p.margin : std::min(row.margin, p.margin);
      for (int d : p.disks)
        if (std::find(row.disks.begin(), row.disks.end(), d) == row.disks.end()) row.disks.push_back(d);
    }
    std::sort(row.disks.begin(), row.disks.end());
    row.covered = outcome == Outcome::kOk;
    out.atoms.push_back(std::move(row));
    if (outcome != Outcome::kOk) {
      out.verdict = outcome == Outcome::kViolated ? Verdict::kViolated : Verdict::kUnknown;
      return;
    }
    const bool certain = starts.size() == 1 && starts[0].certain;
    starts = MergeSyms(std::move(next), ctx.max_start_boxes, certain);
  }
}

// Bisects an initial box part: the component widest relative to its weight,
// at its midpoint. False when it cannot split.
bool SplitPart(const IBox& part, const std::vector<double>& half_widths,
               const std::vector<double>& weight, IBox& a, IBox& b) {
  int best = -1;
  double best_w = 0.0;
  for (std::size_t i = 0; i < part.size() && i < half_widths.size(); ++i) {
    if (half_widths[i] <= 0.0) continue;
    const double w = part[i].width() * (i < weight.size() ? weight[i] : 1.0);
    if (w > best_w) {
      best_w = w;
      best = static_cast<int>(i);
    }
  }
  if (best < 0) return false;
  const double lo = part[best].lo(), hi = part[best].hi();
  const double m = lo + 0.5 * (hi - lo);
  if (!(lo < m && m < hi)) return false;
  a = part;
  b = part;
  a[best] = Interval(lo, m);
  b[best] = Interval(m, hi);
  return true;
}

// How far (in (x, y), per unit) moving the start along component i moves a
// floating-point run of the executor: only a heuristic for choosing which
// component to split, never part of a proof.
std::vector<double> Sensitivities(const automata::Program& program, const InitialSet& set,
                                  const automata::SensingFunction& sensing) {
  const std::size_t n = set.center.size();
  std::vector<double> weight(n, 1.0);
  try {
    automata::ExecuteOptions eo;
    eo.sensing = sensing;
    eo.sample_dt = 0.05;
    eo.start = set.center;
    eo.max_steps_per_atom = 200000;
    const auto base = automata::Execute(program, eo);
    for (std::size_t i = 0; i < n; ++i) {
      const double h = set.half_widths[i];
      if (h <= 0.0) continue;
      eo.start = set.center;
      eo.start[i] += h;
      const auto moved = automata::Execute(program, eo);
      double gap = 0.0;
      const std::size_t m = std::min(base.trajectory.size(), moved.trajectory.size());
      for (std::size_t q = 0; q < m; ++q) {
        const auto& p0 = base.trajectory[q].x;
        const auto& p1 = moved.trajectory[q].x;
        gap = std::max(gap, std::hypot(p1[0] - p0[0], p1[1] - p0[1]));
      }
      if (std::isfinite(gap)) weight[i] = std::max(gap / h, 1e-3);
    }
  } catch (const std::exception&) {
    std::fill(weight.begin(), weight.end(), 1.0);
  }
  return weight;
}

// Appends a part's atoms and pieces to `cert`, offsetting start indices.
void AppendPart(Certificate& cert, Certificate&& part) {
  std::vector<int> offset(part.atoms.size(), 0);
  for (std::size_t k = 0; k < part.atoms.size(); ++k) {
    AtomRow& src = part.atoms[k];
    if (k >= cert.atoms.size()) {
      cert.atoms.push_back(std::move(src));
      continue;
    }
    AtomRow& row = cert.atoms[k];
    offset[k] = static_cast<int>(row.starts.size());
    for (auto& s : src.starts) row.starts.push_back(std::move(s));
    row.pieces += src.pieces;
    if (!std::isnan(src.margin))
      row.margin = std::isnan(row.margin) ? src.margin : std::min(row.margin, src.margin);
    row.t_lo = std::min(row.t_lo, src.t_lo);
    row.t_hi = std::max(row.t_hi, src.t_hi);
    for (const auto& kind : {std::string("timer"), std::string("interrupt"), std::string("behaviour"),
                             std::string("plan"), std::string("skipped")}) {
      const bool in_src = ("|" + src.ended_by + "|").find("|" + kind + "|") != std::string::npos;
      const bool in_row = ("|" + row.ended_by + "|").find("|" + kind + "|") != std::string::npos;
      if (in_src && !in_row) row.ended_by += "|" + kind;
    }
    for (int d : src.disks)
      if (std::find(row.disks.begin(), row.disks.end(), d) == row.disks.end()) row.disks.push_back(d);
    std::sort(row.disks.begin(), row.disks.end());
    row.covered = row.covered && src.covered;
  }
  for (Piece& p : part.pieces) {
    p.start += offset[p.atom];
    cert.pieces.push_back(std::move(p));
  }
}

std::vector<double> ResolveDisturbance(const automata::Program& program, const CertifyOptions& options) {
  const int m = program.model->num_controls();
  std::vector<double> d(m, 0.0);
  if (!options.disturbance.empty()) {
    MDLE_THROW_UNLESS(static_cast<int>(options.disturbance.size()) == m,
                      SourceLocation{}.Field("disturbance"),
                      "the disturbance takes one bound per control (" + std::to_string(m) + ")");
    d = options.disturbance;
  } else if (program.uncertainty) {
    const auto& names = program.model->control_names();
    for (const auto& [name, bound] : program.uncertainty->disturbance) {
      const auto it = std::find(names.begin(), names.end(), name);
      MDLE_THROW_UNLESS(it != names.end(), (SourceLocation{program.file, 0, 0, "uncertainty.disturbance." + name}),
                        "not a control of the model");
      d[it - names.begin()] = bound;
    }
  }
  for (double b : d)
    MDLE_THROW_UNLESS(std::isfinite(b) && b >= 0, SourceLocation{}.Field("disturbance"),
                      "disturbance bounds must be finite and non-negative");
  return d;
}

}  // namespace

Certificate Certify(const automata::Program& program, const std::vector<geometry::Disk>& disks,
                    const CertifyOptions& options) {
  MDLE_THROW_UNLESS(!disks.empty(), SourceLocation{}.Field("disks"), "there are no disks");
  return Certify(std::make_shared<const automata::Program>(program),
                 std::make_shared<const geometry::DiskUnion>(disks), options);
}

Certifier::Certifier(std::vector<geometry::Disk> disks) {
  MDLE_THROW_UNLESS(!disks.empty(), SourceLocation{}.Field("disks"), "there are no disks");
  union_ = std::make_shared<const geometry::DiskUnion>(std::move(disks));
}

Certifier::Certifier(std::shared_ptr<const geometry::DiskUnion> disks) : union_(std::move(disks)) {
  MDLE_THROW_UNLESS(union_ != nullptr && !union_->empty(), SourceLocation{}.Field("disks"),
                    "there are no disks");
}

Certificate Certifier::Certify(const automata::Program& program, const CertifyOptions& options) const {
  return verify::Certify(std::make_shared<const automata::Program>(program), union_, options);
}

Certificate Certifier::Certify(std::shared_ptr<const automata::Program> program,
                               const CertifyOptions& options) const {
  return verify::Certify(std::move(program), union_, options);
}

Certificate Certify(std::shared_ptr<const automata::Program> program_ptr,
                    std::shared_ptr<const geometry::DiskUnion> union_ptr, const CertifyOptions& options) {
  MDLE_THROW_UNLESS(program_ptr != nullptr, SourceLocation{}.Field("plan"), "there is no program");
  const automata::Program& program = *program_ptr;
  MDLE_THROW_UNLESS(program.model != nullptr, (SourceLocation{program.file, 0, 0, ""}), "the program has no model");
  const int n = program.model->num_states();
  automata::RequirePlanar(*program.model, "certifying against disks",
                          options.sensing != nullptr || options.timing == Timing::kAny,
                          SourceLocation{program.file, 0, 0, ""}.Field("model"));
  MDLE_THROW_UNLESS(union_ptr != nullptr && !union_ptr->empty(), SourceLocation{}.Field("disks"),
                    "there are no disks");
  const geometry::DiskUnion& u = *union_ptr;
  const std::vector<geometry::Disk>& disks = u.disks();
  std::vector<double> hw = options.initial_half_widths;
  if (hw.empty() && program.uncertainty) hw = program.uncertainty->initial_box;
  MDLE_THROW_UNLESS(hw.empty() || static_cast<int>(hw.size()) == n, SourceLocation{}.Field("initial_box"),
                    "the initial box takes one half width per state variable (" + std::to_string(n) + ")");
  for (double h : hw)
    MDLE_THROW_UNLESS(std::isfinite(h) && h >= 0, SourceLocation{}.Field("initial_box"),
                      "half widths must be finite and non-negative");
  const std::vector<double> disturbance = ResolveDisturbance(program, options);
  double sensor_error = options.sensor_error.value_or(
      program.uncertainty && program.uncertainty->sensor_error ? *program.uncertainty->sensor_error : 0.0);
  MDLE_THROW_UNLESS(std::isfinite(sensor_error) && sensor_error >= 0, SourceLocation{}.Field("sensor_error"),
                    "the sensor error must be finite and non-negative");
  MDLE_THROW_UNLESS(options.budget_ms > 0, SourceLocation{}.Field("budget_ms"), "the budget must be positive");

  Certificate cert;
  cert.program = std::move(program_ptr);
  cert.disk_union = std::move(union_ptr);
  cert.timing = options.timing;
  cert.initial.center = program.start;
  cert.initial.half_widths.assign(n, 0.0);
  for (std::size_t i = 0; i < hw.size(); ++i) cert.initial.half_widths[i] = hw[i];
  cert.disturbance = disturbance;
  cert.sensor_error = sensor_error;
  cert.robot_radius = options.robot_radius;
  cert.case_json = options.case_json;

  const Flat flat = FlattenPlan(program);
  for (const auto& f : flat.frames) {
    Certificate::Frame cf;
    cf.interrupt = f.interrupt ? f.interrupt->ToString() : "";
    cf.T = f.T;
    cf.first = f.first;
    cf.last = f.last;
    cert.frames.push_back(cf);
  }

  if (options.disk_is_free) {
    for (std::size_t i = 0; i < disks.size(); ++i) {
      // The closed disk of radius r + robot radius, one ulp larger, must be free.
      const double r = NextUp(disks[i].radius + options.robot_radius);
      if (!options.disk_is_free(disks[i].center, r)) cert.unsafe_disks.push_back(static_cast<int>(i));
    }
    cert.collision_checked = cert.unsafe_disks.empty();
    cert.collision_check = cert.unsafe_disks.empty() ? "passed" : "failed";
    if (!cert.unsafe_disks.empty() && options.disks_must_be_free) {
      verify::Unknown unk;
      unk.atom = -1;
      unk.reason = "disk " + std::to_string(cert.unsafe_disks.front()) +
                   " (inflated by the robot radius) is not proven free of the world's obstacles";
      cert.unknown = unk;
      cert.verdict = Verdict::kUnknown;
      return cert;
    }
  }

  // Sensors: +infinity only where the executor reads that (no world) and the
  // timing follows the executor; otherwise any reading.
  const bool free_sensors = options.timing == Timing::kAny || options.sensing ||
                            options.sensor_bounds == SensorBounds::kAnyReading;
  const SensorRange sensors = free_sensors ? SensorRange::kAny : SensorRange::kInfinite;
  cert.any_reading = free_sensors;
  std::vector<AtomFlow> flows;
  flows.reserve(flat.atoms.size());
  for (const auto& a : flat.atoms) flows.emplace_back(program, a.atom, a.alpha, sensors, disturbance);
  Context ctx;
  ctx.program = &program;
  ctx.disks = &u;
  ctx.options = &options;
  ctx.flat = &flat;
  ctx.flows = &flows;
  ctx.sensor_value = free_sensors ? Interval(0.0, kInf) : Interval(kInf);
  ctx.deadline = Clock::now() + std::chrono::milliseconds(options.budget_ms);
  ctx.max_start_boxes = std::max(1, options.max_start_boxes);
  double rsum = 0;
  for (const auto& d : disks) rsum += d.radius;
  ctx.max_length = std::max(0.05, 0.5 * rsum / disks.size());

  const IBox initial = internal::InitialBox(cert.initial);
  CertifyPart(ctx, initial, cert.initial.is_point(), cert);
  if (cert.verdict == Verdict::kUnknown && !cert.initial.is_point() && options.max_initial_parts > 1) {
    // Subdivide the initial box, depth first; certified only if every part is.
    Certificate whole;
    whole.verdict = cert.verdict;
    whole.pieces = std::move(cert.pieces);
    whole.atoms = std::move(cert.atoms);
    whole.unknown = std::move(cert.unknown);
    cert.pieces.clear();
    cert.atoms.clear();
    cert.unknown.reset();
    cert.witness.reset();
    std::vector<std::pair<IBox, int>> stack;
    IBox a, b;
    const std::vector<double> weight = Sensitivities(program, cert.initial, options.sensing);
    const bool split = SplitPart(initial, cert.initial.half_widths, weight, a, b);
    int parts = split ? 2 : 1;
    if (split) {
      stack.emplace_back(std::move(b), 1);
      stack.emplace_back(std::move(a), 1);
    }
    bool all = split;
    std::optional<Certificate> failed;
    int done = 0;
    while (all && !stack.empty()) {
      auto [part, depth] = std::move(stack.back());
      stack.pop_back();
      Certificate pc;
      CertifyPart(ctx, part, false, pc);
      if (pc.verdict == Verdict::kCertified &&
          static_cast<int>(cert.pieces.size() + pc.pieces.size()) <= options.max_pieces) {
        AppendPart(cert, std::move(pc));
        ++done;
        continue;
      }
      if (pc.verdict == Verdict::kUnknown && depth < options.max_initial_depth &&
          parts < options.max_initial_parts && Clock::now() < ctx.deadline &&
          SplitPart(part, cert.initial.half_widths, weight, a, b)) {
        ++parts;
        stack.emplace_back(std::move(b), depth + 1);
        stack.emplace_back(std::move(a), depth + 1);
        continue;
      }
      all = false;
      failed = std::move(pc);
    }
    if (all) {
      cert.verdict = Verdict::kCertified;
      cert.initial_parts = done;
    } else {
      Certificate& f = failed ? *failed : whole;
      cert.verdict = Verdict::kUnknown;
      cert.pieces = std::move(f.pieces);
      cert.atoms = std::move(f.atoms);
      cert.unknown = std::move(f.unknown);
      if (!cert.unknown) {
        verify::Unknown unk;
        unk.reason = "the piece budget (max_pieces) ran out over the parts of the initial box";
        cert.unknown = unk;
      } else if (failed) {
        cert.unknown->reason += " (in a part of the initial box, after " + std::to_string(parts) + " parts)";
      }
      cert.initial_parts = parts;
    }
  }
  if (cert.verdict == Verdict::kUnknown && !cert.initial.is_point()) {
    // Clearly unsafe? Point starts (the centre, then corners) whose own
    // enclosure, switching decided for certain, leaves every disk.
    std::vector<std::vector<double>> points{cert.initial.center};
    std::vector<int> free_dims;
    for (int i = 0; i < n; ++i)
      if (cert.initial.half_widths[i] > 0) free_dims.push_back(i);
    const int corners = free_dims.size() > 4 ? 16 : 1 << free_dims.size();
    for (int c = 0; c < corners; ++c) {
      std::vector<double> p = cert.initial.center;
      for (std::size_t q = 0; q < free_dims.size() && q < 4; ++q) {
        const int i = free_dims[q];
        p[i] = (c >> q) & 1 ? initial[i].hi() : initial[i].lo();
      }
      points.push_back(std::move(p));
    }
    for (const auto& p : points) {
      if (Clock::now() > ctx.deadline + std::chrono::milliseconds(options.budget_ms / 4 + 1)) break;
      IBox box(n);
      for (int i = 0; i < n; ++i) box[i] = Interval(p[i]);
      Certificate pc;
      CertifyPart(ctx, box, true, pc);
      if (pc.verdict == Verdict::kViolated && pc.witness) {
        cert.verdict = Verdict::kViolated;
        cert.witness = std::move(pc.witness);
        cert.witness->start = p;
        cert.unknown.reset();
        break;
      }
    }
  }
  if (cert.witness && cert.witness->start.empty()) cert.witness->start = cert.initial.center;
  cert.min_margin = std::numeric_limits<double>::quiet_NaN();
  for (const auto& p : cert.pieces)
    cert.min_margin = std::isnan(cert.min_margin) ? p.margin : std::min(cert.min_margin, p.margin);
  if (cert.verdict != Verdict::kCertified) cert.pieces.shrink_to_fit();
  return cert;
}

}  // namespace mdle::verify
