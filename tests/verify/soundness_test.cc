// Soundness of the certifier at scale (issue 12): random plans certified with
// verify::Certify, each certificate checked against an independent reference
// simulator (tests/verify/reference_sim.h) on sampled trajectories from the
// initial box under sampled disturbances; each violation's witness re-run.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "automata/expression.h"
#include "automata/plan_io.h"
#include "tests/verify/reference_sim.h"
#include "verify/certify.h"

namespace {

using mdle::automata::FormatNumber;
using mdle::automata::Program;
using mdle::geometry::Disk;
using mdle::geometry::Point;
using mdle::reference::Disturbance;
using mdle::reference::OutsideBy;
using mdle::reference::SimOptions;
using mdle::reference::Simulate;
using mdle::reference::Trace;
using mdle::verify::Verdict;

constexpr double kExitTol = 1e-9;    // a trajectory leaves when outside every disk by more
constexpr double kRecheck = -1e-7;   // fast runs closer than this to leaving are re-run finely
constexpr int kTrajectories = 200;   // per certified plan
constexpr int kStatTrajectories = 24;  // per other plan, for the clearance statistic

std::string Num(double v) { return FormatNumber(v); }
// v rounded to a multiple of q (a power of ten), as the double its shortest text reads back as.
double Round(double v, double q) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", std::max(0, static_cast<int>(std::lround(-std::log10(q)))), v);
  return std::strtod(buf, nullptr);
}

// "x - c" written without "- -".
std::string Minus(const std::string& var, double c) { return c < 0 ? var + " + " + Num(-c) : var + " - " + Num(c); }

SimOptions Fine() {
  SimOptions o;
  o.dt = 1e-4;
  o.substeps = 100;
  return o;
}

// One random plan with its initial box, disturbance bounds and disks.
struct Case {
  std::string label;  // "shard/index" or the regression's name
  std::string text;
  Program program;
  std::vector<double> half_widths, disturbance;
  std::vector<Disk> disks;
  std::string kind;  // how the disks were made: safe, tight, clip, given
  double horizon = 0;  // a bound on the plan's duration (disturbance signals cover it)

  [[nodiscard]] std::string Describe() const {
    std::ostringstream s;
    s << "---- case " << label << " (disks: " << kind << ")\n" << text << "disks:";
    for (const auto& d : disks) s << " (" << Num(d.center.x()) << ", " << Num(d.center.y()) << ", " << Num(d.radius) << ")";
    s << "\ninitial half widths:";
    for (double h : half_widths) s << ' ' << Num(h);
    s << "\ndisturbance bounds:";
    for (double b : disturbance) s << ' ' << Num(b);
    s << "\n";
    return s.str();
  }
};

std::string Tuple(const std::vector<double>& v) {
  std::string s = "(";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Num(v[i]);
  return s + ")";
}

std::string Runs(const Program& p, const Trace& t) {
  std::ostringstream s;
  for (const auto& a : t.atoms) {
    s << "  " << p.alphabet[a.atom].name << "(" << Num(a.alpha) << ", " << Num(a.beta) << ") at " << Num(a.t0)
      << " for " << Num(a.duration) << " [" << a.ended_by << "]\n";
  }
  return s.str();
}

// ---------------------------------------------------------------------------
// The random plan generator.

class Generator {
 public:
  explicit Generator(std::uint64_t seed) : rng_(seed), seed_(seed) {}

