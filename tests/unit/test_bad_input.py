"""Every bad-input case: one clear line naming file, key, value and expectation; exit 2."""

import json
import os
import subprocess
import sys

import pytest

import reliefsim
from reliefsim.cli import main
from reliefsim.errors import InputError

try:
    import tomli_w  # noqa: F401
except ImportError:  # pragma: no cover
    tomli_w = None


def write_toml(path, doc):
    """Minimal TOML writer for the nested dicts of these tests."""
    lines = []

    def emit(table, prefix):
        scalars = {k: v for k, v in table.items() if not isinstance(v, dict)}
        if prefix:
            lines.append(f"[{prefix}]")
        for k, v in scalars.items():
            lines.append(f"{k} = {json.dumps(v) if not isinstance(v, bool) else str(v).lower()}")
        for k, v in table.items():
            if isinstance(v, dict):
                emit(v, f"{prefix}.{k}" if prefix else k)

    emit(doc, "")
    path.write_text("\n".join(lines) + "\n")
    return path


CASES = [
    # (section path, key, value, expected fragment)
    (("valve",), "spring_rat", "1030 lbf/in", "unknown key; did you mean 'valve.spring_rate'?"),
    (("valve",), "spring_rate", "1030 lbf", "needs force/length, got force"),
    (("valve",), "mass", "heavy", "could not parse"),
    (("valve",), "mass", "nan lbf*s^2/in", "NaN or infinity"),
    (("valve",), "max_lift", "inf in", "NaN or infinity"),
    (("valve",), "mass", "0 kg", "must be greater than 0"),
    (("valve",), "mass", "-1 g", "must be greater than 0"),
    (("circuit",), "volume", "0 in^3", "must be greater than 0"),
    (("fluid",), "bulk_modulus", "-5 psi", "must be greater than 0"),
    (("valve",), "spring_rate", "0 lbf/in", "must be greater than 0"),
    (("valve",), "discharge_coefficient", 1.2, "must be in (0, 1]"),
    (("valve",), "discharge_coefficient", 0.0, "must be in (0, 1]"),
    (("valve",), "stop_restitution", 1.5, "must be in [0, 1]"),
    (("valve",), "seat_restitution", -0.1, "must be in [0, 1]"),
    (("valve",), "max_lift", "0 in", "must be greater than 0"),
    (("valve",), "max_lift", "-0.1 in", "must be greater than 0"),
    (("valve",), "damping", "0.3 lbf*s", "needs force*time/length"),
    (("simulation",), "method", "Euler", "expected one of"),
    (("circuit", "pump"), "flow", "20", "with units"),
]


@pytest.mark.parametrize("section,key,value,fragment", CASES)
def test_bad_value_gives_one_line_and_exit_2(tmp_path, run1_doc, capsys, section, key, value, fragment):
    node = run1_doc
    for s in section:
        node = node[s]
    if key == "spring_rate":
        node.pop("spring", None)
    node[key] = value
    path = write_toml(tmp_path / "bad.toml", run1_doc)
    code = main(["run", str(path), "-o", str(tmp_path / "out"), "--no-plot", "--no-table"])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1, err
    dotted = ".".join(section + (key,))
    assert str(path) in err and dotted in err and fragment in err, err


def test_missing_required_key(tmp_path, run1_doc, capsys):
    del run1_doc["valve"]["max_lift"]
    path = write_toml(tmp_path / "m.toml", run1_doc)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert "valve.max_lift" in err and "missing required key" in err and str(path) in err


def test_two_preload_settings_conflict(run1_doc):
    run1_doc["valve"]["cracking_pressure"] = "600 psi"
    with pytest.raises(InputError, match="only one way of setting the preload"):
        reliefsim.load_scenario(run1_doc)


def test_unused_key_for_the_model_is_rejected(run1_doc):
    run1_doc["valve"]["flow_area"]["width"] = "1 in"
    with pytest.raises(InputError, match="not used by flow-area model 'polynomial'"):
        reliefsim.load_scenario(run1_doc)


def test_unknown_section(run1_doc):
    run1_doc["valv"] = {"mass": "1 g"}
    with pytest.raises(InputError, match="unknown section"):
        reliefsim.load_scenario(run1_doc)


