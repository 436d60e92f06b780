// Bindings of the generated closed-form main rotor (flapping matrices and hub loads),
// cpp/include/simmodheli/detail/main_rotor_closed_form.hpp; used by the tests.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <simmodheli/detail/main_rotor_closed_form.hpp>

#include "bindings.hpp"

namespace py = pybind11;

namespace simmodheli::bindings {

void bind_closed_form(py::module_& m) {
  auto cf = m.def_submodule(
      "closed_form",
      "Closed-form main rotor from tools/derive_main_rotor.py (harmonic balance, "
      "docs/main_rotor.md).");

  cf.def(
      "flap_matrices",
      [](double mu, double gamma, double lambda_beta2) {
        const auto f = closed_form::flap_matrices<double>(mu, gamma, lambda_beta2);
        py::dict d;
        d["C"] = Eigen::MatrixXd(f.C);
        d["K"] = Eigen::MatrixXd(f.K);
        d["B_theta"] = Eigen::MatrixXd(f.B_theta);
        d["B_omega"] = Eigen::MatrixXd(f.B_omega);
        d["B_lambda"] = Eigen::MatrixXd(f.B_lambda);
        return d;
      },
      py::arg("mu"), py::arg("gamma"), py::arg("lambda_beta2"),
      "Multiblade flapping matrices, rows (coning, cos, sin):\n"
      "beta'' + C beta' + K beta = (gamma/8) [B_theta (theta0, theta1c, theta1s, theta_tw)\n"
      "  + B_omega (pbar, qbar) + B_lambda (mu_z, lambda0, lambda1c, lambda1s)], ' = d/dpsi.\n"
      "lambda_beta2 = 1 + k_beta/(I_beta Omega^2). Returns a dict of numpy arrays "
      "C, K (3x3), B_theta (3x4), B_omega (3x2), B_lambda (3x4).");

  cf.def(
      "hub_loads",
      [](double mu, double mu_z, double lambda0, double lambda1c, double lambda1s, double pbar,
         double qbar, double theta0, double theta1c, double theta1s, double theta_tw,
         double beta0, double beta1c, double beta1s, double dbeta0, double dbeta1c,
         double dbeta1s, double sigma, double lift_slope, double cd0) {
        closed_form::HubLoadInput<double> in{mu,      mu_z,     lambda0, lambda1c, lambda1s,
                                             pbar,    qbar,     theta0,  theta1c,  theta1s,
                                             theta_tw, beta0,   beta1c,  beta1s,   dbeta0,
                                             dbeta1c, dbeta1s,  sigma,   lift_slope, cd0};
        const auto h = closed_form::hub_loads(in);
        py::dict d;
        d["CX"] = h.CX;
        d["CY"] = h.CY;
        d["CT"] = h.CT;
        d["CQ"] = h.CQ;
        return d;
      },
      py::kw_only(), py::arg("mu") = 0.0, py::arg("mu_z") = 0.0, py::arg("lambda0") = 0.0,
      py::arg("lambda1c") = 0.0, py::arg("lambda1s") = 0.0, py::arg("pbar") = 0.0,
      py::arg("qbar") = 0.0, py::arg("theta0") = 0.0, py::arg("theta1c") = 0.0,
      py::arg("theta1s") = 0.0, py::arg("theta_tw") = 0.0, py::arg("beta0") = 0.0,
      py::arg("beta1c") = 0.0, py::arg("beta1s") = 0.0, py::arg("dbeta0") = 0.0,
      py::arg("dbeta1c") = 0.0, py::arg("dbeta1s") = 0.0, py::arg("sigma"),
      py::arg("lift_slope"), py::arg("cd0"),
      "Hub-load coefficients (multiblade average of the blade-element forces), keyword "
      "arguments only: force = rho pi R^2 (Omega R)^2 (CX, CY, -CT) in hub-wind axes "
      "(x forward, y starboard, z down; CT is the thrust, up), shaft torque required "
      "Q = rho pi R^2 (Omega R)^2 R CQ. dbeta* are d/dpsi of the multiblade flapping "
      "coordinates (beta_dot / Omega). Returns a dict CX, CY, CT, CQ.");
}

}  // namespace simmodheli::bindings
