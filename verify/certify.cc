// The certifier's search: enclose each atom over its whole time span from
// every start box, bisecting time where a piece's enclosure does not fit in
// one disk (and splitting the piece's (x, y) box over several disks), until
// every piece is proven inside, a point is proven outside, or the limits are
// reached.
#include "verify/certify.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "geometry/predicates.h"
#include "verify/enclosure.h"
#include "verify/search.h"

namespace mdle::verify {

using internal::AtomRun;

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

struct Cover {
  bool ok = false;
  std::vector<int> disks;
  double margin = kInf;
};

// Covers an (x, y) box by disks: one disk holding it whole (best margin), or
// halves covered recursively.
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
    if (std::find(out.disks.begin(), out.disks.end(), best) == out.disks.end())
      out.disks.push_back(best);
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
  if (!(std::isfinite(b.xmin) && std::isfinite(b.xmax) && std::isfinite(b.ymin) &&
        std::isfinite(b.ymax))) {
    c.ok = false;
    return c;
  }
  CoverBox(u, b, 6, c);
  if (c.ok) std::sort(c.disks.begin(), c.disks.end());
  return c;
}

double XYWidth(const IBox& b) { return std::max(b[0].width(), b[1].width()); }

enum class Outcome { kOk, kViolated, kUnknown };

class Search {
 public:
  Search(const automata::Program& p, const geometry::DiskUnion& u, const CertifyOptions& o,
         Certificate& cert, bool witness_allowed)
      : program_(p), union_(u), options_(o), cert_(cert), witness_allowed_(witness_allowed) {}

  // Encloses run k from start box j over [0, run.d_hi]; appends pieces; sets
  // *end to the end set (non-anytime runs).
  Outcome Atom(int k, const AtomRun& run, const AtomFlow& flow, int j, const IBox& start,
               IBox* end) {
    if (run.d_hi <= 0.0) {
      *end = start;
      if (Check(k, run, j, start, 0.0, 0.0)) return Outcome::kOk;
      if (Witness(k, run, start, 0.0)) return Outcome::kViolated;
      return Unknown(k, run, start, 0.0, 0.0, "the start set does not fit in the disks");
    }
    if (flow.closed_form()) {
      const double D = run.d_hi;
      // Initial pieces: at most pi/8 of turning and max_length_ of travel each.
      std::vector<Interval> u;
      flow.Controls(start, Interval(0.0, D), u);
      const double speed = u[0].mag();
      const double sweep = flow.Enclose(start, 0.0, D)[2].width() - start[2].width();
      const double pieces = std::max({1.0, std::ceil(sweep / (std::numbers::pi / 8)),
                                      std::ceil(speed * D / max_length_)});
      const int n = static_cast<int>(std::min(pieces, 1024.0));
      double t0 = 0.0;
      for (int i = 1; i <= n; ++i) {
        const double t1 = i == n ? D : D * i / n;
        if (const Outcome o = Bisect(k, run, flow, j, start, t0, t1, 0); o != Outcome::kOk) return o;
        t0 = t1;
      }
      if (!run.anytime) *end = flow.Enclose(start, run.d_lo, run.d_hi);
      return Outcome::kOk;
    }
    return Integrate(k, run, flow, j, start, end);
  }

  void set_max_length(double l) { max_length_ = l; }

 private:
  // Records the piece when its box is covered; otherwise leaves failure_ set
  // to what the caller should report if it cannot refine.
  bool Check(int k, const AtomRun& run, int j, const IBox& box, double t0, double t1) {
    const Cover c = CoverXY(union_, box);
    if (!c.ok) return false;
    Piece p;
    p.atom = k;
    p.start = j;
    p.t0 = t0;
    p.t1 = t1;
    p.lo = internal::Lows(box);
    p.hi = internal::Highs(box);
    p.disks = c.disks;
    p.margin = std::max(0.0, c.margin);
    cert_.pieces.push_back(std::move(p));
    (void)run;
    return true;
  }

  bool TooMany() const { return static_cast<int>(cert_.pieces.size()) >= options_.max_pieces; }

  // A tiny state box at time t that is proven outside every disk.
  bool Witness(int k, const AtomRun& run, const IBox& at, double t) {
    if (!witness_allowed_ || t > run.d_lo) return false;
    const geometry::Box b = internal::XYBox(at);
    if (!internal::BoxOutsideUnion(b, union_)) return false;
    verify::Witness w;
    w.atom = k;
    w.name = run.name;
    w.t = t;
    w.point = b.center();
    w.lo = internal::Lows(at);
    w.hi = internal::Highs(at);
    cert_.witness = w;
    return true;
  }

