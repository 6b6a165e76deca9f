"""The fast path (numpy over parameter rows) builds the same runs as the scenario builders."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from reliefsim.solvers.batch import pack_one
from reliefsim.sweep.plan import build_run, fast_rows
from reliefsim.sweep.runner import prepare

RUN1 = Path(__file__).resolve().parents[2] / "scenarios" / "thesis-run1.toml"


@pytest.mark.parametrize("preload", ['preload = "135 lbf"', 'cracking_pressure = "650 psi"',
                                     'spring_deflection = "0.12 in"'])
def test_fast_rows_equal_generic_rows(write_sweep, tmp_path, preload):
    base = tmp_path / "base.toml"
    text = RUN1.read_text().replace('preload = "135 lbf"', preload)
    text = text.replace('spring = "thesis spring 2"', 'spring_rate = "1030 lbf/in"')
    base.write_text(text.replace('initial_pressure = "608 psi"', 'initial_pressure = "cracking"'))
    p = write_sweep("""
        [sweep]
        method = "random"
        samples = 12
        [vary]
        "valve.spring_rate" = { range = ["500 lbf/in", "2000 lbf/in"] }
        "valve.pressure_area" = { range = ["0.15 in^2", "0.3 in^2"] }
        "circuit.tank_pressure" = { range = ["0 psi", "50 psi"] }
        "circuit.volume" = { range = ["50 in^3", "1000 in^3"] }
        "valve.max_lift" = { range = ["0.02 in", "0.1 in"] }
        "circuit.pump.flow" = { range = ["5 gpm", "30 gpm"] }
    """)
    p.write_text(p.read_text().replace(RUN1.as_posix(), base.as_posix()))
    spec, plan, inputs = prepare(p)
    assert plan.fast
    rows, bad = fast_rows(plan, inputs)
    assert (bad == "").all()
    for i in range(spec.n_runs):
        sc = build_run(plan, {k: inputs[k][i] for k in spec.keys})
        np.testing.assert_allclose(rows[i], pack_one(sc), rtol=1e-14, atol=0)


def test_out_of_range_samples_become_failed_runs(write_sweep):
    from reliefsim.sweep.chunks import run_chunk

    p = write_sweep("""
        [sweep]
        method = "montecarlo"
        samples = 40
        seed = 1
        [set]
        "simulation.duration" = "5 ms"
        [vary]
        "valve.damping" = { distribution = "normal", nominal = "0.01 lbf*s/in", std = "0.02 lbf*s/in" }
    """)
    spec, plan, inputs = prepare(p)
    t = run_chunk(plan, 0, inputs).to_pandas()
    neg = t["valve.damping"] < 0
    assert neg.any() and (~neg).any()
    assert (t.loc[neg, "status"] == "failed").all()
    assert t.loc[neg, "message"].str.contains("valve.damping").all()
    assert (t.loc[~neg, "status"] == "ok").all()
