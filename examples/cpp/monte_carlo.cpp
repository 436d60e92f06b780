// A Monte Carlo batch from C++ with simmodheli::run_batch: closed-loop climbs of airframes
// whose mass and roll inertia are drawn (5 % and 10 %, 1 sigma), each from its own trim,
// with sensor noise, on a thread pool; then the same batch serially, to show that the
// results are bit-identical whatever the number of threads.
//
//   simmodheli_monte_carlo [controller.txt|- [cases]]
//
// controller.txt: a controller designed in Python and written by LQController.save (or
// ScheduledController.save); without it (or with -), a simple altitude hold through the
// collective.
#include <simmodheli/batch/run_batch.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

using namespace simmodheli;

namespace {

std::shared_ptr<const DController> altitude_hold(int n_states) {
  std::vector<int> fb;
  for (int i = 0; i < n_states; ++i)
    if (i != rb::X && i != rb::Y) fb.push_back(i);
  // The collective on the altitude and the vertical speed (u = u_prev - Kx dx - T Ki e): a
  // climb (z falling, e_z < 0) raises it. The other actuators hold their trim.
  LqGains g;
  g.speed = 2.0;
  g.Kx = Eigen::MatrixXd::Zero(4, static_cast<Eigen::Index>(fb.size()));
  g.Kx(0, rb::Z - 2) = -0.1;  // fb skips x and y (indices 9, 10): z is column 9
  g.Kx(0, rb::W) = -0.05;
  g.Ki(0, 0) = 0.2;
  return std::make_shared<const DController>(fb, std::vector<int>{rb::Z, rb::PSI, rb::U, rb::V},
                                             std::vector<LqGains>{g}, 0.02, Eigen::Vector4d::Constant(-0.4),
                                             Eigen::Vector4d::Constant(0.4));
}

}  // namespace

int main(int argc, char** argv) {
  const int n_cases = argc > 2 ? std::atoi(argv[2]) : 16;
  const int samples = 150;  // 3 s at 50 Hz
  const HelicopterParameters nominal;
  const bool from_file = argc > 1 && std::string(argv[1]) != "-";
  const auto controller = from_file ? std::make_shared<const DController>(load_dcontroller(argv[1]))
                                    : altitude_hold(Helicopter(nominal).n_states());
  std::mt19937_64 rng(2003);  // the example's own draws; any generator will do
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<ClosedLoopCase> cases(static_cast<std::size_t>(n_cases));
  for (auto& c : cases) {
    c.model.parameters = nominal;
    c.model.parameters.mass *= 1.0 + 0.05 * normal(rng);
    c.model.parameters.Ixx *= 1.0 + 0.10 * normal(rng);
    c.controller = controller;
    c.trim = TrimCondition{2.0, 0.0, 0.0, 0.0, 10.0};  // each case from its own trim at 2 m/s, 10 m up
    c.relative_references = true;                      // climb 1 m from wherever it starts
    c.inputs.references = Eigen::MatrixXd::Zero(4, samples);
    c.inputs.noise = Eigen::MatrixXd::Zero(Helicopter(nominal).n_states(), samples);
    for (int k = 0; k < samples; ++k) {
      c.inputs.references(0, k) = -std::min(1.0, k / 50.0);
      c.inputs.references(2, k) = 2.0;
      c.inputs.noise(rb::Z, k) = 0.01 * normal(rng);
    }
    c.options.rtol = 1e-4;
    c.options.atol = 1e-6;
  }
  using clock = std::chrono::steady_clock;
  BatchOptions parallel;  // threads = 0: one per hardware thread
  auto t0 = clock::now();
  const auto out = run_batch(cases, parallel);
  const double t_parallel = std::chrono::duration<double>(clock::now() - t0).count();
  BatchOptions serial;
  serial.threads = 1;
  t0 = clock::now();
  const auto ref = run_batch(cases, serial);
  const double t_serial = std::chrono::duration<double>(clock::now() - t0).count();

  int ok = 0, identical = 0;
  double lo = INFINITY, hi = -INFINITY;  // the climb at the end, over the cases
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (out[i].success) {
      ++ok;
      const auto& x = out[i].solution.x;
      const double climb = out[i].x0[rb::Z] - x(rb::Z, x.cols() - 1);
      lo = std::min(lo, climb);
      hi = std::max(hi, climb);
    } else {
      std::printf("case %zu failed: %s\n", i, out[i].message.c_str());
    }
    identical += out[i].success == ref[i].success && out[i].solution.x == ref[i].solution.x &&
                 out[i].solution.u == ref[i].solution.u;
  }
  std::printf(
      "%d cases on %d threads: %d completed, climbed %.2f..%.2f m (commanded 1 m); "
      "%.2f s parallel, %.2f s serial (%.2fx); identical to the serial run: %d of %d\n",
      n_cases, ThreadPool::default_threads(), ok, lo, hi, t_parallel, t_serial, t_serial / t_parallel, identical,
      n_cases);
  return ok == n_cases && identical == n_cases ? 0 : 1;
}
