// The FMI 2.0 Co-Simulation entry points of the SimModHeli FMU, over fmu::Slave (laid out
// like the Modelica Association's Reference-FMUs: one instance struct, a state machine
// checked at every call, errors through the logger). No exception crosses into the
// importer: every entry point catches everything. Only the fmi2* functions are exported
// (fmi2.map).
#include <cctype>
#include <cstdio>
#include <exception>
#include <fstream>
#include <memory>
#include <new>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "fmi2Functions.h"
#include "simmodheli/detail/read_capped.hpp"
#include "simmodheli/errors.hpp"
#include "simmodheli/interop/fmu_slave.hpp"

namespace fmu = simmodheli::fmu;

namespace {

// The FMI 2.0 Co-Simulation states (spec. 4.2.4), as bits for the allowed-call masks.
enum Phase : unsigned {
  Instantiated = 1u << 0,
  InitializationMode = 1u << 1,
  StepComplete = 1u << 2,
  StepFailed = 1u << 3,  // doStep returned fmi2Discard: restore a state, reset or stop
  Terminated = 1u << 4,
  Failed = 1u << 5,  // after fmi2Error: only getters (diagnostics), reset and free
};
constexpr unsigned kAnyLive = Instantiated | InitializationMode | StepComplete | StepFailed | Terminated;
constexpr unsigned kGet = InitializationMode | StepComplete | StepFailed | Terminated | Failed;
constexpr unsigned kSet = Instantiated | InitializationMode | StepComplete;

struct Component {
  std::string name;
  fmi2CallbackFunctions callbacks;
  bool logging = false;
  std::set<std::string> categories;  // empty: all
  Phase phase = Instantiated;
  fmu::Slave slave;
  std::vector<std::pair<unsigned, double>> starts;  // of modelDescription.xml, for fmi2Reset
  double last_successful_time = 0.0;
  fmi2Status last_step = fmi2OK;

  void log(fmi2Status status, const char* category, const std::string& message) const {
    if (!callbacks.logger) return;
    // Warnings, errors and discards always (they report a status, not debug output); the
    // rest when debug logging is on for the category.
    const bool always = status == fmi2Warning || status == fmi2Error || status == fmi2Fatal || status == fmi2Discard;
    if (!always && !(logging && (categories.empty() || categories.count(category)))) return;
    callbacks.logger(callbacks.componentEnvironment, name.c_str(), status, category, escaped(message).c_str());
  }

  // The message is the logger's format: '%' doubled (some loggers print the format
  // without formatting, so the text is passed as the format itself).
  static std::string escaped(const std::string& message) {
    std::string out;
    for (char ch : message) {
      out += ch;
      if (ch == '%') out += '%';
    }
    return out;
  }
};

const char* phase_name(Phase p) {
  switch (p) {
    case Instantiated: return "instantiated";
    case InitializationMode: return "initialization mode";
    case StepComplete: return "step complete";
    case StepFailed: return "step failed";
    case Terminated: return "terminated";
    case Failed: return "error";
  }
  return "?";
}

// Run `body` on the component if the call is allowed in its phase; map every exception
// onto an FMI status with a logged message.
template <class F>
fmi2Status guarded(fmi2Component c, const char* function, unsigned allowed, F&& body) {
  if (!c) return fmi2Error;
  auto* comp = static_cast<Component*>(c);
  if (!(comp->phase & allowed)) {
    comp->log(fmi2Error, "logStatusError",
              std::string(function) + " is not allowed in the state '" + phase_name(comp->phase) + "'");
    return fmi2Error;
  }
  try {
    return body(*comp);
  } catch (const simmodheli::SolverError& e) {
    comp->log(fmi2Error, "logStatusError", std::string(function) + ": " + e.what());
  } catch (const std::bad_alloc&) {
    comp->log(fmi2Fatal, "logStatusFatal", std::string(function) + ": out of memory");
    comp->phase = Failed;
    return fmi2Fatal;
  } catch (const std::exception& e) {
    comp->log(fmi2Error, "logStatusError", std::string(function) + ": " + e.what());
  } catch (...) {
    comp->log(fmi2Error, "logStatusError", std::string(function) + ": unknown exception");
  }
  comp->phase = Failed;
  return fmi2Error;
}

template <class T, class Get>
fmi2Status get_values(fmi2Component c, const char* function, const fmi2ValueReference vr[], size_t nvr, T value[],
                      Get get) {
  return guarded(c, function, kGet, [&](Component& comp) {
    if (nvr > 0 && (!vr || !value)) throw std::invalid_argument("null array");
    for (size_t i = 0; i < nvr; ++i) value[i] = get(comp.slave, vr[i]);
    return fmi2OK;
  });
}

template <class T, class Set>
fmi2Status set_values(fmi2Component c, const char* function, const fmi2ValueReference vr[], size_t nvr, const T value[],
                      Set set) {
  return guarded(c, function, kSet, [&](Component& comp) {
    if (nvr > 0 && (!vr || !value)) throw std::invalid_argument("null array");
    for (size_t i = 0; i < nvr; ++i) set(comp.slave, vr[i], value[i]);
    return fmi2OK;
  });
}

// Largest resource read (the parameter TOML and settings: a few kB each).
constexpr std::size_t kMaxResourceBytes = 1u << 20;

// The file `name` in the resources folder given as a URI (file:///path, file://host/path,
// file:/path) or a plain path.
std::string read_resource(const char* location, const char* name) {
  if (!location || !*location)
    throw std::invalid_argument(std::string("fmuResourceLocation is empty: the FMU reads resources/") + name);
  std::string uri = location, path;
  if (uri.rfind("file:", 0) == 0) {
    uri = uri.substr(5);
    if (uri.rfind("//", 0) == 0) {
      const auto slash = uri.find('/', 2);  // skip the authority (empty or localhost)
      uri = slash == std::string::npos ? "" : uri.substr(slash);
    }
  }
  for (std::size_t i = 0; i < uri.size(); ++i) {  // percent-decoding
    if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
      path += static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      path += uri[i];
    }
  }
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  path += std::string("/") + name;
  if (!std::ifstream(path, std::ios::binary))
    throw std::invalid_argument("cannot read " + path + " (from fmuResourceLocation " + location + ")");
  return simmodheli::detail::read_capped(path, kMaxResourceBytes, "fmuResourceLocation", "a resource of this FMU");
}

