#include "verify/certify.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <random>

#include "automata/executor.h"
#include "automata/plan_io.h"

namespace {

using mdle::geometry::Disk;
using mdle::verify::Certify;
using mdle::verify::CertifyOptions;
using mdle::verify::Timing;
using mdle::verify::Verdict;
using nlohmann::json;

Disk D(double x, double y, double r) { return Disk{{x, y}, r}; }

// A one-behaviour unicycle program from (x, y, theta): atoms given as
// {name, [u...], interrupt-or-null, T}, run in order with alpha = beta = 1.
mdle::automata::Program Plan(std::vector<double> start, const json& alphabet, const json& plan,
                             const std::string& model = "unicycle") {
  json doc = {{"format", "mdle-plan/1"}, {"model", model}, {"start", start},
              {"alphabet", alphabet}, {"plan", plan}};
  return mdle::automata::ProgramFromJson(doc, "test");
}

json Word(std::initializer_list<const char*> names) {
  json b = json::array();
  for (const char* n : names) b.push_back({{"atom", n}, {"alpha", 1}, {"beta", 1}});
  return json::array({b});
}

// A straight segment from (-1, 0) to (1, 0) in the disk of radius 2 at the origin: certified, margin just under 1.
TEST(Certify, StraightLineInOneDiskHasTheAnalyticMargin) {
  const auto p = Plan({-1, 0, 0}, {{"go", {{"u", {"1", "0"}}, {"T", 2}}}}, Word({"go"}));
  const auto c = Certify(p, {D(0, 0, 2)});
  ASSERT_EQ(c.verdict, Verdict::kCertified) << mdle::verify::FormatReport(c);
  EXPECT_LE(c.min_margin, 1.0);
  EXPECT_GT(c.min_margin, 0.99);
  EXPECT_EQ(c.atoms.size(), 1u);
  EXPECT_EQ(c.atoms[0].disks, std::vector<int>{0});
}

// Driving 3 m out of a unit disk is violated, with a witness at y = 0 beyond x = 1.
TEST(Certify, LeavingTheDiskIsViolatedWithAWitness) {
  const auto p = Plan({0, 0, 0}, {{"go", {{"u", {"1", "0"}}, {"T", 3}}}}, Word({"go"}));
  const auto c = Certify(p, {D(0, 0, 1)});
  ASSERT_EQ(c.verdict, Verdict::kViolated);
  ASSERT_TRUE(c.witness.has_value());
  EXPECT_GT(c.witness->point.x(), 1.0);
  EXPECT_NEAR(c.witness->point.y(), 0.0, 1e-12);
  EXPECT_NEAR(c.witness->t, c.witness->point.x(), 1e-9);  // x(t) = t at unit speed
}

// A full turn on the unit circle around (0, 1) (v = omega = 1) stays in the disk of radius 1.25 there; the
// margin of pi/8 pieces' axis-aligned boxes is 1.25 - |far corner| = 1.25 - 1.176 at worst.
TEST(Certify, ArcsAreEnclosedByTheirExtremeAngles) {
  const auto p = Plan({0, 0, 0}, {{"turn", {{"u", {"1", "1"}}, {"T", 2 * std::numbers::pi}}}}, Word({"turn"}));
  const auto c = Certify(p, {D(0, 1, 1.25)});
  ASSERT_EQ(c.verdict, Verdict::kCertified) << mdle::verify::FormatReport(c);
  EXPECT_LE(c.min_margin, 0.25);
  EXPECT_GT(c.min_margin, 0.07);
  // The full circle reaches y = 2: a disk of radius 0.999 misses it.
  const auto v = Certify(p, {D(0, 1, 0.999)});
  EXPECT_EQ(v.verdict, Verdict::kViolated);
}

// A feedback atom (heading regulated to 0 from 0.5) is certified by validated integration.
TEST(Certify, FeedbackAtomsAreCertifiedByValidatedIntegration) {
  const auto p = Plan({0, 0, 0.5}, {{"reg", {{"u", {"1", "-2 * theta"}}, {"T", 3}}}}, Word({"reg"}));
  const auto c = Certify(p, {D(1.5, 0.2, 1.8)});
  ASSERT_EQ(c.verdict, Verdict::kCertified) << mdle::verify::FormatReport(c);
  EXPECT_GT(c.pieces.size(), 10u);
  // theta(t) = 0.5 exp(-2t): the enclosure of theta at the end holds 0.5 e^-6.
  const auto& last = c.pieces.back();
  EXPECT_LE(last.lo[2], 0.5 * std::exp(-6.0));
  EXPECT_GE(last.hi[2], 0.5 * std::exp(-6.0));
  EXPECT_LT(last.hi[2] - last.lo[2], 1e-2);
}

// An initial box: a small one certifies; a wide one whose corner starts
// outside the disk is violated, with that corner as the witness's start and
// a point proven outside on its own trajectory.
TEST(Certify, InitialBoxesAreCovered) {
  const auto p = Plan({0, 0, 0}, {{"go", {{"u", {"1", "0"}}, {"T", 1}}}}, Word({"go"}));
  CertifyOptions o;
  o.initial_half_widths = {0.05, 0.05, 0.05};
  const auto c = Certify(p, {D(0.5, 0, 0.8)}, o);
  EXPECT_EQ(c.verdict, Verdict::kCertified) << mdle::verify::FormatReport(c);
  o.initial_half_widths = {0.5, 0.5, 0.5};
  const auto u = Certify(p, {D(0.5, 0, 0.8)}, o);
  ASSERT_EQ(u.verdict, Verdict::kViolated) << mdle::verify::FormatReport(u);
  ASSERT_TRUE(u.witness.has_value());
  ASSERT_EQ(u.witness->start.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(u.witness->start[i]), 0.5 + 1e-12);
  // x(t) = x0 + t cos(theta0), y(t) = y0 + t sin(theta0): the point lies on it.
  const auto& s = u.witness->start;
  const double t = u.witness->t;
  EXPECT_NEAR(u.witness->point.x(), s[0] + t * std::cos(s[2]), 1e-9);
  EXPECT_NEAR(u.witness->point.y(), s[1] + t * std::sin(s[2]), 1e-9);
  EXPECT_GT(std::hypot(u.witness->point.x() - 0.5, u.witness->point.y()), 0.8);
  // Inside the disk from every start but the box too wide for the
  // enclosures within a tiny budget of parts: unknown, never a witness.
  o.initial_half_widths = {0.1, 0.1, 0.5};
  o.max_initial_parts = 1;
  const auto w = Certify(p, {D(0.5, 0, 1.2)}, o);
  EXPECT_NE(w.verdict, Verdict::kViolated) << mdle::verify::FormatReport(w);
  EXPECT_FALSE(w.witness.has_value());
}

// `any` timing: the sensor in east's interrupt may fire anywhere, and
// stopping anywhere on the way before turning up leaves a corridor that the
// executed run (no world: eye reads +inf, so it stops at x = 2) stays in.
TEST(Certify, AnyTimingCoversEverySwitchingTime) {
  const json alphabet = {{"east", {{"u", {"1", "0"}}, {"interrupt", "x >= 2 || eye < 0.5"}, {"T", 4}}},
                         {"north", {{"u", {"1", "0"}}, {"T", 2}}},
                         {"left", {{"u", {"0", "1"}}, {"T", std::numbers::pi / 2}}}};
  const auto p = Plan({0, 0, 0}, alphabet, Word({"east", "left", "north"}));
  // A corridor along y = 0 to x = 2, then up along x = 2.
  const std::vector<Disk> disks = {D(0, 0, 0.6), D(1, 0, 0.6), D(2, 0, 0.6), D(2, 1, 0.6), D(2, 2, 0.6)};
  CertifyOptions o;
  const auto executed = Certify(p, disks, o);
  EXPECT_EQ(executed.verdict, Verdict::kCertified) << mdle::verify::FormatReport(executed);
  o.timing = Timing::kAny;
  const auto any = Certify(p, disks, o);
  EXPECT_NE(any.verdict, Verdict::kCertified);
  // Without the interrupt both modes certify the same run.
  const auto q = Plan({0, 0, 0}, {{"east", {{"u", {"1", "0"}}, {"T", 2}}},
                                  {"left", {{"u", {"0", "1"}}, {"T", std::numbers::pi / 2}}}},
                      Word({"east", "left", "east"}));
  EXPECT_EQ(Certify(q, disks, o).verdict, Verdict::kCertified);
  o.timing = Timing::kExecuted;
  EXPECT_EQ(Certify(q, disks, o).verdict, Verdict::kCertified);
}

// `any` timing certifies a plan whose interrupt may fire anywhere when every stop is safe.
TEST(Certify, AnyTimingCertifiesWhenEveryStopIsSafe) {
  const json alphabet = {{"east", {{"u", {"1", "0"}}, {"interrupt", "x >= 2"}, {"T", 4}}},
                         {"turn", {{"u", {"0", "1"}}, {"T", 1}}}};
  const auto p = Plan({0, 0, 0}, alphabet, Word({"east", "turn"}));
  CertifyOptions o;
  o.timing = Timing::kAny;
  const auto c = Certify(p, {D(0, 0, 1), D(1.5, 0, 1), D(3, 0, 1), D(4.5, 0, 1)}, o);
  EXPECT_EQ(c.verdict, Verdict::kCertified) << mdle::verify::FormatReport(c);
  EXPECT_TRUE(c.atoms[0].anytime);
}

// `any` timing: a behaviour's interrupt and timer end its atoms only where
// they can fire. East inside `{ east } until x >= 2` stops at x = 2 (east's
// own timer would take it to x = 4), so the turn and the climb after it
// start at (2, 0) and stay in the disks; a behaviour timer that cannot run
// out before the atoms' own (for 10 > 4) changes nothing. A plan whose
// climb starts anywhere on [0, 4] would leave them.
TEST(Certify, AnyTimingEndsAtomsWhereTheirBehavioursCanEnd) {
  const json alphabet = {{"east", {{"u", {"1", "0"}}, {"T", 4}}},
                         {"turn", {{"u", {"0", "1"}}, {"T", 1}}}};
  const json climb = {{"atom", "east"}, {"beta", 0.25}};  // 1 m
  const double half_pi = std::numbers::pi / 2;
  const std::vector<Disk> disks = {D(0, 0, 1), D(1.5, 0, 1), D(3, 0, 1), D(4.5, 0, 1),
                                   D(2, 0.6, 0.7)};
  CertifyOptions o;
  o.timing = Timing::kAny;
  for (const char* timer : {"", "10"}) {
    json behaviour = {{"items", {{{"atom", "east"}}}}, {"interrupt", "x >= 2"}};
    if (*timer) behaviour["T"] = std::stod(timer);
    const json plan = {{"items",
                        {behaviour,
                         {{"items", {{{"atom", "turn"}, {"beta", half_pi}}, climb}}}}}};
    const auto p = Plan({0, 0, 0}, alphabet, plan);
    const auto c = Certify(p, disks, o);
    EXPECT_EQ(c.verdict, Verdict::kCertified) << timer << "\n" << mdle::verify::FormatReport(c);
    ASSERT_EQ(c.atoms.size(), 3u);
    EXPECT_TRUE(c.atoms[0].anytime);
    // The climb's start set hugs x = 2 (end pieces refined to 1/16 of the
    // 0.44 s tube pieces), not east's whole sweep [0, 4].
    ASSERT_FALSE(c.atoms[2].starts.empty());
    double lo = 4, hi = 0;
    for (const auto& st : c.atoms[2].starts) {
      lo = std::min(lo, st.lo[0]);
      hi = std::max(hi, st.hi[0]);
    }
    EXPECT_LE(lo, 2.0);
    EXPECT_GE(hi, 2.0);
    EXPECT_GT(lo, 1.9);
    EXPECT_LT(hi, 2.1);
    const auto r = mdle::verify::Recheck(json::parse(mdle::verify::CertificateToJson(c).dump()));
    EXPECT_TRUE(r.valid) << (r.failures.empty() ? "" : r.failures[0]);
  }
  // A behaviour timer that may cut east anywhere after 1 s: the climb may
  // start anywhere on [1, 4]: not certified.
  const json plan = {{"items",
                      {{{"items", {{{"atom", "east"}}}}, {"T", 1.0}, {"interrupt", "x >= 5"}},
                       {{"items", {{{"atom", "turn"}, {"beta", half_pi}}, climb}}}}}};
  EXPECT_NE(Certify(Plan({0, 0, 0}, alphabet, plan), disks, o).verdict, Verdict::kCertified);
}

// The bundled parallel-parking plan (a `back_in` behaviour `until tail <
// 0.15 for 5` around five atoms) certifies under `any` timing in a 6 m disk:
// the tail sensor reads +inf without a world, so the behaviour's interrupt
// cannot end an atom, and its timer (5 s) outlasts its atoms (4 s). Before
// the behaviour frames were sifted, every atom passed on its whole tube:
// unknown.
TEST(Certify, ParallelParkingCertifiesUnderAnyTiming) {
  const auto p = mdle::automata::LoadProgram(std::string(MDLE_CASES_DIR) + "/plans/parallel_parking.mdle");
  CertifyOptions o;
  o.timing = Timing::kAny;
  const auto c = Certify(p, {D(0, 0, 6)}, o);
  EXPECT_EQ(c.verdict, Verdict::kCertified) << mdle::verify::FormatReport(c);
  const auto r = mdle::verify::Recheck(json::parse(mdle::verify::CertificateToJson(c).dump()));
  EXPECT_TRUE(r.valid) << (r.failures.empty() ? "" : r.failures[0]);
}

// The adversarial generator: an atom through the gap between two disks whose
// boundaries pass e outside the trajectory point P = x(t*) (or, with
// `inside`, e inside it), plus distractor disks away from P.
struct Case {
  mdle::automata::Program program;
  std::vector<Disk> disks;
  double e;
};

Case Adversarial(std::mt19937_64& rng, bool inside) {
  std::uniform_real_distribution<double> u(0, 1);
  double e = inside ? 1e-3 : std::pow(10.0, -9 + 6 * u(rng));
  const int kind = static_cast<int>(u(rng) * 10);  // 0-3 line, 4-7 arc, 8-9 feedback
  // The feedback trajectory is the executor's to ~1e-10: keep e well above that.
  if (kind >= 8) e = std::max(e, 1e-6);
  const double x0 = -2 + 4 * u(rng), y0 = -2 + 4 * u(rng), th0 = -3 + 6 * u(rng);
  const double v = 0.3 + 1.5 * u(rng) * (u(rng) < 0.2 ? -1 : 1);
  double w = 0;
  json alphabet;
  if (kind < 4) {
    alphabet = {{"a", {{"u", {mdle::automata::Expression::Constant(v).ToString(), "0"}}, {"T", 2}}}};
  } else if (kind < 8) {
    w = (u(rng) < 0.5 ? -1 : 1) * (0.2 + 1.2 * u(rng));
    alphabet = {{"a", {{"u", {mdle::automata::Expression::Constant(v).ToString(),
                              mdle::automata::Expression::Constant(w).ToString()}}, {"T", 2}}}};
  } else {
    alphabet = {{"a", {{"u", {mdle::automata::Expression::Constant(v).ToString(), "-0.8 * theta + 0.3 * sin(t)"}}, {"T", 2}}}};
  }
  Case c{Plan({x0, y0, th0}, alphabet, Word({"a"})), {}, e};
  // Positions along the run (the executor's, accurate to ~1e-10 for feedback).
  mdle::automata::ExecuteOptions eo;
  eo.sample_dt = 0.01;
  const auto run = mdle::automata::Execute(c.program, eo);
  const auto& tr = run.trajectory;
  const std::size_t n = tr.size();
  const std::size_t ip = n / 4 + static_cast<std::size_t>(u(rng) * (n / 2));
  const mdle::geometry::Point P(tr[ip].x[0], tr[ip].x[1]);
  const mdle::geometry::Point S(tr.front().x[0], tr.front().x[1]), E(tr.back().x[0], tr.back().x[1]);
  const double sign = inside ? 1 : -1;
  c.disks.push_back(Disk{S, (S - P).norm() + sign * e});
  c.disks.push_back(Disk{E, (E - P).norm() + sign * e});
  // Distractors, none reaching within e of P.
  for (int k = 0; k < 3; ++k) {
    const mdle::geometry::Point q(P.x() + (u(rng) - 0.5) * 3, P.y() + (u(rng) - 0.5) * 3);
    const double r = std::min(0.6 * u(rng), (q - P).norm() - 2 * e);
    if (r > 0.01) c.disks.push_back(Disk{q, r});
  }
  return c;
}

// Soundness: 10,000 plans that leave the union by 1e-9 to 1e-3 (lines, arcs, feedback through necks): none certified,
// every constant-control one violated with a witness.
// (MDLE_ADVERSARIAL_PLANS=N runs the first N instead: the sanitizer build
// runs 1,000, the Release suite all 10,000.)
TEST(Certify, AdversarialPlansAreNeverCertified) {
  std::mt19937_64 rng(2024);
  int count = 10000;
  if (const char* n = std::getenv("MDLE_ADVERSARIAL_PLANS")) count = std::clamp(std::atoi(n), 1, 10000);
  int certified = 0, violated = 0, unknown = 0, total = 0, unknown_constant = 0;
  for (int i = 0; i < count; ++i) {
    Case c = Adversarial(rng, false);
    CertifyOptions o;
    o.max_pieces = 4000;
    const auto r = Certify(c.program, c.disks, o);
    ++total;
    certified += r.verdict == Verdict::kCertified;
    violated += r.verdict == Verdict::kViolated;
    unknown += r.verdict == Verdict::kUnknown;
    if (r.verdict == Verdict::kUnknown && c.program.alphabet[0].u[1].IsConstant()) {
      ++unknown_constant;
    }
  }
  std::printf("adversarial: %d plans, %d certified, %d violated, %d unknown (%d constant-control)\n",
              total, certified, violated, unknown, unknown_constant);
  EXPECT_EQ(total, count);
  EXPECT_EQ(certified, 0);
  // Point start, executed timing: every constant-control plan gets a witness;
  // feedback enclosures (width ~1e-6) are often too coarse for one: unknown.
  EXPECT_EQ(unknown_constant, 0);
  EXPECT_GE(violated, count * 82 / 100);  // 8,287 of 10,000: feedback witnesses from the finer re-integration
}

// Completeness: plans staying inside with margin 1e-3 at the neck are certified at least 95% of the time.
TEST(Certify, PlansInsideWithMarginAreCertified) {
  std::mt19937_64 rng(7);
  int certified = 0, total = 0;
  for (int i = 0; i < 1000; ++i) {
    Case c = Adversarial(rng, true);
    const auto r = Certify(c.program, c.disks);
    ++total;
    if (r.verdict == Verdict::kCertified) {
      ++certified;
    } else {
      ASSERT_NE(r.verdict, Verdict::kViolated) << "a plan inside the union got a witness";
      if (total - certified <= 5) std::printf("not certified: %s", mdle::verify::FormatReport(r).c_str());
    }
  }
  std::printf("completeness: %d of %d certified\n", certified, total);
  EXPECT_GE(certified, 950);
}

// Recheck accepts the certificate as written and rejects shrunk disks, an edited plan and removed pieces.
TEST(Recheck, CatchesTamperedCertificates) {
  const json alphabet = {{"go", {{"u", {"1", "0.3"}}, {"T", 2}}}, {"reg", {{"u", {"0.8", "-theta"}}, {"T", 1.5}}}};
  const auto p = Plan({0, 0, 0}, alphabet, Word({"go", "reg"}));
  const std::vector<Disk> disks = {D(0.5, 0.2, 1), D(1.8, 0.8, 1), D(2.8, 1.0, 1)};
  const auto c = Certify(p, disks);
  ASSERT_EQ(c.verdict, Verdict::kCertified) << mdle::verify::FormatReport(c);
  const json good = json::parse(mdle::verify::CertificateToJson(c).dump());
  const auto ok = mdle::verify::Recheck(good);
  EXPECT_TRUE(ok.valid) << (ok.failures.empty() ? "" : ok.failures[0]);
  EXPECT_EQ(ok.pieces_checked, static_cast<int>(c.pieces.size()));

  json shrunk = good;
  for (auto& d : shrunk["disks"]["disks"]) d["radius"] = d["radius"].get<double>() * 0.9;
  EXPECT_FALSE(mdle::verify::Recheck(shrunk).valid);

  json edited = good;
  edited["plan"]["alphabet"]["go"]["u"][1] = "0.31";
  EXPECT_FALSE(mdle::verify::Recheck(edited).valid);

  json removed = good;
  removed["pieces"].erase(removed["pieces"].begin() + removed["pieces"].size() / 2);
  EXPECT_FALSE(mdle::verify::Recheck(removed).valid);

  json claimed = good;
  claimed["verdict"] = "unknown";
  EXPECT_FALSE(mdle::verify::Recheck(claimed).valid);

  // Margins: every piece's claim is proven (its box in its listed disks
  // shrunk by the margin); an inflated piece margin or min_margin fails.
  for (std::size_t i = 0; i < good["pieces"].size(); ++i) {
    json inflated = good;
    auto& m = inflated["pieces"][i]["margin"];
    m = m.get<double>() + 0.05;
    EXPECT_FALSE(mdle::verify::Recheck(inflated).valid) << "piece " << i;
  }
  json least = good;
  least["min_margin"] = good["min_margin"].get<double>() + 1e-6;
  EXPECT_FALSE(mdle::verify::Recheck(least).valid);
  // A field of the wrong type is bad input, named.
  json typed = good;
  typed["pieces"][0]["box"][1][0] = "0";
  try {
    (void)mdle::verify::Recheck(typed, "cert.json");
    ADD_FAILURE() << "a string box bound was accepted";
  } catch (const mdle::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pieces[0].box[1]"), std::string::npos) << e.what();
  }
}

// Recheck also re-checks `any` timing certificates.
TEST(Recheck, AcceptsAnyTimingCertificates) {
  const json alphabet = {{"east", {{"u", {"1", "0"}}, {"interrupt", "x >= 2"}, {"T", 4}}},
                         {"turn", {{"u", {"0", "1"}}, {"T", 1}}}};
  const auto p = Plan({0, 0, 0}, alphabet, Word({"east", "turn"}));
  CertifyOptions o;
  o.timing = Timing::kAny;
  const auto c = Certify(p, {D(0, 0, 1), D(1.5, 0, 1), D(3, 0, 1), D(4.5, 0, 1)}, o);
  ASSERT_EQ(c.verdict, Verdict::kCertified);
  const auto r = mdle::verify::Recheck(json::parse(mdle::verify::CertificateToJson(c).dump()));
  EXPECT_TRUE(r.valid) << (r.failures.empty() ? "" : r.failures[0]);
}

// CLI exit codes: 0 certified, 1 violated, 3 unknown, 2 bad input; recheck 0 on the written certificate.
TEST(Cli, VerifyExitCodes) {
  const std::string dir = ::testing::TempDir();
  const std::string plan = dir + "/verify_plan.json", disks = dir + "/verify_disks.json",
                    small = dir + "/verify_small.json", cert = dir + "/verify_cert.json";
  std::ofstream(plan) << json{{"format", "mdle-plan/1"}, {"model", "unicycle"}, {"start", {0, 0, 0}},
                              {"alphabet", {{"go", {{"u", {"1", "0"}}, {"T", 1}}}}},
                              {"plan", Word({"go"})}}.dump();
  std::ofstream(disks) << R"({"format":"mdle-disks/1","disks":[{"center":[0.5,0],"radius":1}]})";
  std::ofstream(small) << R"({"format":"mdle-disks/1","disks":[{"center":[0,0],"radius":0.5}]})";
  auto run = [](const std::string& args) {
    const int s = std::system((std::string(MDLE_CLI_PATH) + " " + args + " > /dev/null 2>&1").c_str());
    return WEXITSTATUS(s);
  };
  EXPECT_EQ(run("verify " + plan + " --disks " + disks + " -o " + cert), 0);
  EXPECT_EQ(run("recheck " + cert), 0);
  EXPECT_EQ(run("verify " + plan + " --disks " + small), 1);
  // A corner of this box starts outside the disk: violated.
  EXPECT_EQ(run("verify " + plan + " --disks " + disks + " --initial-box 0.6,0.6,0.6"), 1);
  // theta approaches 1 and never reaches it: the atom truly runs its 100 s
  // and leaves the disk, but the enclosures cannot rule out an earlier end
  // once theta's bound reaches 1, so neither proof goes through: unknown.
  const std::string asymptote = dir + "/verify_asymptote.json", big = dir + "/verify_big.json";
  std::ofstream(asymptote) << json{{"format", "mdle-plan/1"}, {"model", "unicycle"}, {"start", {0, 0, 0}},
                                   {"alphabet", {{"spin", {{"u", {"0.1", "1 - theta"}},
                                                           {"interrupt", "theta >= 1"}, {"T", 100}}}}},
                                   {"plan", Word({"spin"})}}.dump();
  std::ofstream(big) << R"({"format":"mdle-disks/1","disks":[{"center":[0,0],"radius":5}]})";
  EXPECT_EQ(run("verify " + asymptote + " --disks " + big), 3);
  EXPECT_EQ(run("verify " + plan + " --disks " + dir + "/missing.json"), 2);
  EXPECT_EQ(run("verify " + plan + " --disks " + disks + " --timing sometimes"), 2);
  EXPECT_EQ(run("recheck " + plan), 2);
}

}  // namespace

