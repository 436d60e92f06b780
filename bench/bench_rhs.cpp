// Benchmark of the helicopter's right-hand side f(x, u) and its exact Jacobian.
//
//   bench_rhs [path/to/preset.toml]
//
// The xtreme preset values, read from python/simmodheli/presets/xtreme.toml by a minimal
// reader of its `key = { value = ... }` lines (the C++ library has no TOML reader). If the
// file cannot be read, the HelicopterParameters struct defaults are used instead, and it
// says so.
//
// The models: every model option off (for each option of ModelOptions::fields() the
// bool false or the enumerator with the fewest states: quasi-steady flapping, no bar,
// constant rotor speed, quasi-steady inflow), then each other value of each option alone
// on from there, then the default options (the paper's model), read from the options'
// table, so a new option gets its row. Each at a trimmed hover and a trimmed level flight
// at 10 m/s, 10 m up (a model without a trim there, such as the free rotor speed: the
// trims' states and inputs of the other models, by name, and it says so).
//
// Per evaluation: the median ns (over several repetitions of a timed loop), the ratio to
// the all-off model's target (0.5 us), to the all-off model measured, to the rigid body
// alone (RigidBody::derivatives<double>, timed in the same run as the baseline), and the
// heap allocations, counted by a global replacement of operator new/delete and of the
// malloc family (Eigen allocates through malloc, not new). Target: the all-off model
// <= 0.5 us and each option alone on at most 20 % over that (<= 0.6 us), no allocation.
// Then, for the default model, the checked entry point derivatives(Ref, Ref, Ref) of the
// Python binding and Helicopter::jacobian. Last, the all-off and the default model with a
// rotor in the vortex-ring region through a wind (hover in an updraft of 2 m/s: the main
// rotor; 2 m/s in a side wind of 2 m/s: the tail rotor), over the same call in still air.
#include <simmodheli/model/helicopter.hpp>
#include <simmodheli/components/rigid_body.hpp>
#include <simmodheli/analysis/trim.hpp>

#include <algorithm>
#include <climits>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <malloc.h>
#include <map>
#include <new>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

// Allocation counting: the shared counter of the no-allocation test.
#include "support/allocation_counter.hpp"

namespace {

struct AllocCounts {
  double news = 0, mallocs = 0;
  double total() const { return news + mallocs; }
};

/// Allocations per call of f over `calls` calls (after one warm-up call).
template <class F>
AllocCounts allocations_per_call(F&& f, int calls = 100) {
  f();
  const auto [news, mallocs] = alloc_counter::count([&] {
    for (int i = 0; i < calls; ++i) f();
  });
  return {double(news) / calls, double(mallocs) / calls};
}

// ---------------------------------------------------------------------------------------
// Timing.
template <class T>
inline void do_not_optimize(T& v) {
  asm volatile("" : "+m"(v) : : "memory");
}
volatile double g_sink = 0.0;

/// Median over `reps` repetitions of the ns per call of f, each repetition a loop
/// calibrated to about 20 ms.
template <class F>
double median_ns(F&& f, int reps = 15) {
  using clock = std::chrono::steady_clock;
  long inner = 16;
  for (;;) {  // calibrate
    const auto t0 = clock::now();
    for (long i = 0; i < inner; ++i) f();
    const double s = std::chrono::duration<double>(clock::now() - t0).count();
    if (s > 0.02 || inner > (1L << 28)) break;
    inner *= 2;
  }
  std::vector<double> ns;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = clock::now();
    for (long i = 0; i < inner; ++i) f();
    ns.push_back(std::chrono::duration<double, std::nano>(clock::now() - t0).count() / double(inner));
  }
  std::sort(ns.begin(), ns.end());
  return ns[ns.size() / 2];
}

// ---------------------------------------------------------------------------------------
// The xtreme preset: a minimal reader of the `key = { value = number, ... }` lines, setting
// each value by key (HelicopterParameters::set).
using simmodheli::HelicopterParameters;

