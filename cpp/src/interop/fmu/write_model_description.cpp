// Writes modelDescription.xml and resources/start_values.txt of the SimModHeli FMU for the
// default parameters (the C++ defaults), optionally with start values NAME=VALUE, into a
// folder:
//   simmodheli_fmu_description DIR [mass=9.0 trim_speed=5 ...]
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include "simmodheli/interop/fmu_variables.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: " << argv[0] << " DIR [NAME=VALUE ...]\n";
    return 2;
  }
  try {
    std::map<std::string, double> starts;
    for (int i = 2; i < argc; ++i) {
      const std::string arg = argv[i];
      const auto eq = arg.find('=');
      if (eq == std::string::npos) throw std::invalid_argument("expected NAME=VALUE, got '" + arg + "'");
      std::size_t used = 0;
      const double v = std::stod(arg.substr(eq + 1), &used);
      if (used != arg.size() - eq - 1) throw std::invalid_argument("not a number in '" + arg + "'");
      starts[arg.substr(0, eq)] = v;
    }
    const auto files = simmodheli::fmu::describe(starts);
    const std::string dir = argv[1];
    for (const auto& [path, text] :
         {std::pair<std::string, const std::string*>{dir + "/modelDescription.xml", &files.model_description},
          {dir + "/resources/" + simmodheli::fmu::kStartValuesFile, &files.start_values}}) {
      std::ofstream out(path, std::ios::binary);
      out << *text;
      if (!out) throw std::runtime_error("cannot write " + path);
    }
  } catch (const std::exception& e) {
    std::cerr << argv[0] << ": error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
