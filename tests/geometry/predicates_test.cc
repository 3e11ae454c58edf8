#include "geometry/predicates.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace {

using namespace mdle::geometry;

const double kTiny = std::ldexp(1.0, -52);

// Tangent disks (exact binary inputs) touch but do not overlap; a segment through the tangency point is covered.
TEST(PredicatesTest, TangentDisksExactInputs) {
  const Disk a{{0, 0}, 1}, b{{2, 0}, 1};
  EXPECT_TRUE(DisksIntersect(a, b));
  EXPECT_FALSE(DisksOverlap(a, b));
  EXPECT_FALSE(DisksIntersect(a, Disk{{2 + kTiny * 2, 0}, 1}));
  const std::vector<Disk> both{a, b};
  EXPECT_TRUE(SegmentInUnion({-1, 0}, {3, 0}, both));
  EXPECT_FALSE(SegmentInUnion({0, 1e-9}, {2, 1e-9}, both));
  EXPECT_TRUE(PointInUnion({1, 0}, both));
  EXPECT_FALSE(PointInUnion({1, 1e-300}, both));
}

// Decimal "tangent" disks 0.1 + 0.3 = 0.4 are apart as rationals, though naive doubles say they touch.
TEST(PredicatesTest, TangentDisksInexactInputs) {
  const Disk a{{0, 0}, 0.1}, b{{0.4, 0}, 0.3};
  const double naive = 0.4 * 0.4 - (0.1 + 0.3) * (0.1 + 0.3);
  EXPECT_LE(naive, 0.0);  // floating point believes they touch
  EXPECT_FALSE(DisksIntersect(a, b));
  EXPECT_FALSE(SegmentInUnion({0, 0}, {0.4, 0}, std::vector<Disk>{a, b}));
}

// A disk inside another with a margin of 2^-50 (about 1e-15), internally tangent, and out by 2^-51.
TEST(PredicatesTest, ContainmentByOneEMinus15ExactInputs) {
  const Disk big{{0, 0}, 1};
  const double c = std::ldexp(1.0, -50);
  EXPECT_TRUE(DiskInDisk(Disk{{c, 0}, 1 - 2 * c}, big));
  EXPECT_TRUE(DiskInDisk(Disk{{c, 0}, 1 - c}, big));  // internally tangent
  EXPECT_FALSE(DiskInDisk(Disk{{c, 0}, 1 - c / 2}, big));
  EXPECT_FALSE(DiskInDisk(big, Disk{{c, 0}, 1 - 2 * c}));
}

// Decimal containment: 0.4 + 0.1 = 0.5 is not inside as rationals (naive says it is); 1e-15 margins decide right.
TEST(PredicatesTest, ContainmentByOneEMinus15InexactInputs) {
  EXPECT_FALSE(DiskInDisk(Disk{{0.4, 0}, 0.1}, Disk{{0, 0}, 0.5}));
  EXPECT_TRUE(DiskInDisk(Disk{{0.5, 0.2}, 0.5 - 1e-15}, Disk{{0.3, 0.2}, 0.7}));
  EXPECT_FALSE(DiskInDisk(Disk{{0.5, 0.2}, 0.5 + 1e-15}, Disk{{0.3, 0.2}, 0.7}));
}

// A neck of width 8.4e-8 between unit disks 2 - 2^-49 apart: segments through it pass at 4e-8, fail at 4.3e-8.
TEST(PredicatesTest, NarrowNeckExactInputs) {
  const double delta = std::ldexp(1.0, -49);
  const DiskUnion u({Disk{{0, 0}, 1}, Disk{{2 - delta, 0}, 1}});
  const double mid = 1 - delta / 2;
  EXPECT_TRUE(u.ContainsSegment({mid, -4e-8}, {mid, 4e-8}));
  EXPECT_FALSE(u.ContainsSegment({mid, -4.3e-8}, {mid, 4.3e-8}));
  EXPECT_TRUE(u.ContainsSegment({-0.5, 4e-8}, {2.5, 4e-8}));
  EXPECT_FALSE(u.ContainsSegment({-0.5, 4.3e-8}, {2.5, 4.3e-8}));
  EXPECT_TRUE(u.Contains({mid, 4.2e-8}));
  EXPECT_FALSE(u.Contains({mid, 4.3e-8}));
}

