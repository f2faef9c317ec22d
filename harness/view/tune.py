"""The page of a `tune` folder: parallel coordinates of the five objectives and the law's genes over
the final Ps (every generation by a toggle), a scatter of any two objectives coloured by rank
or generation, the rp counts per generation (the paper's Fig. 7), and the selected
individual: its values, its gains as JSON, the `run-drop --gains` command that re-flies it and,
for a member of the final Ps, its nominal drop (Fig. 16 panels), flown here at ≤ 50 Hz."""

from __future__ import annotations

import json
import re
import shlex
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from harness.common.paths import default_study_path
from harness.config.gains import DEFAULT_LAW
from harness.config.study import OBJECTIVE_NAMES, Study, load_study, study_digest
from harness.flight.laws import ControlLaw, law_named
from harness.flight.simulation import DropSetup, DropSimulator, case_factor
from harness.tuning.job import CHECKPOINT, HISTORY
from harness.tuning.plots import METRIC_PANELS, RP_VALUES
from harness.tuning.problem import NOMINAL
from harness.view.detect import ViewError
from harness.view.page import (
    TEMPLATE,
    Page,
    Record,
    Section,
    Selection,
    TraceUpdate,
    decimated,
    fmt,
    paragraph,
    read_json,
    read_table,
    rows_of,
    series_of,
)
from harness.view.panels import DROP_PANELS, Style, drop_panels, stage_shapes
from harness.view.trajectory import Side, track_series, trajectory_figure, trajectory_updates

OBJECTIVE_LABELS = dict((("rp", "rp"), *METRIC_PANELS))
SERIES_COLUMNS = ("t_s", *(c for c, _ in DROP_PANELS), "theta_cmd_deg")


def history_needed(genes: tuple[str, ...]) -> tuple[str, ...]:
    """The history.csv columns view reads, for a law's genes."""
    return ("generation", "individual", "ps_position", "rank", *genes, *OBJECTIVE_NAMES)


@dataclass(frozen=True)
class TuneRun:
    """A tuning folder as view reads it: its history, the study, the run's configuration (from
    its checkpoint, with its control law) and the study option that re-flies with that study."""

    folder: Path
    history: pd.DataFrame
    study: Study
    config: dict
    study_option: str
    law: ControlLaw

    @property
    def failed_value(self) -> float:
        return self.study.objectives.failed_value


def final_ps_of(history: pd.DataFrame) -> pd.DataFrame:
    """The breeding parents Ps of the last generation, in their order."""
    last = history[history["generation"] == history["generation"].max()]
    return last[last["ps_position"] >= 0].sort_values("ps_position")


def read_history(path: Path, genes: tuple[str, ...]) -> pd.DataFrame:
    """history.csv with every column view needs (`genes`: the law's), complete generations
    only (a file cut short is a ViewError)."""
    needed = history_needed(genes)
    frame = read_table(path, needed, complete=needed, text=("bits",))
    sizes = frame.groupby("generation").size()
    if sizes.nunique() > 1:
        short = int(sizes.idxmin())
        raise ViewError(
            f"{path} is truncated: generation {short} has {sizes.min()} rows, the others "
            f"{sizes.max()}"
        )
    if "bits" in frame and frame["bits"].fillna("").str.len().nunique() > 1:
        raise ViewError(f"{path} is truncated or damaged: its chromosomes differ in length")
    return frame


def read_run(folder: Path, study_path: Path | None) -> TuneRun:
    """Read a tuning folder and check that `study_path` is the study it was tuned with."""
    checkpoint = read_json(folder / CHECKPOINT)
    config = checkpoint.get("config") or {}
    law = law_named(str(config.get("law", DEFAULT_LAW)))
    history = read_history(folder / HISTORY, law.genes)
    study_path = study_path or _named_study(checkpoint)
    study = load_study(study_path)
    if checkpoint.get("study_sha256") != study_digest(study):
        given = study_path or default_study_path()
        raise ViewError(
            f"{folder} was tuned with another study than {given}: pass that run's study "
            "with --study"
        )
    option = "" if study_path is None else f" --study {shlex.quote(str(study_path))}"
    return TuneRun(folder, history, study, config, option, law)


def _named_study(checkpoint: dict) -> Path | None:
    """The study file the checkpoint names, when it is not the paper's and still exists (its
    values are checked against the checkpoint's digest by the caller)."""
    source = checkpoint.get("study_source")
    if not isinstance(source, str) or not source or not Path(source).is_file():
        return None
    path = Path(source)
    return None if path.resolve() == default_study_path().resolve() else path