namespace {

// A 2 m straight drive from a box with dtheta = 0.5 inside the disk of radius
// 2.1 at the origin: every trajectory ends within 2 + |(dx, dy)| of it.
mdle::automata::Program Fan() {
  return Plan({0, 0, 0}, {{"go", {{"u", {"1", "0"}}, {"T", 2}}}}, Word({"go"}));
}

// The whole initial box's enclosure (its (x, y) hull at t = 2 reaches 2.24 m
// from the origin) does not fit; bisecting the start box certifies, and the
// certificate (several start boxes tiling the initial box) re-checks.
TEST(Certify, SubdividingTheInitialBoxCertifiesWhatTheWholeBoxCannot) {
  const auto p = Fan();
  CertifyOptions o;
  o.initial_half_widths = {0.02, 0.02, 0.5};
  o.max_initial_parts = 1;
  const auto whole = Certify(p, {D(0, 0, 2.1)}, o);
  ASSERT_EQ(whole.verdict, Verdict::kUnknown) << mdle::verify::FormatReport(whole);
  EXPECT_EQ(whole.initial_parts, 1);

  o.max_initial_parts = 64;
  const auto split = Certify(p, {D(0, 0, 2.1)}, o);
  ASSERT_EQ(split.verdict, Verdict::kCertified) << mdle::verify::FormatReport(split);
  EXPECT_GT(split.initial_parts, 1);
  EXPECT_LE(split.initial_parts, 64);
  EXPECT_EQ(static_cast<int>(split.atoms[0].starts.size()), split.initial_parts);
  // True distance of every trajectory to the boundary is at least 2.1 - 2 - 0.02 sqrt 2.
  EXPECT_GT(split.min_margin, 0.0);
  EXPECT_LE(split.min_margin, 2.1 - 2.0);
  const json cert = json::parse(mdle::verify::CertificateToJson(split).dump());
  const auto r = mdle::verify::Recheck(cert);
  EXPECT_TRUE(r.valid) << (r.failures.empty() ? "" : r.failures[0]);
  // Dropping one part's start box leaves part of the initial set uncovered.
  json dropped = cert;
  dropped["atoms"][0]["starts"].erase(dropped["atoms"][0]["starts"].begin());
  EXPECT_FALSE(mdle::verify::Recheck(dropped).valid);
}

// Boxes straddling a violating start (from x0 = 2.1 - 2 + e the drive ends
// e outside the disk) never certify, however they are subdivided; a witness,
// when there is one, starts inside the box and its point lies on that
// start's own trajectory, outside the disk.
TEST(Certify, SubdividedBoxesStraddlingAViolationNeverCertify) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> e(1e-9, 1e-3), w(1e-6, 0.05), th(0.0, 0.3);
  int decided = 0;
  for (int i = 0; i < 40; ++i) {
    const double x0 = 0.1 + e(rng);
    const auto p = Plan({x0, 0, 0}, {{"go", {{"u", {"1", "0"}}, {"T", 2}}}}, Word({"go"}));
    CertifyOptions o;
    o.initial_half_widths = {w(rng), w(rng), th(rng)};
    o.max_initial_parts = 64;
    const auto c = Certify(p, {D(0, 0, 2.1)}, o);
    EXPECT_NE(c.verdict, Verdict::kCertified) << "x0 " << x0;
    decided += c.verdict != Verdict::kCertified;
    if (!c.witness) continue;
    const auto& s = c.witness->start;
    ASSERT_EQ(s.size(), 3u);
    EXPECT_LE(std::abs(s[0] - x0), o.initial_half_widths[0]);
    EXPECT_LE(std::abs(s[1]), o.initial_half_widths[1]);
    EXPECT_LE(std::abs(s[2]), o.initial_half_widths[2]);
    const double t = c.witness->t;
    const double px = s[0] + t * std::cos(s[2]), py = s[1] + t * std::sin(s[2]);
    EXPECT_NEAR(c.witness->point.x(), px, 1e-9);
    EXPECT_NEAR(c.witness->point.y(), py, 1e-9);
    EXPECT_GT(std::hypot(px, py), 2.1);
  }
  EXPECT_EQ(decided, 40);
}

}  // namespace

