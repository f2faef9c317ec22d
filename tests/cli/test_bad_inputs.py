"""Bad input to every command: exit 2 with one sentence and no traceback, and the previous run
in OUT untouched (each case that reaches OUT is given a finished earlier run and --force, so a
command that failed after replacing it would be caught). In-process (typer's CliRunner): fast.
The kills and interrupts, which need real processes, are in test_signals.py."""

from __future__ import annotations

import hashlib
import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from harness.cli import app
from harness.common.errors import SEED_MAX
from harness.common.files import MARKER
from harness.common.paths import aircraft_dir, data_dir, default_gains_path, default_study_path

runner = CliRunner()
SAMPLE_LOG = data_dir() / "logs" / "sample_drop.csv"
GAINS = json.loads(default_gains_path().read_text(encoding="utf-8"))
GAIN_KEYS = ("kp", "ki", "kd", "ka", "kb", "kc")
STUDY = default_study_path().read_text(encoding="utf-8")
GEOMETRY = (data_dir() / "geometry" / "tandem_uav.toml").read_text(encoding="utf-8")
BIG = "99999999999999999999"


def _gains_text(**change: object) -> str:
    values = {k: GAINS[k] for k in GAIN_KEYS} | change
    return json.dumps(values)


# name -> file content (str) or None for a folder; written once per module into BAD/.
FILES: dict[str, str | bytes | None] = {
    "gains_not_json.json": "{oops",
    "gains_empty.json": "",
    "gains_duplicate.json": _gains_text()[:-1] + ', "kp": 0.3}',
    "gains_array.json": "[0.2, 0.001]",
    "gains_missing.json": json.dumps({k: GAINS[k] for k in GAIN_KEYS[1:]}),
    "gains_extra.json": _gains_text(kq=1.0),
    "gains_string.json": _gains_text(kp="0.2"),
    "gains_nan.json": _gains_text().replace(f'"kd": {GAINS["kd"]}', '"kd": NaN'),
    "gains_bool.json": _gains_text(ki=True),
    "gains_far.json": _gains_text(kp=9.0),
    "gains_latin1.json": '{"kp": 0.2, "comment": "\xe9"}'.encode("latin-1"),
    "gains_folder": None,
    "study_not_toml.toml": "[release\naltitude_m = 620",
    "study_unknown.toml": STUDY.replace("[release]", "[release]\nspeed_mps = 3", 1),
    "study_type.toml": STUDY.replace("[ga]", "[ga]\n", 1).replace(
        "population = 40", 'population = "forty"', 1
    ),
    "study_range.toml": STUDY.replace("[release]", "[release]", 1).replace(
        "dt_s = ", "dt_s = 1.0 #", 1
    ),
    "study_odd_pop.toml": STUDY.replace("population = 40", "population = 41", 1),
    "study_aircraft.toml": STUDY.replace('name = "tandem_uav"', 'name = "../tandem_uav"', 1),
    "study_empty.toml": "",
    "geo_no_surface.toml": GEOMETRY.replace(
        'surfaces = ["front", "rear"]', 'surfaces = ["front", "canard"]', 1
    ),
    "geo_negative_span.toml": GEOMETRY.replace("span_m = 0.990", "span_m = -0.990", 1),
    "geo_unknown.toml": GEOMETRY.replace("[fuselage]", "[fuselage]\nwidth_m = 0.1", 1),
    "geo_not_toml.toml": "[aircraft\nname = 1",
    "geo_ok.toml": GEOMETRY,
    "study_folder": None,
    "log_empty.csv": "",
    "log_no_columns.csv": "t_s,alt_m\n0,620\n0.02,619.9\n",
    "log_text.csv": "not,a\nlog,at all\n",
    "log_unknown.txt": "t_s,alt_m\n0,620\n",
    "log_folder.csv": None,
    "map_not_json.json": "{",
    "map_duplicate.json": '{"alt_m": "alt", "alt_m": "altitude"}',
    "map_array.json": "[]",
    "ckpt_not_json/checkpoint.json": "{",
    "ckpt_other/checkpoint.json": json.dumps({"format": "something else", "version": 1}),
    "ckpt_config/checkpoint.json": json.dumps(
        {"format": "pullup-jsb tune checkpoint", "version": 1, "config": {"seed": "x"}}
    ),
    "plan_not_toml.toml": "[sizes\n",
    "a_file": "",
    "foreign/notes.txt": "the user's own notes",
}


