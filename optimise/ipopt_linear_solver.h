#pragma once
/// @file mdle's dense linear solver for Ipopt's small KKT systems.
///
/// Debian's Ipopt 3.11 factors with MUMPS, whose per-factorisation set-up
/// (Fortran string handling, workspace) costs more than a 10 x 10 system
/// itself. Ipopt loads HSL's MA27 through function pointers that an
/// application may set (LSL_setMA27, HSLLoader.h); mdle sets them to a
/// dense symmetric eigen-decomposition of its own, so `linear_solver ma27`
/// means this solver. It reports the exact inertia Ipopt asks for (counts of
/// negative and of negligible eigenvalues) and solves with the factors.

namespace mdle::optimise {

/// Largest KKT dimension (variables + constraints + inequality slacks) the
/// dense solver takes; larger systems keep MUMPS.
inline constexpr int kDenseKktMaxDimension = 80;

/// Installs the dense solver behind Ipopt's MA27 entry points (idempotent,
/// thread-safe). @returns false when this Ipopt cannot take it.
bool InstallDenseLinearSolver();

}  // namespace mdle::optimise
