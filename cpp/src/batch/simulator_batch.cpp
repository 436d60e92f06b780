#include "simmodheli/batch/simulator_batch.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "simmodheli/errors.hpp"

namespace simmodheli {

void SimulatorBatch::init(std::vector<std::shared_ptr<const Helicopter>>& models,
                          const Eigen::Ref<const RowMatrix>& x0) {
  if (models.empty()) throw std::invalid_argument("SimulatorBatch: no models (expected at least one member)");
  check_size("SimulatorBatch: rows of x0 (one per model)", static_cast<long>(models.size()), x0.rows());
  for (std::size_t i = 0; i < models.size(); ++i) {
    if (!models[i]) throw std::invalid_argument("SimulatorBatch: model " + std::to_string(i) + " is null");
    if (models[i]->n_inputs() != kInputs)
      throw std::invalid_argument("SimulatorBatch: model " + std::to_string(i) + " has " +
                                  std::to_string(models[i]->n_inputs()) +
                                  " inputs; the batch steps the 4 blade-pitch inputs");
  }
  n_ = models[0]->n_states();
  for (std::size_t i = 1; i < models.size(); ++i)
    if (models[i]->n_states() != n_) {
      std::ostringstream os;
      os << "SimulatorBatch: model " << i << " has " << models[i]->n_states() << " states, model 0 has " << n_
         << " (every member must have the same model options)";
      throw std::invalid_argument(os.str());
    }
  check_size("SimulatorBatch: columns of x0 (states)", n_, x0.cols());
  for (std::size_t i = 0; i < models.size(); ++i) models[i]->check_state(x0.row(i).transpose());
  models_ = std::move(models);
  states_ = x0;
  failed_.assign(models_.size(), 0);
  messages_.assign(models_.size(), std::string());
}

SimulatorBatch::SimulatorBatch(std::vector<std::shared_ptr<const Helicopter>> models,
                               const Eigen::Ref<const RowMatrix>& x0, const IntegratorOptions& options,
                               InputChange on_input_change)
    : options_(options), policy_(on_input_change) {
  init(models, x0);
  options_.validate(n_);  // for ETDRK4: max_step > 0, the threshold >= 0
  if (options_.method == Method::Etdrk4) {
    exponential_ = true;
    exp_.resize(models_.size());
    fresh_.reserve(models_.size());
    for (std::size_t i = 0; i < models_.size(); ++i) init_exponential(static_cast<int>(i), x0.row(i).transpose(), 0.0);
    return;
  }
  members_.reserve(models_.size());
  for (std::size_t i = 0; i < models_.size(); ++i)
    members_.push_back(std::make_unique<Simulator>(models_[i], x0.row(i).transpose(), 0.0, options_, policy_));
}

SimulatorBatch::SimulatorBatch(std::vector<std::shared_ptr<const Helicopter>> models,
                               const Eigen::Ref<const RowMatrix>& x0, RungeKutta4 method)
    : substeps_(method.substeps) {
  if (method.substeps < 1) {
    std::ostringstream os;
    os << "SimulatorBatch: RungeKutta4 substeps = " << method.substeps << " must be >= 1";
    throw std::invalid_argument(os.str());
  }
  init(models, x0);
  rk_.resize(models_.size());
  for (std::size_t i = 0; i < models_.size(); ++i) {
    RkMember& m = rk_[i];
    m.x = x0.row(i).transpose();
    m.x_next.resize(n_);
    m.work.resize(n_);
  }
}

void SimulatorBatch::check_member(const char* who, int i) const {
  if (i < 0 || i >= size()) {
    std::ostringstream os;
    os << "SimulatorBatch::" << who << ": member " << i << " is out of range [0, " << size() << ")";
    throw std::out_of_range(os.str());
  }
}

void SimulatorBatch::rk4_step(int i, const Eigen::Vector4d& u, double dt) {
  RkMember& m = rk_[i];
  const Helicopter& model = *models_[i];
  const Eigen::Vector3d* wind = m.wind.isZero(0.0) ? nullptr : &m.wind;
  const double h = dt / substeps_;
  const double t0 = m.t;
  for (int s = 0; s < substeps_; ++s) {
    const double ts = t0 + s * h;
    try {
      simmodheli::rk4_step([&](double, const Eigen::VectorXd& xs,
                               Eigen::VectorXd& k) { model.derivatives<double>(xs, u, k, nullptr, wind); },
                           ts, h, m.x, m.x_next, m.work);
    } catch (const std::exception& e) {
      std::ostringstream os;
      os << "RungeKutta4: the model failed at t = " << ts << ": " << e.what();
      throw std::runtime_error(os.str());
    }
    m.x.swap(m.x_next);
    ++m.steps;
    if (const int k = model.state_bound_violation(m.x); k >= 0) {  // not finite or beyond its bound
      std::ostringstream os;
      os << "RungeKutta4: after the step to t = " << ts + h << ", " << model.state_bound_message(m.x, k, "")
         << " (beyond the stability limit of h = " << h << " s? use more substeps)";
      throw std::runtime_error(os.str());
    }
  }
  m.t = t0 + dt;
}

void SimulatorBatch::init_exponential(int i, const Eigen::Ref<const Eigen::VectorXd>& x, double t) {
  ExpMember& m = exp_[i];
  const Helicopter& model = *models_[i];
  if (!m.ode || m.ode_model != &model) {
    m.ode = std::make_unique<HelicopterOde>(models_[i], Eigen::VectorXd::Zero(model.n_inputs()));
    m.ode_model = &model;
  }
  m.ode->set_wind(Eigen::Vector3d::Zero());
  m.lin.reset();
  m.x = x;
  m.t = t;
  for (Eigen::VectorXd* v : {&m.x_next, &m.n1}) v->resize(n_);
  m.s.resize(options_.relinearization_threshold > 0.0 ? m.ode->n_scheduling() : 0);
  m.work.resize(n_);
}

namespace {
// The fewest equal steps of at most max_step over span, as FixedStepIntegrator divides an
// interval (a span a rounding error above a whole number of steps takes no extra step).
long fixed_steps(double span, double max_step) {
  const double whole = std::ceil(span / max_step * (1.0 - 1e-12));
  return std::max(1L, static_cast<long>(std::min(whole, 9.0e18)));
}

bool same_bits(const double* a, const double* b, Eigen::Index n) {
  return std::memcmp(a, b, static_cast<std::size_t>(n) * sizeof(double)) == 0;
}
}  // namespace

void SimulatorBatch::prepare_exponential(const Eigen::Ref<const RowMatrix>& inputs, double dt,
                                         const Eigen::Ref<const RowMatrix>& wind, const std::vector<char>& active) {
  const bool with_wind = wind.size() > 0;
  fresh_.clear();
  for (int i = 0; i < size(); ++i) {
    if (failed_[i] || (!active.empty() && !active[i])) continue;
    ExpMember& m = exp_[i];
    const Eigen::Vector4d u = inputs.row(i).transpose();
    m.ode->set_input(u);
    if (with_wind) m.ode->set_wind(wind.row(i).transpose());
    if (m.lin) continue;
    ++m.jac_evals;
    // A member that starts where one already taken this step starts (bit for bit) shares its L.
    for (int j : fresh_) {
      const ExpMember& o = exp_[j];
      if (models_[j] == models_[i] && same_bits(o.x.data(), m.x.data(), n_) &&
          same_bits(o.ode->input().data(), m.ode->input().data(), kInputs) &&
          same_bits(o.ode->wind().data(), m.ode->wind().data(), 3)) {
        m.lin = o.lin;
        break;
      }
    }
    if (m.lin) continue;
    m.lin = std::make_shared<Etdrk4Linear>();
    fresh_.push_back(i);
  }
  // Each new L: the exact Jacobian at the member's point, checked, its scheduling quantities
  // and the step matrices of the sample's first step (the steps of a sample are equal).
  auto take = [&](std::size_t k) {
    const int i = fresh_[k];
    ExpMember& m = exp_[i];
    Etdrk4Linear& lin = *m.lin;
    try {
      linearize(m, m.x, lin);  // the first step starts at x_L
      const double t_out = m.t + dt;
      lin.matrices_for((t_out - m.t) / static_cast<double>(fixed_steps(t_out - m.t, options_.max_step)));
    } catch (const std::exception& e) {
      std::ostringstream os;
      os << "ETDRK4: the linear part could not be taken at t = " << m.t << ": " << e.what();
      failed_[i] = 1;
      messages_[i] = os.str();
    }
  };
  if (pool_ && fresh_.size() > 1)
    pool_->parallel_for(fresh_.size(), take);
  else
    for (std::size_t k = 0; k < fresh_.size(); ++k) take(k);
  // A member that shares a failed L fails with it.
  for (int i = 0; i < size(); ++i) {
    if (failed_[i] || (!active.empty() && !active[i]) || !exp_[i].lin) continue;
    for (int j : fresh_)
      if (j != i && exp_[j].lin == exp_[i].lin && failed_[j]) {
        failed_[i] = 1;
        messages_[i] = messages_[j];
      }
  }  // A linear part given at a reset (linearize_at), shared by several members: its step
  // matrices for this sample's step, taken once here, before the members step.
  for (int i = 0; i < size(); ++i) {
    if (failed_[i] || (!active.empty() && !active[i])) continue;
    ExpMember& m = exp_[i];
    const double span = (m.t + dt) - m.t;
    const double h = span / static_cast<double>(fixed_steps(span, options_.max_step));
    if (!m.lin || m.lin->find(h)) continue;
    try {
      m.lin->matrices_for(h);
    } catch (const std::exception& e) {
      std::ostringstream os;
      os << "ETDRK4: the step matrices could not be taken at t = " << m.t << ": " << e.what();
      failed_[i] = 1;
      messages_[i] = os.str();
    }
  }
}

void SimulatorBatch::linearize(ExpMember& m, const Eigen::VectorXd& x, Etdrk4Linear& lin) const {
  lin.L.setZero(n_, n_);
  m.ode->jacobian(m.t, x, lin.L);
  if (!lin.L.allFinite()) throw std::runtime_error("the Jacobian is not finite");
  lin.x = x;
  lin.clear();
  if (m.s.size() > 0) {  // L's scheduling quantities, those of a step that starts at x
    m.ode->scheduling_rhs(m.t, x, m.n1, m.s);
    lin.s = m.s;
    lin.s_set = true;
  }
}

void SimulatorBatch::linearize_at(int i, const Eigen::Ref<const Eigen::VectorXd>& x,
                                  const Eigen::Ref<const Eigen::VectorXd>& u) {
  check_member("linearize_at", i);
  if (!exponential_) throw std::logic_error("SimulatorBatch::linearize_at: not an ETDRK4 batch");
  check_size("SimulatorBatch::linearize_at: length of x (states)", n_, x.size());
  check_size("SimulatorBatch::linearize_at: length of u (inputs)", kInputs, u.size());
  models_[i]->check_state(x);
  for (int j = 0; j < kInputs; ++j)
    if (!std::isfinite(u[j])) {
      std::ostringstream os;
      os << "SimulatorBatch::linearize_at: input " << models_[i]->input_names()[j] << " = " << u[j] << " is not finite";
      throw std::invalid_argument(os.str());
    }
  ExpMember& m = exp_[i];
  for (const SharedLinear& e : shared_)
    if (e.model == models_[i] && same_bits(e.x.data(), x.data(), n_) && same_bits(e.u.data(), u.data(), kInputs)) {
      m.lin = e.lin;
      return;
    }
  // L at (x, u) in calm air, as prepare_exponential takes a member's own at its first step.
  const Eigen::Vector4d u4 = u;
  m.ode->set_input(u4);
  m.ode->set_wind(Eigen::Vector3d::Zero());
  auto lin = std::make_shared<Etdrk4Linear>();
  try {
    linearize(m, Eigen::VectorXd(x), *lin);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("SimulatorBatch::linearize_at: ") + e.what() + " at the given point");
  }
  ++m.jac_evals;
  if (shared_.size() >= kSharedLinearParts) shared_.erase(shared_.begin());  // the oldest
  shared_.push_back(SharedLinear{models_[i], x, u4, lin});
  m.lin = std::move(lin);
}

