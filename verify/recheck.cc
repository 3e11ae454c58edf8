// The independent re-check of an mdle-cert/2 document. It trusts the plan,
// the disks, the initial set, the disturbance, the timing (and the case, for
// sensors) and nothing else. It flattens the plan itself, re-derives every
// atom's enclosures over the listed time partition, decides itself on each
// piece which conditions may or must end the atom, derives the switching
// sets from its own enclosures, and checks that the listed start sets of the
// next atom contain them; that the listed pieces cover every atom from time
// 0 without a gap up to where it ends; and that each box lies in its listed
// disks with the geometry library's exact BoxInUnion (not the certifier's
// cover search). It shares with the certifier only the interval arithmetic,
// the atom enclosures (verify/enclosure.h) and the exact predicates; the
// plan's semantics (frames, switching, skipping, coverage) are its own code.
#include <algorithm>
#include <limits>
#include <map>

#include "automata/plan_io.h"
#include "geometry/disks.h"
#include "geometry/sensors.h"
#include "geometry/world.h"
#include "verify/certify.h"
#include "verify/enclosure.h"
#include "verify/search.h"

namespace mdle::verify {

namespace {

using nlohmann::json;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<double> Numbers(const json& j, const SourceLocation& where) {
  MDLE_THROW_UNLESS(j.is_array(), where, "must be an array of numbers");
  std::vector<double> out;
  for (const auto& v : j) {
    MDLE_THROW_UNLESS(v.is_number(), where, "must be an array of numbers");
    out.push_back(v.get<double>());
  }
  return out;
}

double ReadNumber(const json& j, const SourceLocation& where) {
  MDLE_THROW_UNLESS(j.is_number(), where, "expected a number, got " + std::string(j.type_name()));
  return j.get<double>();
}

// A box [[lo, hi], ...] of n components, finite bounds: bad input otherwise.
IBox ReadBox(const json& j, int n, const SourceLocation& where) {
  MDLE_THROW_UNLESS(j.is_array() && static_cast<int>(j.size()) == n, where,
                    "expected " + std::to_string(n) + " [lo, hi] pairs");
  IBox out(n);
  for (int i = 0; i < n; ++i) {
    const SourceLocation w = where.Field("[" + std::to_string(i) + "]");
    const auto& c = j[i];
    MDLE_THROW_UNLESS(c.is_array() && c.size() == 2, w, "expected [lo, hi]");
    const double lo = ReadNumber(c[0], w.Field("[0]")), hi = ReadNumber(c[1], w.Field("[1]"));
    MDLE_THROW_UNLESS(std::isfinite(lo) && std::isfinite(hi) && lo <= hi, w, "expected finite lo <= hi");
    out[i] = Interval(lo, hi);
  }
  return out;
}

int ReadIndex(const json& j, const SourceLocation& where) {
  MDLE_THROW_UNLESS(j.is_number_integer() && j.get<long long>() >= 0 && j.get<long long>() < (1LL << 30),
                    where, "expected an index >= 0");
  return j.get<int>();
}


bool InBox(const IBox& inner, const IBox& outer) { return Contains(outer, inner); }

// The box b lies in the union of `boxes`: in one of them, or, split at a face
// of one that cuts it, each half does (at most `budget` splits).
bool CoveredBy(const IBox& b, const std::vector<const IBox*>& boxes, int& budget) {
  for (const IBox* s : boxes)
    if (InBox(b, *s)) return true;
  for (const IBox* s : boxes) {
    for (std::size_t i = 0; i < b.size() && i < s->size(); ++i) {
      for (double c : {(*s)[i].lo(), (*s)[i].hi()}) {
        if (!(b[i].lo() < c && c < b[i].hi())) continue;
        if (--budget < 0) return false;
        IBox lo = b, hi = b;
        lo[i] = Interval(b[i].lo(), c);
        hi[i] = Interval(c, b[i].hi());
        return CoveredBy(lo, boxes, budget) && CoveredBy(hi, boxes, budget);
      }
    }
  }
  return false;
}

// The plan's frames (behaviours and plan with an interrupt or timer, in
// pre-order) and atoms, as recheck reads the semantics.
struct RFrame {
  const automata::Expression* interrupt = nullptr;
  double T = kInf;
  int first = 0, last = -1;
};
struct RAtom {
  int atom = 0;
  double alpha = 1, bt = 0;
  std::vector<int> frames;
};

void Walk(const automata::Program& p, const automata::Behaviour& b, std::vector<int> frames,
          std::vector<RFrame>& fs, std::vector<RAtom>& as) {
  int id = -1;
  if (b.interrupt || b.T) {
    id = static_cast<int>(fs.size());
    fs.push_back({b.interrupt ? &*b.interrupt : nullptr, b.T ? *b.T : kInf, static_cast<int>(as.size()), -1});
    frames.push_back(id);
  }
  for (const auto& item : b.items) {
    if (item.is_atom()) {
      as.push_back({item.atom.atom, item.atom.alpha, item.atom.beta * p.alphabet[item.atom.atom].T, frames});
    } else {
      Walk(p, *item.behaviour, frames, fs, as);
    }
  }
  if (id >= 0) fs[id].last = static_cast<int>(as.size()) - 1;
}

// A set of trajectories entering an atom: the states in `x` (where `on`,
// when set, says which of them can be there: those where the margin of the
// condition that ended the previous atom is 0, or >= 0 at an end at time 0).
struct RSym {
  IBox x;
  std::map<int, Interval> clock;  ///< per frame id
  int ended = -1;
  const automata::Expression* on = nullptr;
  Interval on_t;
  bool on_zero = false;
};

// No state of `b` can be in the set `s` stands for (its condition's margin
// certainly excludes 0, or is certainly < 0 for an end at time 0).
bool Excluded(const automata::Program& p, const RSym& s, const IBox& b, const Interval& sensor) {
  if (s.on == nullptr) return false;
  const automata::PlanSlots slots(*p.model);
  std::vector<Interval> v(slots.size, sensor);
  for (int i = 0; i < p.model->num_states(); ++i) v[slots.state + i] = b[i];
  v[slots.t] = s.on_t;
  const Interval m = s.on->Margin<Interval>(v);
  return m.hi() < 0 || (s.on_zero && m.lo() > 0);
}

// The part of s that can hold states lies in the union of `boxes`: b is
// inside one of them, or the condition excludes it, or, cut at a face of a
// box that crosses it (else halved), each part is (at most `budget` cuts).
bool SetCoveredBy(const automata::Program& p, const RSym& s, const IBox& b,
                  const std::vector<const IBox*>& boxes, const Interval& sensor, int& budget) {
  for (const IBox* c : boxes)
    if (InBox(b, *c)) return true;
  if (Excluded(p, s, b, sensor)) return true;
  if (--budget < 0) return false;
  auto cut = [&](std::size_t i, double at) {
    IBox lo = b, hi = b;
    lo[i] = Interval(b[i].lo(), at);
    hi[i] = Interval(at, b[i].hi());
    return SetCoveredBy(p, s, lo, boxes, sensor, budget) && SetCoveredBy(p, s, hi, boxes, sensor, budget);
  };
  for (const IBox* c : boxes) {
    bool overlaps = true;
    for (std::size_t i = 0; i < b.size(); ++i) overlaps = overlaps && b[i].Intersects((*c)[i]);
    if (!overlaps) continue;
    for (std::size_t i = 0; i < b.size(); ++i)
      for (double at : {(*c)[i].lo(), (*c)[i].hi()})
        if (b[i].lo() < at && at < b[i].hi()) return cut(i, at);
  }
  int widest = -1;
  double w = 0;
  for (std::size_t i = 0; i < b.size(); ++i)
    if (b[i].width() > w) {
      w = b[i].width();
      widest = static_cast<int>(i);
    }
  if (widest < 0) return false;
  const double mid = b[widest].lo() + 0.5 * (b[widest].hi() - b[widest].lo());
  if (!(mid > b[widest].lo() && mid < b[widest].hi())) return false;
  return cut(widest, mid);
}

// May / must of every condition that ends atom `a` over box B, times [t0, t1].
struct RFlags {
  std::vector<int> may;  ///< -1: the atom's own; else the frame id
  std::vector<int> by_timer;  ///< the frames in `may` whose timer may run out
  bool must = false;
};

RFlags Decide(const automata::Program& p, const std::vector<RFrame>& fs, const RAtom& a,
              const IBox& B, double t0, double t1, const std::map<int, Interval>& clock,
              const Interval& sensor) {
  const automata::PlanSlots slots(*p.model);
  std::vector<Interval> v(slots.size, sensor);
  for (int i = 0; i < p.model->num_states(); ++i) v[slots.state + i] = B[i];
  RFlags r;
  auto check = [&](const automata::Expression& e, const Interval& t, int who) {
    v[slots.t] = t;
    const Interval m = e.Margin<Interval>(v);
    if (!(m.hi() < 0)) r.may.push_back(who);
    if (m.lo() > 0) r.must = true;
  };
  const Interval t(t0, t1);
  if (p.alphabet[a.atom].interrupt) check(*p.alphabet[a.atom].interrupt, t, -1);
  for (int f : a.frames) {
    const Interval c = clock.at(f);
    if (fs[f].interrupt) check(*fs[f].interrupt, c + t, f);
    if (std::isfinite(fs[f].T)) {
      const Interval tau = Interval(fs[f].T) - c;
      if (!(tau.hi() < t0) && !(tau.lo() > t1)) {
        if (std::find(r.may.begin(), r.may.end(), f) == r.may.end()) r.may.push_back(f);
        r.by_timer.push_back(f);
      }
      if (tau.hi() <= t0) r.must = true;
    }
  }
  return r;
}

struct ListedPiece {
  int index = 0;
  double t0 = 0, t1 = 0;
  IBox box;
  std::vector<int> disks;
  double margin = 0;
};

struct ListedStart {
  IBox box;
  std::vector<Interval> clocks;  ///< per frame of the atom
  int ended = -1;
};

RecheckResult RecheckDocument(const json& cert, const std::string& file) {
  const SourceLocation at{file, 0, 0, ""};
  MDLE_THROW_UNLESS(cert.is_object() && cert.contains("format") && cert["format"].is_string(),
                    at.Field("format"), "not an mdle-cert/2 certificate");
  const std::string format = cert["format"].get<std::string>();
  MDLE_THROW_UNLESS(format != "mdle-cert/1", at.Field("format"),
                    "mdle-cert/1 is the old format, whose switching came from one floating-point run; "
                    "re-run `mdle verify` for an mdle-cert/2 certificate");
  MDLE_THROW_UNLESS(format == "mdle-cert/2", at.Field("format"), "not an mdle-cert/2 certificate");
  for (const char* key : {"verdict", "plan", "disks", "initial_set", "timing", "disturbance", "sensor_error",
                          "frames", "atoms", "pieces"})
    MDLE_THROW_UNLESS(cert.contains(key), at.Field(key), "missing");
  MDLE_THROW_UNLESS(cert["initial_set"].is_object(), at.Field("initial_set"), "expected an object");
  MDLE_THROW_UNLESS(cert["verdict"].is_string(), at.Field("verdict"), "expected a string");
  RecheckResult r;
  const std::string verdict = cert["verdict"].get<std::string>();
  MDLE_THROW_UNLESS(verdict == "certified" || verdict == "violated" || verdict == "unknown",
                    at.Field("verdict"), "must be certified, violated or unknown");
  r.claimed = verdict == "certified" ? Verdict::kCertified
              : verdict == "violated" ? Verdict::kViolated
                                      : Verdict::kUnknown;
  auto fail = [&r](std::string s) {
    if (r.failures.size() < 50) r.failures.push_back(std::move(s));
  };
  if (r.claimed != Verdict::kCertified) fail("the certificate claims '" + verdict + "', not certified");

  const automata::Program program = automata::ProgramFromJson(cert["plan"], file);
  const int n = program.model->num_states();
  const int m = program.model->num_controls();
  const std::vector<geometry::Disk> disks = geometry::ParseDisks(cert["disks"], file).PlainDisks();
  MDLE_THROW_UNLESS(!disks.empty(), at.Field("disks"), "there are no disks");
  InitialSet initial;
  initial.center = Numbers(cert["initial_set"].value("center", json()), at.Field("initial_set.center"));
  initial.half_widths =
      Numbers(cert["initial_set"].value("half_widths", json()), at.Field("initial_set.half_widths"));
  MDLE_THROW_UNLESS(static_cast<int>(initial.center.size()) == n &&
                        static_cast<int>(initial.half_widths.size()) == n,
                    at.Field("initial_set"), "needs one centre and one half width per state variable");
  for (int i = 0; i < n; ++i)
    MDLE_THROW_UNLESS(std::isfinite(initial.center[i]) && std::isfinite(initial.half_widths[i]) &&
                          initial.half_widths[i] >= 0,
                      at.Field("initial_set"), "must be finite, half widths >= 0");
  for (int i = 0; i < n; ++i)
    if (initial.center[i] != program.start[i]) {
      fail("initial_set.center is not the plan's start (" + program.model->state_names()[i] + ")");
      break;
    }
  // Disturbance: one bound per control, by name.
  std::vector<double> dist(m, 0.0);
  {
    const json& d = cert["disturbance"];
    MDLE_THROW_UNLESS(d.is_object(), at.Field("disturbance"), "expected an object of control bounds");
    const auto& names = program.model->control_names();
    for (const auto& [key, value] : d.items()) {
      const auto it = std::find(names.begin(), names.end(), key);
      MDLE_THROW_UNLESS(it != names.end(), at.Field("disturbance." + key), "not a control of the model");
      const double b = ReadNumber(value, at.Field("disturbance." + key));
      MDLE_THROW_UNLESS(std::isfinite(b) && b >= 0, at.Field("disturbance." + key), "must be finite and >= 0");
      dist[it - names.begin()] = b;
    }
  }
  const double sensor_error = ReadNumber(cert["sensor_error"], at.Field("sensor_error"));
  MDLE_THROW_UNLESS(std::isfinite(sensor_error) && sensor_error >= 0, at.Field("sensor_error"),
                    "must be finite and >= 0");
  MDLE_THROW_UNLESS(cert["timing"].is_string(), at.Field("timing"), "expected a string");
  const Timing timing = ParseTiming(cert["timing"].get<std::string>(), at.Field("timing"));

  // Sensors, and the disks against the case's obstacles.
  bool any_sensors = timing == Timing::kAny;
  const bool has_case = cert.contains("case") && !cert["case"].is_null();
  if (has_case) {
    const geometry::Case c = geometry::ParseCase(cert["case"], file);
    any_sensors = true;
    // Which disks are not free, against what the certificate says of them.
    std::vector<int> unsafe;
    for (std::size_t i = 0; i < disks.size(); ++i)
      if (!geometry::ExactDiskIsFree(c.world, disks[i].center, NextUp(disks[i].radius + c.robot.radius)))
        unsafe.push_back(static_cast<int>(i));
    const bool says_failed = cert.contains("collision_check") && cert["collision_check"] == "failed";
    if (!says_failed && !unsafe.empty())
      fail("disk " + std::to_string(unsafe.front()) + " is not free of the case's obstacles");
    if (says_failed) {
      const json& listed = cert.contains("unsafe_disks") ? cert["unsafe_disks"] : json();
      bool same = listed.is_array() && listed.size() == unsafe.size();
      for (std::size_t k = 0; same && k < unsafe.size(); ++k)
        same = listed[k].is_number_integer() && listed[k].get<int>() == unsafe[k];
      if (!same) fail("unsafe_disks: not the disks that are not free of the case's obstacles");
      if (cert.contains("collision_checked") && cert["collision_checked"] == true)
        fail("collision_checked: true while collision_check is \"failed\"");
    }
  }
  if (cert.contains("collision_checked") && cert["collision_checked"].is_boolean() &&
      cert["collision_checked"].get<bool>() && !has_case)
    fail("collision_checked: the certificate claims the disks are free but carries no case");
  if (cert.contains("sensors") && cert["sensors"] == "any") any_sensors = true;
  const Interval sensor = any_sensors ? Interval(0.0, kInf) : Interval(kInf);

  // The plan's semantics, flattened here.
  std::vector<RFrame> frames;
  std::vector<RAtom> flat;
  std::vector<int> top;
  if (program.plan.interrupt || program.plan.T) {
    frames.push_back({program.plan.interrupt ? &*program.plan.interrupt : nullptr,
                      program.plan.T ? *program.plan.T : kInf, 0, -1});
    top.push_back(0);
  }
  for (const auto& b : program.plan.behaviours) Walk(program, b, top, frames, flat);
  if (!top.empty()) frames[0].last = static_cast<int>(flat.size()) - 1;
  {
    const json& fj = cert["frames"];
    MDLE_THROW_UNLESS(fj.is_array(), at.Field("frames"), "expected an array");
    if (fj.size() != frames.size()) fail("frames: the plan has " + std::to_string(frames.size()) + " frames");
  }

  const json& atoms = cert["atoms"];
  const json& pieces = cert["pieces"];
  MDLE_THROW_UNLESS(atoms.is_array(), at.Field("atoms"), "expected an array");
  MDLE_THROW_UNLESS(pieces.is_array(), at.Field("pieces"), "expected an array");
  if (atoms.size() != flat.size())
    fail("the certificate lists " + std::to_string(atoms.size()) + " atoms, the plan has " +
         std::to_string(flat.size()));

  // Listed pieces by (atom, start), in the listed order.
  std::map<std::pair<int, int>, std::vector<ListedPiece>> by_start;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const SourceLocation w = at.Field("pieces[" + std::to_string(i) + "]");
    const json& p = pieces[i];
    MDLE_THROW_UNLESS(p.is_object(), w, "expected an object");
    for (const char* key : {"atom", "start", "t", "box", "disks"})
      MDLE_THROW_UNLESS(p.contains(key), w.Field(key), "missing required field");
    ListedPiece lp;
    lp.index = static_cast<int>(i);
    const int k = ReadIndex(p["atom"], w.Field("atom"));
    const int j = ReadIndex(p["start"], w.Field("start"));
    MDLE_THROW_UNLESS(p["t"].is_array() && p["t"].size() == 2, w.Field("t"), "expected [t0, t1]");
    lp.t0 = ReadNumber(p["t"][0], w.Field("t[0]"));
    lp.t1 = ReadNumber(p["t"][1], w.Field("t[1]"));
    lp.box = ReadBox(p["box"], n, w.Field("box"));
    MDLE_THROW_UNLESS(p["disks"].is_array(), w.Field("disks"), "expected an array of disk indices");
    for (std::size_t d = 0; d < p["disks"].size(); ++d) {
      const int idx = ReadIndex(p["disks"][d], w.Field("disks[" + std::to_string(d) + "]"));
      if (idx >= static_cast<int>(disks.size())) fail(w.field + ": disk index out of range");
      else lp.disks.push_back(idx);
    }
    if (p.contains("margin")) lp.margin = ReadNumber(p["margin"], w.Field("margin"));
    by_start[{k, j}].push_back(std::move(lp));
  }
  if (cert.contains("min_margin") && !cert["min_margin"].is_null())
    ReadNumber(cert["min_margin"], at.Field("min_margin"));