def test_bad_set_override(scenarios_dir, tmp_path, capsys):
    code = main(["run", str(scenarios_dir / "thesis-run1.toml"), "--set", "valve.damping=0.3 lbf",
                 "-o", str(tmp_path), "--no-plot", "--no-table"])
    err = capsys.readouterr().err
    assert code == 2 and "--set: valve.damping = '0.3 lbf': needs force*time/length, got force" in err


def test_set_override_is_applied(scenarios_dir, tmp_path, capsys):
    code = main(["run", str(scenarios_dir / "thesis-run1.toml"), "--set", 'valve.damping="3 lbf*s/in"',
                 "--set", "simulation.duration=\"20 ms\"", "-o", str(tmp_path), "--no-plot", "--no-table"])
    assert code == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["duration_s"] == pytest.approx(0.02)
    assert summary["impacts"] == 0


def test_missing_file(tmp_path, capsys):
    assert main(["run", str(tmp_path / "nope.toml")]) == 2
    assert "file not found" in capsys.readouterr().err


def test_invalid_toml(tmp_path, capsys):
    p = tmp_path / "x.toml"
    p.write_text("[valve\nmass = 1")
    assert main(["check", str(p)]) == 2
    assert "not valid TOML" in capsys.readouterr().err


def test_unwritable_output_directory(tmp_path, scenarios_dir, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code = main(["run", str(scenarios_dir / "thesis-run1.toml"), "-o", str(blocker / "sub"), "--no-plot"])
    assert code == 2
    assert "--output" in capsys.readouterr().err


def test_bad_units_option(scenarios_dir, capsys):
    assert main(["run", str(scenarios_dir / "thesis-run1.toml"), "--units", "imperial"]) == 2
    assert "--units = 'imperial'" in capsys.readouterr().err


def test_solver_failure_writes_partial_results_and_exits_3(tmp_path, scenarios_dir, capsys):
    out = tmp_path / "out"
    code = main(["run", str(scenarios_dir / "thesis-run1.toml"), "--set", "simulation.max_impacts=2",
                 "-o", str(out), "--no-plot", "--no-table"])
    err = capsys.readouterr().err
    assert code == 3
    assert "more than 2 impacts" in err and "t = " in err and "lift=" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False
    rows = (out / "timeseries.csv").read_text().splitlines()
    assert len(rows) > 10                                    # the part computed before the failure
    assert len((out / "events.csv").read_text().splitlines()) >= 4


def test_real_process_exit_code_and_no_traceback(tmp_path, run1_doc):
    run1_doc["valve"]["spring_rate"] = "1030 lbf"
    del run1_doc["valve"]["spring"]
    path = write_toml(tmp_path / "bad.toml", run1_doc)
    proc = subprocess.run([sys.executable, "-m", "reliefsim", "run", str(path)], capture_output=True, text=True,
                          env={**os.environ, "PYTHONWARNINGS": "ignore"})
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert proc.stderr.strip() == f"reliefsim: error: {path}: valve.spring_rate = '1030 lbf': needs force/length, got force"


def test_step_cap_reports_a_collapsing_step(tmp_path, scenarios_dir, capsys):
    """A pilot valve at rest without the laminar blend: √Δp at Δp → 0 collapses the step."""
    out = tmp_path / "o"
    code = main(["run", str(scenarios_dir / "pilot-3000psi.toml"), "--set", 'valve.laminar_pressure="0 psi"',
                 "--set", 'circuit.pump.profile="step"', "--set", 'circuit.pump.initial_flow="30 gpm"',
                 "--set", 'circuit.pump.flow="0 gpm"', "--set", 'circuit.pump.start_time="60 ms"',
                 "--set", 'simulation.duration="120 ms"', "--set", "simulation.max_steps=6000",
                 "-o", str(out), "--no-plot", "--no-table"])
    err = capsys.readouterr().err
    assert code == 3
    assert "more than 6000 steps" in err and "laminar_pressure" in err
    assert json.loads((out / "summary.json").read_text())["complete"] is False
