"""``simmodheli sweep`` and ``simmodheli identify``: a virtual sweep flight written in the
flight-record CSV schema with its figures, and the identification of an airframe's
parameters from flight records (frequency-response figures with coherence and the fitted
model overlaid, the fitted TOML preset, report.md). docs/sysid.md describes both.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from .common import add_preset, load_airframe, output_folder, pyplot, save_figure

ACTUATORS = ("theta0", "theta1c", "theta1s", "theta0t")
#: Sensor noise of a virtual sweep (1 sigma): 0.3 deg/s on the rates, 0.1 deg on the
#: attitude, 2 cm/s on the velocities, 0.05 m/s^2 on the accelerometer.
DEFAULT_NOISE = {"p": 0.005, "q": 0.005, "r": 0.005, "phi": 0.002, "theta": 0.002, "psi": 0.002,
                 "u": 0.02, "v": 0.02, "w": 0.02, "ax": 0.05, "ay": 0.05, "az": 0.05}


COMMANDS = {"sweep": "a virtual sweep flight in the flight-record CSV schema, with figures",
            "identify": "fit airframe parameters to flight records (TOML, report.md, figures)"}


def add_parsers(sub) -> None:
    p = sub.add_parser("sweep", description="A closed-loop sweep flight: the LQ controller holds the trim while an "
                                   "exponential chirp (ArduPilot SystemID's) is added to one actuator after "
                                   "the controller; one flight per --axis, each written as sweep_<axis>.csv "
                                   "(the flight-record schema), with the time histories and the estimated "
                                   "frequency responses against the model's.")
    add_preset(p)
    p.add_argument("--axis", action="append", choices=ACTUATORS, required=True,
                   help="the excited actuator; repeat for sequential flights on several axes")
    p.add_argument("--speed", type=float, default=0.0, help="trim speed [m/s] (default 0: hover)")
    p.add_argument("--duration", type=float, default=60.0, help="the sweep's length [s] (SID_T_REC, default 60)")
    p.add_argument("--magnitude-deg", type=float, default=1.0, help="the chirp's amplitude [deg] (default 1)")
    p.add_argument("--f-start", type=float, default=0.1, help="start frequency [Hz] (default 0.1)")
    p.add_argument("--f-stop", type=float, default=8.0, help="stop frequency [Hz] (default 8)")
    p.add_argument("--fade", type=float, default=None, metavar="S",
                   help="fade-in and fade-out [s] (default: 10 %% of the duration, at most 5 s)")
    p.add_argument("--rate-hz", type=float, default=50.0, help="the controller's and the record's rate (default 50)")
    p.add_argument("--gusts", type=float, default=None, metavar="W20",
                   help="Dryden turbulence for the wind W20 [m/s] at 20 ft (default: calm)")
    p.add_argument("--no-noise", action="store_true", help="no sensor noise (default: typical IMU noise)")
    p.add_argument("--seed", type=int, default=None, help="seed of the noise and the gusts")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("identify", description="Identify the free parameters of an airframe from flight records in the "
                                   "flight-record CSV schema (simmodheli sweep writes them) or from ArduPilot "
                                   ".bin and PX4 .ulg logs (with --mapping): frequency "
                                   "responses with coherence against the model's from its exact "
                                   "linearization (or output error in the time domain), Cramer-Rao bounds, "
                                   "the fitted partial TOML preset and report.md.")
    p.add_argument("logs", nargs="+", metavar="LOG",
                   help="flight records: the CSV schema (simmodheli sweep's), or logs that read_log reads")
    add_preset(p)
    p.add_argument("--free", required=True, help="comma-separated parameter names to fit (and input_delay)")
    p.add_argument("--domain", choices=("frequency", "time"), default="frequency",
                   help="fit the frequency responses (default) or the time histories")
    p.add_argument("--f-min", type=float, default=None, help="lowest frequency fitted [Hz]")
    p.add_argument("--f-max", type=float, default=None, help="highest frequency fitted [Hz]")
    p.add_argument("--mapping", default=None, metavar="FILE.toml",
                   help="for ArduPilot .bin and PX4 .ulg logs: the swashplate mapping from the servo outputs "
                        "to blade pitch (SwashplateMapping.to_toml's format; docs/flight_logs.md)")
    p.add_argument("--speed", type=float, default=None, metavar="M_S",
                   help="for .bin and .ulg logs: the trim speed of the flight [m/s] (default 0: hover)")
    p.add_argument("--input-hold", type=float, default=None, metavar="S",
                   help="for .bin and .ulg logs: the interval over which the servo outputs are held [s] "
                        "(the loop's period), for the zero-order-hold correction")
    p.add_argument("--sysid-run", type=int, default=None, metavar="K",
                   help="for .bin logs: which SystemID run of each log (0: the first)")
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=cmd_identify)


def _heli(args):
    from ..helicopter import Helicopter

    return Helicopter(load_airframe(args.preset))


def cmd_sweep(args: argparse.Namespace) -> int:
    from .. import control, sysid, wind

    for name, v in (("--duration", args.duration), ("--magnitude-deg", args.magnitude_deg),
                    ("--f-start", args.f_start), ("--f-stop", args.f_stop), ("--rate-hz", args.rate_hz)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} {v:g}: must be a positive number")
    if args.duration > 3600:
        raise ValueError(f"--duration {args.duration:g}: at most 3600 s")
    if not math.isfinite(args.speed):
        raise ValueError(f"--speed {args.speed}: not a number")
    heli = _heli(args)
    tp = heli.trim(speed=args.speed)
    ctrl = control.design_lq(heli, tp, rate_hz=args.rate_hz)
    noise = None if args.no_noise else dict(DEFAULT_NOISE)
    gusts = (None if args.gusts is None else
             wind.DrydenTurbulence.low_altitude(airspeed=max(args.speed, 1.0), altitude=10.0, wind_20ft=args.gusts))
    with output_folder(args.out, "sweep") as folder:
        args._folder = folder
        records = []
        for k, axis in enumerate(args.axis):
            rec = sysid.sweep_flight(heli, ctrl, axis, trim=tp, duration=args.duration,
                                     magnitude=math.radians(args.magnitude_deg), f_start_hz=args.f_start,
                                     f_stop_hz=args.f_stop, t_fade_in=args.fade, t_fade_out=args.fade,
                                     noise=noise, wind=gusts,
                                     seed=None if args.seed is None else args.seed + k)
            rec.metadata["preset"] = str(args.preset)
            rec.to_csv(folder.staging / f"sweep_{axis}.csv")
            records.append(rec)
            print(f"sweep {axis}: {rec.t.size} samples at {1 / rec.sample_time:g} Hz", file=sys.stderr)
        _sweep_figures(heli, tp, records, args.axis, folder.staging)
        summary = ["# Sweep flights", "", f"Preset `{args.preset}`, trim at {args.speed:g} m/s, chirp "
                   f"{args.magnitude_deg:g} deg from {args.f_start:g} to {args.f_stop:g} Hz over "
                   f"{args.duration:g} s, {'no' if noise is None else 'typical'} sensor noise"
                   f"{'' if gusts is None else f', Dryden gusts W20 = {args.gusts:g} m/s'}.", ""]
        summary += [f"- `sweep_{a}.csv`: {r.t.size} samples, channels {', '.join(r.names)}"
                    for a, r in zip(args.axis, records)]
        (folder.staging / "summary.md").write_text("\n".join(summary) + "\n")
    print(folder.report())
    return 0


def _sweep_figures(heli, tp, records, axes, out: Path) -> None:
    from .. import sysid

    plt = pyplot()
    for axis, rec in zip(axes, records):
        fig, ax = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
        ax[0].plot(rec.t, np.degrees(rec[sysid.excitation_name(axis)]), lw=0.6)
        ax[0].set_ylabel(f"excitation {axis} [deg]")
        ax[1].plot(rec.t, np.degrees(rec[axis]), lw=0.6)
        ax[1].set_ylabel(f"{axis} [deg]")
        out_name = sysid.ON_AXIS[axis]
        ax[2].plot(rec.t, rec[out_name], lw=0.6)
        ax[2].set_ylabel(f"{out_name} [{rec.unit(out_name)}]")
        ax[2].set_xlabel("t [s]")
        fig.tight_layout()
        save_figure(fig, out / f"sweep_{axis}.png")
    lin = heli.linearize(tp)
    pairs = [(sysid.ON_AXIS[a], a) for a in axes]
    inputs = list(axes) if len(axes) < 4 else list(ACTUATORS)
    for (cond, fr) in sysid.frequency_responses(records, inputs, sorted({o for o, _ in pairs})):
        for o, i in pairs:
            fig = fr[o, i].plot(model=lin)
            fig.suptitle(f"{o}/{i} at {tp.condition['speed']:g} m/s: the sweep flights against the model")
            save_figure(fig, out / f"response_{o}_{i}.png")


def cmd_identify(args: argparse.Namespace) -> int:
    from .. import sysid

    mapping = None if args.mapping is None else sysid.SwashplateMapping.from_toml(args.mapping)  # read once
    records = [_read(sysid, p, args, mapping) for p in args.logs]  # CSV, ArduPilot .bin or PX4 .ulg by extension
    heli = _heli(args)
    f_min = None if args.f_min is None else float(args.f_min)
    f_max = None if args.f_max is None else float(args.f_max)
    with output_folder(args.out, "identify", last=("report.md",)) as folder:
        args._folder = folder
        base = args.preset if not str(args.preset).lower().endswith(".toml") else None
        res = sysid.fit(heli, records, args.free, domain=args.domain, f_min_hz=f_min, f_max_hz=f_max,
                        base=base, progress=sys.stderr.isatty())
        if res.base is not None:
            res.to_toml(folder.staging / "fitted.toml")
        if args.domain == "frequency":
            _identify_figures(heli, res, records, folder.staging, f_min, f_max)
        (folder.staging / "report.md").write_text(res.report())
    print(repr(res))
    print(folder.report())
    return 0 if res.success else 1


def _read(sysid, path, args, mapping):
    """A flight record: a CSV as written; a .bin or .ulg through the mapping, at the trim
    speed given (a log says nothing of the flight condition the model is trimmed at)."""
    if Path(path).suffix.lower() == ".csv":
        given = [f"--{k.replace('_', '-')}" for k in ("mapping", "speed", "input_hold", "sysid_run")
                 if getattr(args, k) is not None]
        if given:
            raise ValueError(f"{path}: a flight-record CSV holds its inputs and trim already; "
                             f"{', '.join(given)} are for .bin and .ulg logs")
        return sysid.read_log(path)
    if mapping is None:
        raise ValueError(f"{path}: a .bin or .ulg log needs --mapping FILE.toml (the servo outputs to blade "
                         "pitch: docs/flight_logs.md)")
    options = {"trim": {"speed": 0.0 if args.speed is None else float(args.speed)}}
    if args.input_hold is not None:
        options["input_hold_s"] = float(args.input_hold)
    if args.sysid_run is not None:
        options["sysid_run"] = int(args.sysid_run)
    if args.preset and not str(args.preset).lower().endswith(".toml"):
        options["preset"] = str(args.preset)
    return sysid.read_log(path, mapping=mapping, **options)


def _identify_figures(heli, res, records, out: Path, f_min, f_max) -> None:
    from .. import sysid
    from ..sysid.fit import estimation_outputs

    pyplot()  # the Agg backend, before FrequencyResponse.plot imports pyplot

    pairs = res.responses
    outputs = estimation_outputs(pairs, res.inputs)
    for g, (cond, fr) in enumerate(sysid.frequency_responses(records, res.inputs, outputs,
                                                           f_min_hz=f_min, f_max_hz=f_max)):
        lin0 = heli.linearize(heli.trim(**cond))
        lin1 = res.heli.linearize(res.heli.trim(**cond))
        for o, i in pairs:
            fig = fr[o, i].plot(model={"initial": lin0, "fitted": lin1})
            fig.suptitle(f"{o}/{i} at {cond['speed']:g} m/s: the flight records, the initial and the fitted model")
            save_figure(fig, out / f"fit_{g}_{o}_{i}.png")