def build(folder: Path, study_path: Path | None) -> Page:
    """The tuning page of `folder`."""
    run = read_run(folder, study_path)
    ok = run.history[run.history["rp"] < run.failed_value]
    ps = final_ps_of(run.history)
    ps_ok = ps[ps["rp"] < run.failed_value]
    flown = fly_members(run.study, run.law, ps)
    figures = {
        "parcoords": parcoords_figure(ps_ok, ok, run.law.genes),
        "scatter": scatter_figure(ok, ps_ok),
        "rp_counts": rp_counts_figure(run.history, run.failed_value),
        "member_drop": member_drop_figure(),
        "member_trajectory": trajectory_figure(
            [Side("nominal drop", None)], selectable=list(flown.values())
        ),
    }
    selection = member_selection(run, ps, flown)
    c, g = run.config, int(run.history["generation"].max())
    title = (
        f"tuning: Strategy {c.get('strategy', '?')}, priority {c.get('priority', '?')}, "
        f"population {c.get('pop_size', '?')}, seed {c.get('seed', '?')}"
    )
    failed = int((run.history["rp"] >= run.failed_value).sum())
    sections = [
        Section(
            "final Ps: objectives and genes",
            paragraph(
                f"Parallel coordinates of the {len(ps_ok)} members of the final Ps (generation "
                f"{g}) that passed their nominal drop; the buttons switch to every individual of "
                f"every generation ({failed} individuals failed their nominal drop and are left "
                f"out: their objectives are all {run.failed_value:g}). Drag along an axis to "
                "filter."
            ),
            ["parcoords"],
        ),
        Section(
            "objectives: any two; the selected individual",
            paragraph(
                "Every individual that passed its nominal drop; the menus choose the axes and "
                "the colour. Ringed: the final Ps. Click a point, or choose a final Ps member "
                "in the list, to select it."
            ),
            ["scatter"],
            selection.panel(),
            beside=True,
        ),
        Section(
            "nominal drop of the selected final Ps member (Fig. 16 panels)",
            paragraph("Flown by view with the run's study; every 4th step (50 Hz)."),
            ["member_drop"],
        ),
        Section(
            "the selected member's nominal drop in 3-D",
            paragraph("Its free flight, coloured by stage; an attitude glyph every 0.5 s."),
            ["member_trajectory"],
        ),
        Section("individuals per robustness value rp (Fig. 7)", figures=["rp_counts"]),
    ]
    return Page(
        title,
        f"{folder} — {g + 1} generations, {len(run.history)} individuals",
        sections,
        figures,
        selection,
    )


# -- flying the final Ps ------------------------------------------------------------------------
def genes_of(row: dict, genes: tuple[str, ...]) -> tuple[float, ...]:
    return tuple(float(row[name]) for name in genes)


def fly_members(study: Study, law: ControlLaw, ps: pd.DataFrame) -> dict[tuple[float, ...], dict]:
    """The nominal drop of every distinct gene set of the final Ps, as the page's series (at
    ≤ 50 Hz, stage lines included), with the drop's summary under 'summary'."""
    simulator = DropSimulator(study)
    setup = DropSetup(factor=case_factor(study, NOMINAL), stop_when_decided=False)
    flown: dict[tuple[float, ...], dict] = {}
    for row in rows_of(ps):
        genes = genes_of(row, law.genes)
        if genes in flown:
            continue
        result = simulator.run(law.gains(genes), setup, record=True)
        frame = result.timeseries
        assert frame is not None
        shapes = stage_shapes(frame)
        every = decimated(frame, study.simulation.dt_s)
        series = series_of(every, SERIES_COLUMNS, shapes) | track_series(every)
        flown[genes] = series | {"summary": result.summary()}
    return flown


# -- the selection ------------------------------------------------------------------------------
def key_of(row: dict) -> str:
    return f"{int(row['generation'])}-{int(row['individual'])}"


def member_selection(run: TuneRun, ps: pd.DataFrame, flown: dict) -> Selection:
    """Every individual the page can show (passed its nominal drop, or in the final Ps) is a
    record; the final Ps members carry their drop."""
    ps_keys = {key_of(row) for row in rows_of(ps)}
    records, series = {}, {}
    for row in rows_of(run.history):
        key = key_of(row)
        if row["rp"] >= run.failed_value and key not in ps_keys:
            continue
        drop = flown.get(genes_of(row, run.law.genes)) if key in ps_keys else None
        if drop is not None:
            series[key] = {k: v for k, v in drop.items() if k != "summary"}
        records[key] = record_of(run, row, drop)
    best = best_gains_key(run, ps)
    choices = [
        (
            key_of(row),
            ("best_gains.json — " if key_of(row) == best else "")
            + f"Ps {int(row['ps_position'])}: generation {int(row['generation'])}, "
            f"individual {int(row['individual'])}, {_objective_text(row)}",
        )
        for row in rows_of(ps)
    ]
    choices.sort(key=lambda choice: choice[0] != best)  # the page opens on the shipped choice
    updates = [
        TraceUpdate(
            "member_drop", tuple(range(len(SERIES_COLUMNS) - 1)), "t_s", SERIES_COLUMNS[1:]
        ),
        *trajectory_updates("member_trajectory"),
    ]
    return Selection(records, choices, ["scatter"], series, updates, "final Ps member")