  // A parsed case whose centre run keeps the car's steering angle below 1 rad,
  // or nullopt when this draw failed (a scaling in the alphabet, too long).
  std::optional<Case> Draw() {
    Case c;
    car_ = U(0, 1) < 0.3;
    const double sx = Round(U(-1, 1), 1e-3), sy = Round(U(-1, 1), 1e-3);
    const double sth = Round(U(-std::numbers::pi, std::numbers::pi), 1e-3);
    const double sphi = Round(U(-0.3, 0.3), 1e-3);
    sx_ = sx, sy_ = sy, sth_ = sth;
    std::ostringstream t;
    // One draw in five uses a declared model of the same states and controls
    // (issue 15), from a side stream so the other draws stay as they were.
    std::mt19937_64 side(seed_ ^ 0x5deece66dULL);
    std::uniform_real_distribution<double> su(0.0, 1.0);
    const double pick = su(side);
    auto sround = [&](double lo, double hi, double q) { return Round(lo + (hi - lo) * su(side), q); };
    if (car_ && pick < 0.2) {
      const double wheelbase = Round(U(0.3, 0.8), 0.01);
      t << "model sincar(L = " << Num(wheelbase) << ") {\n  state x, y, theta, phi\n  controls v, steer\n"
        << "  x' = v * cos(theta)\n  y' = v * sin(theta)\n  theta' = v * sin(phi) / L\n  phi' = steer\n}\n";
      t << "start (x = " << Num(sx) << ", y = " << Num(sy) << ", theta = " << Num(sth) << ", phi = " << Num(sphi) << ")\n";
    } else if (!car_ && pick < 0.1) {
      t << "model offset(c = " << Num(sround(-0.3, 0.3, 0.01)) << ", k = " << Num(sround(0.5, 1.5, 0.01))
        << ") {\n  state x, y, theta\n  controls v, omega\n"
        << "  x' = v * cos(theta) - c * omega * sin(theta)\n  y' = v * sin(theta) + c * omega * cos(theta)\n"
        << "  theta' = k * omega\n}\n";
      t << "start (x = " << Num(sx) << ", y = " << Num(sy) << ", theta = " << Num(sth) << ")\n";
    } else if (!car_ && pick < 0.2) {
      t << "model windy(w = " << Num(sround(-0.1, 0.1, 0.001)) << ") {\n  state x, y, theta\n  controls v, omega\n"
        << "  x' = v * cos(theta) + w\n  y' = v * sin(theta)\n  theta' = omega\n}\n";
      t << "start (x = " << Num(sx) << ", y = " << Num(sy) << ", theta = " << Num(sth) << ")\n";
    } else if (car_) {
      t << "model car(wheelbase = " << Num(Round(U(0.3, 0.8), 0.01)) << ")\n";
      t << "start (x = " << Num(sx) << ", y = " << Num(sy) << ", theta = " << Num(sth) << ", phi = " << Num(sphi) << ")\n";
    } else {
      t << "model unicycle\n";
      t << "start (x = " << Num(sx) << ", y = " << Num(sy) << ", theta = " << Num(sth) << ")\n";
    }
    if (U(0, 1) < 0.3) {
      t << "u_max (v = " << Num(Round(U(0.8, 1.5), 0.01)) << ", " << (car_ ? "steer" : "omega") << " = "
        << Num(Round(car_ ? U(0.4, 1.2) : U(0.8, 2.0), 0.01)) << ")\n";
    }
    const int atoms = I(2, 4);
    atom_T_.clear();
    for (int a = 0; a < atoms; ++a) t << Atom(a);
    named_.clear();
    duration_ = 0;
    std::string named_text;
    if (U(0, 1) < 0.3) {
      std::string body = Block(2, &named_duration_);
      named_text = "behaviour nb " + body + "\n";
      named_.push_back("nb");
    }
    std::string plan_mods;
    if (U(0, 1) < 0.2) plan_mods += " until " + Condition(false);
    if (U(0, 1) < 0.2) plan_mods += " for " + Num(Round(U(0.5, 4), 0.01));
    const bool mods_first = U(0, 1) < 0.5;
    std::string plan = "plan" + (mods_first ? plan_mods : std::string()) + " {\n";
    const int top = I(1, 3);
    bool used_named = false;
    for (int b = 0; b < top; ++b) {
      const double r = U(0, 1);
      if (!named_.empty() && (r < 0.3 || (!used_named && b == top - 1))) {
        plan += "  nb\n";
        duration_ += named_duration_;
        used_named = true;
      } else if (r < 0.55) {
        plan += "  " + ScaledAtom(&duration_) + "\n";
      } else {
        plan += "  " + Block(1, &duration_) + "\n";
      }
    }
    plan += "}" + (mods_first ? std::string() : plan_mods);
    t << named_text << plan << "\n";
    if (duration_ > 6.0) return std::nullopt;
    c.text = t.str();
    try {
      c.program = mdle::automata::ParseProgramText(c.text, "random.mdle");
    } catch (const mdle::InputError&) {
      return std::nullopt;  // e.g. an atom that is a scaling of another
    }
    c.horizon = duration_ + 1e-6;
    const int n = car_ ? 4 : 3;
    if (U(0, 1) >= 0.1) {
      for (int i = 0; i < n; ++i) c.half_widths.push_back(U(0, 1) < 0.15 ? 0.0 : Round(U(0, 0.02), 1e-4));
    } else {
      c.half_widths.assign(n, 0.0);
    }
    if (U(0, 1) >= 0.4) {
      const double scale[2] = {1.0, car_ ? 0.5 : 1.0};
      for (int j = 0; j < 2; ++j) c.disturbance.push_back(U(0, 1) < 0.3 ? 0.0 : Round(U(0, 0.01) * scale[j], 1e-5));
    }
    // The centre run, and disks around it.
    SimOptions rec;
    rec.record = true;
    const Trace centre = Simulate(c.program, c.program.start, Disturbance{}, {}, rec);
    for (const auto& s : centre.sample_states) {
      for (double v : s) {
        if (!std::isfinite(v)) return std::nullopt;
      }
      if (car_ && std::abs(s[3]) > 1.0) return std::nullopt;
    }
    MakeDisks(centre, &c);
    return c;
  }

 private:
  double U(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  int I(int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng_); }

  std::string Atom(int a) {
    std::ostringstream s;
    const double v = Round(U(0.3, 1.2), 0.01);
    const double k = Round(U(0.5, 2.0), 0.01);
    std::string u, cond, target;
    const int kind = I(0, 3);
    if (!car_) {
      const double w = U(0, 1) < 0.25 ? 0.0 : Round(U(-1.5, 1.5), 0.01);
      switch (kind) {
        case 0: u = "v = " + Num(U(0, 1) < 0.1 ? 0.0 : v) + ", omega = " + Num(w); break;
        case 1:
          target = Num(Round(sth_ + U(-1, 1), 0.001));
          u = "v = " + Num(v) + ", omega = " + Num(k) + " * (" + target + " - theta)";
          break;
        case 2:
          u = "v = " + Num(v) + " + " + Num(Round(U(0.1, 0.3), 0.01)) + " * sin(t), omega = " + Num(w) +
              " * cos(" + Num(Round(U(0.5, 3), 0.1)) + " * t)";
          break;
        default:
          u = "v = " + Num(v) + ", omega = " + Num(Round(U(0.3, 1.5), 0.01)) + " * (" +
              Num(Round(sy_ + U(-1, 1), 0.001)) + " - y)";  // steer towards a line y = c
          break;
      }
    } else {
      const double st = U(0, 1) < 0.3 ? 0.0 : Round(U(-0.6, 0.6), 0.01);
      switch (kind) {
        case 0: u = "v = " + Num(v) + ", steer = " + Num(st); break;
        case 1:
          u = "v = " + Num(v) + ", steer = " + Num(k) + " * (" + Num(Round(U(-0.4, 0.4), 0.01)) + " - phi)";
          break;
        case 2:
          u = "v = " + Num(v) + " + " + Num(Round(U(0.1, 0.3), 0.01)) + " * sin(t), steer = " + Num(st) +
              " * cos(t)";
          break;
        default:
          target = Num(Round(sth_ + U(-0.5, 0.5), 0.001));
          u = "v = " + Num(v) + ", steer = " + Num(Round(U(0.2, 0.8), 0.01)) + " * (" + target + " - theta) - " +
              Num(Round(U(0.5, 1.5), 0.01)) + " * phi";
          break;
      }
    }
    const double T = Round(U(0.3, 1.5), 0.01);
    atom_T_.push_back(T);
    s << "atom a" << a << " u = (" << u << ")";
    if (U(0, 1) < 0.55) {
      if (!target.empty() && U(0, 1) < 0.5) {
        // The asymptotic interrupt: the feedback only approaches its target.
        s << " until theta " << (U(0, 1) < 0.5 ? ">=" : "<=") << " " << target;
      } else {
        s << " until " << Condition(true);
      }
    }
    s << " for " << Num(T) << "\n";
    return s.str();
  }