namespace {

// `any` timing with the atom's own interrupt: it ends where `x >= c` holds or
// at its timer, so backing up 1 m afterwards starts from x in [c, 4] only.
mdle::automata::Program EastThenBack(const std::string& interrupt) {
  const json alphabet = {{"east", {{"u", {"1", "0"}}, {"interrupt", interrupt}, {"T", 4}}},
                         {"back", {{"u", {"-1", "0"}}, {"T", 1}}}};
  return Plan({0, 0, 0}, alphabet, Word({"east", "back"}));
}

// The interrupt prunes the end set: from x >= 2 backing up stays in the chain
// (whose left end is x = -0.5; a stop at x < 0.5 would leave it), the
// certificate re-checks; with `x >= 0.3` a stop at 0.3 backs out to -0.7:
// never certified.
TEST(Certify, AnyTimingEndsOnlyWhereTheInterruptHolds) {
  const std::vector<Disk> disks = {D(0.1, 0, 0.6), D(1.2, 0, 0.8), D(2.4, 0, 0.8), D(3.6, 0, 0.8)};
  CertifyOptions o;
  o.timing = Timing::kAny;
  const auto c = Certify(EastThenBack("x >= 2"), disks, o);
  ASSERT_EQ(c.verdict, Verdict::kCertified) << mdle::verify::FormatReport(c);
  // The back atom starts in the pieces holding x = 2, nowhere near the stops
  // below 1.6 that the interrupt excludes, nor the timer's x = 4 (x >= 2
  // holds all the way there: the atom has ended by then).
  double least = 1e9, most = -1e9;
  for (const auto& st : c.atoms[1].starts) {
    least = std::min(least, st.lo[0]);
    most = std::max(most, st.hi[0]);
  }
  EXPECT_GT(least, 1.6);
  EXPECT_LE(least, 2.0);
  EXPECT_GE(most, 2.0);
  EXPECT_LT(most, 2.1);
  const auto r = mdle::verify::Recheck(json::parse(mdle::verify::CertificateToJson(c).dump()));
  EXPECT_TRUE(r.valid) << (r.failures.empty() ? "" : r.failures[0]);

  // Ending at x = 0.3 and backing 1 m leaves the disks: proven, since the
  // point start's switching is decided (one end piece at x = 0.3).
  const auto bad = Certify(EastThenBack("x >= 0.3"), disks, o);
  EXPECT_EQ(bad.verdict, Verdict::kViolated) << mdle::verify::FormatReport(bad);
  ASSERT_TRUE(bad.witness.has_value());
  EXPECT_LT(bad.witness->point.x(), -0.5);
  // A sensor-reading interrupt may hold anywhere (readings in [0, inf] with a
  // world): no pruning, and the stop near x = 0 makes it unknown.
  o.sensor_bounds = mdle::verify::SensorBounds::kAnyReading;
  EXPECT_EQ(Certify(EastThenBack("eye < 1"), disks, o).verdict, Verdict::kUnknown);
}

}  // namespace

