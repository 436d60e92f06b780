#include "simmodheli/simulation/wind_interpolation.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace simmodheli {

std::string to_string(WindInterpolation w) {
  switch (w) {
    case WindInterpolation::Hold: return "hold";
    case WindInterpolation::Linear: return "linear";
    case WindInterpolation::Hermite: return "hermite";
    case WindInterpolation::Spline: return "spline";
  }
  return "?";
}

Eigen::MatrixXd wind_pieces(const Eigen::Ref<const Eigen::MatrixXd>& w, double T, WindInterpolation how) {
  if (!std::isfinite(T) || !(T > 0.0)) {
    std::ostringstream os;
    os << "wind_pieces: sample_time = " << T << " must be positive and finite";
    throw std::invalid_argument(os.str());
  }
  const bool hold = how == WindInterpolation::Hold;
  const Eigen::Index N = hold ? w.cols() : w.cols() - 1;
  if (w.rows() != 3 || N < 1) {
    std::ostringstream os;
    os << "wind_pieces: samples: expected shape (3, n) with n >= " << (hold ? 1 : 2) << " (" << to_string(how)
       << "), got (" << w.rows() << ", " << w.cols() << ")";
    throw std::invalid_argument(os.str());
  }
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(12, N);
  p.topRows(3) = w.leftCols(N);
  if (hold) return p;
  // Chords: the linear interpolant's rate over each sample.
  const Eigen::MatrixXd d = (w.rightCols(N) - w.leftCols(N)) / T;
  if (how == WindInterpolation::Linear) {
    p.middleRows(3, 3) = d;
    return p;
  }
  if (how == WindInterpolation::Hermite) {
    // Slopes m_k: central differences inside, the chords at the ends.
    Eigen::MatrixXd m(3, N + 1);
    m.col(0) = d.col(0);
    m.col(N) = d.col(N - 1);
    for (Eigen::Index k = 1; k < N; ++k) m.col(k) = 0.5 * (d.col(k - 1) + d.col(k));
    // p(s) = w_k + m_k s + c2 s^2 + c3 s^3 with p(T) = w_k+1, p'(T) = m_k+1.
    for (Eigen::Index k = 0; k < N; ++k) {
      p.block<3, 1>(3, k) = m.col(k);
      p.block<3, 1>(6, k) = 2.0 * (3.0 * d.col(k) - 2.0 * m.col(k) - m.col(k + 1)) / T;
      p.block<3, 1>(9, k) = 6.0 * (m.col(k) + m.col(k + 1) - 2.0 * d.col(k)) / (T * T);
    }
    return p;
  }
  // Natural cubic spline: second derivatives M_k with M_0 = M_N = 0 and, inside,
  // M_k-1 + 4 M_k + M_k+1 = 6 (d_k - d_k-1) / T (de Boor, A Practical Guide to Splines,
  // ch. IV), solved by the Thomas algorithm (diagonally dominant: stable without pivoting).
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(3, N + 1);
  if (N >= 2) {
    Eigen::VectorXd c(N);  // the eliminated super-diagonal
    Eigen::MatrixXd r(3, N);
    for (Eigen::Index k = 1; k < N; ++k) {
      const Eigen::Vector3d rhs = 6.0 * (d.col(k) - d.col(k - 1)) / T;
      const double denom = 4.0 - (k > 1 ? c[k - 1] : 0.0);
      c[k] = 1.0 / denom;
      r.col(k) = (rhs - (k > 1 ? Eigen::Vector3d(r.col(k - 1)) : Eigen::Vector3d::Zero())) / denom;
    }
    M.col(N - 1) = r.col(N - 1);
    for (Eigen::Index k = N - 2; k >= 1; --k) M.col(k) = r.col(k) - c[k] * M.col(k + 1);
  }
  for (Eigen::Index k = 0; k < N; ++k) {
    p.block<3, 1>(3, k) = d.col(k) - T * (2.0 * M.col(k) + M.col(k + 1)) / 6.0;
    p.block<3, 1>(6, k) = M.col(k);
    p.block<3, 1>(9, k) = (M.col(k + 1) - M.col(k)) / T;
  }
  return p;
}

}  // namespace simmodheli
