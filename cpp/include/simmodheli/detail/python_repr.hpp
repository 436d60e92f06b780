#pragma once
// A double written as Python's repr(float) writes it, for messages that C++ and Python
// share (internal to the library).
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <system_error>

namespace simmodheli::detail {

// The shortest representation that reads back to the same double, spelled as Python's
// repr(float) spells it ("8.2", "-1.0", "0.0001", "1e-05", "nan", "inf"), so that C++ and
// Python messages agree.
inline std::string format_value(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  if (res.ec != std::errc()) return std::to_string(v);
  const std::string sci(buf, res.ptr);  // [-]d[.ddd]e(+|-)xx
  const std::size_t e = sci.find('e');
  const bool neg = sci[0] == '-';
  std::string digits;
  for (std::size_t i = neg ? 1 : 0; i < e; ++i)
    if (sci[i] != '.') digits += sci[i];
  const int exp10 = std::stoi(sci.substr(e + 1));
  std::string out = neg ? "-" : "";
  if (exp10 < -4 || exp10 >= 16) {  // scientific, as Python: 1e-05, 1.5e+16
    out += digits.substr(0, 1);
    if (digits.size() > 1) out += "." + digits.substr(1);
    const int a = std::abs(exp10);
    out += std::string("e") + (exp10 < 0 ? "-" : "+") + (a < 10 ? "0" : "") + std::to_string(a);
  } else if (exp10 < 0) {  // 0.000ddd
    out += "0." + std::string(static_cast<std::size_t>(-exp10 - 1), '0') + digits;
  } else {  // ddd.ddd, at least one decimal
    const std::size_t point = static_cast<std::size_t>(exp10) + 1;
    if (digits.size() <= point)
      out += digits + std::string(point - digits.size(), '0') + ".0";
    else
      out += digits.substr(0, point) + "." + digits.substr(point);
  }
  return out;
}

}  // namespace simmodheli::detail
