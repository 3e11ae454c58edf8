#include "verify/search.h"

#include <algorithm>
#include <limits>

namespace mdle::verify::internal {

namespace {

// The longest a behaviour can run: its timer, or its items' timers added up.
double MaxDuration(const automata::Program& p, const automata::Behaviour& b) {
  double sum = 0.0;
  for (const auto& item : b.items)
    sum += item.is_atom() ? item.atom.beta * p.alphabet[item.atom.atom].T
                          : MaxDuration(p, *item.behaviour);
  return b.T ? std::min(*b.T, sum) : sum;
}

// `frames`: the enclosing frames that may cut an atom, innermost first, with
// the frame time that may have passed before the current item.
void Flatten(const automata::Program& p, const automata::Behaviour& b,
             std::vector<AtomRun::Frame> frames, std::vector<AtomRun>& out) {
  if (b.interrupt || b.T) {
    AtomRun::Frame f;
    f.interrupt = b.interrupt ? &*b.interrupt : nullptr;
    if (b.T) f.T = *b.T;
    frames.insert(frames.begin(), f);
  }
  for (const auto& item : b.items) {
    double length = 0.0;
    if (!item.is_atom()) {
      Flatten(p, *item.behaviour, frames, out);
      length = MaxDuration(p, *item.behaviour);
    } else {
      const auto& a = p.alphabet[item.atom.atom];
      AtomRun r;
      r.atom = item.atom.atom;
      r.name = a.name;
      r.alpha = item.atom.alpha;
      r.beta = item.atom.beta;
      const double bt = r.beta * a.T;
      r.anytime = !frames.empty() || a.interrupt.has_value();
      r.frames = frames;
      r.d_lo = r.anytime ? 0.0 : NextDown(bt);
      r.d_hi = NextUp(bt);
      r.ended_by = r.anytime ? "any" : "timer";
      r.duration = bt;
      out.push_back(std::move(r));
      length = bt;
    }
    for (auto& f : frames) f.offset_max += length;
  }
}

}  // namespace

std::vector<AtomRun> AtomRuns(const automata::Program& program, Timing timing,
                              const std::vector<double>& start,
                              const automata::SensingFunction& sensing, double interrupt_tol) {
  std::vector<AtomRun> runs;
  if (timing == Timing::kAny) {
    std::vector<AtomRun::Frame> frames;
    if (program.plan.interrupt || program.plan.T) {
      AtomRun::Frame f;
      f.interrupt = program.plan.interrupt ? &*program.plan.interrupt : nullptr;
      if (program.plan.T) f.T = *program.plan.T;
      frames.push_back(f);
    }
    for (const auto& b : program.plan.behaviours) {
      Flatten(program, b, frames, runs);
      const double length = MaxDuration(program, b);
      for (auto& f : frames) f.offset_max += length;
    }
    return runs;
  }
  automata::ExecuteOptions eo;
  eo.sensing = sensing;
  eo.interrupt_tol = interrupt_tol;
  eo.start = start;
  const automata::ExecutionResult result = automata::Execute(program, eo);
  for (const auto& ea : result.atoms) {
    AtomRun r;
    r.atom = ea.atom;
    r.name = ea.name;
    r.alpha = ea.alpha;
    r.beta = ea.beta;
    r.duration = ea.duration;
    r.ended_by = automata::to_string(ea.ended_by);
    const double d = ea.duration;
    const double bt = ea.beta * program.alphabet[ea.atom].T;
    switch (ea.ended_by) {
      case automata::EndedBy::kSkipped:
        r.d_lo = r.d_hi = 0.0;
        break;
      case automata::EndedBy::kTimer:
        r.d_lo = NextDown(d);
        r.d_hi = NextUp(d);
        break;
      default: {
        // Located to interrupt_tol (or cut by a rounded timer): widen.
        const double tol = std::max(interrupt_tol, 1e-12 * (1.0 + d));
        r.d_lo = std::max(0.0, NextDown(d - tol));
        r.d_hi = std::max(NextUp(d), std::min(NextUp(d + tol), NextUp(bt)));
        break;
      }
    }
    runs.push_back(std::move(r));
  }
  return runs;
}

std::vector<char> EndPieces(const automata::Program& program, const AtomRun& run,
                            const Interval& sensor_value, const std::vector<TubePiece>& pieces,
                            double tol) {
  std::vector<char> end(pieces.size(), 1);
  const auto& atom = program.alphabet[run.atom];
  if (!run.anytime || pieces.empty()) return end;
  const automata::PlanSlots slots(*program.model);
  const int n = program.model->num_states();
  // Where a condition that ends the atom may hold: its margin's upper bound
  // is not < 0; or where a frame's timer may run out.
  // Where one certainly holds over the whole piece (`must`).
  std::vector<char> may(pieces.size(), 0), must(pieces.size(), 0);
  std::vector<Interval> values(slots.size, sensor_value);
  for (std::size_t q = 0; q < pieces.size(); ++q) {
    const Interval t(pieces[q].t0, pieces[q].t1);
    for (int i = 0; i < n; ++i) values[slots.state + i] = (*pieces[q].box)[i];
    bool m = false, certain = false;
    auto condition = [&](const automata::Expression& e, const Interval& at) {
      values[slots.t] = at;
      const Interval margin = e.Margin<Interval>(values);
      m = m || !(margin.hi() < 0.0);
      certain = certain || margin.lo() > 0.0;
    };
    if (atom.interrupt) condition(*atom.interrupt, t);
    for (const auto& f : run.frames) {
      // Frame time: the atom's plus what passed in the frame before it.
      const Interval ft = t + Interval(0.0, f.offset_max);
      if (!(ft.hi() < NextDown(f.T * (1.0 - 1e-9)))) m = true;
      if (ft.lo() > NextUp(f.T * (1.0 + 1e-9))) certain = true;
      if (f.interrupt) condition(*f.interrupt, ft);
    }
    may[q] = m;
    must[q] = certain;
  }
  // The timer: the atom's T = duration, enclosed in [NextDown, NextUp].
  const double timer = NextDown(run.duration);
  const double w = std::max(tol, 0.0);
  // An end at t in [t_c, t_c + tol] (the executor locates crossings to tol),
  // t_c in a may-hold piece p, lies in a piece q with p.t0 <= q.t1 and
  // q.t0 <= p.t1 + tol; in time order only p <= q need checking (a later p
  // touching q at q.t1 holds that state itself).
  double reach = -std::numeric_limits<double>::infinity();  // max p.t1 + tol, may-hold p <= q
  for (std::size_t q = 0; q < pieces.size(); ++q) {
    if (may[q]) reach = std::max(reach, NextUp(pieces[q].t1 + w));
    end[q] = pieces[q].t1 >= timer || reach >= pieces[q].t0;
  }
  // A condition that holds over every piece from p to the atom's timer has
  // ended the atom by p.t0 + tol: the executor sees it hold at its next step
  // end (the timer at the latest) and locates the first crossing before p.t0.
  std::size_t suffix = pieces.size();
  while (suffix > 0 && must[suffix - 1]) --suffix;
  if (suffix < pieces.size()) {
    const double cut = NextUp(pieces[suffix].t0 + w);
    for (std::size_t q = 0; q < pieces.size(); ++q)
      if (pieces[q].t0 > cut) end[q] = 0;
  }
  // Skipped because a frame ended during an earlier item: the atom ends where
  // it starts. (First in all its frames, a skip at the start is the
  // condition holding there: `may` at the first piece.)
  for (const auto& f : run.frames)
    if (f.offset_max > 0) end[0] = 1;
  return end;
}

std::vector<IBox> RefinedEndBoxes(const automata::Program& program, const AtomRun& run,
                                  const AtomFlow& flow, const IBox& start,
                                  const Interval& sensor_value,
                                  const std::vector<TubePiece>& tube, double tol, int parts) {
  const std::vector<char> keep = EndPieces(program, run, sensor_value, tube, tol);
  std::vector<IBox> out;
  if (!flow.closed_form() || parts <= 1) {
    for (std::size_t q = 0; q < tube.size(); ++q)
      if (keep[q]) out.push_back(*tube[q].box);
    return out;
  }
  std::vector<IBox> boxes;
  std::vector<std::pair<double, double>> times;
  boxes.reserve(tube.size() * parts);
  for (std::size_t q = 0; q < tube.size(); ++q) {
    const double t0 = tube[q].t0, t1 = tube[q].t1;
    if (!keep[q] || !(t0 < t1)) {
      boxes.push_back(*tube[q].box);
      times.emplace_back(t0, t1);
      continue;
    }
    double a = t0;
    for (int i = 1; i <= parts; ++i) {
      const double b = i == parts ? t1 : std::clamp(t0 + (t1 - t0) * i / parts, a, t1);
      IBox box = flow.Enclose(start, a, b);
      // Both enclose the same states: keep their intersection.
      for (std::size_t k = 0; k < box.size(); ++k)
        if (box[k].Intersects((*tube[q].box)[k])) box[k] = box[k].Intersect((*tube[q].box)[k]);
      boxes.push_back(std::move(box));
      times.emplace_back(a, b);
      a = b;
    }
  }
  std::vector<TubePiece> fine(boxes.size());
  for (std::size_t q = 0; q < boxes.size(); ++q)
    fine[q] = {times[q].first, times[q].second, &boxes[q]};
  const std::vector<char> sifted = EndPieces(program, run, sensor_value, fine, tol);
  for (std::size_t q = 0; q < fine.size(); ++q)
    if (sifted[q]) out.push_back(boxes[q]);
  return out;
}

IBox InitialBox(const InitialSet& set) {
  IBox b(set.center.size());
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double h = i < set.half_widths.size() ? set.half_widths[i] : 0.0;
    if (h == 0.0) {
      b[i] = Interval(set.center[i]);
    } else {
      b[i] = Interval(NextDown(set.center[i] - h), NextUp(set.center[i] + h));
    }
  }
  return b;
}