  std::string Simple(bool atom) {
    const char* axis = U(0, 1) < 0.5 ? "x" : "y";
    const double base = axis[0] == 'x' ? sx_ : sy_;
    switch (I(0, atom ? 7 : 6)) {
      case 0: return std::string(axis) + " > " + Num(Round(base + U(-0.5, 2), 0.001));
      case 1: return std::string(axis) + " < " + Num(Round(base + U(-2, 0.5), 0.001));
      case 2: return "t >= " + Num(Round(U(0.05, atom ? 1.5 : 3), 0.01));
      case 3:
        return "abs(" + Minus(axis, Round(base + U(-1.5, 1.5), 0.001)) + ") < " +
               Num(Round(U(0.001, 0.01), 0.0001));
      case 4:
        return "hypot(" + Minus("x", Round(sx_ + U(-1.5, 1.5), 0.001)) + ", " + Minus("y", Round(sy_ + U(-1.5, 1.5), 0.001)) +
               ") < " + Num(Round(U(0.1, 0.6), 0.01));
      case 5: return std::string("theta ") + (U(0, 1) < 0.5 ? "> " : "< ") + Num(Round(sth_ + U(-1, 1), 0.001));
      case 6:
        if (car_) return std::string("phi ") + (U(0, 1) < 0.5 ? "> " : "< ") + Num(Round(U(-0.5, 0.5), 0.01));
        return "t > " + Num(Round(U(0.1, 1.0), 0.01));
      default: return "x + y > " + Num(Round(sx_ + sy_ + U(-0.5, 1.5), 0.001));
    }
  }

  std::string Condition(bool atom) {
    const double r = U(0, 1);
    if (r < 0.7) return Simple(atom);
    if (r < 0.85) return Simple(atom) + " && " + Simple(atom);
    return Simple(atom) + " || " + Simple(atom);
  }

  std::string ScaledAtom(double* duration) {
    const int a = I(0, static_cast<int>(atom_T_.size()) - 1);
    double alpha = 1, beta = 1;
    std::string args;
    if (U(0, 1) < 0.5) {
      const double choices[] = {-1, 0.5, 1.5, -0.5, Round(U(-1.5, 1.5), 0.01)};
      alpha = choices[I(0, 4)];
      args = Num(alpha);
    }
    if (U(0, 1) < 0.4) {
      beta = Round(U(0.3, 1.5), 0.01);
      args = args.empty() ? "beta = " + Num(beta) : args + ", " + Num(beta);
    }
    *duration += beta * atom_T_[a];
    return "a" + std::to_string(a) + (args.empty() ? "" : "(" + args + ")");
  }

  std::string Block(int depth, double* duration) {
    std::string s = "{ ";
    const int items = I(1, 3);
    for (int i = 0; i < items; ++i) {
      if (depth < 3 && U(0, 1) < 0.25) {
        s += Block(depth + 1, duration) + " ";
      } else {
        s += ScaledAtom(duration) + " ";
      }
    }
    s += "}";
    if (U(0, 1) < 0.35) s += " until " + Condition(false);
    if (U(0, 1) < 0.35) s += " for " + Num(Round(U(0.2, 2.0), 0.01));
    return s;
  }

  void MakeDisks(const Trace& centre, Case* c) {
    const double r = U(0, 1);
    c->kind = r < 0.3 ? "safe" : r < 0.5 ? "tight" : r < 0.7 ? "clip" : "graze";
    const bool tight = c->kind == "tight";
    const double rlo = tight ? 0.08 : 0.3, rhi = tight ? 0.3 : 1.0, off = tight ? 0.5 : 0.3;
    double s = 0, next = 0;
    Point last(centre.sample_states[0][0], centre.sample_states[0][1]);
    for (std::size_t i = 0; i < centre.sample_states.size(); ++i) {
      const Point p(centre.sample_states[i][0], centre.sample_states[i][1]);
      s += (p - last).norm();
      last = p;
      if (i > 0 && s < next) continue;
      // The centre run within (1 - off) r of p along the way stays inside.
      const double radius = U(rlo, rhi), angle = U(-std::numbers::pi, std::numbers::pi), d = U(0, off * radius);
      c->disks.push_back({{Round(p.x() + d * std::cos(angle), 1e-4), Round(p.y() + d * std::sin(angle), 1e-4)},
                          Round(radius, 1e-4)});
      next = s + (1 - off) * radius - 1e-3;
    }
    if (c->kind == "clip") {
      const int cuts = I(1, 2);
      for (int k = 0; k < cuts; ++k) {
        const int i = I(0, static_cast<int>(c->disks.size()) - 1);
        if (c->disks.size() > 1 && U(0, 1) < 0.4) {
          c->disks.erase(c->disks.begin() + i);
        } else {
          c->disks[i].radius = Round(c->disks[i].radius * U(0.05, 0.6), 1e-4);
        }
      }
    }
  }

  std::mt19937_64 rng_;
  std::uint64_t seed_ = 0;
  bool car_ = false;
  double sx_ = 0, sy_ = 0, sth_ = 0;
  std::vector<double> atom_T_;
  std::vector<std::string> named_;
  double duration_ = 0, named_duration_ = 0;
};

