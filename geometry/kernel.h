#pragma once
/// @file The CGAL types of the geometry library, in one place. Include only
/// from geometry/*.cc: it pulls in CGAL, which costs ~25 s per translation unit.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Gmpq.h>
#include <CGAL/Interval_nt.h>

#include "geometry/types.h"

namespace mdle::geometry::kernel {

/// Filtered exact predicates on double coordinates (orientation, segment intersection).
using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
using EPoint = Epick::Point_2;
using ESegment = Epick::Segment_2;
/// Exact rationals; a double converts exactly.
using Q = CGAL::Gmpq;
/// Interval filter; needs CGAL::Protect_FPU_rounding<true> in scope.
using I = CGAL::Interval_nt<false>;

inline EPoint ToE(const Point& p) { return EPoint(p.x(), p.y()); }

}  // namespace mdle::geometry::kernel