/// Reads the preset; returns false (and says why in `why`) if it cannot be used.
bool read_preset(const std::string& path, HelicopterParameters& p, std::string& why) {
  std::ifstream in(path);
  if (!in) {
    why = "cannot open " + path;
    return false;
  }
  std::map<std::string, double> values;
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const auto val = line.find("value", eq);
    if (val == std::string::npos) continue;
    std::string key = line.substr(0, eq);
    key.erase(key.find_last_not_of(" \t") + 1);
    key.erase(0, key.find_first_not_of(" \t"));
    const auto eq2 = line.find('=', val);
    if (eq2 == std::string::npos) continue;
    std::istringstream num(line.substr(eq2 + 1));
    double v;
    if (!(num >> v)) {
      why = "cannot read the value of " + key + " in " + path;
      return false;
    }
    values[key] = v;
  }
  HelicopterParameters q;
  for (const std::string& key : HelicopterParameters::keys()) {
    const auto it = values.find(key);
    if (it == values.end()) {
      why = "no key " + key + " in " + path;
      return false;
    }
    q.set(key, it->second);
  }
  if (values.size() != HelicopterParameters::keys().size()) {
    why = path + " has keys that are not in HelicopterParameters::keys()";
    return false;
  }
  p = q;
  return true;
}

// ---------------------------------------------------------------------------------------
// The models: from the options' table.
using simmodheli::ModelOptions;

/// Every option off: each bool false, each enumeration the enumerator with the fewest states.
ModelOptions all_off() {
  using namespace simmodheli;
  ModelOptions o;
  ModelOptions::fields([&](const char*, auto member, const char*) {
    using T = std::remove_reference_t<decltype(o.*member)>;
    if constexpr (std::is_same_v<T, bool>) {
      o.*member = false;
    } else {
      int fewest = INT_MAX;
      for (const auto& item : EnumTable<T>::kItems) {
        ModelOptions q = o;
        q.*member = item.value;
        if (StateLayout(q).size < fewest) {
          fewest = StateLayout(q).size;
          o.*member = item.value;
        }
      }
    }
  });
  return o;
}

struct Model {
  std::string name;
  ModelOptions options;
};

/// The all-off model, each other value of each option alone on from it, the default options.
std::vector<Model> models() {
  using namespace simmodheli;
  const ModelOptions off = all_off();
  std::vector<Model> out{{"every option off", off}};
  ModelOptions::fields([&](const char* name, auto member, const char*) {
    using T = std::remove_cv_t<std::remove_reference_t<decltype(off.*member)>>;
    if constexpr (std::is_same_v<T, bool>) {
      ModelOptions q = off;
      q.*member = true;
      out.push_back({std::string(name) + " = true", q});
    } else {
      for (const auto& item : EnumTable<T>::kItems)
        if (item.value != off.*member) {
          ModelOptions q = off;
          q.*member = item.value;
          out.push_back({std::string(name) + " = " + item.name, q});
        }
    }
  });
  out.push_back({"default options (paper model)", ModelOptions{}});
  return out;
}

#ifndef SIMMODHELI_PRESETS_DIR
#define SIMMODHELI_PRESETS_DIR "python/simmodheli/presets"
#endif

}  // namespace

