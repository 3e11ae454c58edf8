#pragma once
/// @file The wall between the robot's world and its planner: a SensorSource
/// answers the only two questions a robot can ask of the world, what its
/// rays read now and, inside the low-level loop, what each sensor group's
/// shortest reading is. The simulator (geometry/simulator.h) implements it
/// over a world; Recording/ReplaySensorSource log and replay the answers so a
/// run can be reproduced without any world at all.

#include <memory>
#include <span>
#include <variant>
#include <vector>

#include "automata/sensing.h"
#include "geometry/robot.h"

namespace mdle::geometry {

/// What a robot's sensors return.
class SensorSource {
 public:
  virtual ~SensorSource() = default;
  /// Every ray (eye, body and tail) with the robot at `pose`, its odometry
  /// pose; `reversing` says whether the tail counts in Scan::ofd.
  virtual Scan Read(const Pose& pose, bool reversing) = 0;
  /// Each group's shortest reading at `state` (x, y, theta first), for the
  /// atoms' interrupts; tail is +infinity unless `reversing`.
  virtual automata::SensorValues Values(std::span<const double> state, bool reversing) = 0;
};

/// The executor's sensing callback over `source` (which must outlive it).
[[nodiscard]] automata::SensingFunction SensingOf(SensorSource& source);

/// One question and its answer, as recorded.
struct SensorEvent {
  bool scan = false;               ///< Read (true) or Values (false)
  std::vector<double> state;       ///< the pose (x, y, theta) or the state asked about
  bool reversing = false;
  Scan read;                       ///< Read's answer
  automata::SensorValues values;   ///< Values' answer
};

/// Passes every question to `inner` and keeps the answers in order.
class RecordingSensorSource final : public SensorSource {
 public:
  explicit RecordingSensorSource(SensorSource& inner) : inner_(inner) {}
  Scan Read(const Pose& pose, bool reversing) override;
  automata::SensorValues Values(std::span<const double> state, bool reversing) override;
  [[nodiscard]] const std::vector<SensorEvent>& events() const { return events_; }

 private:
  SensorSource& inner_;
  std::vector<SensorEvent> events_;
};

/// Answers from a recording, in order, with no world. Each question must be
/// the recorded one bit for bit, else std::logic_error names the event.
class ReplaySensorSource final : public SensorSource {
 public:
  explicit ReplaySensorSource(std::vector<SensorEvent> events) : events_(std::move(events)) {}
  Scan Read(const Pose& pose, bool reversing) override;
  automata::SensorValues Values(std::span<const double> state, bool reversing) override;
  /// Every recorded event was asked for.
  [[nodiscard]] bool exhausted() const { return next_ == events_.size(); }
  [[nodiscard]] std::size_t asked() const { return next_; }

 private:
  const SensorEvent& Next(bool scan, std::span<const double> state, bool reversing);
  std::vector<SensorEvent> events_;
  std::size_t next_ = 0;
};

}  // namespace mdle::geometry
