#pragma once
/// @file Internals shared by the certifier and the re-check: boxes of state
/// and exact disk tests. (Not installed API; the re-check shares only these
/// small pieces, the interval arithmetic and the atom enclosures.)

#include <limits>
#include <string>
#include <vector>

#include "geometry/predicates.h"
#include "verify/certify.h"
#include "verify/enclosure.h"
#include "verify/interval.h"

namespace mdle::verify::internal {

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
