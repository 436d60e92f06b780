#include "simmodheli/control/controller.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "simmodheli/detail/read_capped.hpp"
#include "simmodheli/errors.hpp"

namespace simmodheli {

namespace {
[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument("DController: " + what); }
}  // namespace

DController::DController(std::vector<int> feedback_states, std::vector<int> tracked_states,
                         std::vector<LqGains> schedule, double sample_time, const Eigen::Vector4d& u_min,
                         const Eigen::Vector4d& u_max, ScheduleVariable schedule_on, bool reference_feedforward)
    : fb_(std::move(feedback_states)),
      tracked_(std::move(tracked_states)),
      schedule_(std::move(schedule)),
      T_(sample_time),
      u_min_(u_min),
      u_max_(u_max),
      schedule_on_(schedule_on),
      feedforward_(reference_feedforward) {
  if (fb_.empty()) bad("feedback_states is empty");
  check_size("DController: tracked_states", 4, static_cast<Eigen::Index>(tracked_.size()));
  for (std::size_t i = 0; i < fb_.size(); ++i)
    if (fb_[i] < 0) bad("feedback_states[" + std::to_string(i) + "] = " + std::to_string(fb_[i]) + " is negative");
  for (std::size_t i = 0; i < tracked_.size(); ++i)
    if (tracked_[i] < 0)
      bad("tracked_states[" + std::to_string(i) + "] = " + std::to_string(tracked_[i]) + " is negative");
  max_index_ = std::max(*std::max_element(fb_.begin(), fb_.end()), *std::max_element(tracked_.begin(), tracked_.end()));
  if (!std::isfinite(T_) || !(T_ > 0.0)) {
    std::ostringstream os;
    os << "sample_time = " << T_ << " must be positive and finite";
    bad(os.str());
  }
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(u_min_[i]) || !std::isfinite(u_max_[i]) || !(u_min_[i] < u_max_[i])) {
      std::ostringstream os;
      os << "actuator " << i << ": u_min = " << u_min_[i] << ", u_max = " << u_max_[i]
         << " must be finite with u_min < u_max";
      bad(os.str());
    }
  if (schedule_.empty()) bad("the gain schedule is empty");
  const Eigen::Index n = static_cast<Eigen::Index>(fb_.size());
  for (std::size_t k = 0; k < schedule_.size(); ++k) {
    const LqGains& g = schedule_[k];
    const std::string where = "schedule[" + std::to_string(k) + "]";
    if (g.Kx.rows() != 4 || g.Kx.cols() != n) {
      std::ostringstream os;
      os << where << ".Kx: expected shape (4, " << n << "), got (" << g.Kx.rows() << ", " << g.Kx.cols() << ")";
      bad(os.str());
    }
    if (!g.Kx.allFinite() || !g.Ki.allFinite()) bad(where + ": the gains are not all finite");
    if (!std::isfinite(g.speed)) bad(where + ".speed is not finite");
    if (k > 0 && !(g.speed > schedule_[k - 1].speed)) {
      std::ostringstream os;
      os << where << ".speed = " << g.speed << " does not increase (previous " << schedule_[k - 1].speed << ")";
      bad(os.str());
    }
  }
  for (int j = 0; j < 4; ++j) {
    const auto it = std::find(fb_.begin(), fb_.end(), tracked_[j]);
    if (it != fb_.end())
      tracked_slot_[j] = static_cast<int>(it - fb_.begin());
    else if (feedforward_)
      bad("reference feedforward needs the tracked state " + std::to_string(tracked_[j]) +
          " among the feedback states");
  }
  Kx_.resize(4, n);
  dx_.resize(n);
  x_prev_.resize(n);
}

void DController::gains_at(double speed, Eigen::MatrixXd& Kx, Eigen::Matrix4d& Ki) const {
  const std::size_t m = schedule_.size();
  if (m == 1 || !(speed > schedule_.front().speed)) {  // also for a NaN speed
    Kx = schedule_.front().Kx;
    Ki = schedule_.front().Ki;
    return;
  }
  if (speed >= schedule_.back().speed) {
    Kx = schedule_.back().Kx;
    Ki = schedule_.back().Ki;
    return;
  }
  std::size_t j = 0;
  while (schedule_[j + 1].speed < speed) ++j;
  const LqGains &a = schedule_[j], &b = schedule_[j + 1];
  const double s = (speed - a.speed) / (b.speed - a.speed);
  Kx.noalias() = (1.0 - s) * a.Kx + s * b.Kx;
  Ki.noalias() = (1.0 - s) * a.Ki + s * b.Ki;
}