fmi2Status unsupported(fmi2Component c, const char* function, const char* why) {
  return guarded(c, function, kAnyLive | Failed, [&](Component& comp) {
    comp.log(fmi2Error, "logStatusError", std::string(function) + " is not supported: " + why);
    return fmi2Error;
  });
}

}  // namespace

extern "C" {

const char* fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char* fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
  return guarded(c, "fmi2SetDebugLogging", kAnyLive | Failed, [&](Component& comp) {
    static const std::set<std::string> known = {"logStatusError", "logStatusDiscard", "logStatusWarning",
                                                "logStatusFatal", "logEvents"};
    comp.logging = loggingOn != fmi2False;
    comp.categories.clear();
    for (size_t i = 0; i < nCategories; ++i) {
      if (!categories || !categories[i]) throw std::invalid_argument("null category");
      if (!known.count(categories[i]))
        throw std::invalid_argument(std::string("unknown log category '") + categories[i] + "'");
      comp.categories.insert(categories[i]);
    }
    return fmi2OK;
  });
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation, const fmi2CallbackFunctions* functions,
                              fmi2Boolean /*visible*/, fmi2Boolean loggingOn) {
  auto fail = [&](const std::string& message) -> fmi2Component {
    if (functions && functions->logger)
      functions->logger(functions->componentEnvironment, instanceName ? instanceName : "", fmi2Error, "logStatusError",
                        Component::escaped(message).c_str());
    return nullptr;
  };
  try {
    if (!functions) return nullptr;
    if (!instanceName || !*instanceName) return fail("fmi2Instantiate: instanceName must not be empty");
    if (fmuType != fmi2CoSimulation)
      return fail("fmi2Instantiate: SimModHeli is a Co-Simulation FMU; Model Exchange is not supported");
    if (!fmuGUID || fmu::guid() != fmuGUID)
      return fail(std::string("fmi2Instantiate: the guid ") + (fmuGUID ? fmuGUID : "(null)") +
                  " of modelDescription.xml is not this binary's, " + fmu::guid() +
                  ": rebuild the FMU with the same SimModHeli version");
    auto comp = std::make_unique<Component>();
    comp->name = instanceName;
    comp->callbacks = *functions;
    comp->logging = loggingOn != fmi2False;
    // The start values of modelDescription.xml, from resources/start_values.txt.
    comp->starts = fmu::parse_start_values(read_resource(fmuResourceLocation, fmu::kStartValuesFile));
    comp->slave.apply_starts(comp->starts);
    return comp.release();
  } catch (const std::exception& e) {
    return fail(std::string("fmi2Instantiate: ") + e.what());
  } catch (...) {
    return fail("fmi2Instantiate: unknown exception");
  }
}