namespace {

// Subdivision is sound on random arcs from random boxes against a disk of
// random radius near the tube's reach: every start sampled in a certified
// box (corners included) stays in the disk on the executor's trajectory;
// boxes whose sampled starts leave it are never certified.
TEST(Certify, SubdividedCertificatesHoldForSampledStarts) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> omega(-0.6, 0.6), hw(0.0, 0.05), hth(0.0, 0.4),
      radius(1.9, 2.3), unit(-1.0, 1.0);
  int certified = 0, leaving = 0;
  for (int i = 0; i < 150; ++i) {
    const double w = omega(rng);
    const auto p = Plan({0, 0, 0}, {{"go", {{"u", {"1", std::to_string(w)}}, {"T", 2}}}}, Word({"go"}));
    CertifyOptions o;
    o.initial_half_widths = {hw(rng), hw(rng), hth(rng)};
    const Disk disk = D(0, 0, radius(rng));
    const auto c = Certify(p, {disk}, o);
    bool leaves = false;
    for (int s = 0; s < 40; ++s) {
      std::vector<double> start(3);
      for (int k = 0; k < 3; ++k) {
        const double f = s < 8 ? ((s >> k) & 1 ? 1.0 : -1.0) : unit(rng);  // corners first
        start[k] = f * o.initial_half_widths[k];
      }
      mdle::automata::ExecuteOptions eo;
      eo.start = start;
      eo.sample_dt = 0.01;
      for (const auto& q : mdle::automata::Execute(p, eo).trajectory)
        leaves = leaves || std::hypot(q.x[0], q.x[1]) > disk.radius;
    }
    EXPECT_FALSE(leaves && c.ok()) << "plan " << i;
    certified += c.ok();
    leaving += leaves;
  }
  std::printf("subdivision: %d of 150 certified, %d with a sampled start leaving\n", certified, leaving);
  EXPECT_GT(leaving, 0);
  // Nearly every box that samples found safe certifies (148 of 150 here).
  EXPECT_GE(certified + leaving, 145);
}

}  // namespace