void DController::reset(const Eigen::Ref<const Eigen::VectorXd>& x0, const Eigen::Vector4d& u0) {
  if (x0.size() <= max_index_) {
    std::ostringstream os;
    os << "DController::reset: state size: expected at least " << max_index_ + 1 << ", got " << x0.size();
    throw std::invalid_argument(os.str());
  }
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(u0[i]) || u0[i] < u_min_[i] || u0[i] > u_max_[i]) {
      std::ostringstream os;
      os << "DController::reset: u0[" << i << "] = " << u0[i] << " is outside the actuator limits [" << u_min_[i]
         << ", " << u_max_[i] << "]";
      throw std::invalid_argument(os.str());
    }
  for (std::size_t i = 0; i < fb_.size(); ++i) x_prev_[static_cast<Eigen::Index>(i)] = x0[fb_[i]];
  if (!x_prev_.allFinite()) throw std::invalid_argument("DController::reset: the state is not finite");
  u_ = u0;
  e_.setZero();
  have_reference_ = false;
  sat_.setConstant(false);
  initialized_ = true;
}

void DController::reset(const Eigen::Ref<const Eigen::VectorXd>& x0, const Eigen::Vector4d& u0,
                        const Eigen::Vector4d& r0) {
  if (!r0.allFinite()) throw std::invalid_argument("DController::reset: r0 is not finite");
  reset(x0, u0);
  r_prev_ = r0;
  have_reference_ = true;
}

const Eigen::Vector4d& DController::update(const Eigen::Ref<const Eigen::VectorXd>& x,
                                           const Eigen::Vector4d& reference) {
  if (!initialized_) throw std::logic_error("DController::update called before reset(x0, u0)");
  if (x.size() <= max_index_) {
    std::ostringstream os;
    os << "DController::update: state size: expected at least " << max_index_ + 1 << ", got " << x.size();
    throw std::invalid_argument(os.str());
  }
  for (int i = 0; i < 4; ++i)
    if (!std::isfinite(reference[i])) {
      std::ostringstream os;
      os << "DController::update: reference[" << i << "] = " << reference[i] << " is not finite";
      throw std::invalid_argument(os.str());
    }
  for (std::size_t i = 0; i < fb_.size(); ++i) {
    const double xi = x[fb_[i]];
    if (!std::isfinite(xi)) {
      std::ostringstream os;
      os << "DController::update: state " << fb_[i] << " = " << xi << " is not finite";
      throw std::invalid_argument(os.str());
    }
    dx_[static_cast<Eigen::Index>(i)] = xi - x_prev_[static_cast<Eigen::Index>(i)];
    x_prev_[static_cast<Eigen::Index>(i)] = xi;
  }
  for (int i = 0; i < 4; ++i) e_[i] = reference[i] - x[tracked_[i]];
  e_[1] = std::remainder(e_[1], 2.0 * M_PI);  // heading error in (-pi, pi]
  if (feedforward_) {
    // The derivator sees x - r for the tracked states (no reference change before the first sample).
    if (!have_reference_) r_prev_ = reference;
    for (int j = 0; j < 4; ++j) {
      const double dr = reference[j] - r_prev_[j];
      dx_[tracked_slot_[j]] -= j == 1 ? std::remainder(dr, 2.0 * M_PI) : dr;  // a wrapped heading is no jump
    }
    r_prev_ = reference;
    have_reference_ = true;
  }
  const double speed =
      schedule_on_ == ScheduleVariable::Reference ? reference[2] : std::hypot(x[tracked_[2]], x[tracked_[3]]);
  // One design: its gains as they are; a schedule: interpolated into the scratch.
  const Eigen::MatrixXd* Kx = &schedule_.front().Kx;
  const Eigen::Matrix4d* Ki = &schedule_.front().Ki;
  if (schedule_.size() > 1) {
    gains_at(speed, Kx_, Ki_);
    Kx = &Kx_;
    Ki = &Ki_;
  }
  // Fig. 13: derivator on x, gains, integrator at the plant input, saturation inside it.
  Eigen::Vector4d du;
  du.noalias() = -(*Kx * dx_);
  du.noalias() -= T_ * (*Ki * e_);
  for (int i = 0; i < 4; ++i) {
    const double v = u_[i] + du[i];
    u_[i] = std::clamp(v, u_min_[i], u_max_[i]);
    sat_[i] = v != u_[i];
  }
  return u_;
}

