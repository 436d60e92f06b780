// Bindings of the Dryden turbulence (components/dryden.hpp).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <simmodheli/components/dryden.hpp>

#include <stdexcept>
#include <string>

#include "bindings.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace simmodheli::bindings {

void bind_wind(py::module_& m) {
  py::class_<DrydenParameters>(m, "DrydenParameters", "Intensities and scales of Dryden turbulence.")
      .def(py::init([](double airspeed, const Eigen::Vector3d& sigma, const Eigen::Vector3d& length,
                       const Eigen::Vector3d& mean_ned, double track) {
             DrydenParameters p;
             p.airspeed = airspeed;
             p.sigma = sigma;
             p.length = length;
             p.mean_ned = mean_ned;
             p.track = track;
             p.validate();
             return p;
           }),
           "airspeed"_a, "sigma"_a, "length"_a, "mean_ned"_a = Eigen::Vector3d::Zero().eval(), "track"_a = 0.0,
           "airspeed [m/s] > 0; sigma: standard deviations (u, v, w) [m/s]; length: scale lengths (u, v, w) [m]; "
           "mean_ned: steady wind [m/s]; track: direction of the mean flight from north [rad].")
      .def_static("low_altitude", &DrydenParameters::low_altitude, "airspeed"_a, "altitude"_a = 10.0,
                  "wind_20ft"_a = 5.0, "track"_a = 0.0, "mean_ned"_a = Eigen::Vector3d::Zero().eval(),
                  "MIL-HDBK-1797's low-altitude scales and intensities at altitude [m] for the wind at 20 ft [m/s].")
      .def_readonly("airspeed", &DrydenParameters::airspeed)
      .def_readonly("sigma", &DrydenParameters::sigma)
      .def_readonly("length", &DrydenParameters::length)
      .def_readonly("mean_ned", &DrydenParameters::mean_ned)
      .def_readonly("track", &DrydenParameters::track);

  py::class_<DrydenTurbulence>(
      m, "DrydenTurbulence", "Dryden turbulence sampled at a fixed rate (exact discretisation of the forming filters).")
      .def(py::init<const DrydenParameters&, double>(), "params"_a, "sample_time"_a,
           "params: DrydenParameters; sample_time [s] > 0.")
      .def_readonly_static("n_normals", &DrydenTurbulence::kStates, "Standard normals drawn per sample (5).")
      .def("sample", py::overload_cast<Eigen::Index, std::uint64_t>(&DrydenTurbulence::sample, py::const_), "n"_a,
           "seed"_a, "The wind (NED) [m/s] at t_k = k T, k < n, shape (3, n), from the C++ stream of the seed.")
      .def("filter", &DrydenTurbulence::filter, "initial"_a, "innovations"_a,
           "The wind (3, n) from standard normals: initial (5) for the stationary start, innovations (5, n - 1).")
      .def(
          "axis",
          [](const DrydenTurbulence& d, int i) {
            if (i < 0 || i > 2)
              throw std::invalid_argument("axis: i = " + std::to_string(i) + " must be 0 (u), 1 (v) or 2 (w)");
            const auto& a = d.axis(i);
            const int m = a.order;
            return py::dict("order"_a = m, "F"_a = Eigen::MatrixXd(a.F.topLeftCorner(m, m)),
                            "L"_a = Eigen::MatrixXd(a.L.topLeftCorner(m, m)),
                            "P0"_a = Eigen::MatrixXd(a.P0.topLeftCorner(m, m)),
                            "C"_a = Eigen::RowVectorXd(a.C.head(m)));
          },
          "i"_a,
          "The exact discretisation of axis i (0 u, 1 v, 2 w): x+ = F x + L n, gust = sigma C x, x0 = P0 n, "
          "n standard normal (L, P0 the Cholesky factors of the step's and the stationary covariance).")
      .def_property_readonly("sample_time", &DrydenTurbulence::sample_time);
}

}  // namespace simmodheli::bindings