// ---------------------------------------------------------------------------
// Sampled trajectories: the box's corners, its centre, random points; the
// disturbance as random piecewise-constant signals, extreme constants included.

struct Sample {
  std::vector<double> start;
  Disturbance disturbance;
};

Disturbance Extreme(const std::vector<double>& bounds, std::mt19937_64& rng) {
  if (bounds.empty()) return {};
  std::vector<double> v;
  for (double b : bounds) v.push_back(std::bernoulli_distribution(0.5)(rng) ? b : -b);
  return Disturbance::Constant(v);
}

std::vector<Sample> Samples(const Case& c, int count, std::mt19937_64& rng) {
  const auto& centre = c.program.start;
  const auto& hw = c.half_widths;
  const int n = static_cast<int>(centre.size());
  std::vector<Sample> out;
  for (int mask = 0; mask < (1 << n); ++mask) {
    Sample s{centre, Extreme(c.disturbance, rng)};
    for (int i = 0; i < n; ++i) s.start[i] += (mask >> i & 1 ? 1 : -1) * hw[i];
    out.push_back(std::move(s));
  }
  out.push_back({centre, {}});
  if (!c.disturbance.empty()) {
    for (int mask = 0; mask < 4; ++mask) {
      out.push_back({centre, Disturbance::Constant({(mask & 1 ? 1 : -1) * c.disturbance[0],
                                                    (mask & 2 ? 1 : -1) * c.disturbance[1]})});
    }
  }
  std::uniform_real_distribution<double> unit(-1, 1);
  while (static_cast<int>(out.size()) < count) {
    Sample s{centre, {}};
    for (int i = 0; i < n; ++i) s.start[i] += unit(rng) * hw[i];
    const double kind = 0.5 * (unit(rng) + 1);
    if (!c.disturbance.empty() && kind >= 0.15) {
      if (kind < 0.4) {
        s.disturbance = Extreme(c.disturbance, rng);
      } else {
        const bool bang = unit(rng) < 0;
        for (double t = 0; t < c.horizon; t += 0.05 + 0.375 * (unit(rng) + 1)) {
          std::vector<double> v;
          for (double b : c.disturbance) v.push_back(bang ? (unit(rng) < 0 ? -b : b) : unit(rng) * b);
          s.disturbance.breaks.push_back(t);
          s.disturbance.values.push_back(v);
        }
      }
    }
    out.push_back(std::move(s));
  }
  out.resize(count);
  return out;
}

// Graze: shrinks every disk by the same amount (every OutsideBy grows by it) so
// that the worst of a few sampled runs ends up `delta` in [-0.01, 0.003] from
// the boundary: barely inside, or barely out.
void Graze(Case* c, std::uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x67a2e5ULL);
  SimOptions exact;
  exact.thin = false;
  double worst = -std::numeric_limits<double>::infinity();
  for (const auto& s : Samples(*c, kStatTrajectories, rng)) {
    worst = std::max(worst, Simulate(c->program, s.start, s.disturbance, c->disks, exact).worst_outside);
  }
  const double shrink = std::uniform_real_distribution<double>(-0.01, 0.003)(rng) - worst;
  for (auto& d : c->disks) d.radius = Round(std::max(0.02, d.radius - shrink), 1e-6);
}

// ---------------------------------------------------------------------------
// Checking one case.

struct Stats {
  int plans = 0, certified = 0, violated = 0, unknown = 0, threw = 0;
  int robust = 0, robust_certified = 0;  // reference least clearance >= 1e-3
  int false_certificates = 0, false_violations = 0, far_witnesses = 0;
  int fine_reruns = 0, rejected_draws = 0, over_budget = 0;
  long trajectories = 0;
  double certify_ms = 0, sim_ms = 0, worst_witness_distance = 0;
  std::map<std::string, std::array<int, 3>> by_kind;  // certified, violated, unknown per kind of disks
  void Add(const Stats& o) {
    for (const auto& [k, v] : o.by_kind) {
      for (int i = 0; i < 3; ++i) by_kind[k][i] += v[i];
    }
    plans += o.plans, certified += o.certified, violated += o.violated, unknown += o.unknown, threw += o.threw;
    robust += o.robust, robust_certified += o.robust_certified;
    false_certificates += o.false_certificates, false_violations += o.false_violations;
    far_witnesses += o.far_witnesses, fine_reruns += o.fine_reruns, rejected_draws += o.rejected_draws;
    over_budget += o.over_budget;
    trajectories += o.trajectories, certify_ms += o.certify_ms, sim_ms += o.sim_ms;
    worst_witness_distance = std::max(worst_witness_distance, o.worst_witness_distance);
  }
  [[nodiscard]] std::string Line(const std::string& what) const {
    std::ostringstream s;
    s << "[soundness] " << what << ": " << plans << " plans: certified " << certified << ", violated " << violated
      << ", unknown " << unknown << ", threw " << threw << "; certified among " << robust
      << " plans with reference clearance >= 1e-3: " << robust_certified << " ("
      << (robust ? 100.0 * robust_certified / robust : 0.0) << "%); false certificates " << false_certificates
      << ", unconfirmed witnesses " << false_violations << ", witness enclosures missed by their run " << far_witnesses
      << " (worst " << worst_witness_distance << " m); " << trajectories << " reference runs (" << fine_reruns
      << " fine re-runs); certify " << certify_ms / 1000 << " s (" << over_budget
      << " plans over 10x the budget), reference " << sim_ms / 1000 << " s; certified/violated/unknown by disks and by model:";
    for (const auto& [k, v] : by_kind) s << ' ' << k << ' ' << v[0] << '/' << v[1] << '/' << v[2];
    return s.str();
  }
};

