#pragma once
/// @file Internals shared by the certifier and the re-check: the atom
/// sequence a timing mode gives, boxes of state, and exact disk tests.
/// (Not installed API; the re-check shares only these small pieces.)

#include <limits>
#include <string>
#include <vector>

#include "automata/executor.h"
#include "geometry/predicates.h"
#include "verify/certify.h"
#include "verify/enclosure.h"
#include "verify/interval.h"

namespace mdle::verify::internal {

/// One atom as the timing mode runs it: enclosed over [0, d_hi]; it ends
/// somewhere in [d_lo, d_hi], or anywhere in [0, d_hi] when `anytime`.
struct AtomRun {
  int atom = -1;  ///< alphabet index
  std::string name;
  double alpha = 1, beta = 1;
  double d_lo = 0, d_hi = 0;
  bool anytime = false;
  std::string ended_by;
  double duration = 0;  ///< executed timing: the run's duration
  /// Any timing: the enclosing behaviours and plan that may cut the atom
  /// short (innermost first), each by its interrupt or its timer.
  struct Frame {
    const automata::Expression* interrupt = nullptr;  ///< null for none
    double T = std::numeric_limits<double>::infinity();  ///< the frame's timer
    /// The most frame time that can have passed when the atom starts (the
    /// earlier items' timers added up); at least 0 passes.
    double offset_max = 0;
  };
  std::vector<Frame> frames;
};

/// One piece of an anytime atom's tube from one start box.
struct TubePiece {
  double t0 = 0, t1 = 0;
  const IBox* box = nullptr;
};

/// Any timing: which pieces may hold the atom's end state: the piece at its
/// timer, and every piece within `tol` seconds after a piece where a
/// condition that ends it may hold (outward intervals; sensors read as
/// `sensor_value`): its own interrupt, an enclosing frame's interrupt (its
/// time `t` read as frame time, the atom's time plus [0, offset_max]), an
/// enclosing frame's timer (from atom time T - offset_max on); none after
/// `tol` past the first piece of a run of pieces, reaching the timer, where
/// such a condition certainly holds (it has ended the atom). Not first in a
/// frame, the first piece too: a frame ended by an earlier item skips this
/// atom, which then ends where it starts.
/// @pre pieces in time order, contiguous (one start box's tube)
std::vector<char> EndPieces(const automata::Program& program, const AtomRun& run,
                            const Interval& sensor_value, const std::vector<TubePiece>& pieces,
                            double tol);

/// Any timing: the boxes that may hold the atom's end state, from one start
/// box's tube: the end pieces (EndPieces); for a closed-form atom each split
/// in `parts` sub-pieces enclosed afresh from `start` and sifted again, a
/// tighter end set. The certifier and recheck both use it.
std::vector<IBox> RefinedEndBoxes(const automata::Program& program, const AtomRun& run,
                                  const AtomFlow& flow, const IBox& start,
                                  const Interval& sensor_value,
                                  const std::vector<TubePiece>& tube, double tol, int parts = 16);

/// The atoms of `program` under `timing` (executed: one run of the executor
/// from `start`, interrupt-ended durations widened by interrupt_tol).
std::vector<AtomRun> AtomRuns(const automata::Program& program, Timing timing,
                              const std::vector<double>& start,
                              const automata::SensingFunction& sensing, double interrupt_tol);

/// The box center +- half_widths, outward.
IBox InitialBox(const InitialSet& set);

/// The (x, y) box of a state box (exact: the bounds are doubles).
geometry::Box XYBox(const IBox& b);

/// A lower bound on r - max |p - c| over the box's corners (> 0: the box is
/// strictly inside the disk), in outward-rounded arithmetic.
double MarginLower(const geometry::Box& b, const geometry::Disk& d);

/// The closed box lies in the closed disk, exactly.
bool BoxInDisk(const geometry::Box& b, const geometry::Disk& d);

/// Proven: no point of the closed box is in any of the union's disks.
bool BoxOutsideUnion(const geometry::Box& b, const geometry::DiskUnion& u);

std::vector<double> Lows(const IBox& b);
std::vector<double> Highs(const IBox& b);
IBox FromBounds(const std::vector<double>& lo, const std::vector<double>& hi);

}  // namespace mdle::verify::internal