  Outcome Unknown(int k, const AtomRun& run, const IBox& box, double t0, double t1,
                  const std::string& reason) {
    verify::Unknown u;
    u.atom = k;
    u.name = run.name;
    u.t0 = t0;
    u.t1 = t1;
    u.lo = internal::Lows(box);
    u.hi = internal::Highs(box);
    u.width = XYWidth(box);
    u.reason = reason;
    cert_.unknown = u;
    return Outcome::kUnknown;
  }

  Outcome Bisect(int k, const AtomRun& run, const AtomFlow& flow, int j, const IBox& start,
                 double t0, double t1, int depth) {
    const IBox box = flow.Enclose(start, t0, t1);
    if (Check(k, run, j, box, t0, t1)) return Outcome::kOk;
    const double tm = t0 + 0.5 * (t1 - t0);
    if (witness_allowed_) {
      for (double t : {tm, t0, t1})
        if (Witness(k, run, flow.Enclose(start, t, t), t)) return Outcome::kViolated;
    }
    if (TooMany())
      return Unknown(k, run, box, t0, t1, "the piece budget (max_pieces) ran out");
    if (depth >= options_.max_depth || !(t0 < tm && tm < t1))
      return Unknown(k, run, box, t0, t1,
                     "the enclosure does not fit in the disks at the finest time subdivision");
    if (const Outcome o = Bisect(k, run, flow, j, start, t0, tm, depth + 1); o != Outcome::kOk)
      return o;
    return Bisect(k, run, flow, j, start, tm, t1, depth + 1);
  }

  Outcome Integrate(int k, const AtomRun& run, const AtomFlow& flow, int j, const IBox& start,
                    IBox* end) {
    std::vector<double> targets;
    if (run.d_lo > 0 && run.d_lo < run.d_hi) targets.push_back(run.d_lo);
    targets.push_back(run.d_hi);
    IBox X = start;
    double t = 0.0;
    double h = std::min(options_.max_step, run.d_hi);
    const std::size_t first = cert_.pieces.size();
    IBox at_lo;  // the step end at d_lo
    for (double target : targets) {
      while (t < target) {
        double t1 = std::min(t + h, target);
        if (target - t1 < 1e-3 * h) t1 = target;
        const auto step = flow.Advance(X, t, t1);
        if (step.ok && Check(k, run, j, step.apriori, t, t1)) {
          X = step.next;
          t = t1;
          h = std::min(options_.max_step, 2.0 * h);
          continue;
        }
        if (step.ok && witness_allowed_) {
          if (Witness(k, run, X, t)) return Outcome::kViolated;
          if (Witness(k, run, step.next, t1)) return Outcome::kViolated;
        }
        if (TooMany())
          return Unknown(k, run, step.ok ? step.apriori : X, t, t1,
                         "the piece budget (max_pieces) ran out");
        if (t1 - t <= options_.min_step) {
          if (witness_allowed_ && WitnessAhead(k, run, flow, start)) return Outcome::kViolated;
          return Unknown(k, run, step.ok ? step.apriori : X, t, t1,
                         step.ok ? "the validated enclosure does not fit in the disks at the "
                                   "smallest step"
                                 : "no a-priori enclosure at the smallest step");
        }
        h = 0.5 * (t1 - t);
      }
      if (target == run.d_lo || at_lo.empty()) at_lo = X;
    }
    if (!run.anytime) {
      // End set: the step end at d_lo, and the a-priori boxes of the steps
      // over [d_lo, d_hi] (the atom ends somewhere in there).
      IBox e = at_lo.empty() ? X : at_lo;
      for (std::size_t i = first; i < cert_.pieces.size(); ++i) {
        const Piece& p = cert_.pieces[i];
        if (p.t0 < run.d_lo || p.t0 >= run.d_hi) continue;
        e = Hull(e, internal::FromBounds(p.lo, p.hi));
      }
      *end = e;
    }
    return Outcome::kOk;
  }