  std::vector<RSym> incoming(1);
  incoming[0].x = internal::InitialBox(initial);
  double least_margin = kInf;
  const int K = static_cast<int>(std::min<std::size_t>(atoms.size(), flat.size()));
  for (int k = 0; k < K; ++k) {
    const RAtom& a = flat[k];
    const SourceLocation w = at.Field("atoms[" + std::to_string(k) + "]");
    const std::string name = "atom " + std::to_string(k) + " (" + program.alphabet[a.atom].name + ")";
    MDLE_THROW_UNLESS(atoms[k].is_object() && atoms[k].contains("starts") && atoms[k]["starts"].is_array(),
                      w.Field("starts"), "expected an array of start sets");
    if (atoms[k].contains("frames")) {
      std::vector<int> listed;
      const json& lf = atoms[k]["frames"];
      MDLE_THROW_UNLESS(lf.is_array(), w.Field("frames"), "expected an array of frame ids");
      for (std::size_t i = 0; i < lf.size(); ++i) listed.push_back(ReadIndex(lf[i], w.Field("frames")));
      if (listed != a.frames) fail(name + ": frames do not match the plan's behaviours");
    }
    // Entering the atom: leave passed-through frames, start new clocks.
    for (auto& s : incoming) {
      if (s.ended >= 0 && std::find(a.frames.begin(), a.frames.end(), s.ended) == a.frames.end()) s.ended = -1;
      for (int f : a.frames)
        if (frames[f].first == k || !s.clock.count(f)) s.clock[f] = Interval(0.0);
    }
    std::vector<ListedStart> starts;
    const json& sj = atoms[k]["starts"];
    for (std::size_t j = 0; j < sj.size(); ++j) {
      const SourceLocation ws = w.Field("starts[" + std::to_string(j) + "]");
      MDLE_THROW_UNLESS(sj[j].is_object() && sj[j].contains("box"), ws.Field("box"), "missing");
      ListedStart ls;
      ls.box = ReadBox(sj[j]["box"], n, ws.Field("box"));
      const IBox clocks = ReadBox(sj[j].value("clocks", json::array()), static_cast<int>(a.frames.size()),
                                  ws.Field("clocks"));
      ls.clocks.assign(clocks.begin(), clocks.end());
      if (sj[j].contains("ended") && !sj[j]["ended"].is_null())
        ls.ended = ReadIndex(sj[j]["ended"], ws.Field("ended"));
      starts.push_back(std::move(ls));
    }
    // Every incoming set lies in listed starts of its mode with its clocks.
    for (const auto& s : incoming) {
      std::vector<const IBox*> candidates;
      for (const auto& ls : starts) {
        if (ls.ended != s.ended) continue;
        bool clocks_ok = true;
        for (std::size_t i = 0; i < a.frames.size(); ++i)
          clocks_ok = clocks_ok && Contains(std::vector<Interval>{ls.clocks[i]},
                                            std::vector<Interval>{s.clock.at(a.frames[i])});
        if (clocks_ok) candidates.push_back(&ls.box);
      }
      int budget = 4096, pruned = 4096;
      if (!CoveredBy(s.x, candidates, budget) && !SetCoveredBy(program, s, s.x, candidates, sensor, pruned)) {
        fail(name + ": the states it may start in are not inside its listed start sets");
        break;
      }
    }
    const AtomFlow flow(program, a.atom, a.alpha, any_sensors ? SensorRange::kAny : SensorRange::kInfinite,
                        dist);
    std::vector<RSym> next;
    for (int j = 0; j < static_cast<int>(starts.size()); ++j) {
      const ListedStart& ls = starts[j];
      RSym base;
      base.x = ls.box;
      for (std::size_t i = 0; i < a.frames.size(); ++i) base.clock[a.frames[i]] = ls.clocks[i];
      base.ended = ls.ended;
      if (ls.ended >= 0) {
        if (std::find(a.frames.begin(), a.frames.end(), ls.ended) == a.frames.end())
          fail(name + ", start " + std::to_string(j) + ": passes through a frame that does not hold the atom");
        next.push_back(base);  // skipped: the frame it is passing through has ended
        continue;
      }
      const auto it = by_start.find({k, j});
      if (it == by_start.end()) {
        fail(name + ", start " + std::to_string(j) + ": no pieces");
        continue;
      }
      const auto& list = it->second;
      auto emit = [&](const IBox& box, double t0, double t1, const RFlags& fl) {
        for (int f : fl.may) {
          RSym e = base;
          e.x = box;
          for (int fr : a.frames) e.clock[fr] = base.clock[fr] + Interval(t0, t1);
          e.ended = f;
          e.on = nullptr;
          const bool timer = std::find(fl.by_timer.begin(), fl.by_timer.end(), f) != fl.by_timer.end();
          const automata::Expression* cond = f < 0 ? &*program.alphabet[a.atom].interrupt : frames[f].interrupt;
          if (!timer && cond != nullptr && cond->MarginIsContinuous()) {
            e.on = cond;
            e.on_t = f < 0 ? Interval(t0, t1) : base.clock.at(f) + Interval(t0, t1);
            e.on_zero = t0 > 0;
          }
          next.push_back(std::move(e));
        }
      };
      IBox X = ls.box;
      double reach = 0.0;
      bool stopped = false, broken = false;
      for (const auto& lp : list) {
        const std::string pw = "pieces[" + std::to_string(lp.index) + "]";
        if (lp.t0 != reach || !(lp.t1 >= lp.t0) || lp.t1 > a.bt) {
          fail(pw + ": the pieces of " + name + " do not run from 0 without gaps up to its timer");
          broken = true;
          break;
        }
        IBox E;
        if (lp.t1 == lp.t0) {
          if (lp.t0 != 0.0) {
            fail(pw + ": an empty piece after time 0");
            broken = true;
            break;
          }
          E = ls.box;
        } else if (flow.closed_form()) {
          E = flow.Enclose(ls.box, lp.t0, lp.t1);
        } else {
          const auto step = flow.Advance(X, lp.t0, lp.t1);
          if (!step.ok) {
            fail(pw + ": no validated enclosure over its step");
            broken = true;
            break;
          }
          E = step.apriori;
          X = step.next;
        }
        reach = lp.t1;
        ++r.pieces_checked;
        if (!InBox(E, lp.box)) fail(pw + ": the box does not contain the recomputed enclosure");
        std::vector<geometry::Disk> cover;
        for (int d : lp.disks) cover.push_back(disks[d]);
        const geometry::Box xy = internal::XYBox(E);
        if (cover.empty() || geometry::BoxInUnion(xy, cover, 12).status != geometry::BoxStatus::kInside)
          fail(pw + ": the enclosure is not proven inside its listed disks");
        if (lp.margin > 0) {
          std::vector<geometry::Disk> shrunk;
          for (const auto& d : cover)
            if (NextUp(d.radius - lp.margin) > 0) shrunk.push_back({d.center, NextUp(d.radius - lp.margin)});
          if (shrunk.empty() ||
              geometry::BoxInUnion(internal::XYBox(lp.box), shrunk, 12).status != geometry::BoxStatus::kInside)
            fail(pw + ": the claimed margin is larger than proven");
        }
        least_margin = std::min(least_margin, lp.margin);
        const RFlags fl = Decide(program, frames, a, E, lp.t0, lp.t1, base.clock, sensor);
        if (!fl.may.empty() && !(fl.must && lp.t0 > 0)) emit(E, lp.t0, lp.t1, fl);
        if (fl.must) {
          stopped = true;
          break;
        }
      }
      if (broken) continue;
      if (!stopped) {
        if (reach != a.bt) {
          fail(name + ", start " + std::to_string(j) + ": the pieces end at " + std::to_string(reach) +
               " s, before the atom can have ended (" + std::to_string(a.bt) + " s)");
          continue;
        }
        RSym e = base;
        e.x = flow.closed_form() ? flow.Enclose(ls.box, a.bt, a.bt) : X;
        for (int fr : a.frames) e.clock[fr] = base.clock[fr] + Interval(a.bt);
        e.ended = -1;
        next.push_back(std::move(e));
      }
    }
    incoming = std::move(next);
  }
  if (cert.contains("min_margin") && cert["min_margin"].is_number() && r.pieces_checked > 0 &&
      cert["min_margin"].get<double>() > least_margin)
    fail("min_margin is larger than the least margin of the pieces");
  r.valid = r.failures.empty() && r.claimed == Verdict::kCertified;
  return r;
}

}  // namespace

RecheckResult Recheck(const json& cert, const std::string& file) {
  try {
    return RecheckDocument(cert, file);
  } catch (const json::exception& e) {
    throw InputError(SourceLocation{file, 0, 0, ""}, std::string("malformed certificate: ") + e.what());
  }
}

}  // namespace mdle::verify