namespace {

// A car that steers standing still, then drives the arc its wheel sets, runs
// in closed form: certified.
TEST(Certify, CarSteeringInPlaceThenDrivingCertifies) {
  json word = json::array();
  for (int k = 0; k < 4; ++k) {
    const double swing = k == 0 ? 0.3 : (k % 2 == 0 ? 0.6 : -0.6);
    word.push_back({{"atom", "steer"}, {"alpha", swing}, {"beta", 1}});
    word.push_back({{"atom", "drive"}, {"alpha", 1}, {"beta", 0.5}});
  }
  const auto p = Plan({0, 0, 0, 0},
                      {{"steer", {{"u", {"0", "1"}}, {"T", 1}}},
                       {"drive", {{"u", {"1", "0"}}, {"T", 1}}}},
                      json::array({word}), "car");
  // The wheel swings 0.3 -> -0.3 -> 0.3 -> -0.3: the car zigzags along the
  // x axis; 2 m of driving in a wide disk.
  const auto c = Certify(p, {D(5, 0, 8)});
  ASSERT_EQ(c.verdict, Verdict::kCertified) << mdle::verify::FormatReport(c);
  EXPECT_GT(c.min_margin, 1.0);
}

}  // namespace

namespace {

// Forged certificates: each edit alone makes recheck say invalid. The plan
// has a switching interrupt, a behaviour frame and an initial box, so every
// kind of field is present.
TEST(Recheck, EveryForgedFieldIsCaught) {
  const json alphabet = {{"east", {{"u", {"1", "0"}}, {"interrupt", "x >= 1"}, {"T", 3}}},
                         {"turn", {{"u", {"0", "1"}}, {"T", 1}}}};
  const json plan = {{{"items", {{{"atom", "east"}}, {{"atom", "turn"}}}}, {"T", 10.0}}};
  const auto p = Plan({0, 0, 0}, alphabet, plan);
  CertifyOptions o;
  o.initial_half_widths = {0.01, 0.01, 0.01};
  const std::vector<Disk> disks = {D(0, 0, 0.8), D(1, 0, 0.8)};
  const auto c = Certify(p, disks, o);
  ASSERT_EQ(c.verdict, Verdict::kCertified) << mdle::verify::FormatReport(c);
  const json good = json::parse(mdle::verify::CertificateToJson(c).dump());
  ASSERT_EQ(good["format"], "mdle-cert/2");
  ASSERT_TRUE(mdle::verify::Recheck(good).valid);
  auto invalid = [](const json& j) {
    try {
      return !mdle::verify::Recheck(j).valid;
    } catch (const mdle::InputError&) {
      return true;  // bad input: not valid either
    }
  };
  std::vector<std::pair<std::string, json>> forged;
  auto edit = [&](const std::string& what, auto&& f) {
    json j = good;
    f(j);
    forged.emplace_back(what, std::move(j));
  };
  edit("plan.start", [](json& j) { j["plan"]["start"][1] = 0.5; });
  edit("initial_set.center", [](json& j) { j["initial_set"]["center"][1] = 0.5; });
  edit("initial_set.half_widths", [](json& j) { j["initial_set"]["half_widths"][0] = 0.3; });
  edit("disturbance", [](json& j) { j["disturbance"]["v"] = 0.5; });
  edit("disks", [](json& j) { j["disks"]["disks"][1]["radius"] = 0.3; });
  edit("interrupt", [](json& j) { j["plan"]["alphabet"]["east"]["interrupt"] = "x >= 1.5"; });
  edit("frame T", [](json& j) { j["plan"]["plan"][0]["T"] = 0.5; });
  edit("timing", [](json& j) { j["timing"] = "any"; j["plan"]["alphabet"]["east"]["interrupt"] = "x >= 1 || eye < 1"; });
  edit("verdict", [](json& j) { j["verdict"] = "violated"; });
  edit("format", [](json& j) { j["format"] = "mdle-cert/1"; });
  edit("atoms[1].starts", [](json& j) {
    for (auto& s : j["atoms"][1]["starts"]) s["box"][0][1] = s["box"][0][0];
  });
  edit("atoms[0].starts clocks", [](json& j) { j["atoms"][1]["starts"][0]["clocks"][0] = {0, 0}; });
  // A partition that straddles the timer and runs on past it.
  edit("pieces past the timer", [](json& j) {
    for (auto& q : j["pieces"])
      if (q["atom"] == 1 && q["t"][1].get<double>() == 1.0) q["t"][1] = 2.0;
  });
  edit("a piece removed", [](json& j) { j["pieces"].erase(j["pieces"].begin() + 1); });
  edit("a piece's box shrunk", [](json& j) { j["pieces"][2]["box"][0][1] = j["pieces"][2]["box"][0][0]; });
  edit("a piece's disks", [](json& j) { j["pieces"][2]["disks"] = json::array(); });
  edit("min_margin", [&](json& j) { j["min_margin"] = good["min_margin"].get<double>() + 0.1; });
  edit("collision_checked", [](json& j) { j["collision_checked"] = true; });
  for (const auto& [what, j] : forged) EXPECT_TRUE(invalid(j)) << what;
}

}  // namespace