  // Point start, stuck where the tube leaves the disks: integrate the atom
  // again from its start box with steps of max_step / 16 (the enclosure's
  // width falls with the step squared), without asking for cover, up to
  // d_lo, looking for a step end proven outside every disk.
  bool WitnessAhead(int k, const AtomRun& run, const AtomFlow& flow, IBox X) {
    const double h_max = options_.max_step / 16;
    int budget = static_cast<int>(std::min(4096.0, 2.0 * run.d_lo / h_max + 64));
    double t = 0.0, h = h_max;
    while (t < run.d_lo && budget-- > 0) {
      const double t1 = std::min(t + h, run.d_lo);
      const auto step = flow.Advance(X, t, t1);
      if (!step.ok) {
        h *= 0.5;
        if (h < options_.min_step) return false;
        continue;
      }
      if (Witness(k, run, step.next, t1)) return true;
      X = step.next;
      t = t1;
      if (!(XYWidth(X) < 1e-2)) return false;  // too coarse for a witness
      h = std::min(h_max, 2.0 * h);
    }
    return false;
  }

  const automata::Program& program_;
  const geometry::DiskUnion& union_;
  const CertifyOptions& options_;
  Certificate& cert_;
  bool witness_allowed_;
  double max_length_ = 0.5;
};

// Hulls of consecutive groups of boxes: at most `max` boxes.
std::vector<IBox> MergeBoxes(const std::vector<IBox>& boxes, int max) {
  std::vector<IBox> out;
  const std::size_t m = boxes.size();
  if (m == 0) return out;
  const std::size_t g = (m + max - 1) / max;
  for (std::size_t i = 0; i < m; i += g) {
    IBox b = boxes[i];
    for (std::size_t q = i + 1; q < std::min(m, i + g); ++q) b = Hull(b, boxes[q]);
    out.push_back(std::move(b));
  }
  return out;
}

// Any timing: the boxes of the atom's pieces (from `first`) that may hold
// its end state, per start box (internal::RefinedEndBoxes).
std::vector<IBox> EndBoxes(const automata::Program& program, const AtomRun& run,
                           const AtomFlow& flow, const std::vector<IBox>& starts,
                           const Interval& sensor_value, double tol,
                           const std::vector<Piece>& pieces, std::size_t first) {
  std::vector<IBox> all;
  for (std::size_t i = first; i < pieces.size(); ++i)
    all.push_back(internal::FromBounds(pieces[i].lo, pieces[i].hi));
  std::vector<IBox> out;
  for (std::size_t i = 0; i < all.size();) {
    std::size_t e = i;
    std::vector<internal::TubePiece> tube;
    const int j = pieces[first + i].start;
    while (e < all.size() && pieces[first + e].start == j) {
      tube.push_back({pieces[first + e].t0, pieces[first + e].t1, &all[e]});
      ++e;
    }
    for (auto& b : internal::RefinedEndBoxes(program, run, flow, starts[j], sensor_value, tube, tol))
      out.push_back(std::move(b));
    i = e;
  }
  return out;
}

// The atom sequence from one start box (one part of the initial set): every
// atom enclosed from each of its start boxes, the end sets passed on. Fills
// `out`'s pieces, atoms, verdict, witness and unknown.
struct PartContext {
  const automata::Program* program = nullptr;
  const geometry::DiskUnion* disks = nullptr;
  const CertifyOptions* options = nullptr;
  const std::vector<AtomRun>* runs = nullptr;
  const std::vector<AtomFlow>* flows = nullptr;
  bool witness_allowed = false;
  double max_length = 0.5;
  Interval sensor_value;  ///< what the enclosures read for a sensor
};

void CertifyPart(const PartContext& ctx, const IBox& initial, Certificate& out) {
  const CertifyOptions& options = *ctx.options;
  const auto& runs = *ctx.runs;
  Search search(*ctx.program, *ctx.disks, options, out, ctx.witness_allowed);
  search.set_max_length(ctx.max_length);
  std::vector<IBox> starts{initial};
  out.verdict = Verdict::kCertified;
  for (int k = 0; k < static_cast<int>(runs.size()); ++k) {
    const AtomRun& run = runs[k];
    const AtomFlow& flow = (*ctx.flows)[k];
    AtomRow row;
    row.atom = k;
    row.name = run.name;
    row.alpha = run.alpha;
    row.beta = run.beta;
    row.t_lo = run.d_lo;
    row.t_hi = run.d_hi;
    row.anytime = run.anytime;
    row.ended_by = run.ended_by;
    row.duration = run.duration;
    for (const auto& s : starts) {
      row.start_lo.push_back(internal::Lows(s));
      row.start_hi.push_back(internal::Highs(s));
    }
    const std::size_t first = out.pieces.size();
    std::vector<IBox> next;
    Outcome outcome = Outcome::kOk;
    for (int j = 0; j < static_cast<int>(starts.size()) && outcome == Outcome::kOk; ++j) {
      IBox end;
      outcome = search.Atom(k, run, flow, j, starts[j], &end);
      if (outcome == Outcome::kOk && !run.anytime) next.push_back(std::move(end));
    }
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
    if (run.anytime) {
      next = MergeBoxes(EndBoxes(*ctx.program, run, flow, starts, ctx.sensor_value,
                                 options.interrupt_tol, out.pieces, first),
                        std::max(1, options.max_start_boxes));
    } else if (static_cast<int>(next.size()) > std::max(1, options.max_start_boxes)) {
      std::vector<IBox> merged;
      const std::size_t g = (next.size() + options.max_start_boxes - 1) / options.max_start_boxes;
      for (std::size_t i = 0; i < next.size(); i += g) {
        IBox b = next[i];
        for (std::size_t q = i + 1; q < std::min(next.size(), i + g); ++q) b = Hull(b, next[q]);
        merged.push_back(std::move(b));
      }
      next = std::move(merged);
    }
    starts = std::move(next);
  }
}

