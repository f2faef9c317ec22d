"""What a calibration writes (docs/calibration.md): calibration.json, fit.csv, overlay.png and
the calibrated aircraft folder `<name>_calibrated/` with its starter study `study.toml`."""

from __future__ import annotations

import json
import math
import os
import re
import shutil
from pathlib import Path

import pandas as pd

from harness.calibration.fit import FitResult, Uncertainty
from harness.calibration.job import CalibrationRun
from harness.common.figures import save_figure
from harness.common.files import write_csv_atomic, write_json_atomic, write_text_atomic
from harness.common.paths import default_study_path
from harness.flight.simulation import DropSimulator
from harness.model.factors import FACTORS, calibration_xml
from harness.model.jsbsim_adapter import reference_geometry

G0 = 9.80665  # standard gravity, m/s²


def _num(v: float) -> float | None:
    """A JSON number, None for NaN or an infinity."""
    return float(v) if math.isfinite(v) else None


def factor_table(run: CalibrationRun) -> dict[str, dict[str, object]]:
    """Per requested factor: its value and 95 % interval when identifiable; on a bound, the
    bound it is flown at (`at_bound`, no interval); else no value and why not; its bounds and
    start value."""
    fitted, unc = run.calibration.final
    final = {n: i for i, n in enumerate(fitted.spec.names)}
    req = run.calibration.requested
    out = {}
    for k, name in enumerate(req.names):
        entry: dict[str, object] = {
            "value": None,
            "ci95": None,
            "identifiable": False,
            "bounds": [req.lo[k], req.hi[k]],
            "start": req.start[k],
        }
        i = final.get(name)
        if i is not None and unc.bound[i]:  # flown at the bound; no interval describes it
            entry.update(value=float(fitted.x[i]), at_bound=True, why=unc.why[i])
        elif i is not None and unc.identifiable[i]:
            entry.update(
                value=float(fitted.x[i]),
                ci95=[_num(c) for c in unc.ci95[i]],
                sd=_num(unc.sd[i]),
                identifiable=True,
            )
        else:
            entry["why"] = run.calibration.dropped.get(name) or (
                unc.why[i] if i is not None else ""
            )
        out[name] = entry
    return out


def cg_shift_mm(run: CalibrationRun, offset: float) -> dict[str, float]:
    """The CG shift (mm, + aft) equivalent to a pitch_offset ΔCm at the lift coefficient of
    1-g level flight at the study's cruise airspeed: Δx = ΔCm · c / CL."""
    study = run.study
    ac = DropSimulator(study).aircraft
    geo = reference_geometry(ac.fdm)
    rho = 1.225  # kg/m³, sea level (the CL of the reference condition)
    v = study.cruise.ias_cmd_mps
    cl = ac.mass_kg() * G0 / (0.5 * rho * v * v * geo.wing_area_m2)
    return {"cg_shift_mm": 1000.0 * offset * geo.chord_m / cl, "at_cl": cl, "at_ias_mps": v}


def _points(run: CalibrationRun) -> tuple[tuple, tuple]:
    """The factor points before (the aircraft's own values) and after calibration."""
    req = run.calibration.requested
    return req.pairs(req.start), run.final_point


def calibration_payload(run: CalibrationRun) -> dict[str, object]:
    """calibration.json's content."""
    fitted, unc = run.calibration.final
    first, _ = run.calibration.rounds[0]
    p = run.problem
    factors = factor_table(run)
    offset = factors.get("pitch_offset")
    if offset and offset["value"] is not None:
        offset.update(cg_shift_equivalent=cg_shift_mm(run, float(offset["value"])))
    return {
        "factors": factors,
        "converged": run.converged,
        "message": fitted.message,
        "cost": {"start": first.cost_start, "final": fitted.cost,
                 "residuals": len(fitted.residual),
                 "residual_variance": unc.residual_variance},
        **p.summary(*_points(run)),
        **p.weights_info(),
        "correlation": {"factors": list(fitted.spec.names),
                        "matrix": [[_num(c) for c in row] for row in unc.correlation]},
        "rounds": [round_record(f, u) for f, u in run.calibration.rounds],
        "dropped": run.calibration.dropped,
        "holdout": run.holdout,
        "flights": p.flights,
        "evaluations": run.calibration.evaluations,
        "wall_s": run.wall_s,
        **run.provenance,
    }  # fmt: skip