@pytest.fixture(scope="module")
def bad(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("bad")
    for name, content in FILES.items():
        path = root / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if content is None:
            path.mkdir()
        elif isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content, encoding="utf-8")
    truncated = root / "truncated" / "tandem_uav"
    shutil.copytree(aircraft_dir(), truncated)
    main = truncated / "tandem_uav.xml"
    main.write_text(main.read_text(encoding="utf-8")[:400], encoding="utf-8")
    refused = root / "refused" / "tandem_uav"
    shutil.copytree(aircraft_dir(), refused)
    aero = refused / "aerodynamics.xml"
    if aero.is_file():  # a file the model pulls in, broken: `aircraft check` refuses it
        aero.write_text("<aerodynamics><axis name='LIFT'>", encoding="utf-8")
    return root


def B(name: str) -> str:
    """Placeholder for a path under the module's bad-files folder."""
    return f"@{name}"


LOG = str(SAMPLE_LOG)
# (command line, a fragment of the one-sentence error, command whose earlier run sits in OUT)
CASES: list[tuple[list[str], str, str | None]] = [
    # gains files, through every command that reads them
    (["run-drop", "--gains", B("none.json")], "does not exist", "run-drop"),
    (["run-drop", "--gains", B("gains_not_json.json")], "not valid JSON", "run-drop"),
    (["run-drop", "--gains", B("gains_empty.json")], "not valid JSON", "run-drop"),
    (["run-drop", "--gains", B("gains_duplicate.json")], "key 'kp' twice", "run-drop"),
    (["run-drop", "--gains", B("gains_array.json")], "JSON object", "run-drop"),
    (["run-drop", "--gains", B("gains_missing.json")], "missing gain kp", "run-drop"),
    (["run-drop", "--gains", B("gains_extra.json")], "unknown key 'kq'", "run-drop"),
    (["run-drop", "--gains", B("gains_string.json")], "must be a number", "run-drop"),
    (["run-drop", "--gains", B("gains_nan.json")], "must be finite", "run-drop"),
    (["run-drop", "--gains", B("gains_bool.json")], "must be a number", "run-drop"),
    (["run-drop", "--gains", B("gains_far.json")], "outside its bounds", "run-drop"),
    (["run-drop", "--gains", B("gains_latin1.json")], "not UTF-8", "run-drop"),
    (["run-drop", "--gains", B("gains_folder")], "cannot be read", "run-drop"),
    (["monte-carlo", "-n", "2", "--gains", B("gains_duplicate.json")], "twice", "monte-carlo"),
    (["monte-carlo", "-n", "2", "--gains", B("gains_far.json")], "outside", "monte-carlo"),
    (["replay", LOG, "--gains", B("gains_duplicate.json")], "twice", "replay"),
    (["export-fcs", "--gains", B("gains_far.json")], "outside its bounds", "export-fcs"),
    (["export-fcs", "--gains", B("gains_not_json.json")], "not valid JSON", "export-fcs"),
    # study files
    (["run-drop", "--study", B("study_not_toml.toml")], "not valid TOML", "run-drop"),
    (["run-drop", "--study", B("study_unknown.toml")], "release.speed_mps", "run-drop"),
    (["run-drop", "--study", B("study_type.toml")], "ga.population", "run-drop"),
    (["run-drop", "--study", B("study_range.toml")], "simulation.dt_s", "run-drop"),
    (["run-drop", "--study", B("study_aircraft.toml")], "aircraft.name", "run-drop"),
    (["run-drop", "--study", B("study_empty.toml")], "missing key", "run-drop"),
    (["run-drop", "--study", B("study_folder")], "cannot be read", "run-drop"),
    (["tune", "--study", B("study_odd_pop.toml")], "must be even", "tune"),
    (["tune", "--study", B("none.toml")], "does not exist", "tune"),
    (["monte-carlo", "--study", B("study_unknown.toml")], "speed_mps", "monte-carlo"),
    (["replay", LOG, "--study", B("study_range.toml")], "dt_s", "replay"),
    (["aircraft", "check", "--study", B("study_not_toml.toml")], "TOML", None),
    (["aircraft", "info", "--study", B("study_unknown.toml")], "speed_mps", "aircraft info"),
    (["export-fcs", "--study", B("study_type.toml")], "ga.population", "export-fcs"),
    # flight logs and mappings
    (["replay", B("none.csv")], "does not exist", "replay"),
    (["replay", B("log_empty.csv")], "", "replay"),
    (["replay", B("log_no_columns.csv")], "", "replay"),
    (["replay", B("log_text.csv")], "", "replay"),
    (["replay", B("log_unknown.txt")], "unknown", "replay"),
    (["replay", B("log_folder.csv")], "folder", "replay"),
    (["replay", LOG, "--mapping", B("map_not_json.json")], "not valid JSON", "replay"),
    (["replay", LOG, "--mapping", B("map_duplicate.json")], "'alt_m' twice", "replay"),
    (["replay", LOG, "--mapping", B("map_array.json")], "one JSON object", "replay"),
    (["replay", LOG, "--mapping", B("none.json")], "does not exist", "replay"),
    # checkpoints and plans
    (["tune", "--resume", "--out", B("ckpt_not_json")], "corrupt", None),
    (["tune", "--resume", "--out", B("ckpt_other")], "corrupt", None),
    (["tune", "--resume", "--out", B("ckpt_config")], "corrupt", None),
    (["tune", "--resume", "--out", B("no_run")], "nothing to resume", None),
    (["study", "paper", "--plan", B("plan_not_toml.toml")], "", None),
    (["study", "paper", "--plan", B("none.toml")], "does not exist", None),
    # output paths
    (["run-drop", "--out", B("a_file")], "it is a file", None),
    (["run-drop", "--out", B("foreign")], "holds no pullup-jsb run", None),
    (["monte-carlo", "-n", "2", "--out", B("foreign")], "holds no pullup-jsb run", None),
    (["replay", LOG, "--out", B("a_file")], "it is a file", None),
    (["aircraft", "info", "--out", B("a_file/sub")], "", None),
    (["export-fcs", "--out", B("foreign")], "holds no pullup-jsb run", None),
    (["tune", "--out", B("foreign")], "holds no pullup-jsb run", None),
    (["study", "paper", "--quick", "--out", B("a_file")], "", None),
    # numbers at and beyond every limit
    (["run-drop", "--hang-time", "1e6"], "within [0.25, 600] s", "run-drop"),
    (["run-drop", "--hang-time", "600.001"], "600", "run-drop"),
    (["run-drop", "--hang-time", "0.2"], "0.25", "run-drop"),
    (["run-drop", "--hang-time", "nan"], "hang time nan", "run-drop"),
    (["run-drop", "--wind-speed", "100.5"], "within [0, 100] m/s", "run-drop"),
    (["run-drop", "--wind-speed", "-0.1"], "wind speed", "run-drop"),
    (["run-drop", "--turbulence", "inf"], "turbulence inf", "run-drop"),
    (["run-drop", "--release-alt", "nan"], "release altitude", "run-drop"),
    (["run-drop", "--release-alt", "20001"], "within [1, 20000] m", "run-drop"),
    (["run-drop", "--seed", "-1"], f"[0, {SEED_MAX}]", "run-drop"),
    (["run-drop", "--seed", str(SEED_MAX + 1)], f"[0, {SEED_MAX}]", "run-drop"),
    (["run-drop", "--seed", BIG], f"[0, {SEED_MAX}]", "run-drop"),
    (["run-drop", "--mc-seed", "-1", "--mc-index", "0"], f"[0, {SEED_MAX}]", "run-drop"),
    (["run-drop", "--mc-seed", "0", "--mc-index", "-1"], "index", "run-drop"),
    (["run-drop", "--mc-seed", "0"], "go together", "run-drop"),
    (["run-drop", "--case", "sideways"], "unknown case", "run-drop"),
    (["replay", LOG, "--wind-speed", "nan"], "wind speed nan", "replay"),
    (["replay", LOG, "--wind-speed", "inf"], "wind speed inf", "replay"),
    (["replay", LOG, "--wind-speed", "-50"], "wind speed -50", "replay"),
    (["replay", LOG, "--wind-from", "720"], "wind direction", "replay"),
    (["tune", "--seed", "-1"], f"[0, {SEED_MAX}]", "tune"),
    (["tune", "--seed", str(SEED_MAX + 1)], f"[0, {SEED_MAX}]", "tune"),
    (["tune", "--seed", BIG], f"[0, {SEED_MAX}]", "tune"),
    (["tune", "--pop", "3"], "the population = 3 must be >= 4", "tune"),
    (["tune", "--pop", "41"], "the population = 41 must be even", "tune"),
    (["tune", "--pop", "42", "--pop", "100002"], "population = 100002 must be <= 100000", "tune"),
    (["tune", "--gens", "0"], "the generations = 0 must be >= 1", "tune"),
    (["tune", "--priority", "Z"], "Z", "tune"),
    (["tune", "--workers", "0"], "--workers", "tune"),
    (["tune", "--scheduler", "notanaddress"], "not a Dask address", "tune"),
    (["tune", "--scheduler", "tcp://host:port"], "not a Dask address", "tune"),
    (["monte-carlo", "-n", "0"], "must lie in [1, 100000], not 0", "monte-carlo"),
    (["monte-carlo", "-n", str(10**12)], "[1, 100000], not 1000000000000", "monte-carlo"),
    (
        ["monte-carlo", "-n", "2", "--workers", "100000"],
        "--workers must lie in [1, 256]",
        "monte-carlo",
    ),
    (["tune", "--workers", "100000"], "--workers must lie in [1, 256], not 100000", "tune"),
    (["monte-carlo", "-n", "2", "--seed", "-1"], f"[0, {SEED_MAX}]", "monte-carlo"),
    (["monte-carlo", "-n", "2", "--seed", BIG], f"[0, {SEED_MAX}]", "monte-carlo"),
    (["monte-carlo", "-n", "2", "--workers", "0"], "--workers", "monte-carlo"),
    (["monte-carlo", "-n", "2", "--scheduler", "notanaddress"], "Dask", "monte-carlo"),
    (["aircraft", "info", "--altitude", "-100000"], "trim altitude", "aircraft info"),
    (["aircraft", "info", "--altitude", "nan"], "trim altitude", "aircraft info"),
    (["aircraft", "info", "--altitude", "20000.5"], "[-500, 20000]", "aircraft info"),
    (["aircraft", "info", "--v-step", "0"], "step > 0", "aircraft info"),
    (["aircraft", "info", "--v-step", "1e-6"], "more than 1000", "aircraft info"),
    (["aircraft", "info", "--v-max", "inf"], "trim speeds", "aircraft info"),
    (["aircraft", "info", "--v-min", "-1"], "trim speeds", "aircraft info"),
    # geometry files (aircraft new; the database and static-margin cases, which need the
    # generation tools, are in tests/model/test_generate.py)
    (
        ["aircraft", "new", "--geometry", B("geo_no_surface.toml"), "--out", B("o/tandem_uav")],
        "reference.surfaces: 'canard' is not a surface",
        None,
    ),
    (
        ["aircraft", "new", "--geometry", B("geo_negative_span.toml"), "--out", B("o/tandem_uav")],
        "surface[1].span_m = -0.99 must be > 0",
        None,
    ),
    (
        ["aircraft", "new", "--geometry", B("geo_unknown.toml"), "--out", B("o/tandem_uav")],
        "unknown key fuselage.width_m",
        None,
    ),
    (
        ["aircraft", "new", "--geometry", B("geo_not_toml.toml"), "--out", B("o/tandem_uav")],
        "not valid TOML",
        None,
    ),
    (
        ["aircraft", "new", "--geometry", B("none.toml"), "--out", B("o/tandem_uav")],
        "does not exist",
        None,
    ),
    (
        ["aircraft", "new", "--geometry", B("geo_ok.toml"), "--out", B("o/other")],
        "named after aircraft.name",
        None,
    ),
    # aircraft folders
    (["aircraft", "check", B("none")], "does not exist", None),
    (["aircraft", "info", B("none")], "does not exist", "aircraft info"),
    (["aircraft", "info", B("truncated/tandem_uav")], "aircraft check", "aircraft info"),
    (["aircraft", "info", B("refused/tandem_uav")], "aircraft check", "aircraft info"),
    (["aircraft", "info", B("gains_folder")], "not an aircraft folder", "aircraft info"),
]


