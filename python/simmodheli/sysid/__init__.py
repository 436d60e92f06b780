"""System identification: excitation signals, sweep flights, frequency responses with
coherence, low-order equivalent systems and physical-parameter fits with error bounds
(docs/sysid.md); the model against identified helicopters (docs/validation.md)."""
from .record import FlightRecord
from .signals import (MultisineDesign, chirp, chirp_dwell, chirp_frequency, chirp_phase, doublet,
                      input_3211, multisine, multisine_design, relative_peak_factor)
from .frequency_response import FrequencyResponse, frequency_response, model_response
from .cost import cost_frequencies, tischler_cost, tischler_residuals
from .loes import LoesFit, fit_transfer_function
from .flight import ACCELERATIONS, MEASURED_STATES, command_name, excitation_name, specific_force, sweep_flight
from .replay import replay
from .fit import (ON_AXIS, FitError, FitResult, coherent_band, fit, frequency_responses, verify)
from .swashplate import SwashplateMapping
from .logs import read_log
from .log_check import Finding, LogCheck, check_log
from .handling import Bandwidth, bandwidth, froude_scale
from .hybrid import HybridModel, IdentifiedHelicopter, identified_models, load_identified, reduce_to_hybrid
from .validation import Validation, fit_to_identified, validate

__all__ = ["FlightRecord",
           "chirp", "chirp_frequency", "chirp_phase", "chirp_dwell", "multisine", "multisine_design",
           "MultisineDesign", "relative_peak_factor", "input_3211", "doublet",
           "frequency_response", "FrequencyResponse", "model_response",
           "tischler_cost", "tischler_residuals", "cost_frequencies",
           "fit_transfer_function", "LoesFit",
           "sweep_flight", "excitation_name", "command_name", "specific_force", "MEASURED_STATES", "ACCELERATIONS",
           "replay", "fit", "FitResult", "FitError", "verify", "frequency_responses", "coherent_band", "ON_AXIS",
           "SwashplateMapping", "read_log", "check_log", "LogCheck", "Finding",
           "bandwidth", "froude_scale", "Bandwidth",
           "HybridModel", "IdentifiedHelicopter", "identified_models", "load_identified", "reduce_to_hybrid",
           "validate", "Validation", "fit_to_identified"]