// Member i by one sample of n equal steps, as ExponentialRk4Integrator takes them (the
// first remainder with the re-linearisation test, then the kernel).
void SimulatorBatch::exp_step(int i, double dt) {
  ExpMember& m = exp_[i];
  HelicopterOde& ode = *m.ode;
  const Helicopter& model = *models_[i];
  const double t_start = m.t, t_out = t_start + dt;
  const long n = fixed_steps(t_out - t_start, options_.max_step);
  const double h = (t_out - t_start) / static_cast<double>(n);
  const Etdrk4Matrices* mat = m.lin->find(h);
  if (!mat) {
    // Another step size than the one prepared (dt changed): matrices of the member's own.
    if (m.lin.use_count() > 1) m.lin = std::make_shared<Etdrk4Linear>(*m.lin);
    mat = &m.lin->matrices_for(h);
  }
  auto f = [&](double t, const Eigen::VectorXd& x, Eigen::VectorXd& k) {
    ode.rhs(t, x, k);
    if (!k.allFinite()) {
      Eigen::Index j = 0;
      while (j < k.size() && std::isfinite(k[j])) ++j;
      std::ostringstream os;
      os << "right-hand side returned a non-finite value (" << k[j] << ") in component " << j << " at t = " << t;
      throw std::runtime_error(os.str());
    }
  };
  double t = t_start;
  for (long s = 0; s < n; ++s) {
    try {
      if (m.s.size() > 0) {
        ode.scheduling_rhs(t, m.x, m.n1, m.s);
        if (!m.n1.allFinite()) {
          f(t, m.x, m.n1);  // the same evaluation again, to name the non-finite value
        } else if ((m.s - m.lin->s).cwiseAbs().maxCoeff() > options_.relinearization_threshold) {
          // L at (t, x), where the deviation is zero and N = f (the single-run rule).
          auto lin = std::make_shared<Etdrk4Linear>();
          lin->L.setZero(n_, n_);
          ode.jacobian(t, m.x, lin->L);
          if (!lin->L.allFinite()) throw std::runtime_error("the Jacobian is not finite");
          lin->x = m.x;
          lin->s = m.s;
          lin->s_set = true;
          mat = &lin->matrices_for(h);
          m.lin = std::move(lin);
          ++m.jac_evals;
        } else {
          etdrk4_subtract_linear(*m.lin, m.x, m.n1, m.work.tmp);
        }
      } else {
        etdrk4_remainder(f, t, m.x, *m.lin, m.n1, m.work.tmp);
      }
      etdrk4_step(f, t, h, m.x, m.n1, *m.lin, *mat, m.x_next, m.work);
    } catch (const std::exception& e) {
      std::ostringstream os;
      os << "ETDRK4: the model failed in the step from t = " << t << ": " << e.what();
      throw std::runtime_error(os.str());
    }
    m.x.swap(m.x_next);
    t = s + 1 == n ? t_out : t_start + static_cast<double>(s + 1) * h;
    m.t = t;
    ++m.steps;
    if (const int k = model.state_bound_violation(m.x); k >= 0) {
      std::ostringstream os;
      os << "ETDRK4: after the step to t = " << t << ", " << model.state_bound_message(m.x, k, "");
      throw std::runtime_error(os.str());
    }
  }
}