int main(int argc, char** argv) {
  using namespace simmodheli;
  const std::string preset = argc > 1 ? argv[1] : std::string(SIMMODHELI_PRESETS_DIR) + "/xtreme.toml";
  HelicopterParameters params;
  std::string why;
  if (read_preset(preset, params, why))
    std::printf("parameters: xtreme preset values read from %s\n", preset.c_str());
  else
    std::printf("parameters: HelicopterParameters struct defaults (%s)\n", why.c_str());

  const std::vector<Model> ms = models();
  std::vector<Helicopter> helis;
  for (const Model& m : ms) helis.emplace_back(params, m.options);

  struct Case {
    const char* name;
    double speed;
  };
  const Case cases[] = {{"hover", 0.0}, {"level flight 10 m/s", 10.0}};
  constexpr double kTargetNs = 500.0, kOptionFactor = 1.2;
  bool ok = true;
  for (const Case& c : cases) {
    TrimCondition cond;
    cond.speed = c.speed;
    cond.altitude = 10.0;
    // Each model's trim; the values of every trimmed state and input by name, for the
    // models without a trim.
    std::vector<TrimResult> trims;
    std::map<std::string, double> by_name;
    for (std::size_t k = 0; k < ms.size(); ++k) {
      trims.push_back(trim(helis[k], cond));
      if (!trims.back().success) continue;
      for (int i = 0; i < helis[k].n_states(); ++i) by_name.emplace(helis[k].state_names()[i], trims.back().x[i]);
      for (int i = 0; i < helis[k].n_inputs(); ++i) by_name.emplace(helis[k].input_names()[i], trims.back().u[i]);
    }
    // Baseline: the rigid body alone under some force and moment (its cost does not depend on them).
    const Eigen::Vector3d f(1.0, -2.0, -80.0), m(0.5, 1.0, -0.3);
    Eigen::Matrix<double, rb::kSize, 1> rbdot;
    Eigen::VectorXd x0 = trims[0].x;
    auto rigid = [&] {
      do_not_optimize(x0.data()[0]);
      helis[0].body().derivatives<double>(x0.head<rb::kSize>(), f, m, rbdot);
      do_not_optimize(rbdot.data()[0]);
    };
    const double ns_rb = median_ns(rigid);
    const AllocCounts a_rb = allocations_per_call(rigid);
    std::printf("\n[%s]\n", c.name);
    std::printf("  %-40s %6s %9s %9s %9s %9s %7s\n", "", "states", "ns/call", "/0.5 us", "/all off", "/rigid",
                "allocs");
    std::printf("  %-40s %6d %9.1f %9s %9s %9.2f %7.2f\n", "RigidBody::derivatives<double>", 12, ns_rb, "", "", 1.0,
                a_rb.total());
    double ns_off = 0.0;
    for (std::size_t k = 0; k < ms.size(); ++k) {
      const Helicopter& heli = helis[k];
      Eigen::VectorXd x = trims[k].x, u = trims[k].u;
      std::string note;
      if (!trims[k].success) {  // the other trims' values by name
        x = Eigen::VectorXd::Zero(heli.n_states());
        u = Eigen::VectorXd::Zero(heli.n_inputs());
        for (int i = 0; i < heli.n_states(); ++i)
          x[i] = by_name.count(heli.state_names()[i]) ? by_name[heli.state_names()[i]] : 0.0;
        for (int i = 0; i < heli.n_inputs(); ++i)
          u[i] = by_name.count(heli.input_names()[i]) ? by_name[heli.input_names()[i]] : 0.0;
        note = "  (no trim: the other trims' values)";
      }
      Eigen::VectorXd xdot = Eigen::VectorXd::Zero(heli.n_states());
      heli.derivatives<double>(x, u, xdot);
      if (!xdot.allFinite()) {
        std::printf("%s, %s: non-finite derivatives\n", c.name, ms[k].name.c_str());
        return 1;
      }
      auto rhs = [&] {
        do_not_optimize(x.data()[0]);
        heli.derivatives<double>(x, u, xdot);
        do_not_optimize(xdot.data()[0]);
      };
      const double ns = median_ns(rhs);
      const AllocCounts a = allocations_per_call(rhs);
      g_sink = g_sink + xdot[0];
      if (k == 0) ns_off = ns;
      const double limit = k == 0 ? kTargetNs : kOptionFactor * kTargetNs;
      const bool met = ns <= limit && a.total() == 0;
      if (k + 1 < ms.size()) ok = ok && met;
      char tgt[32];
      std::snprintf(tgt, sizeof tgt, "%.3f", ns / kTargetNs);
      std::printf("  %-40s %6d %9.1f %9s %9.2f %9.2f %7.2f  %s%s\n", ms[k].name.c_str(), heli.n_states(), ns, tgt,
                  ns / ns_off, ns / ns_rb, a.total(), k + 1 < ms.size() ? (met ? "met" : "NOT met") : "", note.c_str());
    }
    // The default model: the checked entry point (the Python binding's) and the Jacobian.
    const Helicopter& heli = helis.back();
    const Eigen::VectorXd x = trims.back().x, u = trims.back().u;
    Eigen::VectorXd xdot(heli.n_states());
    Eigen::MatrixXd A(heli.n_states(), heli.n_states()), B(heli.n_states(), heli.n_inputs());
    auto rhs_checked = [&] {
      heli.derivatives(x, u, xdot);
      do_not_optimize(xdot.data()[0]);
    };
    auto jac = [&] {
      heli.jacobian(x, u, A, B);
      do_not_optimize(A.data()[0]);
    };
    const double ns_chk = median_ns(rhs_checked), ns_jac = median_ns(jac);
    const AllocCounts a_chk = allocations_per_call(rhs_checked), a_jac = allocations_per_call(jac);
    g_sink = g_sink + A(0, 0);
    std::printf("  %-40s %6d %9.1f %9s %9.2f %9.2f %7.2f\n", "default: derivatives (checked)", heli.n_states(), ns_chk,
                "", ns_chk / ns_off, ns_chk / ns_rb, a_chk.total());
    std::printf("  %-40s %6d %9.1f %9s %9.2f %9.2f %7.2f\n", "default: jacobian (A and B)", heli.n_states(), ns_jac, "",
                ns_jac / ns_off, ns_jac / ns_rb, a_jac.total());
  }
  // The vortex-ring region (Johnson's model, components/vortex_ring.hpp, where the inflow is the
  // nested iteration): a rotor in it through a uniform wind in earth axes at a trim in still
  // air: the main rotor in hover with an updraft of 2 m/s, the tail rotor at 2 m/s with a side
  // wind of 2 m/s (from the left). Per call, and over the same model at the same state in
  // still air.
  {
    struct WindCase {
      const char* name;
      double speed;
      Eigen::Vector3d wind;
    };
    const WindCase wind_cases[] = {{"hover, updraft 2 m/s (main rotor)", 0.0, Eigen::Vector3d(0.0, 0.0, -2.0)},
                                   {"2 m/s, side wind 2 m/s (tail rotor)", 2.0, Eigen::Vector3d(0.0, 2.0, 0.0)}};
    std::printf("\n[vortex-ring region: a rotor in it through a wind]\n");
    std::printf("  %-68s %6s %9s %9s %7s\n", "", "states", "ns/call", "/still", "allocs");
    for (std::size_t k : {std::size_t(0), ms.size() - 1}) {
      const Helicopter& heli = helis[k];
      for (const WindCase& w : wind_cases) {
        TrimCondition cond;
        cond.speed = w.speed;
        cond.altitude = 10.0;
        const TrimResult t = trim(heli, cond);
        if (!t.success) {
          std::printf("  %s, %s: no trim (%s)\n", ms[k].name.c_str(), w.name, t.message.c_str());
          continue;
        }
        const Eigen::VectorXd x = t.x, u = t.u;
        Eigen::VectorXd xdot = Eigen::VectorXd::Zero(heli.n_states());
        const Eigen::Vector3d* calm = nullptr;
        auto rhs_at = [&](const Eigen::Vector3d* wind) {
          return [&heli, &x, &u, &xdot, wind] {
            heli.derivatives<double>(x, u, xdot, nullptr, wind);
            do_not_optimize(xdot.data()[0]);
          };
        };
        const auto in_wind = rhs_at(&w.wind), still = rhs_at(calm);
        in_wind();
        if (!xdot.allFinite()) {
          std::printf("%s, %s: non-finite derivatives\n", ms[k].name.c_str(), w.name);
          return 1;
        }
        const double ns = median_ns(in_wind), ns_still = median_ns(still);
        const AllocCounts a = allocations_per_call(in_wind);
        g_sink = g_sink + xdot[0];
        const std::string row = ms[k].name + ", " + w.name;
        std::printf("  %-68s %6d %9.1f %9.2f %7.2f\n", row.c_str(), heli.n_states(), ns, ns / ns_still, a.total());
      }
    }
  }
  std::printf("\ntarget (every option off <= %.1f us, each option alone on <= %.1f x that, no allocation): %s\n",
              kTargetNs / 1000.0, kOptionFactor, ok ? "met" : "NOT met");
  return 0;
}
