#include "geometry/sensor_source.h"

#include <bit>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace mdle::geometry {
namespace {

bool SameBits(std::span<const double> a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::bit_cast<std::uint64_t>(a[i]) != std::bit_cast<std::uint64_t>(b[i])) return false;
  return true;
}

}  // namespace

automata::SensingFunction SensingOf(SensorSource& source) {
  return [&source](std::span<const double> state, bool reversing) {
    return source.Values(state, reversing);
  };
}

Scan RecordingSensorSource::Read(const Pose& pose, bool reversing) {
  SensorEvent e;
  e.scan = true;
  e.state = {pose.x, pose.y, pose.theta};
  e.reversing = reversing;
  e.read = inner_.Read(pose, reversing);
  events_.push_back(e);
  return e.read;
}

automata::SensorValues RecordingSensorSource::Values(std::span<const double> state,
                                                     bool reversing) {
  SensorEvent e;
  e.state.assign(state.begin(), state.end());
  e.reversing = reversing;
  e.values = inner_.Values(state, reversing);
  events_.push_back(e);
  return e.values;
}

const SensorEvent& ReplaySensorSource::Next(bool scan, std::span<const double> state,
                                            bool reversing) {
  if (next_ >= events_.size())
    throw std::logic_error("replay: question " + std::to_string(next_) + " was never recorded");
  const SensorEvent& e = events_[next_];
  if (e.scan != scan || e.reversing != reversing || !SameBits(state, e.state))
    throw std::logic_error("replay: question " + std::to_string(next_) +
                           " differs from the recorded one");
  ++next_;
  return e;
}

Scan ReplaySensorSource::Read(const Pose& pose, bool reversing) {
  const double q[3] = {pose.x, pose.y, pose.theta};
  return Next(true, q, reversing).read;
}

automata::SensorValues ReplaySensorSource::Values(std::span<const double> state, bool reversing) {
  return Next(false, state, reversing).values;
}

}  // namespace mdle::geometry