void SimulatorBatch::step(const Eigen::Ref<const RowMatrix>& inputs, double dt, const Eigen::Ref<const RowMatrix>& wind,
                          const std::vector<char>& active) {
  const int N = size();
  check_size("SimulatorBatch::step: rows of inputs (members)", N, inputs.rows());
  check_size("SimulatorBatch::step: columns of inputs", kInputs, inputs.cols());
  const bool with_wind = wind.size() > 0;
  if (with_wind) {
    check_size("SimulatorBatch::step: rows of wind (members)", N, wind.rows());
    check_size("SimulatorBatch::step: columns of wind (north, east, down)", 3, wind.cols());
  }
  if (!active.empty())
    check_size("SimulatorBatch::step: length of active (members)", N, static_cast<long>(active.size()));
  if (!std::isfinite(dt) || !(dt > 0.0)) {
    std::ostringstream os;
    os << "SimulatorBatch::step: dt = " << dt << " must be positive and finite";
    throw std::invalid_argument(os.str());
  }
  // Check everything first, so that bad input leaves every member where it was.
  for (int i = 0; i < N; ++i) {
    if (!active.empty() && !active[i]) continue;
    for (int j = 0; j < kInputs; ++j)
      if (!std::isfinite(inputs(i, j))) {
        std::ostringstream os;
        os << "SimulatorBatch::step: member " << i << ": input " << models_[i]->input_names()[j] << " = "
           << inputs(i, j) << " is not finite";
        throw std::invalid_argument(os.str());
      }
    if (with_wind)
      for (int j = 0; j < 3; ++j)
        if (!std::isfinite(wind(i, j))) {
          std::ostringstream os;
          os << "SimulatorBatch::step: member " << i << ": wind component " << j << " = " << wind(i, j)
             << " is not finite";
          throw std::invalid_argument(os.str());
        }
  }
  if (exponential_) prepare_exponential(inputs, dt, wind, active);
  auto member = [&](std::size_t k) {
    const int i = static_cast<int>(k);
    if (!failed_[i] && (active.empty() || active[i])) advance(i, inputs, dt, wind);
  };
  if (pool_ && N > 1) {
    // A few hand-outs per worker: the members' costs are alike and a hand-out per member
    // would cost about as much as the member.
    const std::size_t grain = std::max<std::size_t>(1, static_cast<std::size_t>(N) / (2 * pool_->size()));
    pool_->parallel_for(static_cast<std::size_t>(N), member, {}, 0.1, grain);
  } else {
    for (int i = 0; i < N; ++i) member(static_cast<std::size_t>(i));
  }
}