namespace {

// The switching state is pinned to the condition's boundary (margin 0) only
// where the margin is continuous: `(x > 1) * 1 > 0.5` jumps from -0.5 to 0.5
// at x = 1, so its end set must not be cut to "margin = 0" (which would be
// empty and certify the drive on to x = 2 out of the disk vacuously).
TEST(Certify, DiscontinuousMarginsAreNotUsedToPinTheSwitch) {
  const json alphabet = {{"go", {{"u", {"1", "0"}}, {"interrupt", "(x > 1) * 1 > 0.5"}, {"T", 3}}},
                         {"on", {{"u", {"1", "0"}}, {"T", 1}}}};
  const auto p = Plan({0, 0, 0}, alphabet, Word({"go", "on"}));
  const auto c = Certify(p, {D(0.5, 0, 1.0)});
  EXPECT_EQ(c.verdict, Verdict::kViolated) << mdle::verify::FormatReport(c);
  const auto q = Plan({0, 0, 0}, {{"go", {{"u", {"1", "0"}}, {"interrupt", "x > 1"}, {"T", 3}}},
                                  {"on", {{"u", {"1", "0"}}, {"T", 1}}}},
                      Word({"go", "on"}));
  EXPECT_EQ(Certify(q, {D(0.5, 0, 1.0)}).verdict, Verdict::kViolated);
  // The continuity rule itself.
  const mdle::automata::PlanSlots slots(*p.model);
  auto continuous = [&](const char* text) {
    return mdle::automata::Expression::Parse(text, slots.table).MarginIsContinuous();
  };
  EXPECT_TRUE(continuous("x > 1"));
  EXPECT_TRUE(continuous("abs(x - 0.52) < 0.001 && t > 0.4 || !(hypot(x, y) >= 2)"));
  EXPECT_TRUE(continuous("x == 0.977"));
  EXPECT_FALSE(continuous("(x > 1) * 1 > 0.5"));
  EXPECT_FALSE(continuous("1 / x > 2"));
  EXPECT_FALSE(continuous("atan2(y, x) > 3"));
  EXPECT_FALSE(continuous("tan(theta) > 1"));
}

// A 20-atom plan with interrupts from a 2 cm box certifies: each drive's
// switching states are pinned to x = k + 1, so the start sets do not grow
// from atom to atom; the certificate rechecks.
TEST(Certify, SwitchingStatesArePinnedToTheBoundary) {
  json alphabet = json::object();
  json word = json::array();
  for (int k = 0; k < 10; ++k) {
    const std::string name = "to" + std::to_string(k + 1);
    alphabet[name] = {{"u", {"1", "0"}}, {"interrupt", "x > " + std::to_string(k + 1)}, {"T", 2.0}};
    word.push_back({{"atom", name}, {"alpha", 1}, {"beta", 1}});
    word.push_back({{"atom", "wiggle"}, {"alpha", k % 2 ? -1 : 1}, {"beta", 1}});
  }
  alphabet["wiggle"] = {{"u", {"0", "0.5"}}, {"T", 0.2}};
  const auto p = Plan({0, 0, 0}, alphabet, json::array({word}));
  std::vector<Disk> disks;
  for (int i = 0; i < 14; ++i) disks.push_back(D(i - 1.0, 0, 1.0));
  CertifyOptions o;
  o.initial_half_widths = {0.02, 0.02, 0.01};
  const auto c = Certify(p, disks, o);
  ASSERT_EQ(c.verdict, Verdict::kCertified) << mdle::verify::FormatReport(c);
  for (const auto& row : c.atoms)
    if (row.name != "wiggle") EXPECT_LT(row.t_hi, 1.05) << row.name;  // switching window stays narrow
  const auto r = mdle::verify::Recheck(json::parse(mdle::verify::CertificateToJson(c).dump()));
  EXPECT_TRUE(r.valid) << (r.failures.empty() ? "" : r.failures[0]);
}

}  // namespace

