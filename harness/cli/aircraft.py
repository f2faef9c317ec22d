"""`pullup-jsb aircraft check|info` and `pullup-jsb export-fcs`: the model in JSBSim's own tools."""

import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from harness.cli import app
from harness.cli.common import (
    AircraftOption,
    ForceOption,
    GainsOption,
    LawOption,
    StudyOption,
    console,
    out_untouched,
    print_sources,
    titled_table,
    user_errors,
)

if TYPE_CHECKING:  # the library is imported by each command itself, when it runs
    from rich.table import Table

    from harness.config.study import Study
    from harness.model.aircraft_info import AircraftInfo

aircraft_app = typer.Typer(
    help="Check, describe, generate and adapt aircraft models.", no_args_is_help=True
)
app.add_typer(aircraft_app, name="aircraft")

PathArg = Annotated[
    Path | None, typer.Argument(help="Aircraft folder (default: the study's aircraft).")
]


def _folder(path: Path | None, study: Path | None) -> "tuple[Study, Path]":
    """The study and the aircraft folder given, else the study's; says which are used."""
    from harness.config.study import load_study

    s = load_study(study)
    folder = path if path is not None else s.aircraft.folder
    print_sources(s, folder)
    return s, folder


@aircraft_app.command("check")
@user_errors
def check(
    path: PathArg = None,
    schema: Annotated[
        Path | None, typer.Option(help="JSBSim schema folder (JSBSim.xsd, JSBSimSystem.xsd).")
    ] = None,
    study: StudyOption = None,
) -> None:
    """Validate every XML file of an aircraft folder; exit 1 when anything is wrong."""
    from harness.common.extras import require_extra
    from harness.model.aircraft_check import check_aircraft

    if schema is not None:
        require_extra("schema", "aircraft check --schema")
    report = check_aircraft(_folder(path, study)[1], schema)
    for finding in report.findings:
        console().print(str(finding), highlight=False, markup=False)
    for note in report.notes:
        console().print(f"note: {note}", highlight=False, markup=False)
    schema_text = " and the schema" if schema is not None else ""
    verdict = "clean" if report.ok else f"{len(report.findings)} finding(s)"
    console().print(f"{report.folder}: {len(report.files)} files checked{schema_text}: {verdict}")
    if not report.ok:
        raise typer.Exit(1)


@aircraft_app.command("info")
@user_errors(interrupted=out_untouched)
def info(
    path: PathArg = None,
    study: StudyOption = None,
    out: Annotated[Path, typer.Option(help="Folder for aero.png.")] = Path("runs/aircraft"),
    force: ForceOption = False,
    altitude: Annotated[float, typer.Option(help="Trim-table altitude, m.")] = 0.0,
    v_min: Annotated[
        float | None,
        typer.Option(help="Lowest trim-table speed, m/s (default: the stall speed, rounded down)."),
    ] = None,
    v_max: Annotated[
        float | None,
        typer.Option(
            help="Highest trim-table speed, m/s (default: twice the stall speed, rounded up)."
        ),
    ] = None,
    v_step: Annotated[float, typer.Option(help="Trim-table speed step, m/s.")] = 1.0,
) -> None:
    """Mass properties, reference geometry, stall speed, neutral point, static margin, a
    level-flight trim table (by default from the stall speed to twice it), and OUT/aero.png."""
    from harness.common.files import staged_output
    from harness.model.aircraft_info import TrimSpeeds, aircraft_info, write_aero_figure

    speeds = TrimSpeeds(v_min, v_max, v_step)
    with staged_output(out, "aircraft info", force) as stage:
        s, folder = _folder(path, study)
        limit = s.servo.elevon_limit_deg
        result = aircraft_info(folder, s.simulation.dt_s, limit, speeds, altitude)
        figure = stage.final([write_aero_figure(result, stage.path)])[0]
    console().print(summary_table(result))
    console().print(trim_table(result, altitude))
    console().print(f"wrote {figure}")


def summary_table(i: "AircraftInfo") -> "Table":
    """Mass, geometry, stall and stability figures."""
    j = i.mass.inertia_kg_m2
    rows = (
        ("mass", f"{i.mass.mass_kg:.3f} kg"),
        ("CG (x aft, y, z up)", ", ".join(f"{c:.4f}" for c in i.mass.cg_m) + " m"),
        ("Ixx, Iyy, Izz", f"{j[0][0]:.4f}, {j[1][1]:.4f}, {j[2][2]:.4f} kg·m²"),
        ("Ixz", f"{-j[0][2]:.4f} kg·m²"),
        ("wing area S", f"{i.geometry.wing_area_m2:.5f} m²"),
        ("span b", f"{i.geometry.span_m:.4f} m"),
        ("mean chord c", f"{i.geometry.chord_m:.5f} m"),
        ("trimmed CL_max", f"{i.cl_max_trimmed:.3f} at α {i.alpha_stall_deg:.2f}°"),
        ("1-g stall speed (sea level)", f"{i.stall_speed_mps:.2f} m/s"),
        ("neutral point x", f"{i.neutral_point_x_m:.4f} m"),
        ("static margin", f"{100 * i.static_margin_mac:.1f} % MAC"),
    )
    table = titled_table(f"{i.name}: the JSBSim model")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    for row in rows:
        table.add_row(*row)
    return table


