// The word search (eq. 8) with its pruning against an exhaustive reference.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "optimise/optimise.h"
#include "tests/optimise/problems.h"

namespace {

using namespace mdle::optimise;
using mdle::optimise::testing::UnicycleProblem;

/// The reference: every admissible word of length <= K optimised on its own
/// (all its starts, no pruning), the least Pi kept. Infinity when none reaches.
double ExhaustiveBest(const ScalingProblem& base, int K, const OptimiseOptions& o) {
  const int A = base.alphabet.size();
  double best = INFINITY;
  std::vector<std::vector<int>> words = {{}};
  for (int len = 1; len <= K; ++len) {
    std::vector<std::vector<int>> longer;
    for (const auto& w : words)
      for (int a = 0; a < A; ++a) {
        if (!w.empty() && w.back() == a) continue;
        std::vector<int> next = w;
        next.push_back(a);
        longer.push_back(next);
      }
    for (const auto& w : longer) {
      ScalingProblem p = base;
      p.word = w;
      OptimiseOptions single = o;
      single.search_words = 0;
      single.try_dropping_atoms = false;
      const ScalingResult r = OptimiseScaling(p, single);
      if (r.answer) best = std::min(best, r.performance);
    }
    words = longer;
  }
  return best;
}

// On 25 random targets the pruned search ends at the exhaustive reference's Pi
// (it never drops the word the reference chooses) and solves fewer words.
TEST(WordSearch, PruningKeepsTheBestWord) {
  std::mt19937 rng(14);
  std::uniform_real_distribution<double> coord(-4.0, 4.0);
  int fewer = 0;
  for (int trial = 0; trial < 25; ++trial) {
    ScalingProblem p = UnicycleProblem({}, {coord(rng), coord(rng)}, /*arc=*/true);
    OptimiseOptions o;
    o.backend = "nlopt";
    o.search_words = 2;
    const ScalingResult searched = OptimiseScaling(p, o);
    const double reference = ExhaustiveBest(p, 2, o);
    ASSERT_TRUE(std::isfinite(reference)) << "trial " << trial;
    ASSERT_TRUE(searched.answer) << "trial " << trial << ": " << searched.message;
    EXPECT_NEAR(searched.performance, reference, 1e-6 * std::max(1.0, reference))
        << "trial " << trial << " target (" << p.target.x << ", " << p.target.y << ")";
    fewer += searched.words_tried < 9 ? 1 : 0;  // 3 + 3 * 2 admissible words
  }
  EXPECT_GT(fewer, 0);
}

// The first atom runs on its own circle or line: a target off it by more
// than the rest of the word can move is proven out of reach.
TEST(WordSearch, OneAtomOffItsPathIsProvenUnreachable) {
  const ScalingResult line = OptimiseScaling(UnicycleProblem({1}, {3, 4}), {});
  EXPECT_EQ(line.status, Status::kInfeasible);
  EXPECT_NE(line.message.find("from the line"), std::string::npos) << line.message;
  EXPECT_EQ(line.starts, 0);
  const ScalingResult circle = OptimiseScaling(UnicycleProblem({2}, {3, 4}, true), {});
  EXPECT_EQ(circle.status, Status::kInfeasible);
  EXPECT_NE(circle.message.find("from the circle"), std::string::npos) << circle.message;
  // [straight, arc]: the arc moves at most its diameter 2 off the x axis.
  const ScalingResult two = OptimiseScaling(UnicycleProblem({1, 2}, {3, 4}, true), {});
  EXPECT_EQ(two.status, Status::kInfeasible);
  EXPECT_NE(two.message.find("moves at most 2"), std::string::npos) << two.message;
  // [turn, arc]: in place, then within the diameter 2 of the start.
  const ScalingResult near = OptimiseScaling(UnicycleProblem({0, 2}, {3, 4}, true), {});
  EXPECT_EQ(near.status, Status::kInfeasible);
  EXPECT_NE(near.message.find("beyond reach"), std::string::npos) << near.message;
  // On the circle of radius 1 about (0, 1): reachable, and solved.
  const ScalingResult on = OptimiseScaling(UnicycleProblem({2}, {1, 1}, true), {});
  EXPECT_TRUE(on.ok()) << to_string(on.status) << ": " << on.message;
  EXPECT_NEAR(on.duration, M_PI / 2, 1e-6);
}

}  // namespace