// Declared models (issue 15): the bundled plans certify in disks around
// their runs, and fail where a disk is too small; the certifier refuses a
// model whose position is not its first two states.
TEST(Certify, DeclaredModelPlansCertifyInDisks) {
  struct Row {
    const char* plan;
    std::vector<Disk> disks;
  };
  const std::vector<Row> rows = {
      {"trailer_align.mdle", {D(1, 0, 1.5), D(3, 1, 1.8), D(4.5, 2.3, 1.2)}},
      {"dubins_turn.mdle", {D(0.5, 0.5, 1.2), D(1, 2.5, 1.5), D(1.8, 4.3, 1.3)}},
      {"unicycle2_cruise.mdle", {D(1, 0, 1.5), D(3, 0, 1.5)}},
      {"diffdrive_square.mdle", {D(0.5, 0.5, 1.0)}},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(r.plan);
    const auto p = mdle::automata::LoadProgram(std::string(MDLE_CASES_DIR) + "/plans/" + r.plan);
    const auto cert = Certify(p, r.disks);
    EXPECT_EQ(cert.verdict, Verdict::kCertified);
    // The second-order unicycle brakes to x = 3.5: a last disk ending at 3.4 is left.
    if (std::string(r.plan) == "unicycle2_cruise.mdle") {
      const auto bad = Certify(p, {D(1, 0, 1.5), D(2.4, 0, 1.0)});
      EXPECT_EQ(bad.verdict, Verdict::kViolated);
    }
  }
  const auto swapped = mdle::automata::ParseProgramText(
      "model s {\n state y, x\n controls v\n position x, y\n x' = v\n y' = 0\n}\n"
      "atom a u = (v = 1) for 1\nplan { a }\n",
      "s.mdle");
  try {
    Certify(swapped, {D(0, 0, 5)});
    ADD_FAILURE() << "a model with its position in states 2 and 1 was certified";
  } catch (const mdle::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("reads the position from the first two states"), std::string::npos)
        << e.what();
  }
  const auto nowhere = mdle::automata::ParseProgramText(
      "model n {\n state a\n controls v\n a' = v\n}\natom go u = (v = 1) for 1\nplan { go }\n", "n.mdle");
  EXPECT_THROW(Certify(nowhere, {D(0, 0, 5)}), mdle::InputError);
}