def trim_table(i: "AircraftInfo", altitude_m: float) -> "Table":
    """The level-flight trim table."""
    table = titled_table(f"level-flight trim at {altitude_m:g} m")
    for column in ("TAS (m/s)", "α (°)", "elevon (°)", "throttle"):
        table.add_column(column, justify="right")
    for r in i.trim:
        if math.isnan(r.alpha_deg):
            table.add_row(f"{r.tas_mps:g}", r.note, "", "")
        else:
            table.add_row(
                f"{r.tas_mps:g}", f"{r.alpha_deg:.2f}", f"{r.elevator_deg:.2f}", f"{r.throttle:.3f}"
            )
    return table


@aircraft_app.command("new")
@user_errors(interrupted=out_untouched)
def new(
    geometry: Annotated[Path, typer.Option(help="Geometry file (TOML, SI), e.g. data/geometry/.")],
    out: Annotated[Path, typer.Option(help="Aircraft folder to write, named after the aircraft.")],
    study_out: Annotated[
        Path | None, typer.Option(help="Starter study to write (default: OUT/study.toml).")
    ] = None,
    force: ForceOption = False,
) -> None:
    """Generate a complete JSBSim aircraft folder from a geometry file (AeroSandbox buildup,
    AVL, APC propeller, database motor) and a starter study from the paper's."""
    import datetime

    from harness.common.extras import require_extra

    require_extra("aerogen", "aircraft new")
    from harness.common.files import staged_output, write_text_atomic
    from harness.config.study import load_study
    from harness.design.folder import (
        aircraft_reference,
        build_aircraft,
        check_out_name,
        check_study_out,
    )
    from harness.design.geometry import load_geometry

    geo = load_geometry(geometry)
    check_out_name(geo, out)
    study_path = study_out or out / "study.toml"
    if study_out is not None:
        check_study_out(study_path, force)
    paper = load_study(None)
    ref = aircraft_reference(out, study_path.parent)
    with staged_output(out, "aircraft new", force) as stage:
        made = build_aircraft(geo, stage.path, paper, datetime.date.today().isoformat(), ref)
        if study_out is None:
            write_text_atomic(stage.path / "study.toml", made.study_text)
    if study_out is not None:
        write_text_atomic(study_path, made.study_text)
    console().print(summary_table(made.info))
    console().print(trim_table(made.info, 0.0))
    sp = made.speeds
    console().print(
        f"wrote {out} ({len(made.generated.files)} files) and the starter study {study_path}: "
        f"laws.variable-pid.ias_min_mps {sp.ias_min_mps:g}, "
        f"stages.cruise_ias_mps {sp.cruise_ias_mps:g}, cruise.ias_cmd_mps {sp.ias_cmd_mps:g}",
        highlight=False,
        markup=False,
    )
    console().print(
        f"fly it: pullup-jsb run-drop --study {study_path}", highlight=False, markup=False
    )


@aircraft_app.command("adapt")
@user_errors(interrupted=out_untouched)
def adapt_command(
    path: Annotated[Path, typer.Argument(help="An existing JSBSim aircraft folder.")],
    out: Annotated[Path, typer.Option(help="JSBSim root to write: OUT/aircraft/<name>/.")],
    force: ForceOption = False,
) -> None:
    """Copy a JSBSim aircraft and add what the harness needs (docs/aircraft-interface.md):
    its systems, the perturbation factors, six point masses; print every change."""
    from harness.common.files import staged_output
    from harness.config.study import load_study
    from harness.design.adapt import adapt

    servo = load_study(None).servo
    with staged_output(out, "aircraft adapt", force) as stage:
        changes = adapt(path, stage.path / "aircraft" / Path(path).resolve().name, servo)
    moved = out / "aircraft" / Path(path).resolve().name
    for change in changes:
        console().print(
            f"- {change}".replace(str(stage.path), str(out)), highlight=False, markup=False
        )
    console().print(f"wrote {moved}", highlight=False, markup=False)
    console().print(
        f"fly it: pullup-jsb run-drop --aircraft {moved} (with a study of its own "
        "speeds: docs/aircraft-interface.md)",
        highlight=False,
        markup=False,
    )


@app.command("export-fcs")
@user_errors(interrupted=out_untouched)
def export(
    out: Annotated[Path, typer.Option(help="Folder for the standalone JSBSim root.")],
    gains: GainsOption = None,
    law: LawOption = None,
    study: StudyOption = None,
    aircraft: AircraftOption = None,
    force: ForceOption = False,
) -> None:
    """Write a self-contained JSBSim root at OUT: the aircraft flown by the pull-up controller
    (with the gains' control law) as a JSBSim system, and a script of the nominal drop that
    logs CSV."""
    from harness.common.files import staged_output
    from harness.config.study import load_study
    from harness.flight.export_fcs import export_fcs
    from harness.flight.laws import check_gains, load_gains

    with staged_output(out, "export-fcs", force) as stage:
        s = load_study(study, aircraft)
        print_sources(s)
        g = load_gains(gains, law)
        check_gains(s, g)
        result = export_fcs(s, g, stage.path)
    console().print(f"wrote {len(result.files)} files under {out}")
    rate = round(1.0 / s.simulation.dt_s)
    console().print(
        f"fly it: jsbsim --root={out} --script={result.script} --simulation-rate={rate}",
        highlight=False,
        markup=False,
    )