// Member i by one sample; it writes its own row, flag and message only.
void SimulatorBatch::advance(int i, const Eigen::Ref<const RowMatrix>& inputs, double dt,
                             const Eigen::Ref<const RowMatrix>& wind) {
  if (exponential_) {  // the input and wind were set by prepare_exponential
    ExpMember& m = exp_[i];
    try {
      exp_step(i, dt);
    } catch (const std::runtime_error& e) {
      failed_[i] = 1;
      messages_[i] = e.what();
    }
    states_.row(i) = m.x.transpose();
    return;
  }
  const Eigen::Vector4d u = inputs.row(i).transpose();
  const bool with_wind = wind.size() > 0;
  if (substeps_ > 0) {
    RkMember& m = rk_[i];
    if (with_wind) m.wind = wind.row(i).transpose();
    try {
      rk4_step(i, u, dt);
    } catch (const std::runtime_error& e) {
      failed_[i] = 1;
      messages_[i] = e.what();
    }
    states_.row(i) = m.x.transpose();
    return;
  }
  Simulator& sim = *members_[i];
  if (with_wind) sim.set_wind(wind.row(i).transpose());
  try {
    states_.row(i) = sim.step(u, dt).transpose();
  } catch (const SolverError& e) {
    failed_[i] = 1;
    messages_[i] = e.what();
    states_.row(i) = sim.state().transpose();
  }
}