// Decimal neck (centres 0.1 and 0.7 - 8e-16, radius 0.3, half-width 1.55e-8): decided as the rationals say.
TEST(PredicatesTest, NarrowNeckInexactInputs) {
  const double bx = 0.7 - 8e-16;
  const DiskUnion u({Disk{{0.1, 0.1}, 0.3}, Disk{{bx, 0.1}, 0.3}});
  const double xm = (0.1 + bx) / 2;
  EXPECT_TRUE(u.ContainsSegment({xm, 0.1 - 1.5e-8}, {xm, 0.1 + 1.5e-8}));
  EXPECT_FALSE(u.ContainsSegment({xm, 0.1 - 1.6e-8}, {xm, 0.1 + 1.6e-8}));
  EXPECT_TRUE(u.ContainsSegment({0.0, 0.1 + 1e-8}, {0.9, 0.1 + 1e-8}));
  EXPECT_FALSE(u.ContainsSegment({0.0, 0.1 + 2e-8}, {0.9, 0.1 + 2e-8}));
}

// Arcs touching the boundary from inside are in the (closed) union; 2^-52 outside is not.
TEST(PredicatesTest, ArcTouchingBoundaryExactInputs) {
  const DiskUnion u({Disk{{0, 0}, 2}});
  Arc on_boundary;
  on_boundary.center = {0, 0};
  on_boundary.radius = 2;
  on_boundary.full = true;
  EXPECT_TRUE(u.ContainsArc(on_boundary));
  const Arc tangent = Arc::FromAngles({1, 0}, 1, -1.0, 2.0);  // internally tangent at (2, 0)
  EXPECT_TRUE(u.ContainsArc(tangent));
  const Arc out = Arc::FromAngles({1 + 2 * kTiny, 0}, 1, -1.0, 2.0);
  EXPECT_FALSE(u.ContainsArc(out));
  const Arc away = Arc::FromAngles({1 + 2 * kTiny, 0}, 1, 1.0, 2.0);  // misses the bulge
  EXPECT_TRUE(u.ContainsArc(away));
  Arc cw = away;
  std::swap(cw.from, cw.to);
  cw.ccw = false;  // the same set, described clockwise
  EXPECT_TRUE(u.ContainsArc(cw));
  // an arc ending exactly where it would leave: the circle x = 2 touches at angle 0
  Arc upto;
  upto.center = {1 + 2 * kTiny, 0};
  upto.radius = 1;
  upto.from = {0, 1};
  upto.to = {1, 0};
  upto.ccw = false;  // from 90 deg down to 0 deg, clockwise
  EXPECT_FALSE(u.ContainsArc(upto));
}

// Decimal arc meant to be internally tangent at (0.4, 0.1) pokes out as rationals.
TEST(PredicatesTest, ArcTouchingBoundaryInexactInputs) {
  const DiskUnion u({Disk{{0.1, 0.1}, 0.3}});
  EXPECT_FALSE(u.ContainsArc(Arc::FromAngles({0.2, 0.1}, 0.2, -0.5, 1.0)));
  EXPECT_TRUE(u.ContainsArc(Arc::FromAngles({0.2, 0.1}, 0.2, 1.0, 4.0)));
}