def best_gains_key(run: TuneRun, ps: pd.DataFrame) -> str | None:
    """The key of the final Ps member best_gains.json holds (the run's choice): the one its
    `source` names ("... (generation G, individual I)"), else the first with its genes;
    without that file (no member passed), the first member that passed its nominal drop."""
    path = run.folder / "best_gains.json"
    chosen = read_json(path) if path.is_file() else {}
    named = re.search(r"\(generation (\d+), individual (\d+)", str(chosen.get("source", "")))
    keys = {key_of(row) for row in rows_of(ps)}
    if named and f"{named[1]}-{named[2]}" in keys:
        return f"{named[1]}-{named[2]}"
    for row in rows_of(ps):
        if chosen and all(chosen.get(g) == float(row[g]) for g in run.law.genes):
            return key_of(row)
    passed = [row for row in rows_of(ps) if row["rp"] < run.failed_value]
    return key_of(passed[0]) if passed else None


def _objective_text(row: dict) -> str:
    return (
        f"rp {row['rp']:g}, a_z {row['az_max_mps2']:.2f}, V_I {row['vi_max_mps']:.2f}, "
        f"H_d {row['hd_max_m']:.1f}, α {row['alpha_max_deg']:.2f}"
    )


def record_of(run: TuneRun, row: dict, drop: dict | None) -> Record:
    """One individual: generation, rank, objectives; its gains and the command that flies it."""
    g, i = int(row["generation"]), int(row["individual"])
    gains = {"law": run.law.name, **{name: float(row[name]) for name in run.law.genes}}
    name = f"gains-g{g}-i{i}.json"
    text = json.dumps(gains)
    command = (
        f"echo '{text}' > {name} && pullup-jsb run-drop --gains {name}{run.study_option} "
        f"--out runs/drop-g{g}-i{i}"
    )
    rows = [
        ("generation", str(g)),
        ("individual", str(i)),
        ("mode", str(row.get("mode", ""))),
        ("Ps position", fmt(int(row["ps_position"])) if row["ps_position"] >= 0 else "—"),
        ("rank", str(int(row["rank"]))),
        ("crowding", fmt(row.get("crowding"), 4)),
        ("fc", fmt(row.get("fc"), 1)),
        *((OBJECTIVE_LABELS[n], fmt(row[n], 3)) for n in OBJECTIVE_NAMES),
    ]
    note = "Not in the final Ps: its drop is not embedded; the command below flies it."
    if drop is not None:
        s = drop["summary"]
        verdict = "passed" if s["success"] else f"failed ({s['reason']})"
        note = (
            f"Nominal drop flown by view: {verdict}; a_z {s['az_max_mps2']:.3f} m/s², V_I "
            f"{s['vi_max_mps']:.3f} m/s, H_d {s['hd_max_m']:.3f} m, α {s['alpha_max_deg']:.3f}°."
        )
    title = f"generation {g}, individual {i}"
    return Record(title, rows, command, text, name, key_of(row) if drop else None, note)


# -- figures ------------------------------------------------------------------------------------
def _dimensions(frame: pd.DataFrame, genes: tuple[str, ...]) -> list[dict]:
    names = (*OBJECTIVE_NAMES, *genes)
    return [
        {"label": OBJECTIVE_LABELS.get(n, n), "values": frame[n].to_numpy(float)} for n in names
    ]


