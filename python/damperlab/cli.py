"""The ``damperlab`` command line: a thin layer over the library.

Verbs:
  check SHEET.toml                                    validate a build sheet
  simulate SHEET.toml --protocol NAME --out DIR      the virtual bench, analysed like a lab
  simulate SHEET.toml --input RECORD --out DIR       replay a measured record through a model
  analyze DATA... --protocol auto|NAME --out DIR     analyse measured dyno files
  protocol NAME --out drive.csv                      a drive signal for a real rig
  modes VEHICLE.toml                                 natural frequencies and mode shapes
  road --class B --length 2000 --out road.csv        an ISO 8608 road profile
  ride VEHICLE.toml --road B --speeds 10:80:10 --out DIR   ride comfort against speed
  demo [--out DIR]                                   the bundled examples through a standard VDA
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from damperlab.errors import SheetError
from damperlab.units import UnitError, parse_quantity

#: VDA-style shortcuts and the generator options they set.
_SHORTCUTS = {
    "amplitude": "amplitude_m",
    "speeds": "speeds_m_s",
    "cycles": "cycles",
    "evaluate": "evaluate",
    "sample_rate": "sample_rate_Hz",
}


def _speeds(text: str) -> list[float]:
    try:
        return [parse_quantity(s, "m/s", "m/s") for s in text.split(",") if s.strip()]
    except UnitError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def _amplitude(text: str) -> float:
    try:
        return parse_quantity(text, "mm", "m")
    except UnitError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def _rig(args: argparse.Namespace):
    from dataclasses import fields

    from damperlab.options import parse_options
    from damperlab.protocols.rig import RigLimits

    defaults = {f.name: f.default for f in fields(RigLimits)}
    return RigLimits(**parse_options(args.rig, defaults))


def _unit_options(unit, args: argparse.Namespace) -> dict[str, Any]:
    """Generator options from ``--opt`` and the VDA-style shortcuts."""
    from damperlab.options import parse_options

    known = {k: o.default for k, o in unit.options.items()}
    opts = parse_options(args.opt, known)
    for attr, key in _SHORTCUTS.items():
        value = getattr(args, attr, None)
        if value is None:
            continue
        if key not in known:
            raise ValueError(f"--{attr.replace('_', '-')}: protocol '{unit.name}' has no {key}")
        opts[key] = value
    return opts


def _print_problems(e: SheetError) -> None:
    print(f"{e.source}: invalid, {len(e.problems)} problem(s)", file=sys.stderr)
    for p in e.problems:
        print(f"  {p}", file=sys.stderr)


def cmd_check(args: argparse.Namespace) -> int:
    from damperlab.sheet import load_sheet

    try:
        sheet = load_sheet(args.sheet)
    except SheetError as e:
        if args.json:
            print(json.dumps({"valid": False, "problems": [str(p) for p in e.problems]}, indent=2))
        else:
            _print_problems(e)
        return 1
    if args.json:
        print(json.dumps({"valid": True, "damper": sheet.name, "model": sheet.model_kind}))
    else:
        print(f"{args.sheet}: valid ({sheet.model_kind} model '{sheet.name}')")
    return 0


def _print_run(written, results, as_json: bool) -> None:
    if as_json:
        print(json.dumps(written.summary, indent=2))
        return
    files = sorted(p.name for p in written.folder.iterdir() if not p.name.startswith("."))
    print(f"wrote {written.folder}/: " + ", ".join(files))
    for r in results:
        frame = r.to_frame()
        print(f"\n{r.name}:")
        print(frame.to_string(index=False, max_rows=10, float_format=lambda v: f"{v:.4g}"))


def _analyse_record(record, protocol: str, opts_pairs: Sequence[str] | None):
    """Segments and analyses a (measured or replayed) record: (unit, record, results)."""
    from damperlab.options import parse_options
    from damperlab.protocols import registry

    name = protocol
    if protocol == "auto":
        name, _scores = registry.detect(record)
    unit = registry.get_unit(name)
    opts = parse_options(opts_pairs, {k: o.default for k, o in unit.options.items()})
    params = {**unit.resolve_options({}), **(record.metadata.get("protocol_parameters") or {})}
    params.update(opts)
    record.metadata["protocol_parameters"] = params
    record.metadata["protocol"] = name
    segmented = unit.segment(record).apply(record)
    return unit, segmented, unit.analyse(segmented)


def _import_args(args: argparse.Namespace) -> dict[str, Any]:
    from damperlab.io import parse_const, parse_map, parse_units

    return {
        "map": parse_map(args.map) or None,
        "units": parse_units(args.unit) or None,
        "rate": args.rate,
        "const": parse_const(args.const) or None,
        "remove_offsets": _offsets(args.remove_offset),
        "derive_velocity": None if args.derive_velocity == "none" else args.derive_velocity,
        "cutoff_Hz": args.cutoff,
    }


def _offsets(items: Sequence[str] | None) -> list[str] | dict[str, str | float]:
    """``--remove-offset force`` (the importer's default method for the channel),
    ``--remove-offset force=12.5`` (N) or ``--remove-offset force=mean``."""
    pairs = [item.partition("=") for item in items or []]
    if all(not how for _name, _, how in pairs):
        return [name.strip() for name, _, _ in pairs]
    out: dict[str, str | float] = {}
    for name, _, how in pairs:
        if not how:
            raise ValueError(
                f"--remove-offset {name}: give every channel a method or value when one has one"
            )
        try:
            out[name.strip()] = float(how)
        except ValueError:
            out[name.strip()] = how.strip()
    return out


def cmd_simulate(args: argparse.Namespace) -> int:
    from damperlab.bench import run
    from damperlab.output.run_folder import write_run
    from damperlab.protocols import load_protocol, registry
    from damperlab.sheet import load_sheet

    sheet = load_sheet(args.sheet)
    if args.input:
        from damperlab.io import read_record
        from damperlab.replay import replay

        imported = read_record(args.input, **_import_args(args))
        for w in imported.warnings:
            print(f"warning: {w}", file=sys.stderr)
        record = replay(sheet, imported.record, solver=args.solver)
        record.metadata["damper"] = sheet.name
        _unit, record, results = _analyse_record(record, args.protocol, args.opt)
    else:
        rig = _rig(args)
        if args.protocol.endswith(".toml"):
            protocol = load_protocol(args.protocol)
            unit = registry.get_unit(protocol.name)
        else:
            unit = registry.get_unit(args.protocol)
            protocol = unit.generate(_unit_options(unit, args), rig)
        for skipped in protocol.skipped:
            print(f"skipped: {skipped}", file=sys.stderr)
        record = run(sheet, protocol, solver=args.solver, progress=not args.no_progress, rig=rig)
        for w in record.metadata.get("rig_warnings", []):
            print(f"warning: {w}", file=sys.stderr)
        results = unit.analyse(record)
    written = write_run(args.out, record, results, sheet_text=sheet.text)
    _print_run(written, results, args.json)
    return 0


def cmd_analyze(args: argparse.Namespace) -> int:
    from damperlab.io import read_manifest_records, read_record
    from damperlab.output.run_folder import write_run

    if args.manifest:
        imported = read_manifest_records(args.manifest)
    elif args.data:
        imported = [read_record(p, **_import_args(args)) for p in args.data]
    else:
        raise ValueError("analyze needs DATA files or --manifest runs.toml")
    out = Path(args.out)
    summaries = []
    for k, imp in enumerate(imported):
        for w in imp.warnings:
            print(f"warning: {w}", file=sys.stderr)
        record = imp.record
        _unit, record, results = _analyse_record(record, args.protocol, args.opt)
        source = Path(str(record.metadata.get("source_file", record.metadata.get("source", k))))
        folder = out if len(imported) == 1 else out / (source.stem or f"record{k}")
        written = write_run(folder, record, results)
        summaries.append(written.summary)
        if not args.json:
            _print_run(written, results, False)
    if args.json:
        print(json.dumps(summaries[0] if len(summaries) == 1 else summaries, indent=2))
    return 0


def cmd_protocol(args: argparse.Namespace) -> int:
    from damperlab.output.atomic import atomic_write_with
    from damperlab.protocols import registry

    unit = registry.get_unit(args.name)
    protocol = unit.generate(_unit_options(unit, args), _rig(args))
    drive = protocol.generate()
    import numpy as np

    cols = [drive.time, drive.displacement, drive.velocity]
    head = ["time[s]", "displacement[m]", "velocity[m/s]"]
    if drive.control is not None:
        cols.append(drive.control)
        head.append("current[A]")
    for name, values in drive.extra_controls.items():
        cols.append(values)
        head.append(f"{name}[-]")
    data = np.column_stack(cols)

    def write(f) -> None:
        f.write((",".join(head) + "\n").encode())
        np.savetxt(f, data, delimiter=",", fmt="%.10g")

    atomic_write_with(args.out, write)
    for skipped in protocol.skipped:
        print(f"skipped: {skipped}", file=sys.stderr)
    print(
        f"wrote {args.out}: protocol '{protocol.name}', {len(drive.time)} samples at "
        f"{protocol.sample_rate_Hz:g} Hz, {protocol.duration_s:.1f} s; stroke "
        f"{drive.displacement.min() * 1e3:.2f} to {drive.displacement.max() * 1e3:.2f} mm, "
        f"peak speed {np.abs(drive.velocity).max():.4g} m/s"
    )
    return 0


def _records(args: argparse.Namespace) -> list:
    """The records of ``--data FILES...`` or ``--manifest runs.toml``, warnings printed."""
    from damperlab.io import read_manifest_records, read_record

    if args.manifest:
        imported = read_manifest_records(args.manifest)
    elif args.data:
        imported = [read_record(p, **_import_args(args)) for p in args.data]
    else:
        raise ValueError(f"{args.verb} needs --data FILES or --manifest runs.toml")
    for imp in imported:
        for w in imp.warnings:
            print(f"warning: {w}", file=sys.stderr)
    return [imp.record for imp in imported]


def cmd_fit(args: argparse.Namespace) -> int:
    from damperlab.identify import fit, write_fit

    free = [k.strip() for item in args.free or [] for k in item.split(",") if k.strip()]
    result = fit(args.model, _records(args), init=args.init, free=free or None)
    write_fit(args.out, result)
    summary = result.to_summary()
    if args.json:
        print(json.dumps(summary["metrics"], indent=2))
    else:
        print(result.to_frame().to_string(index=False, max_rows=60))
        print(f"converged: {result.converged}; wrote {args.out}/")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from damperlab.identify import compare
    from damperlab.sheet import load_sheet

    sheet = load_sheet(args.sheet)
    records = _records(args)
    if len(records) != 1:
        raise ValueError("compare takes one record (--data FILE)")
    result = compare(sheet, records[0])
    doc = {"metrics": dict(result.metrics)}
    print(
        json.dumps(doc, indent=2)
        if args.json
        else "\n".join(f"{k:>18s}: {v:.5g}" for k, v in doc["metrics"].items())
    )
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from damperlab.output.atomic import atomic_write_bytes, atomic_write_text
    from damperlab.plots.style import figure_to_png
    from damperlab.protocols import registry
    from damperlab.sheet import load_sheet
    from damperlab.tuning import parse_vary_option, study

    sheet = load_sheet(args.sheet)
    variations = dict(parse_vary_option(v) for v in args.vary)
    unit = registry.get_unit(args.protocol)
    result = study(sheet, variations, args.protocol, _unit_options(unit, args))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary = result.to_summary()
    atomic_write_text(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    atomic_write_text(out / "variants.csv", result.to_frame().to_csv(index=False))
    for name, fig in result.figures().items():
        atomic_write_bytes(out / name, figure_to_png(fig))
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(result.to_frame().to_string(index=False, max_rows=30))
        print(f"wrote {out}/")
    return 0


def cmd_valve(args: argparse.Namespace) -> int:
    from damperlab.output.atomic import atomic_write_bytes
    from damperlab.plots.style import figure_to_png
    from damperlab.valve import load_valve, parse_dp_list, solve_valve

    result = solve_valve(load_valve(args.stack), parse_dp_list(args.dp))
    print(result.to_json() if args.json else result.to_text())
    if args.plot:
        atomic_write_bytes(args.plot, figure_to_png(result.figures()["shim_stack.png"]))
    return 0


def cmd_export_fmu(args: argparse.Namespace) -> int:
    from damperlab.fmu import export_fmu

    path = export_fmu(args.sheet, args.output, fmi_version=args.fmi, step=args.step)
    print(f"wrote {path}: FMI {args.fmi} co-simulation, communication step {args.step:g} s")
    return 0


def cmd_modes(args: argparse.Namespace) -> int:
    from damperlab.vehicle import modes

    result = modes(args.vehicle)
    print(result.dumps() if args.json else result.table())
    return 0


def cmd_road(args: argparse.Namespace) -> int:
    from damperlab import road

    profile = road.generate(
        args.road_class,
        args.length,
        args.step,
        args.seed,
        two_tracks=args.two_tracks,
        coherence=args.coherence,
        track_width=args.track_width,
    )
    road.write_csv(args.out, profile)
    print(
        f"wrote {args.out}: ISO 8608 class {args.road_class}, {args.length:g} m every "
        f"{args.step:g} m, seed {args.seed}, {profile.n_tracks} track(s)"
    )
    return 0


def cmd_ride(args: argparse.Namespace) -> int:
    from damperlab.output.atomic import atomic_write_bytes, atomic_write_text
    from damperlab.plots.style import figure_to_png
    from damperlab.vehicle.ride import parse_speeds, plot_ride, ride

    replacements: dict[str, str] = {}
    for item in args.damper or []:
        if "=" not in item:
            raise ValueError(f"--damper {item}: must be NAME=SHEET.toml")
        name, sheet = item.split("=", 1)
        replacements[name.strip()] = sheet.strip()
    # The vehicle as built, and with the replaced dampers: one line each in the figure.
    variants: dict[str, dict[str, str] | None] = {"as built": None}
    if replacements:
        label = ", ".join(f"{n}={Path(s).stem}" for n, s in replacements.items())
        variants[label] = replacements
    speeds = parse_speeds(args.speeds)
    results = {
        label: ride(
            args.vehicle,
            args.road,
            speeds,
            duration_s=args.duration,
            seed=args.seed,
            dampers=dampers,
        )
        for label, dampers in variants.items()
    }
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary = {label: r.to_json() for label, r in results.items()}
    atomic_write_text(out / "ride.json", json.dumps(summary, indent=2) + "\n")
    for k, r in enumerate(results.values()):
        name = "ride.csv" if k == 0 else f"ride_{k}.csv"
        atomic_write_text(out / name, r.to_frame().to_csv(index=False))
    atomic_write_bytes(out / "ride.png", figure_to_png(plot_ride(results)))
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        for label, r in results.items():
            print(f"{label}:")
            print(
                r.to_frame().iloc[:, :5].to_string(index=False, float_format=lambda v: f"{v:.4g}")
            )
        print(f"wrote {out}/: ride.json, ride.csv, ride.png")
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from damperlab.demo import run_demo

    entries = run_demo(args.out, progress=not args.no_progress)
    for e in entries:
        v, f = e.result.rebound_curve()
        print(
            f"{e.name:<40s} {e.model:<9s} rebound {f[-1]:8.0f} N at {v[-1]:.2f} m/s"
            f" -> {e.folder}/report.html"
        )
    print(f"index: {Path(args.out) / 'report.html'}")
    return 0


def _add_protocol_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--opt",
        action="append",
        metavar="KEY=VALUE",
        help="protocol option in SI, e.g. --opt hold_s=10 --opt speeds_m_s=0.001,0.002",
    )
    p.add_argument(
        "--rig",
        action="append",
        metavar="KEY=VALUE",
        help="rig limit, e.g. --rig stroke_max_m=0.08 --rig velocity_max_m_s=3",
    )
    p.add_argument("--amplitude", type=_amplitude, help="amplitude, e.g. 40mm (bare number: mm)")
    p.add_argument("--speeds", type=_speeds, help="peak speeds, e.g. 0.055,0.1,0.3 (m/s)")
    p.add_argument("--cycles", type=int, help="full cycles per speed")
    p.add_argument("--evaluate", type=int, help="cycle evaluated (1-based; default the last)")
    p.add_argument("--sample-rate", type=float, help="sample rate, Hz")


def _add_import_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--map", action="append", metavar="CHANNEL=COLUMN", help="column by name or 0-based index"
    )
    p.add_argument(
        "--unit",
        action="append",
        metavar="CHANNEL=UNIT",
        help="unit of a column, e.g. displacement=mm",
    )
    p.add_argument("--rate", type=float, help="sample rate, Hz, when the file has no time column")
    p.add_argument(
        "--remove-offset",
        action="append",
        metavar="CHANNEL[=METHOD]",
        help="remove an offset: displacement (centre of range), force (mean), or CHANNEL=VALUE",
    )
    p.add_argument(
        "--derive-velocity",
        choices=("auto", "fft", "savgol", "none"),
        default="auto",
        help="velocity from displacement when not measured (auto: FFT)",
    )
    p.add_argument("--cutoff", type=float, help="low-pass cut-off of the FFT derivative, Hz")
    p.add_argument(
        "--const",
        action="append",
        metavar="CHANNEL=VALUE",
        help="constant channel, e.g. current=0.5",
    )


def build_parser() -> argparse.ArgumentParser:
    from damperlab import __version__
    from damperlab.protocols import registry

    protocols = ", ".join(registry.names())
    parser = argparse.ArgumentParser(
        prog="damperlab",
        description="Engineering toolkit for automotive shock absorbers.",
    )
    parser.add_argument("--version", action="version", version=f"damperlab {__version__}")
    sub = parser.add_subparsers(dest="verb", required=True, metavar="VERB")

    p = sub.add_parser("check", help="validate a build sheet")
    p.add_argument("sheet", help="build sheet (.toml)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("simulate", help="run a build sheet through a protocol on the virtual bench")
    p.add_argument("sheet", help="build sheet (.toml)")
    p.add_argument("--protocol", default="vda", help=f"{protocols}, or a protocol .toml file")
    p.add_argument("--input", help="replay this measured record instead of a protocol")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--json", action="store_true", help="print summary.json to stdout")
    p.add_argument(
        "--solver", default="auto", choices=("auto", "rk4", "dopri5", "radau5"), help="solver"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    _add_protocol_options(p)
    _add_import_options(p)
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("analyze", help="analyse measured records the way a damper lab does")
    p.add_argument("data", nargs="*", help="record files (CSV/TSV/text, .mat, .parquet)")
    p.add_argument("--manifest", help="runs.toml listing the records")
    p.add_argument("--protocol", default="auto", help=f"auto, {protocols}")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--json", action="store_true", help="print summary.json to stdout")
    p.add_argument("--opt", action="append", metavar="KEY=VALUE", help="analysis option in SI")
    _add_import_options(p)
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser("protocol", help="export a protocol's drive signal for a real rig")
    p.add_argument("name", help=protocols)
    p.add_argument("--out", required=True, help="drive file (.csv)")
    _add_protocol_options(p)
    p.set_defaults(func=cmd_protocol)

    p = sub.add_parser("fit", help="identify a model's parameters from test records")
    p.add_argument("model", help="model kind: quadrant, adjustable, bouc_wen, or any with --init")
    p.add_argument("--data", nargs="+", help="record files")
    p.add_argument("--manifest", help="runs.toml listing the records")
    p.add_argument("--init", help="build sheet with the starting values")
    p.add_argument("--free", action="append", metavar="KEY,...", help="key paths to fit")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--json", action="store_true", help="print the metrics per record and overall")
    _add_import_options(p)
    p.set_defaults(func=cmd_fit)

    p = sub.add_parser("compare", help="replay a record through a model and rate the fit")
    p.add_argument("sheet", help="build sheet (.toml)")
    p.add_argument("--data", nargs="+", help="one record file")
    p.add_argument("--manifest", help="runs.toml with one record")
    p.add_argument("--json", action="store_true", help="print the metrics as JSON")
    _add_import_options(p)
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("sweep", help="virtual tuning: overlay the curves of build-sheet variants")
    p.add_argument("sheet", help="build sheet (.toml)")
    p.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="KEY=CHANGES",
        help="e.g. piston.rebound.bleed.holes=-50%%,0,+50%% (several: the full grid)",
    )
    p.add_argument("--protocol", default="sweep", help="vda, advanced-vda or sweep")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    _add_protocol_options(p)
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("valve", help="shim-stack deflection, contact forces, lift and flow area")
    p.add_argument("stack", help="valve sheet (.toml)")
    p.add_argument("--dp", required=True, help="pressure differences, Pa, e.g. 1e5,5e5,1e6")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.add_argument("--plot", metavar="FILE", help="draw the deflected stack to a PNG")
    p.set_defaults(func=cmd_valve)

    p = sub.add_parser("export-fmu", help="export a damper as an FMU (FMI 2.0/3.0 co-simulation)")
    p.add_argument("sheet", help="build sheet (.toml)")
    p.add_argument("-o", "--output", required=True, help="FMU file to write (.fmu)")
    p.add_argument("--fmi", type=int, choices=(2, 3), default=2, help="FMI version (default 2)")
    p.add_argument("--step", type=float, default=1e-3, help="default communication step, s")
    p.set_defaults(func=cmd_export_fmu)

    p = sub.add_parser("modes", help="natural frequencies and mode shapes of a vehicle")
    p.add_argument("vehicle", help="vehicle sheet (.toml)")
    p.add_argument("--json", action="store_true", help="print the modes as JSON")
    p.set_defaults(func=cmd_modes)

    p = sub.add_parser("road", help="write an ISO 8608 random road profile")
    p.add_argument("--class", dest="road_class", default="B", help="road class A-H (default B)")
    p.add_argument("--length", type=float, default=2000.0, help="length, m")
    p.add_argument("--step", type=float, default=0.05, help="sample spacing, m")
    p.add_argument("--seed", type=int, default=1, help="random seed (same seed, same road)")
    p.add_argument("--two-tracks", action="store_true", help="add a right track")
    p.add_argument("--coherence", default="isotropic", help="left/right coherence model")
    p.add_argument("--track-width", type=float, default=1.8, help="track width, m")
    p.add_argument("--out", required=True, help="profile (.csv: x[m], z[m])")
    p.set_defaults(func=cmd_road)

    p = sub.add_parser("ride", help="RMS seat and body accelerations against speed")
    p.add_argument("vehicle", help="vehicle sheet (.toml)")
    p.add_argument("--road", default="B", help="ISO 8608 road class (default B)")
    p.add_argument("--speeds", default="10:80:10", help="km/h: start:stop:step or a list")
    p.add_argument("--damper", action="append", metavar="NAME=SHEET", help="replace a damper")
    p.add_argument("--duration", type=float, default=60.0, help="simulated time per speed, s")
    p.add_argument("--seed", type=int, default=1, help="road seed")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--json", action="store_true", help="print the results as JSON")
    p.set_defaults(func=cmd_ride)

    p = sub.add_parser("demo", help="run the bundled examples and write a report")
    p.add_argument("--out", default="out", help="output folder (default ./out)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from damperlab import _core
    from damperlab.protocols import ProtocolError
    from damperlab.protocols.rig import RigLimitError

    try:
        return int(args.func(args))
    except SheetError as e:
        _print_problems(e)
        return 1
    except (
        ProtocolError,
        RigLimitError,
        UnitError,
        ValueError,
        OSError,
        _core.SimulationError,
    ) as e:
        print(f"damperlab {args.verb}: error: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
