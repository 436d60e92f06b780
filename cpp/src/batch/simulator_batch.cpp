#include "simmodheli/batch/simulator_batch.hpp"

#include <algorithm>
#include <cmath>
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
  options_.validate(n_);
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
  if (substeps_ > 0) {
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
  if (substeps_ > 0) {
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
  return substeps_ > 0 ? rk_[i].t : members_[i]->time();
}

IntegratorStats SimulatorBatch::stats(int i) const {
  check_member("stats", i);
  if (substeps_ == 0) return members_[i]->stats();
  IntegratorStats s;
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
  if (substeps_ > 0) throw std::logic_error("SimulatorBatch::member: an RK4 batch has no Simulators");
  return *members_[i];
}

}  // namespace simmodheli