geometry::Box XYBox(const IBox& b) {
  return geometry::Box{b[0].lo(), b[1].lo(), b[0].hi(), b[1].hi()};
}

double MarginLower(const geometry::Box& b, const geometry::Disk& d) {
  const Interval cx(d.center.x()), cy(d.center.y());
  const Interval ex = Max(Abs(Interval(b.xmin) - cx), Abs(Interval(b.xmax) - cx));
  const Interval ey = Max(Abs(Interval(b.ymin) - cy), Abs(Interval(b.ymax) - cy));
  const Interval m = Interval(d.radius) - Sqrt(Sqr(ex) + Sqr(ey));
  return m.lo();
}

bool BoxInDisk(const geometry::Box& b, const geometry::Disk& d) {
  if (!(std::isfinite(b.xmin) && std::isfinite(b.xmax) && std::isfinite(b.ymin) &&
        std::isfinite(b.ymax)))
    return false;
  if (MarginLower(b, d) > 0) return true;
  // The disk is convex: the box is in it iff its four corners are (exact).
  return geometry::PointInDisk({b.xmin, b.ymin}, d) && geometry::PointInDisk({b.xmax, b.ymin}, d) &&
         geometry::PointInDisk({b.xmin, b.ymax}, d) && geometry::PointInDisk({b.xmax, b.ymax}, d);
}