def _resolve(args: list[str], bad: Path) -> list[str]:
    return [str(bad / a[1:]) if a.startswith("@") else a for a in args]


def previous_run(folder: Path, command: str) -> str:
    """A finished earlier run of `command` in `folder`; returns a digest of its files."""
    folder.mkdir(parents=True)
    (folder / MARKER).write_text(json.dumps({"command": command}) + "\n", encoding="utf-8")
    (folder / "result.csv").write_text("a,b\n1,2\n", encoding="utf-8")
    if command == "tune":
        (folder / "checkpoint.json").write_text("{}", encoding="utf-8")
    return tree_digest(folder)


def tree_digest(folder: Path) -> str:
    digest = hashlib.sha256()
    for path in sorted(folder.rglob("*")):
        digest.update(str(path.relative_to(folder)).encode())
        if path.is_file():
            digest.update(path.read_bytes())
    return digest.hexdigest()


def assert_one_sentence(result) -> str:
    """Exit 2, no traceback, stderr exactly one line `error: ...`; return that line."""
    assert result.exit_code == 2, (result.exit_code, result.output, result.exception)
    assert result.exception is None or isinstance(result.exception, SystemExit)
    message = result.stderr.strip()
    assert "Traceback" not in result.output and "Traceback" not in message
    assert message.startswith("error: ") and "\n" not in message, message
    return message