// Bisects an initial box part that did not certify: the component widest
// relative to the initial set's half width, at its midpoint (the halves share
// the midpoint exactly, so they cover the part). False when it cannot split.
// `weight[i]` scales component i's width by how far it moves the (x, y)
// trajectory (see Sensitivities); the widest weighted component is split.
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

// How far (in (x, y), per unit) moving the start along component i moves the
// trajectory: floating-point runs of the executor from the centre and from
// the centre + h_i e_i, the largest gap over their common samples. Only a
// heuristic for choosing which component to split (never part of a proof).
std::vector<double> Sensitivities(const automata::Program& program, const InitialSet& set,
                                  const automata::SensingFunction& sensing) {
  const std::size_t n = set.center.size();
  std::vector<double> weight(n, 1.0);
  try {
    automata::ExecuteOptions eo;
    eo.sensing = sensing;
    eo.sample_dt = 0.05;
    eo.start = set.center;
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
    std::fill(weight.begin(), weight.end(), 1.0);  // plain widths
  }
  return weight;
}

// Appends a part's atoms and pieces to `cert`: start indices are offset by
// the start boxes the earlier parts listed for the same atom.
void AppendPart(Certificate& cert, Certificate&& part) {
  std::vector<int> offset(part.atoms.size(), 0);
  for (std::size_t k = 0; k < part.atoms.size(); ++k) {
    AtomRow& src = part.atoms[k];
    if (k >= cert.atoms.size()) {
      cert.atoms.push_back(std::move(src));
      continue;
    }
    AtomRow& row = cert.atoms[k];
    offset[k] = static_cast<int>(row.start_lo.size());
    for (std::size_t i = 0; i < src.start_lo.size(); ++i) {
      row.start_lo.push_back(std::move(src.start_lo[i]));
      row.start_hi.push_back(std::move(src.start_hi[i]));
    }
    row.pieces += src.pieces;
    if (!std::isnan(src.margin))
      row.margin = std::isnan(row.margin) ? src.margin : std::min(row.margin, src.margin);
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
  MDLE_THROW_UNLESS(union_ptr != nullptr && !union_ptr->empty(), SourceLocation{}.Field("disks"),
                    "there are no disks");
  const geometry::DiskUnion& u = *union_ptr;
  const std::vector<geometry::Disk>& disks = u.disks();
  const auto& hw = options.initial_half_widths;
  MDLE_THROW_UNLESS(hw.empty() || hw.size() == 3 || static_cast<int>(hw.size()) == n,
                    SourceLocation{}.Field("initial_box"),
                    "the initial box takes dx,dy,dtheta or one half width per state component");
  for (double h : hw)
    MDLE_THROW_UNLESS(std::isfinite(h) && h >= 0, SourceLocation{}.Field("initial_box"),
                      "half widths must be finite and non-negative");
  MDLE_THROW_UNLESS(options.interrupt_tol >= 0 && std::isfinite(options.interrupt_tol),
                    SourceLocation{}.Field("interrupt_tol"), "interrupt_tol must be >= 0");

  Certificate cert;
  cert.program = std::move(program_ptr);
  cert.disk_union = std::move(union_ptr);
  cert.timing = options.timing;
  cert.interrupt_tol = options.interrupt_tol;
  cert.initial.center = program.start;
  cert.initial.half_widths.assign(n, 0.0);
  for (std::size_t i = 0; i < hw.size(); ++i) cert.initial.half_widths[i] = hw[i];
  cert.robot_radius = options.robot_radius;
  cert.case_json = options.case_json;

  if (options.disk_is_free) {
    cert.collision_checked = true;
    for (std::size_t i = 0; i < disks.size(); ++i) {
      // Robot body: the closed disk of radius r + robot radius around the
      // disk's centre must be free; the open disk one ulp larger is checked.
      const double r = NextUp(disks[i].radius + options.robot_radius);
      if (!options.disk_is_free(disks[i].center, r)) {
        verify::Unknown unk;
        unk.atom = -1;
        unk.reason = "disk " + std::to_string(i) + " (inflated by the robot radius) is not proven "
                     "free of the world's obstacles";
        cert.unknown = unk;
        cert.verdict = Verdict::kUnknown;
        return cert;
      }
    }
  }

  const auto runs = internal::AtomRuns(program, options.timing, program.start, options.sensing,
                                       options.interrupt_tol);
  cert.durations.reserve(runs.size());
  cert.ended_by.reserve(runs.size());
  for (const auto& r : runs) {
    cert.durations.push_back(r.duration);
    cert.ended_by.push_back(r.ended_by);
  }
  // With sensing (a world) the readings are finite: +infinity would be unsound.
  const SensorRange sensors =
      options.sensor_bounds == SensorBounds::kNone && !options.sensing ? SensorRange::kInfinite
                                                                       : SensorRange::kAny;
  std::vector<AtomFlow> flows;
  flows.reserve(runs.size());
  for (const auto& r : runs) flows.emplace_back(program, r.atom, r.alpha, sensors);
  PartContext ctx;
  ctx.program = &program;
  ctx.disks = &u;
  ctx.options = &options;
  ctx.runs = &runs;
  ctx.flows = &flows;
  // Witnesses only from a point start: from a box, a point proven outside
  // need not be reached by any trajectory.
  ctx.witness_allowed = options.timing == Timing::kExecuted && cert.initial.is_point();
  ctx.sensor_value = sensors == SensorRange::kInfinite ? Interval(kInf) : Interval(0.0, kInf);
  double rsum = 0;
  for (const auto& d : disks) rsum += d.radius;
  ctx.max_length = std::max(0.05, 0.5 * rsum / disks.size());

  const IBox initial = internal::InitialBox(cert.initial);
  CertifyPart(ctx, initial, cert);
  if (cert.verdict == Verdict::kUnknown && !cert.initial.is_point() && options.max_initial_parts > 1) {
    // Subdivide the initial box, depth first; certified only if every part is.
    Certificate whole_failure;
    whole_failure.verdict = cert.verdict;
    whole_failure.pieces = std::move(cert.pieces);
    whole_failure.atoms = std::move(cert.atoms);
    whole_failure.unknown = std::move(cert.unknown);
    cert.pieces.clear();
    cert.atoms.clear();
    cert.unknown.reset();
    cert.witness.reset();
    std::vector<std::pair<IBox, int>> stack;  // (part, depth)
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
      CertifyPart(ctx, part, pc);
      if (pc.verdict == Verdict::kCertified &&
          static_cast<int>(cert.pieces.size() + pc.pieces.size()) <= options.max_pieces) {
        AppendPart(cert, std::move(pc));
        ++done;
        continue;
      }
      if (pc.verdict == Verdict::kUnknown && depth < options.max_initial_depth &&
          parts < options.max_initial_parts && SplitPart(part, cert.initial.half_widths, weight, a, b)) {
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
      // Report the part that did not go through (or the whole box).
      Certificate& f = failed ? *failed : whole_failure;
      cert.verdict = f.verdict == Verdict::kCertified ? Verdict::kUnknown : f.verdict;
      cert.pieces = std::move(f.pieces);
      cert.atoms = std::move(f.atoms);
      cert.witness = std::move(f.witness);
      cert.unknown = std::move(f.unknown);
      if (!cert.unknown) {
        verify::Unknown unk;
        unk.reason = "the piece budget (max_pieces) ran out over the parts of the initial box";
        cert.unknown = unk;
      } else if (failed) {
        cert.unknown->reason += " (in a part of the initial box, after " + std::to_string(parts) +
                                " parts)";
      }
      cert.initial_parts = parts;
    }
  }
  cert.min_margin = std::numeric_limits<double>::quiet_NaN();
  for (const auto& p : cert.pieces)
    cert.min_margin = std::isnan(cert.min_margin) ? p.margin : std::min(cert.min_margin, p.margin);
  if (cert.verdict != Verdict::kCertified) cert.pieces.shrink_to_fit();
  return cert;
}

}  // namespace mdle::verify
