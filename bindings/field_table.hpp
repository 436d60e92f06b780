#pragma once
// The Python face of a C++ struct whose static fields(v) visitor lists every member once,
// v(name, member pointer, doc) (IntegratorOptions, SolverSettings): its repr, its
// constructor's doc, its fields() rows, and the refusal of an unknown keyword, all read from
// the table. to_python(value) is the struct's own conversion of one member's value.
#include <pybind11/pybind11.h>

#include <cstddef>

#include <stdexcept>
#include <string>

namespace simmodheli::bindings {

/// "Type(a=1, b='x')": every field of s in the table's order.
template <class S, class ToPython>
std::string fields_repr(const char* type, const S& s, ToPython to_python) {
  std::string out = std::string(type) + "(";
  bool first = true;
  S::fields([&](const char* name, auto member, const char*) {
    out += (first ? "" : ", ") + std::string(name) + "=" +
           pybind11::repr(to_python(s.*member)).template cast<std::string>();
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

/// S from keywords (each field not given keeps S's default), each value converted by
/// from_python(member, name, value); an unknown keyword is refused, listing the fields.
template <class S, class FromPython>
S fields_from_kwargs(const char* type, const char* what, const pybind11::kwargs& kwargs, FromPython from_python) {
  S s;
  std::size_t used = 0;
  S::fields([&](const char* name, auto member, const char*) {
    if (!kwargs.contains(name)) return;
    from_python(s.*member, name, kwargs[pybind11::str(name)]);
    ++used;
  });
  if (used < kwargs.size()) refuse_unknown_keywords<S>(type, what, kwargs);
  return s;
}

/// S from positional values (in S::fields() order) and keywords, each value converted by
/// from_python(member, name, value): too many values, a field given both ways and an unknown
/// keyword are refused by name ("Type: ..."; the unknown one listing the fields).
template <class S, class FromPython>
S fields_from_args_kwargs(const char* type, const char* what, const pybind11::tuple& args, const pybind11::dict& kwargs,
                          FromPython from_python) {
  S s;
  std::size_t n = 0;
  S::fields([&](const char*, auto, const char*) { ++n; });
  if (args.size() > n)
    throw std::invalid_argument(std::string(type) + ": " + std::to_string(args.size()) + " positional values, but " +
                                std::to_string(n) + " " + what + "s");
  std::size_t i = 0, by_name = 0;
  S::fields([&](const char* name, auto member, const char*) {
    const bool positional = i++ < args.size(), named = kwargs.contains(name);
    if (positional && named) throw std::invalid_argument(std::string(type) + ": " + name + " given twice");
    if (positional) from_python(s.*member, name, args[i - 1]);
    if (named) {
      from_python(s.*member, name, kwargs[pybind11::str(name)]);
      ++by_name;
    }
  });
  if (by_name < kwargs.size()) refuse_unknown_keywords<S>(type, what, pybind11::kwargs(kwargs));
  return s;
}

/// A field's value by pybind11's own conversion; std::invalid_argument naming type.name.
template <class T>
void cast_field(T& out, const char* type, const char* name, const pybind11::handle& v) {
  try {
    out = v.template cast<T>();
  } catch (const pybind11::cast_error&) {
    throw std::invalid_argument(std::string(type) + "." + name + ": " + pybind11::repr(v).template cast<std::string>() +
                                " is of the wrong type");
  }
}

/// A class of S bound from its table: the keyword constructor (from_python per field), the
/// read-only attributes and repr (to_python per field), S.fields().
template <class S, class FromPython, class ToPython>
void bind_field_table(pybind11::class_<S>& cls, const char* type, const char* what, FromPython from_python,
                      ToPython to_python) {
  cls.def(pybind11::init([type, what, from_python](const pybind11::kwargs& kwargs) {
            return fields_from_kwargs<S>(type, what, kwargs, from_python);
          }),
          (std::string(type) + "(**fields): each field by name (" + type +
           ".fields()); those not given keep their "
           "defaults.")
              .c_str());
  S::fields([&](const char* name, auto member, const char* doc) {
    cls.def_property_readonly(
        name, [member, to_python](const S& s) { return to_python(s.*member); }, doc);
  });
  cls.def_static(
      "fields", [to_python] { return fields_rows<S>(to_python); },
      (std::string("The fields (C++ ") + type + "::fields()): dicts of name, doc and default.").c_str());
  cls.def("__repr__", [type, to_python](const S& s) { return fields_repr(type, s, to_python); });
}

}  // namespace simmodheli::bindings