// A model of the general class with a disturbance: no Gronwall bound through
// B(x), only the first-order step over the disturbed field; it still proves
// a wide disk and refuses one the disturbance can leave.
TEST(Certify, GeneralModelWithDisturbanceUsesTheFirstOrderStep) {
  const auto p = mdle::automata::ParseProgramText(
      "model g {\n state x, y, theta\n controls v, omega\n x' = v^3 * cos(theta)\n y' = v^3 * sin(theta)\n"
      " theta' = omega\n}\natom a u = (v = 1, omega = 0.2) for 2\nplan { a }\n",
      "g.mdle");
  EXPECT_EQ(Certify(p, {D(1, 0, 3)}).verdict, Verdict::kCertified);
  CertifyOptions o;
  o.disturbance = {0.01, 0.0};
  const auto calm = Certify(p, {D(1, 0, 3)});
  const auto windy = Certify(p, {D(1, 0, 3)}, o);
  EXPECT_EQ(windy.verdict, Verdict::kCertified);
  EXPECT_LT(windy.min_margin, calm.min_margin);
  // x' = (1 + d)^3 cos(theta) with d = 0.01 all along drives about 6% further:
  // a disk that only the undisturbed run fits is not certified.
  const auto exact_end = mdle::automata::Execute(p).final_state;
  const double reach = std::hypot(exact_end[0], exact_end[1]);
  const std::vector<Disk> snug = {D(0, 0, reach + 0.02)};
  EXPECT_EQ(Certify(p, snug).verdict, Verdict::kCertified);
  EXPECT_NE(Certify(p, snug, o).verdict, Verdict::kCertified);
}

// A declared model named like a built-in is enclosed through its own flow,
// never the built-in's closed-form arcs: a "car" whose theta' reads sin(phi)
// certifies where its own run goes and is refuted where only the built-in
// car's arc would fit.
TEST(Certify, DeclaredModelSharesNoClosedFormWithABuiltin) {
  const std::string plan = "start (0, 0, 0, 0.5)\natom a u = (v = 1, steer = 0) for 2\nplan { a }\n";
  const auto builtin = mdle::automata::ParseProgramText("model car(wheelbase = 0.5)\n" + plan, "b.mdle");
  const auto declared = mdle::automata::ParseProgramText(
      "model car(wheelbase = 0.5) {\n state x, y, theta, phi\n controls v, steer\n x' = v * cos(theta)\n"
      " y' = v * sin(theta)\n theta' = v * sin(phi) / wheelbase\n phi' = steer\n}\n" + plan,
      "d.mdle");
  const auto b_end = mdle::automata::Execute(builtin).final_state;
  const auto d_end = mdle::automata::Execute(declared).final_state;
  ASSERT_GT(std::hypot(b_end[0] - d_end[0], b_end[1] - d_end[1]), 0.1);
  // A small disk at each end, joined to one around the start by a wide one.
  auto disks_to = [](const std::vector<double>& end) {
    return std::vector<Disk>{D(0, 0, 0.3), D(end[0] / 2, end[1] / 2, std::hypot(end[0], end[1]) / 2 + 0.05),
                             D(end[0], end[1], 0.04)};
  };
  EXPECT_EQ(Certify(declared, disks_to(d_end)).verdict, Verdict::kCertified);
  EXPECT_NE(Certify(declared, {D(0, 0, 0.3), D(b_end[0] / 2, b_end[1] / 2, std::hypot(b_end[0], b_end[1]) / 2 + 0.05)}).verdict,
            Verdict::kCertified);
}