void fmi2FreeInstance(fmi2Component c) { delete static_cast<Component*>(c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined, fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean /*stopTimeDefined*/, fmi2Real /*stopTime*/) {
  return guarded(c, "fmi2SetupExperiment", Instantiated, [&](Component& comp) {
    comp.slave.set_start_time(startTime);
    comp.last_successful_time = startTime;
    if (toleranceDefined) {
      // The importer's relative tolerance replaces the rtol parameter.
      comp.slave.set("rtol", tolerance);
      comp.log(fmi2OK, "logEvents", "rtol = " + std::to_string(tolerance) + " from fmi2SetupExperiment");
    }
    return fmi2OK;
  });
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2EnterInitializationMode", Instantiated, [&](Component& comp) {
    comp.phase = InitializationMode;
    return fmi2OK;
  });
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return guarded(c, "fmi2ExitInitializationMode", InitializationMode, [&](Component& comp) {
    comp.slave.initialise();
    if (!comp.slave.info().empty()) comp.log(fmi2OK, "logEvents", comp.slave.info());
    for (const std::string& w : comp.slave.warnings()) comp.log(fmi2Warning, "logStatusWarning", w);
    comp.last_successful_time = comp.slave.time();
    comp.phase = StepComplete;
    return comp.slave.warnings().empty() ? fmi2OK : fmi2Warning;
  });
}

fmi2Status fmi2Terminate(fmi2Component c) {
  return guarded(c, "fmi2Terminate", StepComplete | StepFailed, [&](Component& comp) {
    comp.phase = Terminated;
    return fmi2OK;
  });
}

fmi2Status fmi2Reset(fmi2Component c) {
  return guarded(c, "fmi2Reset", kAnyLive | Failed, [&](Component& comp) {
    comp.slave = fmu::Slave();
    comp.slave.apply_starts(comp.starts);
    comp.last_successful_time = 0.0;
    comp.last_step = fmi2OK;
    comp.phase = Instantiated;
    return fmi2OK;
  });
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[]) {
  return get_values(c, "fmi2GetReal", vr, nvr, value, [](fmu::Slave& s, unsigned r) { return s.get_real(r); });
}
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[]) {
  return get_values(c, "fmi2GetInteger", vr, nvr, value, [](fmu::Slave& s, unsigned r) { return s.get_integer(r); });
}
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[]) {
  return get_values(c, "fmi2GetBoolean", vr, nvr, value,
                    [](fmu::Slave& s, unsigned r) { return s.get_boolean(r) ? fmi2True : fmi2False; });
}
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, fmi2String value[]) {
  return get_values(c, "fmi2GetString", vr, nvr, value, [](fmu::Slave&, unsigned r) -> fmi2String {
    throw std::invalid_argument("no String variable has the value reference " + std::to_string(r));
  });
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[]) {
  return set_values(c, "fmi2SetReal", vr, nvr, value, [](fmu::Slave& s, unsigned r, double v) { s.set_real(r, v); });
}
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Integer value[]) {
  return set_values(c, "fmi2SetInteger", vr, nvr, value, [](fmu::Slave& s, unsigned r, int v) { s.set_integer(r, v); });
}
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2Boolean value[]) {
  return set_values(c, "fmi2SetBoolean", vr, nvr, value,
                    [](fmu::Slave& s, unsigned r, fmi2Boolean v) { s.set_boolean(r, v != fmi2False); });
}
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr, const fmi2String value[]) {
  return set_values(c, "fmi2SetString", vr, nvr, value, [](fmu::Slave&, unsigned r, fmi2String) {
    throw std::invalid_argument("no String variable has the value reference " + std::to_string(r));
  });
}

// --- FMU state: save, restore, serialize ---------------------------------------------

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate* state) {
  return guarded(c, "fmi2GetFMUstate", kAnyLive, [&](Component& comp) {
    if (!state) throw std::invalid_argument("null FMUstate pointer");
    auto* s = static_cast<fmu::Slave::State*>(*state);
    if (s)
      *s = comp.slave.get_state();  // overwrite a state given back by the importer
    else
      *state = new fmu::Slave::State(comp.slave.get_state());
    return fmi2OK;
  });
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
  return guarded(c, "fmi2SetFMUstate", kAnyLive, [&](Component& comp) {
    if (!state) throw std::invalid_argument("null FMUstate");
    const auto& s = *static_cast<const fmu::Slave::State*>(state);
    comp.slave.set_state(s);
    comp.last_successful_time = comp.slave.time();
    comp.last_step = fmi2OK;
    // A state saved after initialisation resumes stepping (also after a failed step);
    // one saved before stays before.
    if (s.initialised)
      comp.phase = StepComplete;
    else if (comp.phase != InitializationMode)
      comp.phase = Instantiated;
    comp.log(fmi2OK, "logEvents", "state restored at t = " + std::to_string(comp.slave.time()) + " s");
    return fmi2OK;
  });
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate* state) {
  return guarded(c, "fmi2FreeFMUstate", kAnyLive | Failed, [&](Component&) {
    if (state) {
      delete static_cast<fmu::Slave::State*>(*state);
      *state = nullptr;
    }
    return fmi2OK;
  });
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t* size) {
  return guarded(c, "fmi2SerializedFMUstateSize", kAnyLive, [&](Component&) {
    if (!state || !size) throw std::invalid_argument("null argument");
    *size = fmu::Slave::serialize(*static_cast<const fmu::Slave::State*>(state)).size();
    return fmi2OK;
  });
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte bytes[], size_t size) {
  return guarded(c, "fmi2SerializeFMUstate", kAnyLive, [&](Component&) {
    if (!state || !bytes) throw std::invalid_argument("null argument");
    const std::vector<char> data = fmu::Slave::serialize(*static_cast<const fmu::Slave::State*>(state));
    if (size < data.size())
      throw std::invalid_argument("the buffer has " + std::to_string(size) + " bytes, the state needs " +
                                  std::to_string(data.size()));
    std::copy(data.begin(), data.end(), bytes);
    return fmi2OK;
  });
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte bytes[], size_t size, fmi2FMUstate* state) {
  return guarded(c, "fmi2DeSerializeFMUstate", kAnyLive, [&](Component&) {
    if (!state) throw std::invalid_argument("null FMUstate pointer");
    fmu::Slave::State s = fmu::Slave::deserialize(bytes, size);
    delete static_cast<fmu::Slave::State*>(*state);
    *state = new fmu::Slave::State(std::move(s));
    return fmi2OK;
  });
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2ValueReference[],
                                        size_t, const fmi2Real[], fmi2Real[]) {
  return unsupported(c, "fmi2GetDirectionalDerivative", "providesDirectionalDerivative = false");
}

