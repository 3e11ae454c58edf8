// The independent re-check of an mdle-cert/1 document. It trusts the plan,
// the disks, the initial set, the timing (and the case, for sensors) and
// nothing else: durations come from a fresh run of the executor, every
// enclosure is recomputed, coverage of each atom's time span is checked
// piece by piece, and each box is tested against its listed disks with the
// geometry library's exact BoxInUnion (not the certifier's own cover search).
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

std::vector<double> Numbers(const json& j, const SourceLocation& where) {
  MDLE_THROW_UNLESS(j.is_array(), where, "must be an array of numbers");
  std::vector<double> out;
  for (const auto& v : j) {
    MDLE_THROW_UNLESS(v.is_number(), where, "must be an array of numbers");
    out.push_back(v.get<double>());
  }
  return out;
}

// A box [[lo, hi], ...] of n components; null bounds read as infinite.
bool ReadBox(const json& j, int n, IBox& out) {
  if (!j.is_array() || static_cast<int>(j.size()) != n) return false;
  out.assign(n, Interval());
  for (int i = 0; i < n; ++i) {
    const auto& c = j[i];
    if (!c.is_array() || c.size() != 2 || !c[0].is_number() || !c[1].is_number()) return false;
    const double lo = c[0].get<double>(), hi = c[1].get<double>();
    if (!(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) return false;
    out[i] = Interval(lo, hi);
  }
  return true;
}

bool InSomeBox(const IBox& b, const std::vector<IBox>& boxes) {
  for (const auto& s : boxes)
    if (Contains(s, b)) return true;
  return false;
}

// The box b lies in the union of `boxes`: in one of them, or, split at a face
// of one that cuts it, each half does (at most `budget` splits).
bool CoveredBy(const IBox& b, const std::vector<IBox>& boxes, int& budget) {
  if (InSomeBox(b, boxes)) return true;
  for (const auto& s : boxes) {
    for (std::size_t i = 0; i < b.size() && i < s.size(); ++i) {
      for (double c : {s[i].lo(), s[i].hi()}) {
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

// The shape of the fields recheck reads beyond the plan, disks and initial
// set: a certificate with a field of the wrong type is bad input (exit 2,
// naming the field), not one that fails to check (exit 1).
void CheckShape(const json& cert, int n, const SourceLocation& at) {
  auto number = [&](const json& j, const SourceLocation& where) {
    MDLE_THROW_UNLESS(j.is_number(), where, "expected a number, got " + std::string(j.type_name()));
  };
  auto box = [&](const json& j, const SourceLocation& where) {
    MDLE_THROW_UNLESS(j.is_array() && static_cast<int>(j.size()) == n, where,
                      "expected " + std::to_string(n) + " [lo, hi] pairs, one per state component");
    for (std::size_t i = 0; i < j.size(); ++i) {
      const SourceLocation w = where.Field("[" + std::to_string(i) + "]");
      MDLE_THROW_UNLESS(j[i].is_array() && j[i].size() == 2, w, "expected [lo, hi]");
      number(j[i][0], w.Field("[0]"));
      number(j[i][1], w.Field("[1]"));
      MDLE_THROW_UNLESS(j[i][0].get<double>() <= j[i][1].get<double>(), w, "lo > hi");
    }
  };
  for (const char* key : {"min_margin", "interrupt_tol"})
    if (cert.contains(key) && !cert[key].is_null()) number(cert[key], at.Field(key));
  if (cert.contains("atoms")) {
    const json& atoms = cert["atoms"];
    MDLE_THROW_UNLESS(atoms.is_array(), at.Field("atoms"), "expected an array");
    for (std::size_t k = 0; k < atoms.size(); ++k) {
      const SourceLocation w = at.Field("atoms").Field("[" + std::to_string(k) + "]");
      MDLE_THROW_UNLESS(atoms[k].is_object(), w, "expected an object");
      if (!atoms[k].contains("starts")) continue;
      const json& starts = atoms[k]["starts"];
      MDLE_THROW_UNLESS(starts.is_array(), w.Field("starts"), "expected an array of boxes");
      for (std::size_t j = 0; j < starts.size(); ++j)
        box(starts[j], w.Field("starts").Field("[" + std::to_string(j) + "]"));
    }
  }
  if (cert.contains("pieces")) {
    const json& pieces = cert["pieces"];
    MDLE_THROW_UNLESS(pieces.is_array(), at.Field("pieces"), "expected an array");
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      const SourceLocation w = at.Field("pieces").Field("[" + std::to_string(i) + "]");
      const json& p = pieces[i];
      MDLE_THROW_UNLESS(p.is_object(), w, "expected an object");
      for (const char* key : {"atom", "start"}) {
        MDLE_THROW_UNLESS(p.contains(key), w.Field(key), "missing required field");
        MDLE_THROW_UNLESS(p[key].is_number_integer() && p[key].get<long long>() >= 0, w.Field(key),
                          "expected an index >= 0");
      }
      MDLE_THROW_UNLESS(p.contains("t") && p["t"].is_array() && p["t"].size() == 2, w.Field("t"),
                        "expected [t0, t1]");
      number(p["t"][0], w.Field("t").Field("[0]"));
      number(p["t"][1], w.Field("t").Field("[1]"));
      MDLE_THROW_UNLESS(p.contains("box"), w.Field("box"), "missing required field");
      box(p["box"], w.Field("box"));
      MDLE_THROW_UNLESS(p.contains("disks") && p["disks"].is_array(), w.Field("disks"),
                        "expected an array of disk indices");
      for (std::size_t d = 0; d < p["disks"].size(); ++d)
        MDLE_THROW_UNLESS(p["disks"][d].is_number_integer(),
                          w.Field("disks").Field("[" + std::to_string(d) + "]"),
                          "expected a disk index");
      if (p.contains("margin")) number(p["margin"], w.Field("margin"));
    }
  }
}

struct ListedPiece {
  int index = 0;
  double t0 = 0, t1 = 0;
  IBox box;
  std::vector<int> disks;
  double margin = 0;
};

}  // namespace

namespace {

RecheckResult RecheckDocument(const json& cert, const std::string& file) {
  const SourceLocation at{file, 0, 0, ""};
  MDLE_THROW_UNLESS(cert.is_object() && cert.contains("format") && cert["format"].is_string() &&
                        cert["format"].get<std::string>() == "mdle-cert/1",
                    at.Field("format"), "not an mdle-cert/1 certificate");
  for (const char* key : {"verdict", "plan", "disks", "initial_set", "timing"})
    MDLE_THROW_UNLESS(cert.contains(key), at.Field(key), "missing");
  MDLE_THROW_UNLESS(cert["initial_set"].is_object(), at.Field("initial_set"), "expected an object");
  RecheckResult r;
  const std::string verdict = cert["verdict"].is_string() ? cert["verdict"].get<std::string>() : "";
  r.claimed = verdict == "certified" ? Verdict::kCertified
              : verdict == "violated" ? Verdict::kViolated
                                      : Verdict::kUnknown;
  MDLE_THROW_UNLESS(verdict == "certified" || verdict == "violated" || verdict == "unknown",
                    at.Field("verdict"), "must be certified, violated or unknown");

  const automata::Program program = automata::ProgramFromJson(cert["plan"], file);
  const int n = program.model->num_states();
  const std::vector<geometry::Disk> disks = geometry::ParseDisks(cert["disks"], file).PlainDisks();
  MDLE_THROW_UNLESS(!disks.empty(), at.Field("disks"), "there are no disks");
  InitialSet initial;
  initial.center = Numbers(cert["initial_set"].value("center", json()), at.Field("initial_set.center"));
  initial.half_widths =
      Numbers(cert["initial_set"].value("half_widths", json()), at.Field("initial_set.half_widths"));
  MDLE_THROW_UNLESS(static_cast<int>(initial.center.size()) == n &&
                        static_cast<int>(initial.half_widths.size()) == n,
                    at.Field("initial_set"), "needs one centre and one half width per state component");
  for (std::size_t i = 0; i < initial.center.size(); ++i)
    MDLE_THROW_UNLESS(std::isfinite(initial.center[i]) && std::isfinite(initial.half_widths[i]) &&
                          initial.half_widths[i] >= 0,
                      at.Field("initial_set"), "must be finite, half widths >= 0");
  CheckShape(cert, n, at);
  const Timing timing =
      ParseTiming(cert["timing"].is_string() ? cert["timing"].get<std::string>() : "", at.Field("timing"));

  auto fail = [&r](std::string s) {
    if (r.failures.size() < 50) r.failures.push_back(std::move(s));
  };
  if (r.claimed != Verdict::kCertified) fail(std::string("the certificate claims '") + verdict + "', not certified");

  // Sensors and collision-freedom from the case, when there is one.
  automata::SensingFunction sensing;
  SensorRange sensors = SensorRange::kInfinite;
  if (cert.contains("case") && !cert["case"].is_null()) {
    const geometry::Case c = geometry::ParseCase(cert["case"], file);
    sensing = geometry::MakeSensingFunction(c.world, c.robot);
    sensors = SensorRange::kAny;
    for (std::size_t i = 0; i < disks.size(); ++i)
      if (!geometry::ExactDiskIsFree(c.world, disks[i].center,
                                     NextUp(disks[i].radius + c.robot.radius)))
        fail("disk " + std::to_string(i) + " is not free of the case's obstacles");
  }
  double tol = cert.value("interrupt_tol", 1e-9);
  if (!(tol >= 1e-9 && std::isfinite(tol))) {
    fail("interrupt_tol below 1e-9");
    tol = 1e-9;
  }
  const auto runs = internal::AtomRuns(program, timing, initial.center, sensing, tol);
  const Interval sensor_value = sensors == SensorRange::kInfinite
                                    ? Interval(std::numeric_limits<double>::infinity())
                                    : Interval(0.0, std::numeric_limits<double>::infinity());

  // Index the listed atoms and pieces.
  const json atoms = cert.value("atoms", json::array());
  const json pieces = cert.value("pieces", json::array());
  if (!atoms.is_array() || atoms.size() != runs.size())
    fail("the certificate lists " + std::to_string(atoms.is_array() ? atoms.size() : 0) +
         " atoms, the plan runs " + std::to_string(runs.size()));
  std::map<std::pair<int, int>, std::vector<ListedPiece>> by_start;
  if (!pieces.is_array()) fail("pieces is not an array");
  for (std::size_t i = 0; pieces.is_array() && i < pieces.size(); ++i) {
    const auto& p = pieces[i];
    ListedPiece lp;
    lp.index = static_cast<int>(i);
    const std::string where = "pieces[" + std::to_string(i) + "]";
    if (!p.is_object() || !p.value("atom", json()).is_number_integer() ||
        !p.value("start", json()).is_number_integer() || !p.value("t", json()).is_array() ||
        p["t"].size() != 2 || !p["t"][0].is_number() || !p["t"][1].is_number() ||
        !ReadBox(p.value("box", json()), n, lp.box) || !p.value("disks", json()).is_array()) {
      fail(where + " is malformed");
      continue;
    }
    lp.t0 = p["t"][0].get<double>();
    lp.t1 = p["t"][1].get<double>();
    lp.margin = p.value("margin", 0.0);
    bool ok = true;
    for (const auto& d : p["disks"]) {
      if (!d.is_number_integer() || d.get<int>() < 0 || d.get<int>() >= static_cast<int>(disks.size())) {
        ok = false;
        break;
      }
      lp.disks.push_back(d.get<int>());
    }
    if (!ok || lp.disks.empty()) {
      fail(where + " lists no valid disk");
      continue;
    }
    by_start[{p["atom"].get<int>(), p["start"].get<int>()}].push_back(std::move(lp));
  }
  if (!r.failures.empty() && r.claimed != Verdict::kCertified) return r;

  const geometry::DiskUnion everything(disks);
  double least_margin = std::numeric_limits<double>::infinity();  // over the listed pieces
  std::vector<IBox> incoming{internal::InitialBox(initial)};  // sets the next atom must start in
  for (int k = 0; k < static_cast<int>(runs.size()) && k < static_cast<int>(atoms.size()); ++k) {
    const auto& run = runs[k];
    const std::string name = "atom " + std::to_string(k) + " (" + run.name + ")";
    std::vector<IBox> starts;
    const json listed = atoms[k].value("starts", json::array());
    for (const auto& s : listed) {
      IBox b;
      if (!ReadBox(s, n, b)) {
        fail(name + ": a malformed start box");
        continue;
      }
      starts.push_back(b);
    }
    int budget = 4096;
    for (const auto& b : incoming)
      if (!CoveredBy(b, starts, budget)) {
        fail(name + ": the states it may start in are not inside its listed start boxes");
        break;
      }
    const AtomFlow flow(program, run.atom, run.alpha, sensors);
    std::vector<IBox> next;
    for (int j = 0; j < static_cast<int>(starts.size()); ++j) {
      auto it = by_start.find({k, j});
      if (it == by_start.end()) {
        fail(name + ", start " + std::to_string(j) + ": no pieces");
        continue;
      }
      const auto& list = it->second;
      // Coverage of [0, d_hi]: contiguous pieces from 0.
      double reach = 0.0;
      bool contiguous = true;
      for (std::size_t q = 0; q < list.size(); ++q) {
        if (list[q].t0 != reach || list[q].t1 < list[q].t0) {
          contiguous = false;
          break;
        }
        reach = list[q].t1;
      }
      if (!contiguous || reach < run.d_hi) {
        fail(name + ", start " + std::to_string(j) + ": the pieces do not cover [0, " +
             std::to_string(run.d_hi) + "] without gaps");
        continue;
      }
      IBox X = starts[j];
      IBox end, at_lo;  // as the certifier: the step end at d_lo, then the
      bool have_end = false;  // a-priori boxes of the steps over [d_lo, d_hi]
      for (const auto& lp : list) {
        IBox enclosure;
        if (lp.t1 <= 0.0) {
          enclosure = starts[j];
        } else if (flow.closed_form()) {
          enclosure = flow.Enclose(starts[j], lp.t0, lp.t1);
        } else {
          const auto step = flow.Advance(X, lp.t0, lp.t1);
          if (!step.ok) {
            fail("pieces[" + std::to_string(lp.index) + "]: no validated enclosure over its step");
            break;
          }
          enclosure = step.apriori;
          X = step.next;
        }
        ++r.pieces_checked;
        if (!Contains(lp.box, enclosure))
          fail("pieces[" + std::to_string(lp.index) + "]: the box does not contain the recomputed enclosure");
        std::vector<geometry::Disk> cover;
        for (int d : lp.disks) cover.push_back(disks[d]);
        const geometry::Box xy = internal::XYBox(lp.box);
        if (geometry::BoxInUnion(xy, cover, 12).status != geometry::BoxStatus::kInside)
          fail("pieces[" + std::to_string(lp.index) + "]: the box is not proven inside its listed disks");
        if (lp.margin > 0) {
          // Margin m: the box lies in the union of its disks shrunk by m
          // (radii r - m rounded up: proven to within an ulp).
          std::vector<geometry::Disk> shrunk;
          for (const auto& d : cover)
            if (NextUp(d.radius - lp.margin) > 0) shrunk.push_back({d.center, NextUp(d.radius - lp.margin)});
          if (shrunk.empty() ||
              geometry::BoxInUnion(xy, shrunk, 12).status != geometry::BoxStatus::kInside)
            fail("pieces[" + std::to_string(lp.index) + "]: the claimed margin is larger than proven");
        }
        least_margin = std::min(least_margin, lp.margin);
        if (run.anytime) {
          // below: only the pieces that may hold the end state
        } else if (!flow.closed_form()) {
          if (lp.t1 == run.d_lo) at_lo = X;
          if (lp.t0 >= run.d_lo && lp.t0 < run.d_hi) {
            end = have_end ? Hull(end, enclosure) : enclosure;
            have_end = true;
          }
        }
      }
      if (run.anytime) {
        std::vector<internal::TubePiece> tube;
        for (const auto& lp : list) tube.push_back({lp.t0, lp.t1, &lp.box});
        for (auto& b : internal::RefinedEndBoxes(program, run, flow, starts[j], sensor_value, tube, tol))
          next.push_back(std::move(b));
      } else {
        if (flow.closed_form()) {
          next.push_back(run.d_hi <= 0 ? starts[j] : flow.Enclose(starts[j], run.d_lo, run.d_hi));
        } else {
          const IBox& first = at_lo.empty() ? X : at_lo;
          next.push_back(have_end ? Hull(first, end) : first);
        }
      }
    }
    incoming = std::move(next);
  }
  (void)everything;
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
    // A field of the wrong type deep in the document: bad input, not a crash.
    throw InputError(SourceLocation{file, 0, 0, ""},
                     std::string("malformed certificate: ") + e.what());
  }
}

}  // namespace mdle::verify