namespace {
// Largest controller file read (100 designs of 20 feedback states: about 200 kB).
constexpr std::size_t kMaxControllerBytes = 16u << 20;

class LineReader {
 public:
  explicit LineReader(const std::string& path)
      : path_(path), in_(detail::read_capped(path, kMaxControllerBytes, "load_dcontroller", "a controller file")) {}
  /// The next non-empty, non-comment line, which must start with `key`; its values.
  std::istringstream expect(const std::string& key) {
    std::string line;
    while (std::getline(in_, line)) {
      ++number_;
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.erase(hash);
      std::istringstream ss(line);
      std::string first;
      if (!(ss >> first)) continue;
      if (first != key) fail("expected '" + key + "', got '" + first + "'");
      return ss;
    }
    fail("expected '" + key + "', got the end of the file");
  }
  template <class T>
  std::vector<T> values(const std::string& key, std::size_t n) {
    std::istringstream ss = expect(key);
    std::vector<T> out;
    T v;
    while (ss >> v) out.push_back(v);
    if (!ss.eof() || (n > 0 && out.size() != n) || (n == 0 && out.empty())) {
      std::ostringstream os;
      os << "'" << key << "': expected " << (n > 0 ? std::to_string(n) : std::string("some")) << " numbers, got "
         << out.size() << (ss.eof() ? "" : " and text that is not a number");
      fail(os.str());
    }
    return out;
  }
  std::string word(const std::string& key) {
    std::istringstream ss = expect(key);
    std::string w;
    if (!(ss >> w)) fail("'" + key + "': expected a word");
    return w;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw std::invalid_argument("load_dcontroller: " + path_ + ", line " + std::to_string(number_) + ": " + what);
  }

 private:
  std::string path_;
  std::istringstream in_;
  int number_ = 0;
};
}  // namespace

DController load_dcontroller(const std::string& path) {
  LineReader r(path);
  const auto version = r.values<int>("simmodheli-dcontroller", 1);
  if (version[0] != 1) r.fail("format version " + std::to_string(version[0]) + " is not supported (expected 1)");
  const double T = r.values<double>("sample_time", 1)[0];
  const auto lo = r.values<double>("u_min", 4), hi = r.values<double>("u_max", 4);
  const auto fb = r.values<int>("feedback_states", 0);
  const auto tracked = r.values<int>("tracked_states", 4);
  const bool ff = r.values<int>("reference_feedforward", 1)[0] != 0;
  const std::string on = r.word("schedule_on");
  if (on != "reference" && on != "measured")
    r.fail("schedule_on: expected 'reference' or 'measured', got '" + on + "'");
  const int m = r.values<int>("designs", 1)[0];
  if (m < 1) r.fail("designs: expected at least 1, got " + std::to_string(m));
  std::vector<LqGains> schedule(static_cast<std::size_t>(m));
  for (auto& g : schedule) {
    g.speed = r.values<double>("speed", 1)[0];
    g.Kx.resize(4, static_cast<Eigen::Index>(fb.size()));
    for (int i = 0; i < 4; ++i) {
      const auto row = r.values<double>("Kx", fb.size());
      for (std::size_t j = 0; j < fb.size(); ++j) g.Kx(i, static_cast<Eigen::Index>(j)) = row[j];
    }
    for (int i = 0; i < 4; ++i) {
      const auto row = r.values<double>("Ki", 4);
      for (int j = 0; j < 4; ++j) g.Ki(i, j) = row[static_cast<std::size_t>(j)];
    }
  }
  return DController(fb, tracked, std::move(schedule), T, Eigen::Vector4d(lo[0], lo[1], lo[2], lo[3]),
                     Eigen::Vector4d(hi[0], hi[1], hi[2], hi[3]),
                     on == "reference" ? ScheduleVariable::Reference : ScheduleVariable::Measured, ff);
}

}  // namespace simmodheli