@pytest.mark.parametrize(
    ("args", "fragment", "previous"), CASES, ids=[" ".join(c[0])[:60] for c in CASES]
)
def test_bad_input_is_one_sentence_and_leaves_the_previous_run(
    args: list[str], fragment: str, previous: str | None, bad: Path, tmp_path: Path
) -> None:
    argv = _resolve(args, bad)
    out, before = tmp_path / "previous", None
    if previous is not None:
        before = previous_run(out, previous)
        argv += ["--out", str(out), "--force"]
    elif "--out" not in argv and argv[:2] != ["aircraft", "check"]:
        argv += ["--out", str(tmp_path / "new")]
    message = assert_one_sentence(runner.invoke(app, argv))
    assert fragment in message
    if before is not None:
        assert tree_digest(out) == before, "the earlier run in OUT changed"
        assert [p.name for p in tmp_path.iterdir()] == ["previous"], "a partial folder was left"


def test_the_suite_covers_every_command() -> None:
    commands = {c[0][0] if c[0][0] not in ("aircraft", "study") else " ".join(c[0][:2])
                for c in CASES}  # fmt: skip
    expected = {"run-drop", "tune", "monte-carlo", "replay", "aircraft check", "aircraft info",
                "aircraft new", "export-fcs", "study paper"}  # fmt: skip
    assert commands == expected and len(CASES) >= 60