// --- Co-Simulation ---------------------------------------------------------------------

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2Integer[],
                                       const fmi2Real[]) {
  return unsupported(c, "fmi2SetRealInputDerivatives", "canInterpolateInputs = false (inputs are held)");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[], size_t, const fmi2Integer[],
                                        fmi2Real[]) {
  return unsupported(c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder = 0");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint, fmi2Real communicationStepSize,
                      fmi2Boolean /*noSetFMUStatePriorToCurrentPoint*/) {
  return guarded(c, "fmi2DoStep", StepComplete, [&](Component& comp) {
    try {
      comp.slave.do_step(currentCommunicationPoint, communicationStepSize);
    } catch (const simmodheli::SolverError& e) {
      // CVODE could not complete the step: the Simulator is back at the start of the step
      // (Simulator::step rolls back), so the outputs and fmi2LastSuccessfulTime are those of
      // the end of the last completed communication step; the log says where CVODE stopped.
      // The master may restore a saved state and retry with a smaller step, or stop.
      comp.last_successful_time = comp.slave.time();
      comp.last_step = fmi2Discard;
      comp.phase = StepFailed;
      comp.log(fmi2Discard, "logStatusDiscard",
               "fmi2DoStep from t = " + std::to_string(currentCommunicationPoint) + " s by " +
                   std::to_string(communicationStepSize) + " s: " + e.what());
      return fmi2Discard;
    }
    if (!comp.slave.info().empty()) comp.log(fmi2OK, "logEvents", comp.slave.info());
    comp.last_successful_time = comp.slave.time();
    comp.last_step = fmi2OK;
    return fmi2OK;
  });
}

fmi2Status fmi2CancelStep(fmi2Component c) {
  return unsupported(c, "fmi2CancelStep", "doStep is synchronous (canRunAsynchronuously = false)");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status* value) {
  return guarded(c, "fmi2GetStatus", StepComplete | StepFailed | Terminated, [&](Component& comp) {
    if (s != fmi2DoStepStatus || !value) throw std::invalid_argument("only fmi2DoStepStatus is a Status");
    *value = comp.last_step;
    return fmi2OK;
  });
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real* value) {
  return guarded(c, "fmi2GetRealStatus", StepComplete | StepFailed | Terminated, [&](Component& comp) {
    if (s != fmi2LastSuccessfulTime || !value) throw std::invalid_argument("only fmi2LastSuccessfulTime is a Real");
    *value = comp.last_successful_time;
    return fmi2OK;
  });
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind, fmi2Integer*) {
  return unsupported(c, "fmi2GetIntegerStatus", "no Integer status is defined");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean* value) {
  return guarded(c, "fmi2GetBooleanStatus", StepComplete | StepFailed | Terminated, [&](Component& comp) {
    if (s != fmi2Terminated || !value) throw std::invalid_argument("only fmi2Terminated is a Boolean");
    // After a failed step the slave cannot go on without a restored state.
    *value = comp.phase == StepFailed ? fmi2True : fmi2False;
    return fmi2OK;
  });
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String* value) {
  return guarded(c, "fmi2GetStringStatus", StepComplete | StepFailed | Terminated, [&](Component&) {
    if (s != fmi2PendingStatus || !value) throw std::invalid_argument("only fmi2PendingStatus is a String");
    *value = "";
    return fmi2OK;
  });
}

}  // extern "C"