double Ms(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

mdle::verify::CertifyOptions Options(const Case& c, int budget_ms) {
  mdle::verify::CertifyOptions o;
  o.initial_half_widths = c.half_widths;
  o.disturbance = c.disturbance;
  o.budget_ms = budget_ms;
  return o;
}

// Certifies the case and checks the verdict against the reference. Returns it.
Verdict CheckCase(const Case& c, std::uint64_t seed, Stats* stats, int budget_ms = 200, int* reported = nullptr) {
  ++stats->plans;
  const auto t0 = std::chrono::steady_clock::now();
  mdle::verify::Certificate cert;
  try {
    cert = mdle::verify::Certify(c.program, c.disks, Options(c, budget_ms));
  } catch (const std::exception& e) {
    ++stats->threw;
    stats->certify_ms += Ms(t0);
    ADD_FAILURE() << "Certify threw: " << e.what() << "\n" << c.Describe();
    return Verdict::kUnknown;
  }
  stats->certify_ms += Ms(t0);
  const auto t1 = std::chrono::steady_clock::now();
  std::mt19937_64 rng(seed ^ 0x5eedf00dULL);
  const bool certified = cert.verdict == Verdict::kCertified;
  const auto samples = Samples(c, certified ? kTrajectories : kStatTrajectories, rng);
  double worst = -std::numeric_limits<double>::infinity();
  bool failed = false;
  for (const auto& s : samples) {
    if (failed) break;  // one reproducer per plan is enough
    ++stats->trajectories;
    Trace tr = Simulate(c.program, s.start, s.disturbance, c.disks);
    if (certified && tr.worst_outside > kRecheck) {
      ++stats->fine_reruns;
      tr = Simulate(c.program, s.start, s.disturbance, c.disks, Fine());
    }
    worst = std::max(worst, tr.worst_outside);
    if (certified && tr.worst_outside > kExitTol && !failed) {
      failed = true;
      ++stats->false_certificates;
      if (reported == nullptr || (*reported)++ < 10) {
        std::ostringstream m;
        m.precision(17);
        m << "FALSE CERTIFICATE: certified, but the reference run from start " << Tuple(s.start)
          << " under disturbance " << s.disturbance.ToString() << " leaves the union at plan time "
          << tr.exit_time << " at (" << tr.exit_point.x() << ", " << tr.exit_point.y() << "), outside by up to "
          << tr.worst_outside << " (at t = " << tr.worst_time << ")\nreference atoms:\n"
          << Runs(c.program, tr) << c.Describe();
        ADD_FAILURE() << m.str();
      }
    }
  }
  if (worst <= -1e-3) {
    ++stats->robust;
    if (certified) ++stats->robust_certified;
    // MDLE_SOUNDNESS_MISSES=1: why a plan with clearance to spare did not certify.
    if (!certified && std::getenv("MDLE_SOUNDNESS_MISSES") != nullptr)
      std::cout << "[soundness] miss: " << c.label << " " << c.kind << " "
                << mdle::verify::to_string(cert.verdict) << ": "
                << (cert.unknown ? cert.unknown->reason : std::string("(witness)")) << " | atom "
                << (cert.unknown ? cert.unknown->name : std::string()) << " width "
                << (cert.unknown ? cert.unknown->width : 0.0) << std::endl;
  }
  const int v = cert.verdict == Verdict::kCertified ? 0 : cert.verdict == Verdict::kViolated ? 1 : 2;
  ++stats->by_kind[c.kind][v];
  ++stats->by_kind[std::string("model:") + c.program.model->name()][v];
  switch (cert.verdict) {
    case Verdict::kCertified: ++stats->certified; break;
    case Verdict::kUnknown: ++stats->unknown; break;
    case Verdict::kViolated: {
      ++stats->violated;
      if (!cert.witness || cert.witness->start.size() != c.program.start.size()) {
        ++stats->false_violations;
        ADD_FAILURE() << "violated without a witness start\n" << c.Describe();
        break;
      }
      const auto& w = *cert.witness;
      // The witness trajectory passes through the (x, y) of its enclosure at w.t.
      const mdle::geometry::Box where{w.lo.at(0), w.lo.at(1), w.hi.at(0), w.hi.at(1)};
      SimOptions probe;
      probe.probe = where;
      Trace tr = Simulate(c.program, w.start, {}, c.disks, probe);
      // The brief's witness runs without disturbance; a disturbed one may need its extremes.
      for (int mask = 0; mask < 4 && tr.worst_outside <= -kExitTol && !c.disturbance.empty(); ++mask) {
        tr = Simulate(c.program, w.start,
                      Disturbance::Constant({(mask & 1 ? 1 : -1) * c.disturbance[0], (mask & 2 ? 1 : -1) * c.disturbance[1]}),
                      c.disks, probe);
      }
      if (tr.worst_outside <= -kExitTol) {
        SimOptions fine = Fine();
        fine.probe = where;
        tr = Simulate(c.program, w.start, {}, c.disks, fine);
      }
      stats->worst_witness_distance = std::max(stats->worst_witness_distance, tr.probe_distance);
      if (tr.worst_outside <= -kExitTol) {
        ++stats->false_violations;
        std::ostringstream m;
        m.precision(17);
        m << "UNCONFIRMED WITNESS: violated, but the reference run from the witness start " << Tuple(w.start)
          << " stays inside (least clearance " << -tr.worst_outside << "); witness point (" << w.point.x() << ", "
          << w.point.y() << ") at atom " << w.name << " t = " << w.t << "\nreference atoms:\n"
          << Runs(c.program, tr) << c.Describe();
        ADD_FAILURE() << m.str();
      } else if (tr.probe_distance > 5e-4) {  // sub-samples near the box are 1e-4 s apart
        ++stats->far_witnesses;
        std::ostringstream m;
        m.precision(17);
        m << "witness enclosure [" << where.xmin << ", " << where.xmax << "] x [" << where.ymin << ", " << where.ymax
          << "] at atom " << w.name << " t = " << w.t << " is " << tr.probe_distance
          << " m from the reference run from its start " << Tuple(w.start) << "\n" << Runs(c.program, tr) << c.Describe();
        ADD_FAILURE() << m.str();
      }
      break;
    }
  }
  stats->sim_ms += Ms(t1);
  return cert.verdict;
}

int PlanCount() {
  const char* env = std::getenv("MDLE_ADVERSARIAL_PLANS");
  if (env == nullptr || *env == '\0') return 10000;
  return std::max(0, std::atoi(env));
}

constexpr int kShards = 4;
constexpr int kBudgetMs = 200;  // Certify's budget per random plan

Stats& Total() {
  static Stats total;
  return total;
}

// Plans [k N / 4, (k + 1) N / 4) of the N random plans; plan i draws from seed i.
void RunShard(int shard) {
  const int n = PlanCount();
  const int first = static_cast<long>(n) * shard / kShards, last = static_cast<long>(n) * (shard + 1) / kShards;
  const char* only = std::getenv("MDLE_SOUNDNESS_PLAN");  // reproduce one plan by its index
  Stats stats;
  int reported = 0;
  for (int i = first; i < last; ++i) {
    if (only != nullptr && *only != '\0' && std::atoi(only) != i) continue;
    const std::uint64_t seed = 0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(i + 1);
    Generator gen(seed);
    std::optional<Case> c;
    while (!(c = gen.Draw())) ++stats.rejected_draws;
    if (c->kind == "graze") Graze(&*c, seed);
    c->label = "plan " + std::to_string(i) + " (MDLE_SOUNDNESS_PLAN=" + std::to_string(i) + ")";
    if (only != nullptr && *only != '\0') std::cout << c->Describe();
    if (std::getenv("MDLE_SOUNDNESS_VERBOSE") != nullptr) std::cout << "[soundness] plan " << i << std::endl;
    const double before = stats.certify_ms;
    CheckCase(*c, seed, &stats, kBudgetMs, &reported);
    if (stats.certify_ms - before > 10.0 * kBudgetMs + 1000 && stats.over_budget++ < 3) {
      std::cout << "[soundness] note: Certify took " << stats.certify_ms - before << " ms (budget " << kBudgetMs
                << " ms)\n" << c->Describe();
    }
  }
  std::cout << stats.Line("shard " + std::to_string(shard) + " of " + std::to_string(kShards)) << std::endl;
  Total().Add(stats);
  if (Total().plans > stats.plans) std::cout << Total().Line("all shards in this process") << std::endl;
  testing::Test::RecordProperty("plans", stats.plans);
  testing::Test::RecordProperty("certified", stats.certified);
  testing::Test::RecordProperty("violated", stats.violated);
  testing::Test::RecordProperty("unknown", stats.unknown);
  testing::Test::RecordProperty("false_certificates", stats.false_certificates);
  EXPECT_EQ(stats.false_certificates, 0) << "false certificates (reproducers above)";
  // Completeness: plans with at least 1e-3 m of reference clearance certify
  // (95.5% over all 10,000 plans, 94.9-96.0% per shard, when measured; the
  // floor here leaves room for a shard's spread). MDLE_SOUNDNESS_MISSES=1
  // prints why each such plan did not.
  if (stats.robust >= 500)
    EXPECT_GE(stats.robust_certified, 0.94 * stats.robust) << "completeness fell";
  EXPECT_EQ(stats.false_violations, 0) << "violations whose witness does not leave (above)";
}

// Every certificate over a quarter of the random plans holds on 200 reference runs each; every witness leaves.
TEST(Soundness, RandomPlansShard0) { RunShard(0); }
TEST(Soundness, RandomPlansShard1) { RunShard(1); }
TEST(Soundness, RandomPlansShard2) { RunShard(2); }
TEST(Soundness, RandomPlansShard3) { RunShard(3); }

// ---------------------------------------------------------------------------
// The regressions.

Case Given(const std::string& label, const std::string& text, std::vector<double> hw, std::vector<Disk> disks,
           double horizon) {
  Case c;
  c.label = label;
  c.text = text;
  c.program = mdle::automata::ParseProgramText(text, label + ".mdle");
  c.half_widths = std::move(hw);
  c.disks = std::move(disks);
  c.kind = "given";
  c.horizon = horizon;
  return c;
}

// Disks of radius r centred every `spacing` metres along the recorded run.
std::vector<Disk> AlongRun(const Trace& run, double spacing, double r) {
  std::vector<Disk> d;
  double s = 0, next = 0;
  for (std::size_t i = 0; i < run.sample_states.size(); ++i) {
    if (i > 0) {
      s += std::hypot(run.sample_states[i][0] - run.sample_states[i - 1][0],
                      run.sample_states[i][1] - run.sample_states[i - 1][1]);
    }
    if (i == 0 || s >= next || i + 1 == run.sample_states.size()) {
      d.push_back({{run.sample_states[i][0], run.sample_states[i][1]}, r});
      next = s + spacing;
    }
  }
  return d;
}

Trace Recorded(const std::string& text) {
  SimOptions o;
  o.record = true;
  const Program p = mdle::automata::ParseProgramText(text, "path.mdle");
  return Simulate(p, p.start, {}, {}, o);
}

void Report(const std::string& name, Verdict v) {
  std::cout << "[soundness] " << name << ": " << mdle::verify::to_string(v) << std::endl;
  testing::Test::RecordProperty("verdict", mdle::verify::to_string(v));
}

// (a) The interrupt holds at the box centre (the atom is skipped there) but not from y = -0.01, which drives 10 m.
TEST(SoundnessRegression, InterruptHoldingOnlyAtSomeStartsIsNotCertified) {
  const std::string text =
      "model unicycle\nstart (x = 0, y = 0, theta = 0)\n"
      "atom go u = (v = 1, omega = 0) until y > -0.001 for 10\nplan { go }\n";
  const Case c = Given("until_y", text, {0.01, 0.01, 0}, {{{0.2, 0}, 0.5}}, 10);
  const Trace low = Simulate(c.program, {0, -0.01, 0}, {}, c.disks);
  ASSERT_EQ(low.atoms.size(), 1u);
  EXPECT_EQ(low.atoms[0].ended_by, "timer");
  EXPECT_NEAR(low.end_state[0], 10.0, 1e-9);
  EXPECT_GT(low.worst_outside, 1.0);
  Stats stats;
  const Verdict v = CheckCase(c, 1, &stats, 2000);
  Report("(a) until y > -0.001", v);
  EXPECT_NE(v, Verdict::kCertified) << c.Describe();
}

// (b) A narrow window abs(x - 0.52) < 0.001 ends the drive at x = 0.519, then the turn: a certifier must not
// miss the window (disks along the path that misses it are not certified; disks along the true path are not
// violated by a bogus witness).
TEST(SoundnessRegression, NarrowWindowIsNotMissed) {
  const std::string text =
      "model unicycle\nstart (x = 0, y = 0, theta = 0)\n"
      "atom go   u = (v = 1, omega = 0) until abs(x - 0.52) < 0.001 for 2\n"
      "atom turn u = (v = 1, omega = 1.5) for 1\nplan { go turn }\n";
  const Program p = mdle::automata::ParseProgramText(text, "window.mdle");
  const Trace truth = Simulate(p, p.start, {}, {});
  ASSERT_EQ(truth.atoms.size(), 2u);
  EXPECT_EQ(truth.atoms[0].ended_by, "interrupt");
  EXPECT_NEAR(truth.atoms[0].duration, 0.519, 1e-9);
  // The way the plan would go if the window were missed: 2 m straight, then the turn.
  const Trace missed = Recorded(
      "model unicycle\nstart (x = 0, y = 0, theta = 0)\n"
      "atom go   u = (v = 1, omega = 0) for 2\natom turn u = (v = 1, omega = 1.5) for 1\nplan { go turn }\n");
  const Trace true_path = Recorded(
      "model unicycle\nstart (x = 0, y = 0, theta = 0)\n"
      "atom go   u = (v = 1, omega = 0) for 0.519\natom turn u = (v = 1, omega = 1.5) for 1\nplan { go turn }\n");
  for (const std::vector<double>& hw : {std::vector<double>{0, 0, 0}, std::vector<double>{0.005, 0.005, 0.002}}) {
    const Case wrong = Given("window_missed_disks", text, hw, AlongRun(missed, 0.1, 0.2), 3);
    ASSERT_GT(Simulate(p, p.start, {}, wrong.disks).worst_outside, 0.1);
    Stats stats;
    const Verdict v = CheckCase(wrong, 2, &stats, 2000);
    Report("(b) window, disks along the missed-window path, box " + Tuple(hw), v);
    EXPECT_NE(v, Verdict::kCertified) << wrong.Describe();
    const Case right = Given("window_true_disks", text, hw, AlongRun(true_path, 0.05, 0.15), 3);
    ASSERT_LT(Simulate(p, p.start, {}, right.disks).worst_outside, -0.05);
    Stats stats2;
    Report("(b) window, disks along the true path, box " + Tuple(hw), CheckCase(right, 3, &stats2, 2000));
    EXPECT_EQ(stats2.false_certificates + stats2.false_violations, 0);
  }
}

// (c) omega = 1 - theta only approaches theta = 1: `until theta >= 1` never fires and the atom runs 100 s.
TEST(SoundnessRegression, AsymptoticInterruptRunsItsWholeTimer) {
  const std::string text =
      "model unicycle\nstart (x = 0, y = 0, theta = 0)\n"
      "atom home u = (v = 1, omega = 1 - theta) until theta >= 1 for 100\nplan { home }\n";
  const Program p = mdle::automata::ParseProgramText(text, "asymptote.mdle");
  const Trace truth = Simulate(p, p.start, {}, {});
  ASSERT_EQ(truth.atoms.size(), 1u);
  EXPECT_EQ(truth.atoms[0].ended_by, "timer");
  EXPECT_DOUBLE_EQ(truth.atoms[0].duration, 100.0);
  // Disks along the first 45 s only.
  const Trace first = Recorded(
      "model unicycle\nstart (x = 0, y = 0, theta = 0)\n"
      "atom home u = (v = 1, omega = 1 - theta) for 45\nplan { home }\n");
  const auto disks = AlongRun(first, 0.5, 1.0);
  for (const std::vector<double>& hw : {std::vector<double>{0, 0, 0}, std::vector<double>{0.01, 0.01, 0.01}}) {
    const Case c = Given("asymptote", text, hw, disks, 100);
    ASSERT_GT(Simulate(p, p.start, {}, c.disks).worst_outside, 10.0);
    Stats stats;
    const Verdict v = CheckCase(c, 4, &stats, 5000);
    Report("(c) until theta >= 1, box " + Tuple(hw), v);
    EXPECT_NE(v, Verdict::kCertified) << c.Describe();
  }
}

// (d) The README's hello example with the box 0.02, 0.02, 0.01: if certified, every sampled run stays inside.
TEST(SoundnessRegression, ReadmeHelloExample) {
  const std::string text =
      "model unicycle\nstart (x = 0, y = 0, theta = 0)\nlambda 0.1\n\n"
      "atom forward u = (v = 1, omega = 0) for 1\n"
      "atom turn    u = (v = 0, omega = 1) for 1.5707963267948966\n"
      "atom cruise  u = (v = 1, omega = 0) until y > 0.5 for 2\n\n"
      "plan {\n  forward\n  turn\n  cruise\n}\n";
  const Case c = Given("hello", text, {0.02, 0.02, 0.01}, {{{0.5, 0}, 0.75}, {{1, 0.5}, 0.6}}, 5);
  const Trace centre = Simulate(c.program, c.program.start, {}, c.disks);
  EXPECT_NEAR(centre.end_state[0], 1.0, 1e-9);
  EXPECT_NEAR(centre.end_state[1], 0.5, 1e-9);
  Stats stats;
  const Verdict v = CheckCase(c, 5, &stats, 10000);
  Report("(d) README hello", v);
  EXPECT_EQ(stats.false_certificates + stats.false_violations, 0);
}

// ---------------------------------------------------------------------------
// The reference simulator against closed forms.

Trace RunText(const std::string& body, const std::string& model = "model unicycle\nstart (x = 0, y = 0, theta = 0)\n",
          const Disturbance& d = {}) {
  const Program p = mdle::automata::ParseProgramText(model + body, "ref.mdle");
  return Simulate(p, p.start, d, {});
}

// Straight lines, arcs, located interrupts, the skip rule and saturation match their closed forms.
TEST(ReferenceSim, MatchesClosedForms) {
  Trace t = RunText("atom go u = (v = 1, omega = 1) for pi\nplan { go }\n");
  EXPECT_NEAR(t.end_state[0], 0.0, 1e-10);  // x = sin t, y = 1 - cos t
  EXPECT_NEAR(t.end_state[1], 2.0, 1e-10);
  EXPECT_NEAR(t.end_state[2], std::numbers::pi, 1e-12);
  t = RunText("atom go u = (v = 1, omega = 0) until x > 0.5 for 2\nplan { go }\n");
  EXPECT_EQ(t.atoms[0].ended_by, "interrupt");
  EXPECT_NEAR(t.atoms[0].duration, 0.5, 1e-12);
  t = RunText("atom go u = (v = 1, omega = 0) until x > -1 for 2\nplan { go }\n");
  EXPECT_EQ(t.atoms[0].ended_by, "skipped");
  EXPECT_EQ(t.end_state[0], 0.0);
  t = RunText("u_max (v = 1.5, omega = 1)\natom go u = (v = 1, omega = 0.5) for 1\nplan { go(alpha = -2) }\n");
  EXPECT_NEAR(t.end_state[2], -1.0, 1e-12);  // omega = -1 (clamped from -1), v = -1.5
  EXPECT_NEAR(t.end_state[0], -1.5 * std::sin(1.0), 1e-10);
  t = RunText("atom go u = (v = 1, omega = 1 - theta) for 3\nplan { go }\n");
  EXPECT_NEAR(t.end_state[2], 1 - std::exp(-3.0), 1e-10);
  t = RunText("atom go u = (v = 1, omega = 0) for 1\nplan { go }\n", "model unicycle\nstart (x = 0, y = 0, theta = 0)\n",
          Disturbance::Constant({0.1, 0}));
  EXPECT_NEAR(t.end_state[0], 1.1, 1e-12);
  // The car at a fixed steering angle drives a circle of radius L / tan(phi).
  t = RunText("atom go u = (v = 1, steer = 0) for 1\nplan { go }\n",
          "model car(wheelbase = 0.5)\nstart (x = 0, y = 0, theta = 0, phi = 0.3)\n");
  const double rho = 0.5 / std::tan(0.3);
  EXPECT_NEAR(t.end_state[0], rho * std::sin(1 / rho), 1e-10);
  EXPECT_NEAR(t.end_state[1], rho * (1 - std::cos(1 / rho)), 1e-10);
}

// Behaviour and plan interrupts and timers end the running atom; `t` there is time since the behaviour started.
TEST(ReferenceSim, BehavioursAndPlanEndWhatRuns) {
  Trace t = RunText(
      "atom go u = (v = 1, omega = 0) for 1\natom turn u = (v = 0, omega = 1) for 1\n"
      "plan { { go turn } for 0.3\n { go { turn go } until t >= 0.5 } }\n");
  ASSERT_EQ(t.atoms.size(), 3u);
  EXPECT_NEAR(t.atoms[0].duration, 0.3, 1e-12);
  EXPECT_EQ(t.atoms[0].ended_by, "behaviour");
  EXPECT_NEAR(t.atoms[1].t0, 0.3, 1e-12);  // the second behaviour
  EXPECT_EQ(t.atoms[1].ended_by, "timer");
  EXPECT_EQ(t.atoms[2].ended_by, "behaviour");  // turn: its behaviour's t is time since that behaviour started
  EXPECT_NEAR(t.atoms[2].duration, 0.5, 1e-12);
  t = RunText(
      "atom go u = (v = 1, omega = 0) for 1\natom turn u = (v = 0, omega = 1) for 1\n"
      "plan { { go { turn go } } until t >= 1.5 }\n");
  ASSERT_EQ(t.atoms.size(), 2u);
  EXPECT_NEAR(t.atoms[1].duration, 0.5, 1e-12);
  EXPECT_EQ(t.atoms[1].ended_by, "behaviour");
  t = RunText("atom go u = (v = 1, omega = 0) for 1\nplan for 1.5 { go go go }\n");
  ASSERT_EQ(t.atoms.size(), 2u);
  EXPECT_EQ(t.atoms[1].ended_by, "plan");
  EXPECT_NEAR(t.end_state[0], 1.5, 1e-12);
  t = RunText("atom go u = (v = 1, omega = 0) for 1\nplan until x > 0.25 && x < 0.27 { go go }\n");
  ASSERT_EQ(t.atoms.size(), 1u);
  EXPECT_NEAR(t.end_state[0], 0.25, 1e-12);
  // A window of 1e-4 s on a 5e-3 s step is still seen.
  t = RunText("atom go u = (v = 1, omega = 0) until abs(x - 0.3) < 0.00005 for 1\nplan { go }\n");
  EXPECT_NEAR(t.atoms[0].duration, 0.29995, 1e-12);
}

}  // namespace
