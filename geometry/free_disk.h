#pragma once
/// @file Free disks from readings alone (no world): the two rules a planner
/// may use for the radius rho of B(C, rho).
///
/// - PaperFreeRadius: paper section 3.1, rho_ofd = the least active reading
///   (capped at r_max). Footnote 4 of the paper: an obstacle between two rays
///   or in a blind sector is missed, so the disk may hold obstacle points.
/// - SoundFreeRadius: a radius proven obstacle-free from the readings under
///   one declared assumption, world.min_obstacle_width = w: every point p of
///   an obstacle lies on a segment [q, p] inside the obstacle, |p - q| <= w,
///   where the disk B(q, w/2) lies inside the obstacle. The proof, for an
///   obstacle point p with |p - C| < rho: the segments of the rays from C up
///   to their readings meet no obstacle. Let W be the wedge between two
///   neighbouring rays i, i+1 (gap Delta < pi) that holds p. If q lies in W,
///   B(q, w/2) misses both rays, so |q - C| >= (w/2) / sin(Delta/2) and
///   |p - C| >= (w/2) / sin(Delta/2) - w. If q lies outside W, [q, p] crosses
///   ray i or i+1 beyond its reading r, so |p - C| > r - w. Hence wedge W is
///   free up to min((w/2)/sin(Delta/2), r_i, r_{i+1}) - w. A wedge (or a blind
///   sector, Delta >= pi) is also free as far as a disk already known free
///   (the robot's memory: earlier sound disks and its own body) covers it.
///   rho is the least over the wedges of the larger of the two.

#include <vector>

#include "geometry/robot.h"

namespace mdle::geometry {

/// rho = min(scan.ofd, r_max).
[[nodiscard]] double PaperFreeRadius(const Scan& scan, double r_max);

/// The sound radius at centre `c` (see the file comment): every ray of the
/// scan (eye, body and tail) is used; `memory` holds open disks known to be
/// free. Never above r_max; >= 0. Assumes the readings are exact.
[[nodiscard]] double SoundFreeRadius(const Scan& scan, const Point& c, double r_max,
                                     double min_obstacle_width, const std::vector<Disk>& memory);

/// The largest rho with the closed sector {c + s u(phi): 0 <= s <= rho, phi in
/// [a, b]} (b - a <= pi/2) inside the open disk d; 0 if c is not inside d.
[[nodiscard]] double SectorInDisk(const Point& c, double a, double b, const Disk& d);

}  // namespace mdle::geometry