// An arc through a chain of overlapping disks is covered; removing the middle disk opens a gap.
TEST(PredicatesTest, ArcAcrossSeveralDisks) {
  std::vector<Disk> chain;
  for (int k = 0; k < 8; ++k) {
    const double a = k * M_PI / 8;
    chain.push_back({{5 * std::cos(a), 5 * std::sin(a)}, 1.2});
  }
  const Arc arc = Arc::FromAngles({0, 0}, 5, 0.0, 7 * M_PI / 8);
  EXPECT_TRUE(DiskUnion(chain).ContainsArc(arc));
  EXPECT_TRUE(inexact::ArcInUnion(arc, chain));
  chain.erase(chain.begin() + 4);
  EXPECT_FALSE(DiskUnion(chain).ContainsArc(arc));
}

// Box in union: inside, outside with a witness outside every disk, unknown at a tangency.
TEST(PredicatesTest, BoxInUnionTriState) {
  const DiskUnion u({Disk{{0, 0}, 1}, Disk{{1.5, 0}, 1}});
  EXPECT_EQ(u.ContainsBox({-0.5, -0.5, 2.0, 0.5}).status, BoxStatus::kInside);
  const BoxVerdict out = u.ContainsBox({-0.5, -0.5, 2.0, 1.5});
  ASSERT_EQ(out.status, BoxStatus::kOutside);
  EXPECT_FALSE(u.Contains(*out.witness));
  EXPECT_EQ(to_string(out.status), "outside");
  const DiskUnion t({Disk{{0, 0}, 1}, Disk{{2, 0}, 1}});
  // a box whose only point outside the union would be arbitrarily near the tangency
  EXPECT_EQ(t.ContainsBox({0.99, -1e-3, 1.01, 1e-3}, 6).status, BoxStatus::kOutside);
  EXPECT_TRUE(u.BoxOutside({3, 3, 4, 4}));
  EXPECT_FALSE(u.BoxOutside({1, 1 - 1e-12, 4, 4}));
  EXPECT_TRUE(BoxOutsideAllDisks({1, 1, 4, 4}, std::vector<Disk>{{{0, 0}, 1}}));  // corner (1,1) is outside
  EXPECT_FALSE(BoxOutsideAllDisks({1, 0, 4, 4}, std::vector<Disk>{{{0, 0}, 1}}));  // touches at (1,0)
}

// Randomised: the filtered-exact segment test agrees with dense sampling whenever sampling is clear-cut.
TEST(PredicatesTest, SegmentAgreesWithSamplingOnRandomDisks) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 10), R(0.5, 2);
  std::vector<Disk> disks;
  for (int i = 0; i < 40; ++i) disks.push_back({{U(rng), U(rng)}, R(rng)});
  const DiskUnion u(disks);
  int agree = 0;
  for (int q = 0; q < 300; ++q) {
    const Point a(U(rng), U(rng));
    const Point b = a + Point(R(rng) - 1.25, R(rng) - 1.25);
    // sampled depth: minimum over samples of (max over disks of r - |p - c|)
    double worst = 1e9;
    for (int s = 0; s <= 2000; ++s) {
      const Point p = a + (b - a) * (s / 2000.0);
      double best = -1e9;
      for (const Disk& d : disks) best = std::max(best, d.radius - (p - d.center).norm());
      worst = std::min(worst, best);
    }
    if (std::abs(worst) < 1e-2) continue;
    EXPECT_EQ(u.ContainsSegment(a, b), worst > 0) << q;
    EXPECT_EQ(inexact::SegmentInUnion(a, b, disks), worst > 0) << q;
    ++agree;
  }
  EXPECT_GT(agree, 200);
}

}  // namespace

