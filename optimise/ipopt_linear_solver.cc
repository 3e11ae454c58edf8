// The dense solver behind Ipopt's MA27 entry points (see the header). The
// factors live in the arrays Ipopt hands over (A after its matrix values,
// IW for the offset), so every Ipopt instance keeps its own and no state is
// shared. Sizes follow the MA27 calling sequence: MA27AD states how much
// real and integer workspace MA27BD will need (INFO(5), INFO(6)).
#include "optimise/ipopt_linear_solver.h"

#include <HSLLoader.h>

#include <Eigen/Dense>

#include <cmath>
#include <mutex>

namespace mdle::optimise {
namespace {

// S A S = V diag(lambda) V' with S the diagonal equilibration (rows of
// S A S have largest entry 1, so the barrier terms near a bound, 1e10 and
// more, do not swamp the rest), stored after the nz matrix values: V (n x n,
// column-major), lambda (n), then S (n). S A S has the inertia of A.
long FactorSize(long n, long nz) { return nz + n * n + 2 * n; }

// Eigenvalues of S A S below this fraction of the largest are taken as zero
// (their sign is roundoff): the matrix is reported singular, as MA27 does.
constexpr double kNegligible = 1e-14;

void Ma27Id(ipfint* icntl, double* cntl) {
  for (int i = 0; i < 30; ++i) icntl[i] = 0;
  for (int i = 0; i < 5; ++i) cntl[i] = 0.0;
}

// Analysis: nothing to order for a dense factorisation; report the sizes.
void Ma27Ad(ipfint* n, ipfint* nz, const ipfint*, const ipfint*, ipfint*, ipfint*, ipfint*,
            ipfint*, ipfint* nsteps, ipfint*, ipfint*, double*, ipfint* info, double* ops) {
  for (int i = 0; i < 20; ++i) info[i] = 0;
  if (*n < 1) info[0] = -1;
  if (*nz < 0) info[0] = -2;
  info[4] = static_cast<ipfint>(FactorSize(*n, *nz));  // real workspace MA27BD needs
  info[5] = 2;                                          // integer workspace
  *nsteps = 1;
  *ops = static_cast<double>(*n) * *n * *n;
}

// Factorisation: the triplets (1-based, one triangle, duplicates summed)
// into a dense symmetric matrix, then its eigen-decomposition.
void Ma27Bd(ipfint* n_in, ipfint* nz_in, const ipfint* irn, const ipfint* icn, double* a,
            ipfint* la, ipfint* iw, ipfint* liw, ipfint*, ipfint*, ipfint* maxfrt, ipfint*,
            ipfint*, double*, ipfint* info) {
  for (int i = 0; i < 20; ++i) info[i] = 0;
  const long n = *n_in, nz = *nz_in;
  if (*liw < 2) {
    info[0] = -3;
    info[1] = 2;
    return;
  }
  if (*la < FactorSize(n, nz)) {
    info[0] = -4;
    info[1] = static_cast<ipfint>(FactorSize(n, nz));
    return;
  }
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (long k = 0; k < nz; ++k) {
    const long i = irn[k] - 1, j = icn[k] - 1;
    if (i < 0 || j < 0 || i >= n || j >= n) continue;
    m(i, j) += a[k];
    if (i != j) m(j, i) += a[k];
  }
  Eigen::VectorXd scale(n);
  for (long i = 0; i < n; ++i) {
    const double row = m.row(i).cwiseAbs().maxCoeff();
    scale[i] = row > 0 && std::isfinite(row) ? 1.0 / std::sqrt(row) : 1.0;
  }
  m = scale.asDiagonal() * m * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(m);
  if (eigen.info() != Eigen::Success) {
    info[0] = -5;  // no factors: Ipopt treats it as singular
    return;
  }
  const Eigen::VectorXd& lambda = eigen.eigenvalues();
  const double largest = lambda.cwiseAbs().maxCoeff();
  int negative = 0, zero = 0;
  for (long i = 0; i < n; ++i) {
    if (!(std::abs(lambda[i]) > kNegligible * largest)) ++zero;
    else if (lambda[i] < 0) ++negative;
  }
  Eigen::Map<Eigen::MatrixXd>(a + nz, n, n) = eigen.eigenvectors();
  Eigen::Map<Eigen::VectorXd>(a + nz + n * n, n) = lambda;
  Eigen::Map<Eigen::VectorXd>(a + nz + n * n + n, n) = scale;
  iw[0] = static_cast<ipfint>(nz);
  *maxfrt = static_cast<ipfint>(n);  // the solve's workspace W holds n values
  info[14] = negative;               // INFO(15): negative eigenvalues
  if (zero > 0) {
    info[0] = 3;  // rank deficient; INFO(2) the rank
    info[1] = static_cast<ipfint>(n - zero);
  }
}

// Solve: x = S V diag(1 / lambda) V' S b, in place in rhs.
void Ma27Cd(ipfint* n_in, double* a, ipfint*, ipfint* iw, ipfint*, double* w, ipfint*,
            double* rhs, ipfint*, ipfint*, ipfint*, double*) {
  const long n = *n_in, offset = iw[0];
  const Eigen::Map<const Eigen::MatrixXd> v(a + offset, n, n);
  const Eigen::Map<const Eigen::VectorXd> lambda(a + offset + n * n, n);
  const Eigen::Map<const Eigen::VectorXd> scale(a + offset + n * n + n, n);
  Eigen::Map<Eigen::VectorXd> b(rhs, n), y(w, n);
  b.array() *= scale.array();
  y.noalias() = v.transpose() * b;
  y.array() /= lambda.array();
  b.noalias() = v * y;
  b.array() *= scale.array();
}

}  // namespace

bool InstallDenseLinearSolver() {
  static std::once_flag once;
  std::call_once(once, [] { LSL_setMA27(&Ma27Ad, &Ma27Bd, &Ma27Cd, &Ma27Id); });
  return LSL_isMA27available() != 0;
}

}  // namespace mdle::optimise