def round_record(fitted: FitResult, unc: Uncertainty) -> dict[str, object]:
    """One round of the fit: its factors and their values, none for a factor the round found
    not identifiable (a number the data do not support is not given: why not instead)."""
    shown = [ok or bound for ok, bound in zip(unc.identifiable, unc.bound, strict=True)]
    return {
        "factors": list(fitted.spec.names),
        "values": [float(x) if ok else None for x, ok in zip(fitted.x, shown, strict=True)],
        "cost": fitted.cost,
        "converged": fitted.converged,
        "evaluations": fitted.evaluations,
        "not_identifiable": {n: w for n, w in zip(fitted.spec.names, unc.why, strict=True) if w},
    }


def fit_frame(run: CalibrationRun) -> pd.DataFrame:
    """fit.csv: the problem's rows before and after (per channel of a log, per metric of a
    targets file)."""
    return run.problem.fit_frame(*_points(run))


def overlay_figure(run: CalibrationRun):
    """Before against after: the log's channels, or the metrics against their targets."""
    title = f"calibration of {run.study.aircraft.name} to {run.source_name}" + (
        f" ({run.job.mode} loop)" if run.job.log is not None else ""
    )
    return run.problem.figure(*_points(run), title)


def write_aircraft(run: CalibrationRun, out: Path) -> tuple[Path, Path]:
    """`out/<name>_calibrated/`: the study's aircraft with the final factors in its
    Systems/calibration.xml (the main file renamed after the folder), and `out/study.toml`:
    an overlay of the calibration's study that flies it (docs/studies.md)."""
    src = run.study.aircraft.folder
    dst = out / f"{src.name}_calibrated"
    shutil.copytree(src, dst, ignore=shutil.ignore_patterns(".pullup-jsb.json"))
    (dst / f"{src.name}.xml").rename(dst / f"{dst.name}.xml")
    note = (
        f"calibrated by pullup-jsb calibrate to {run.source_name}; "
        "calibration.json beside this folder; factors not fitted or not identifiable "
        "keep the aircraft's own values"
    )
    own = dict(run.calibration.requested.pairs(run.calibration.requested.start))
    values = {**_aircraft_values(src), **own, **dict(run.final_point)}
    write_text_atomic(dst / "Systems" / "calibration.xml", calibration_xml(values, note))
    write_text_atomic(out / "study.toml", starter_study(run, dst.name, out))
    return dst, out / "study.toml"


def starter_study(run: CalibrationRun, folder: str, out: Path) -> str:
    """The overlay study of a calibrated aircraft in `out`: the calibration's study (`extends`:
    a shipped study by its name, else its path relative to `out`) with `[aircraft] name` the
    folder beside it."""
    base = Path(run.study.source).absolute()
    shipped = base.parent == default_study_path().parent.absolute()
    extends = base.name if shipped else os.path.relpath(base, Path(out).absolute())
    return (
        f"# pullup-jsb calibrate: {base.name} flying the aircraft calibrated to "
        f"{run.source_name}\n# (calibration.json beside this file)\n"
        f"extends = {json.dumps(extends)}\n\n"
        f"[aircraft]\nname = {json.dumps('./' + folder)}   # the folder beside this file\n"
    )


def _aircraft_values(folder: Path) -> dict[str, float]:
    """The factor values of an aircraft folder's Systems/calibration.xml, by factor name."""
    text = (folder / "Systems" / "calibration.xml").read_text(encoding="utf-8")
    props = {prop: float(v) for v, prop in
             re.findall(r'<property value="([^"]+)"> (\S+) </property>', text)}  # fmt: skip
    return {f.name: props[f.prop] for f in FACTORS if f.prop in props}


def write_outputs(run: CalibrationRun, out: Path) -> list[Path]:
    """Every output into `out`; their paths."""
    paths = [out / "calibration.json", out / "fit.csv", out / "overlay.png"]
    write_json_atomic(paths[0], calibration_payload(run))
    write_csv_atomic(paths[1], fit_frame(run))
    save_figure(overlay_figure(run), paths[2])
    series = run.problem.series_frame(*_points(run))
    if series is not None:
        paths.append(out / "series.csv")
        write_csv_atomic(paths[-1], series)
    paths += write_aircraft(run, out)
    return paths