namespace {

// ContainsSegmentIfCertain either says nothing or says what the exact test
// says: on random unions and segments, and on the tangent and narrow-neck
// inputs above, where intervals cannot decide.
TEST(PredicatesTest, ContainsSegmentIfCertainAgreesWithExact) {
  std::mt19937_64 rng(20261219);
  std::uniform_real_distribution<double> pos(-3, 3), rad(0.2, 1.5);
  int decided = 0, total = 0;
  for (int world = 0; world < 200; ++world) {
    std::vector<Disk> disks;
    const int n = 1 + static_cast<int>(rng() % 12);
    for (int i = 0; i < n; ++i) disks.push_back(Disk{{pos(rng), pos(rng)}, rad(rng)});
    const DiskUnion u(disks);
    for (int q = 0; q < 20; ++q) {
      // Half the segments join two disk centres (often inside), half are random.
      const Point a = q % 2 ? disks[rng() % n].center : Point(pos(rng), pos(rng));
      const Point b = q % 2 ? disks[rng() % n].center : Point(pos(rng), pos(rng));
      const auto certain = u.ContainsSegmentIfCertain(a, b);
      ++total;
      if (!certain) continue;
      ++decided;
      EXPECT_EQ(*certain, u.ContainsSegment(a, b)) << a.transpose() << " -> " << b.transpose();
    }
  }
  EXPECT_GT(decided, total * 9 / 10);  // intervals decide nearly always
  // Through the tangency point of two unit disks: intervals cannot tell.
  const DiskUnion tangent({Disk{{0, 0}, 1}, Disk{{2, 0}, 1}});
  const auto t = tangent.ContainsSegmentIfCertain({-1, 0}, {3, 0});
  EXPECT_TRUE(!t || *t);
  EXPECT_TRUE(tangent.ContainsSegment({-1, 0}, {3, 0}));
  const double delta = std::ldexp(1.0, -49);
  const DiskUnion neck({Disk{{0, 0}, 1}, Disk{{2 - delta, 0}, 1}});
  const auto m = neck.ContainsSegmentIfCertain({-0.5, 4.3e-8}, {2.5, 4.3e-8});
  EXPECT_TRUE(!m || !*m);
  EXPECT_FALSE(neck.ContainsSegmentIfCertain({0, 0}, {0, 5}).value_or(true));  // plainly out
  EXPECT_TRUE(neck.ContainsSegmentIfCertain({-0.5, 0.1}, {0.5, -0.1}).value_or(false));  // plainly in
}

}  // namespace

namespace {

// The exact segment test against dense sampling, an implementation sharing
// nothing with it, on segments that end at disk centres (where the interval
// filter now decides the sign of u + v sqrt(D) from v) and at random points:
// a segment called inside has every sample inside some disk; one called
// outside has a sample that is not inside any disk by more than 1e-6.
TEST(PredicatesTest, SegmentTestAgreesWithSamplingAtDiskCentres) {
  std::mt19937_64 rng(1219);
  std::uniform_real_distribution<double> pos(-3, 3), rad(0.2, 1.5);
  auto depth = [](const std::vector<Disk>& disks, const Point& p) {
    double best = -1e300;
    for (const Disk& d : disks) best = std::max(best, d.radius - (p - d.center).norm());
    return best;
  };
  int inside = 0, outside = 0;
  for (int world = 0; world < 300; ++world) {
    std::vector<Disk> disks;
    const int n = 1 + static_cast<int>(rng() % 10);
    for (int i = 0; i < n; ++i) disks.push_back(Disk{{pos(rng), pos(rng)}, rad(rng)});
    const DiskUnion u(disks);
    for (int q = 0; q < 10; ++q) {
      const Point a = disks[rng() % n].center;
      const Point b = q % 3 == 0 ? Point(pos(rng), pos(rng)) : disks[rng() % n].center;
      double least = 1e300;
      for (int k = 0; k <= 2000; ++k) least = std::min(least, depth(disks, a + (b - a) * (k / 2000.0)));
      if (u.ContainsSegment(a, b)) {
        ++inside;
        EXPECT_GE(least, -1e-12) << a.transpose() << " -> " << b.transpose();
      } else {
        ++outside;
        EXPECT_LT(least, 1e-6) << a.transpose() << " -> " << b.transpose();
      }
    }
  }
  EXPECT_GT(inside, 300);
  EXPECT_GT(outside, 300);
}

}  // namespace