void SimulatorBatch::set_threads(int threads) {
  if (threads < 0) {
    std::ostringstream os;
    os << "SimulatorBatch::set_threads: threads = " << threads << " must be >= 0 (0: one per hardware thread, "
       << "1: in the calling thread)";
    throw std::invalid_argument(os.str());
  }
  const int n = threads == 0 ? ThreadPool::default_threads() : threads;
  if (n == this->threads()) return;
  pool_ = n > 1 ? std::make_unique<ThreadPool>(n) : nullptr;
}

void SimulatorBatch::reset(int i, const Eigen::Ref<const Eigen::VectorXd>& x, double t) {
  check_member("reset", i);
  models_[i]->check_state(x);
  if (exponential_) {
    init_exponential(i, x, t);
  } else if (substeps_ > 0) {
    RkMember& m = rk_[i];
    m.x = x;
    m.t = t;
    m.wind.setZero();
  } else {
    Simulator& sim = *members_[i];
    sim.reset(t, x);
    sim.set_wind(Eigen::Vector3d::Zero());
  }
  states_.row(i) = x.transpose();
  failed_[i] = 0;
  messages_[i].clear();
}

void SimulatorBatch::reset(int i, std::shared_ptr<const Helicopter> model, const Eigen::Ref<const Eigen::VectorXd>& x,
                           double t) {
  check_member("reset", i);
  if (!model) throw std::invalid_argument("SimulatorBatch::reset: the model is null");
  if (model->n_states() != n_) {
    std::ostringstream os;
    os << "SimulatorBatch::reset: the model has " << model->n_states() << " states, the batch " << n_;
    throw std::invalid_argument(os.str());
  }
  model->check_state(x);
  if (substeps_ > 0 || exponential_) {
    models_[i] = std::move(model);
    reset(i, x, t);
    return;
  }
  members_[i] = std::make_unique<Simulator>(model, x, t, options_, policy_);
  models_[i] = std::move(model);
  states_.row(i) = x.transpose();
  failed_[i] = 0;
  messages_[i].clear();
}

