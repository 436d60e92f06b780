// Bindings of the FMU's variable table and modelDescription.xml writer
// (simmodheli/interop/fmu_variables.hpp), for `simmodheli fmu` (simmodheli.interop.fmu).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <simmodheli/interop/fmu_variables.hpp>

#include "bindings.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace simmodheli::bindings {

void bind_fmu(py::module_& m) {
  m.attr("FMU_MODEL_IDENTIFIER") = fmu::kModelIdentifier;
  m.def("fmu_guid", &fmu::guid, "The GUID of the FMU binary built with this module (a hash of its variable table).");
  m.def(
      "fmu_variables",
      []() {
        py::list out;
        for (const auto& v : fmu::variables()) {
          py::dict d("name"_a = v.name, "value_reference"_a = v.value_reference, "type"_a = fmu::name(v.type),
                     "causality"_a = fmu::name(v.causality), "variability"_a = fmu::name(v.variability),
                     "unit"_a = v.unit, "description"_a = v.description, "start"_a = v.start,
                     "declared_type"_a = v.declared_type);
          d["min"] = v.has_min ? py::object(py::float_(v.min)) : py::object(py::none());
          d["max"] = v.has_max ? py::object(py::float_(v.max)) : py::object(py::none());
          out.append(d);
        }
        return out;
      },
      "The FMU's variables in modelDescription.xml order, as dicts (name, value_reference, type, "
      "causality, variability, unit, description, start (the default), min, max, declared_type).");
  m.def(
      "fmu_enumerations",
      []() {
        py::dict out;
        for (const auto& e : fmu::enumerations()) {
          py::list items;
          for (const auto& i : e.items) items.append(i.name);
          out[py::str(e.name)] = items;
        }
        return out;
      },
      "Enumeration type name -> item names (values 1, 2, ...).");
  m.def(
      "fmu_describe",
      [](const std::map<std::string, double>& starts, const std::string& model_name, const std::string& description,
         const std::string& generation_date, double stop_time, double step_size) {
        fmu::DescriptionOptions o;
        o.model_name = model_name;
        o.description = description;
        o.generation_date = generation_date;
        o.stop_time = stop_time;
        o.step_size = step_size;
        const fmu::Description d = fmu::describe(starts, o);
        return py::make_tuple(d.model_description, d.start_values);
      },
      "starts"_a, "model_name"_a = "SimModHeli", "description"_a = "", "generation_date"_a = "", "stop_time"_a = 10.0,
      "step_size"_a = 0.02,
      "(modelDescription.xml, resources/start_values.txt) with these start values (name -> value; "
      "enumerations by their value 1, 2, ..., Booleans 0/1) over the defaults. The set is checked as the FMU "
      "checks it at initialisation: ValueError naming a bad value, SolverError for a trim that fails.");
  m.attr("FMU_START_VALUES_FILE") = fmu::kStartValuesFile;
}

}  // namespace simmodheli::bindings