bool BoxOutsideUnion(const geometry::Box& b, const geometry::DiskUnion& u) {
  if (!(std::isfinite(b.xmin) && std::isfinite(b.xmax) && std::isfinite(b.ymin) &&
        std::isfinite(b.ymax)))
    return false;
  for (int i : u.Candidates(b)) {
    const auto& d = u.disks()[i];
    // Distance from the centre to the box's nearest point, outward.
    auto gap = [](double lo, double hi, double c) {
      if (c < lo) return Interval(lo) - Interval(c);
      if (c > hi) return Interval(c) - Interval(hi);
      return Interval(0.0);
    };
    const Interval gx = gap(b.xmin, b.xmax, d.center.x());
    const Interval gy = gap(b.ymin, b.ymax, d.center.y());
    if (!((Sqr(gx) + Sqr(gy)).lo() > Sqr(Interval(d.radius)).hi())) return false;
  }
  return true;
}

std::vector<double> Lows(const IBox& b) {
  std::vector<double> r(b.size());
  for (std::size_t i = 0; i < b.size(); ++i) r[i] = b[i].lo();
  return r;
}
std::vector<double> Highs(const IBox& b) {
  std::vector<double> r(b.size());
  for (std::size_t i = 0; i < b.size(); ++i) r[i] = b[i].hi();
  return r;
}
IBox FromBounds(const std::vector<double>& lo, const std::vector<double>& hi) {
  IBox b(lo.size());
  for (std::size_t i = 0; i < lo.size(); ++i) b[i] = Interval(lo[i], hi[i]);
  return b;
}

}  // namespace mdle::verify::internal