def parcoords_figure(ps: pd.DataFrame, every: pd.DataFrame, genes: tuple[str, ...]):
    """Parallel coordinates of objectives and genes: the final Ps (coloured by rp) and, by the
    buttons, every individual of every generation (coloured by generation)."""
    import plotly.graph_objects as go

    fig = go.Figure()
    for frame, color, title, visible in (
        (ps, "rp", "rp", True),
        (every, "generation", "generation", False),
    ):
        fig.add_trace(
            go.Parcoords(
                dimensions=_dimensions(frame, genes),
                visible=visible,
                line=dict(
                    color=frame[color].to_numpy(float),
                    colorscale="Viridis",
                    showscale=True,
                    colorbar=dict(title=dict(text=title)),
                ),
            )
        )
    buttons = [
        dict(label="final Ps", method="restyle", args=[{"visible": [True, False]}]),
        dict(label="every generation", method="restyle", args=[{"visible": [False, True]}]),
    ]
    fig.update_layout(
        template=TEMPLATE,
        height=480,
        margin=dict(l=60, r=40, t=90, b=30),
        updatemenus=[
            dict(
                type="buttons",
                direction="right",
                buttons=buttons,
                x=0,
                y=1.22,
                xanchor="left",
                showactive=True,
            )
        ],
    )
    return fig


def scatter_figure(
    every: pd.DataFrame, ps: pd.DataFrame, x: str = "az_max_mps2", y: str = "hd_max_m"
):
    """Two objectives of every passing individual (colour: rank or generation, by a menu),
    the final Ps ringed; menus choose the axes. customdata: the record key."""
    import plotly.graph_objects as go

    rank_colours = dict(
        color=every["rank"],
        colorscale="Viridis_r",
        size=7,
        showscale=True,
        colorbar=dict(title=dict(text="rank")),
    )
    ring = dict(symbol="circle-open", size=13, color="black", line=dict(width=2))
    fig = go.Figure(
        [
            _points(go, every, x, y, "every individual", rank_colours),
            _points(go, ps, x, y, "final Ps", ring),
        ]
    )
    fig.update_layout(
        template=TEMPLATE,
        height=560,
        margin=dict(t=110),
        legend=dict(x=1.12, y=1),
        xaxis_title=OBJECTIVE_LABELS[x],
        yaxis_title=OBJECTIVE_LABELS[y],
        updatemenus=[
            _axis_menu("x", every, ps, 0.0),
            _axis_menu("y", every, ps, 0.3),
            dict(
                buttons=[
                    dict(
                        label=f"colour: {c}",
                        method="restyle",
                        args=[
                            {
                                "marker.color": [every[c].to_numpy(float)],
                                "marker.colorbar.title.text": c,
                            },
                            [0],
                        ],
                    )
                    for c in ("rank", "generation")
                ],
                x=0.6,
                y=1.2,
                xanchor="left",
            ),
        ],
    )
    return fig


def _points(go, frame: pd.DataFrame, x: str, y: str, name: str, marker: dict):
    """Individuals as points of objectives x and y; customdata: the record key."""
    return go.Scatter(
        x=frame[x],
        y=frame[y],
        mode="markers",
        name=name,
        customdata=[key_of(r) for r in rows_of(frame)],
        marker=marker,
        hovertemplate=f"{name} %{{customdata}}<br>%{{x:.3f}}, %{{y:.3f}}<extra></extra>",
    )


def _axis_menu(axis: str, every: pd.DataFrame, ps: pd.DataFrame, at: float) -> dict:
    buttons = [
        dict(
            label=f"{axis}: {OBJECTIVE_LABELS[n]}",
            method="update",
            args=[
                {axis: [every[n].to_numpy(float), ps[n].to_numpy(float)]},
                {f"{axis}axis.title.text": OBJECTIVE_LABELS[n]},
            ],
        )
        for n in OBJECTIVE_NAMES
    ]
    active = OBJECTIVE_NAMES.index("az_max_mps2" if axis == "x" else "hd_max_m")
    return dict(buttons=buttons, active=active, x=at, y=1.2, xanchor="left")


def rp_counts_figure(history: pd.DataFrame, failed_value: float):
    """Fig. 7: individuals per rp value in each generation (stacked bars)."""
    import plotly.graph_objects as go

    gens = np.sort(history["generation"].unique())
    fig = go.Figure()
    for value in (*RP_VALUES, failed_value):
        counts = history[history["rp"] == value].groupby("generation").size()
        fig.add_trace(
            go.Bar(
                x=gens,
                y=counts.reindex(gens, fill_value=0).to_numpy(),
                name=f"rp = {value:g}",
                hovertemplate=f"generation %{{x}}<br>rp = {value:g}: %{{y}} individuals"
                "<extra></extra>",
            )
        )
    fig.update_layout(
        template=TEMPLATE,
        barmode="stack",
        height=380,
        xaxis_title="generation",
        yaxis_title="N_r (individuals)",
    )
    return fig


def member_drop_figure():
    """The Fig. 16 panels with empty traces the page fills with the selected member's drop."""
    return drop_panels(Style("nominal drop"))
