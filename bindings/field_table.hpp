#pragma once
// The Python face of a C++ struct whose static fields(v) visitor lists every member once,
// v(name, member pointer, doc) (IntegratorOptions, SolverSettings): its repr, its
// constructor's doc, its fields() rows, and the refusal of an unknown keyword, all read from
// the table. to_python(value) is the struct's own conversion of one member's value.
#include <pybind11/pybind11.h>

#include <stdexcept>
#include <string>

namespace simmodheli::bindings {

/// "Type(a=1, b='x')": every field of s in the table's order.
template <class S, class ToPython>
std::string fields_repr(const char* type, const S& s, ToPython to_python) {
  std::string out = std::string(type) + "(";
  bool first = true;
  S::fields([&](const char* name, auto member, const char*) {
    out += (first ? "" : ", ") + std::string(name) + "=" + pybind11::repr(to_python(s.*member)).template cast<std::string>();
    first = false;
  });
  return out + ")";
}

/// intro, then a line per field: its name, its default (a default-constructed S's) and doc.
template <class S, class ToPython>
std::string fields_doc(const std::string& intro, ToPython to_python) {
  const S defaults;
  std::string d = intro;
  S::fields([&](const char* name, auto member, const char* text) {
    d += std::string("\n  ") + name + " = " + pybind11::repr(to_python(defaults.*member)).template cast<std::string>() +
         ": " + text;
  });
  return d;
}

/// The table as a list of dicts: name, doc, default.
template <class S, class ToPython>
pybind11::list fields_rows(ToPython to_python) {
  using namespace pybind11::literals;
  const S defaults;
  pybind11::list rows;
  S::fields([&](const char* name, auto member, const char* doc) {
    rows.append(pybind11::dict("name"_a = name, "doc"_a = doc, "default"_a = to_python(defaults.*member)));
  });
  return rows;
}

/// std::invalid_argument for the first keyword that is not a field, listing the fields
/// ("Type: unknown <what> 'x'; the <what>s are a, b, c").
template <class S>
void refuse_unknown_keywords(const char* type, const char* what, const pybind11::kwargs& kwargs) {
  std::string names;
  S::fields([&](const char* name, auto, const char*) { names += (names.empty() ? "" : ", ") + std::string(name); });
  for (const auto& kv : kwargs) {
    const std::string key = kv.first.template cast<std::string>();
    bool known = false;
    S::fields([&](const char* name, auto, const char*) { known |= key == name; });
    if (!known)
      throw std::invalid_argument(std::string(type) + ": unknown " + what + " '" + key + "'; the " + what + "s are " +
                                  names);
  }
}

}  // namespace simmodheli::bindings
