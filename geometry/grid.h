#pragma once
/// @file Cell arithmetic shared by the uniform grids over disks
/// (DiskUnion) and over obstacles (WorldIndex).

#include <cmath>

namespace mdle::geometry::internal {

/// floor(v) clamped to [0, n - 1] before the cast: a coordinate far outside
/// the bounds (an obstacle vertex at 1e13, a query box to 2e16) or NaN would
/// overflow int.
inline int ClampedCell(double v, int n) {
  const double c = std::floor(v);
  if (!(c > 0)) return 0;
  if (c >= n - 1) return n - 1;
  return static_cast<int>(c);
}

/// ceil(v) cells along a side, in [1, max].
inline int CellCount(double v, int max) {
  const double c = std::ceil(v);
  if (!(c > 1)) return 1;
  return c >= max ? max : static_cast<int>(c);
}

}  // namespace mdle::geometry::internal