const std::string& SimulatorBatch::message(int i) const {
  check_member("message", i);
  return messages_[i];
}

double SimulatorBatch::time(int i) const {
  check_member("time", i);
  return exponential_ ? exp_[i].t : substeps_ > 0 ? rk_[i].t : members_[i]->time();
}

IntegratorStats SimulatorBatch::stats(int i) const {
  check_member("stats", i);
  IntegratorStats s;
  if (exponential_) {
    s.steps = exp_[i].steps;
    s.rhs_evals = 4 * exp_[i].steps;
    s.jac_evals = exp_[i].jac_evals;
    s.last_order = 4;
    return s;
  }
  if (substeps_ == 0) return members_[i]->stats();
  s.steps = rk_[i].steps;
  s.rhs_evals = 4 * rk_[i].steps;
  s.last_order = 4;
  return s;
}

const std::shared_ptr<const Helicopter>& SimulatorBatch::model(int i) const {
  check_member("model", i);
  return models_[i];
}

const Simulator& SimulatorBatch::member(int i) const {
  check_member("member", i);
  if (substeps_ > 0 || exponential_)
    throw std::logic_error(std::string("SimulatorBatch::member: an ") + (exponential_ ? "ETDRK4" : "RK4") +
                           " batch has no Simulators");
  return *members_[i];
}

const Etdrk4Linear* SimulatorBatch::linear_part(int i) const {
  check_member("linear_part", i);
  if (!exponential_) throw std::logic_error("SimulatorBatch::linear_part: not an ETDRK4 batch");
  return exp_[i].lin.get();
}

}  // namespace simmodheli
