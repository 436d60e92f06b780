// Bindings of the generated closed-form main rotor (flapping matrices and hub loads),
// main_rotor_closed_form_wind.hpp (the hub-wind axes forms, which only the tests use) and
// cpp/include/simmodheli/components/detail/main_rotor_closed_form.hpp (hub axes, flybar).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include "main_rotor_closed_form_wind.hpp"

#include "bindings.hpp"

namespace py = pybind11;

namespace simmodheli::bindings {

void bind_closed_form(py::module_& m) {
  auto cf = m.def_submodule("closed_form",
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
      [](double mu, double mu_z, double lambda0, double lambda1c, double lambda1s, double pbar, double qbar,
         double theta0, double theta1c, double theta1s, double theta_tw, double beta0, double beta1c, double beta1s,
         double dbeta0, double dbeta1c, double dbeta1s, double sigma, double lift_slope, double cd0) {
        closed_form::HubLoadInput<double> in{mu,     mu_z,    lambda0, lambda1c, lambda1s,   pbar,   qbar,
                                             theta0, theta1c, theta1s, theta_tw, beta0,      beta1c, beta1s,
                                             dbeta0, dbeta1c, dbeta1s, sigma,    lift_slope, cd0};
        const auto h = closed_form::hub_loads(in);
        py::dict d;
        d["CX"] = h.CX;
        d["CY"] = h.CY;
        d["CT"] = h.CT;
        d["CQ"] = h.CQ;
        return d;
      },
      py::kw_only(), py::arg("mu") = 0.0, py::arg("mu_z") = 0.0, py::arg("lambda0") = 0.0, py::arg("lambda1c") = 0.0,
      py::arg("lambda1s") = 0.0, py::arg("pbar") = 0.0, py::arg("qbar") = 0.0, py::arg("theta0") = 0.0,
      py::arg("theta1c") = 0.0, py::arg("theta1s") = 0.0, py::arg("theta_tw") = 0.0, py::arg("beta0") = 0.0,
      py::arg("beta1c") = 0.0, py::arg("beta1s") = 0.0, py::arg("dbeta0") = 0.0, py::arg("dbeta1c") = 0.0,
      py::arg("dbeta1s") = 0.0, py::arg("sigma"), py::arg("lift_slope"), py::arg("cd0"),
      "Hub-load coefficients (multiblade average of the blade-element forces), keyword "
      "arguments only: force = rho pi R^2 (Omega R)^2 (CX, CY, -CT) in hub-wind axes "
      "(x forward, y starboard, z down; CT is the thrust, up), shaft torque required "
      "Q = rho pi R^2 (Omega R)^2 R CQ. dbeta* are d/dpsi of the multiblade flapping "
      "coordinates (beta_dot / Omega). Returns a dict CX, CY, CT, CQ.");

  cf.def(
      "flap_matrices_hub",
      [](double mu_x, double mu_y, double gamma, double lambda_beta2) {
        const auto f = closed_form::flap_matrices_hub<double>(mu_x, mu_y, gamma, lambda_beta2);
        py::dict d;
        d["C"] = Eigen::MatrixXd(f.C);
        d["K"] = Eigen::MatrixXd(f.K);
        d["B_theta"] = Eigen::MatrixXd(f.B_theta);
        d["B_omega"] = Eigen::MatrixXd(f.B_omega);
        d["B_lambda"] = Eigen::MatrixXd(f.B_lambda);
        return d;
      },
      py::arg("mu_x"), py::arg("mu_y"), py::arg("gamma"), py::arg("lambda_beta2"),
      "Multiblade flapping matrices in HUB axes (x forward, y starboard, z down), "
      "mu_x = u_hub/(Omega R), mu_y = v_hub/(Omega R); same rows and columns as "
      "flap_matrices, all harmonics about the hub azimuth, (pbar, qbar) hub-axes rates. "
      "Equals flap_matrices(mu) at (mu_x, mu_y) = (mu, 0). Returns a dict of numpy arrays "
      "C, K (3x3), B_theta (3x4), B_omega (3x2), B_lambda (3x4).");

  cf.def(
      "hub_loads_hub",
      [](double mu_x, double mu_y, double mu_z, double lambda0, double lambda1c, double lambda1s, double pbar,
         double qbar, double theta0, double theta1c, double theta1s, double theta_tw, double beta0, double beta1c,
         double beta1s, double dbeta0, double dbeta1c, double dbeta1s, double sigma, double lift_slope, double cd0) {
        closed_form::HubLoadInputHub<double> in{mu_x,   mu_y,   mu_z,    lambda0, lambda1c, lambda1s,   pbar,
                                                qbar,   theta0, theta1c, theta1s, theta_tw, beta0,      beta1c,
                                                beta1s, dbeta0, dbeta1c, dbeta1s, sigma,    lift_slope, cd0};
        const auto h = closed_form::hub_loads_hub(in);
        py::dict d;
        d["CX"] = h.CX;
        d["CY"] = h.CY;
        d["CT"] = h.CT;
        d["CQ"] = h.CQ;
        return d;
      },
      py::kw_only(), py::arg("mu_x") = 0.0, py::arg("mu_y") = 0.0, py::arg("mu_z") = 0.0, py::arg("lambda0") = 0.0,
      py::arg("lambda1c") = 0.0, py::arg("lambda1s") = 0.0, py::arg("pbar") = 0.0, py::arg("qbar") = 0.0,
      py::arg("theta0") = 0.0, py::arg("theta1c") = 0.0, py::arg("theta1s") = 0.0, py::arg("theta_tw") = 0.0,
      py::arg("beta0") = 0.0, py::arg("beta1c") = 0.0, py::arg("beta1s") = 0.0, py::arg("dbeta0") = 0.0,
      py::arg("dbeta1c") = 0.0, py::arg("dbeta1s") = 0.0, py::arg("sigma"), py::arg("lift_slope"), py::arg("cd0"),
      "Hub-load coefficients in HUB axes, keyword arguments only: as hub_loads but with the "
      "in-plane advance ratio (mu_x, mu_y) and CX, CY along hub x (forward) and y "
      "(starboard); every harmonic about the hub azimuth. Returns a dict CX, CY, CT, CQ.");

  cf.def(
      "flybar_matrices_hub",
      [](double mu_x, double mu_y, double gamma_f, double r1, double r2) {
        const auto f = closed_form::flybar_matrices_hub<double>(mu_x, mu_y, gamma_f, r1, r2);
        py::dict d;
        d["C"] = Eigen::MatrixXd(f.C);
        d["K"] = Eigen::MatrixXd(f.K);
        d["B_theta"] = Eigen::MatrixXd(f.B_theta);
        d["B_omega"] = Eigen::MatrixXd(f.B_omega);
        d["B_lambda"] = Eigen::MatrixXd(f.B_lambda);
        return d;
      },
      py::arg("mu_x"), py::arg("mu_y"), py::arg("gamma_f"), py::arg("r1"), py::arg("r2"),
      "Teetering flybar (stabilizing bar) cyclic flapping matrices in hub axes, rows (cos, "
      "sin) of b = b1c cos psi_f + b1s sin psi_f:\n"
      "b'' + C b' + K b = (gamma_f/8) [B_theta (sc, ss) + B_omega (pbar, qbar)\n"
      "  + B_lambda (mu_z, lambda0, lambda1c, lambda1s)], ' = d/dpsi.\n"
      "gamma_f = rho c_f a_f (R2^4 - R1^4)/I_beta_f, r1 = R1/R, r2 = R2/R (paddle span in "
      "units of the main rotor radius), (sc, ss) the paddle cyclic pitch. Returns a dict of "
      "numpy arrays C, K, B_theta, B_omega (2x2), B_lambda (2x4).");
}

}  // namespace simmodheli::bindings
