// simmodheli._core: the compiled core of SimModHeli.
#include <simmodheli/version.hpp>

#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "SimModHeli compiled core: rigid body, CVODE integrator (SUNDIALS), helicopter model.";
  m.attr("__version__") = simmodheli::kVersion;
  simmodheli::bindings::bind_errors(m);
  simmodheli::bindings::bind_parameters(m);
  simmodheli::bindings::bind_integrator(m);
  simmodheli::bindings::bind_rigid_body(m);
  simmodheli::bindings::bind_helicopter(m);
  simmodheli::bindings::bind_simulation(m);
  simmodheli::bindings::bind_trim(m);
  simmodheli::bindings::bind_closed_form(m);
  simmodheli::bindings::bind_control(m);
  simmodheli::bindings::bind_simulator_batch(m);
  simmodheli::bindings::bind_wind(m);
  simmodheli::bindings::bind_fmu(m);
  simmodheli::bindings::bind_run_batch(m);
}