def test_an_earlier_run_is_refused_without_force(tmp_path: Path) -> None:
    for command, argv in (
        ("run-drop", ["run-drop"]),
        ("monte-carlo", ["monte-carlo", "-n", "2"]),
        ("replay", ["replay", LOG]),
        ("aircraft info", ["aircraft", "info"]),
        ("export-fcs", ["export-fcs"]),
        ("tune", ["tune"]),
    ):
        out = tmp_path / command.replace(" ", "-")
        before = previous_run(out, command)
        message = assert_one_sentence(runner.invoke(app, [*argv, "--out", str(out)]))
        assert "already holds" in message and "--force" in message
        assert tree_digest(out) == before


def test_a_run_of_another_command_is_refused_even_with_force(tmp_path: Path) -> None:
    out = tmp_path / "mc"
    before = previous_run(out, "monte-carlo")
    result = runner.invoke(app, ["run-drop", "--out", str(out), "--force"])
    assert "holds a run of monte-carlo" in assert_one_sentence(result)
    assert tree_digest(out) == before


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["run-drop", "--seed", "abc"], "Invalid value for '--seed'"),
        (["run-drop", "--wind-from", "sideways"], "'sideways' is not one of 'head', 'tail'"),
        (["tune", "--strategy", "Q"], "'Q' is not one of 'A', 'B'"),
        (["monte-carlo", "--noise", "loud"], "'loud' is not one of 'awgn', 'snr-measured'"),
        (["replay"], "Missing argument 'log'"),
        (["run-drop", "--bogus"], "No such option: --bogus"),
    ],
)
def test_a_usage_error_typer_catches_is_one_sentence(
    tmp_path: Path, argv: list[str], fragment: str
) -> None:
    """Types and choices typer checks itself: exit 2, one sentence naming the option and the
    command's --help, no usage box, nothing written."""
    result = runner.invoke(app, [*argv, "--out", str(tmp_path / "x")])
    message = assert_one_sentence(result)
    assert fragment in message and message.endswith(f"(see pullup-jsb {argv[0]} --help)")
    assert "╭" not in result.output and not (tmp_path / "x").exists()


def test_no_arguments_still_show_the_help() -> None:
    result = runner.invoke(app, [])
    assert "Usage: pullup-jsb" in result.output and "run-drop" in result.output


def test_values_at_the_limits_are_accepted(study) -> None:
    """The other side of each limit above: its edge itself is a valid input."""
    from harness.flight.simulation import DropSetup, check_setup
    from harness.model.aircraft_info import MAX_TRIM_ROWS, trim_speeds
    from harness.runs.replay import Wind
    from harness.tuning.job import TuneConfig

    edge = DropSetup(hang_time_s=600.0, wind_speed_mps=100.0, turbulence_mps=100.0,
                     release_alt_m=20000.0, seed=SEED_MAX)  # fmt: skip
    check_setup(study, edge)
    check_setup(study, DropSetup(hang_time_s=0.0, seed=0))
    check_setup(study, DropSetup(hang_time_s=0.25))
    Wind(100.0, 360.0)
    Wind(0.0, -360.0)
    TuneConfig("B", "paper", 40, 10, SEED_MAX)
    assert len(trim_speeds(1.0, 1.0 + (MAX_TRIM_ROWS - 1) * 0.5, 0.5)) == MAX_TRIM_ROWS
