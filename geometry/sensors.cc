#include "geometry/sensors.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>

#include "geometry/simulator.h"

namespace mdle::geometry {
namespace {

constexpr double kDeg = M_PI / 180.0;

std::vector<double> Fan(int rays, double fov_deg, double centre) {
  std::vector<double> out;
  if (rays <= 0) return out;
  if (rays == 1) return {centre};
  const double fov = fov_deg * kDeg;
  for (int i = 0; i < rays; ++i) out.push_back(centre - fov / 2 + fov * i / (rays - 1));
  return out;
}

std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Standard normal variate from (seed, pose, ray), Box-Muller.
double Gaussian(std::uint64_t seed, const Pose& p, int ray) {
  std::uint64_t h = SplitMix(seed);
  for (double v : {p.x, p.y, p.theta}) h = SplitMix(h ^ std::bit_cast<std::uint64_t>(v));
  h = SplitMix(h ^ static_cast<std::uint64_t>(ray));
  const std::uint64_t h2 = SplitMix(h);
  const double u1 = (static_cast<double>(h >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(h2 >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

std::string_view to_string(SensorGroup g) {
  switch (g) {
    case SensorGroup::kEye: return "eye";
    case SensorGroup::kBody: return "body";
    case SensorGroup::kTail: return "tail";
  }
  return "eye";
}

std::vector<double> RayAngles(const Sensors& s, SensorGroup g, double theta) {
  switch (g) {
    case SensorGroup::kEye:
      return Fan(s.eye.rays, s.eye.fov_deg, theta);
    case SensorGroup::kBody: {
      const int left = (s.body.rays + 1) / 2;
      std::vector<double> out = Fan(left, s.body.fov_deg, theta + M_PI / 2);
      const std::vector<double> right = Fan(s.body.rays - left, s.body.fov_deg, theta - M_PI / 2);
      out.insert(out.end(), right.begin(), right.end());
      return out;
    }
    case SensorGroup::kTail:
      return Fan(s.tail.rays, s.tail.fov_deg, theta + M_PI);
  }
  return {};
}

Scan Sense(const World& w, const Sensors& s, const Pose& pose, bool reversing) {
  Scan scan;
  scan.reversing = reversing;
  const Point c(pose.x, pose.y);
  int ray = 0;
  double ofd = s.r_max;
  for (SensorGroup g : {SensorGroup::kEye, SensorGroup::kBody, SensorGroup::kTail}) {
    std::vector<double>& out =
        g == SensorGroup::kEye ? scan.eye : (g == SensorGroup::kBody ? scan.body : scan.tail);
    for (double a : RayAngles(s, g, pose.theta)) {
      const Point d(std::cos(a), std::sin(a));
      const RayHit h = RayCast(w, c, d, s.r_max);
      double range = h.distance;
      if (s.noise_sigma > 0)
        range = std::clamp(range + s.noise_sigma * Gaussian(s.seed, pose, ray), 0.0, s.r_max);
      ++ray;
      out.push_back(range);
      scan.rays.push_back({g, a, range, h.hit, c + range * d});
      if (g != SensorGroup::kTail || reversing) ofd = std::min(ofd, range);
    }
  }
  scan.ofd = ofd;
  return scan;
}

automata::SensingFunction MakeSensingFunction(const World& w, const Robot& robot) {
  auto sim = std::make_shared<Simulator>(w, robot);
  return [sim](std::span<const double> state, bool reversing) {
    return sim->Values(state, reversing);
  };
}

}  // namespace mdle::geometry
