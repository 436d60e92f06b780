#include "simmodheli/numerics/exponential_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "simmodheli/errors.hpp"
#include "simmodheli/numerics/linear_part.hpp"
#include "simmodheli/numerics/phi_functions.hpp"

namespace simmodheli {

ExponentialRk4Integrator::ExponentialRk4Integrator(std::shared_ptr<OdeSystem> system, double t0,
                                                   const Eigen::Ref<const Eigen::VectorXd>& x0,
                                                   const IntegratorOptions& options)
    : FixedStepIntegrator("ETDRK4", "ExponentialRk4Integrator", Method::Etdrk4, std::move(system), t0, x0, options) {
  for (Eigen::VectorXd* v : {&n1_, &stage_, &f_, &tmp_}) v->resize(size());
  work_.resize(size());
  threshold_ = options.relinearization_threshold;
  if (threshold_ > 0.0) s_.resize(system_->n_scheduling());
  lin_.s.resize(s_.size());
  // Linearized at the first step, with the input the system then holds (a Simulator sets
  // its first input after building the integrator).
}

void ExponentialRk4Integrator::linearize(double t, const Eigen::VectorXd& x) {
  take_linear_part(*system_, t, x, lin_.L, f_, tmp_, stats_, "ETDRK4");
  lin_.x = x;
  lin_.clear();
  stale_ = false;
}

void ExponentialRk4Integrator::begin_interval(double h) {
  if (stale_) linearize(t_, x_);
  m_ = &lin_.matrices_for(h);
}

void ExponentialRk4Integrator::remainder(double t, const Eigen::VectorXd& x, Eigen::VectorXd& out) {
  etdrk4_remainder(evaluator(), t, x, lin_, out, tmp_);
}

void ExponentialRk4Integrator::first_remainder(double t, double h, const Eigen::VectorXd& x, Eigen::VectorXd& out) {
  if (s_.size() == 0) {
    remainder(t, x, out);
    return;
  }
  system_->scheduling_rhs(t, x, out, s_);
  ++stats_.rhs_evals;
  if (!out.allFinite()) {
    remainder(t, x, out);  // the same evaluation again, for evaluate()'s message
    return;
  }
  if (!lin_.s_set) {
    lin_.s = s_;  // the first step after linearize() starts at x_L
    lin_.s_set = true;
  } else if ((s_ - lin_.s).cwiseAbs().maxCoeff() > threshold_) {
    // f(t, x) is out already: L at (t, x), where the deviation is zero and N = f.
    linearize(t, x);
    lin_.s = s_;
    lin_.s_set = true;
    m_ = &lin_.matrices_for(h);
    return;
  }
  etdrk4_subtract_linear(lin_, x, out, tmp_);
}

void ExponentialRk4Integrator::step(double t, double h, const Eigen::VectorXd& x, Eigen::VectorXd& x_next) {
  first_remainder(t, h, x, n1_);  // may take L again, and with it m_
  etdrk4_step(evaluator(), t, h, x, n1_, lin_, *m_, x_next, work_);
}

}  // namespace simmodheli
