"""Sweep files: sampling, units parsed once, and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from reliefsim.cli import main
from reliefsim.errors import InputError
from reliefsim.sweep.spec import load_sweep, sample_inputs

LBF_IN = 4.4482216152605 / 0.0254


def test_grid_is_the_full_factorial_in_si(write_sweep):
    p = write_sweep("""
        [sweep]
        method = "grid"
        [vary]
        "valve.spring_rate" = { range = ["500 lbf/in", "2000 lbf/in"], steps = 4 }
        "valve.damping" = { values = ["0 lbf*s/in", "1 lbf*s/in"] }
    """)
    spec = load_sweep(p)
    assert spec.n_runs == 8
    x = sample_inputs(spec, {})
    assert np.allclose(np.unique(x["valve.spring_rate"]), np.linspace(500, 2000, 4) * LBF_IN)
    assert np.allclose(np.unique(x["valve.damping"]), [0.0, LBF_IN])
    pairs = set(zip(x["valve.spring_rate"].round(3), x["valve.damping"].round(6)))
    assert len(pairs) == 8


@pytest.mark.parametrize("method", ["random", "lhs", "sobol"])
def test_sampled_methods_stay_in_range_and_are_reproducible(write_sweep, method):
    p = write_sweep(f"""
        [sweep]
        method = "{method}"
        samples = 64
        seed = 3
        [vary]
        "circuit.pump.flow" = {{ range = ["5 gpm", "30 gpm"] }}
        "circuit.volume" = {{ range = ["50 in^3", "1000 in^3"], scale = "log" }}
    """)
    spec = load_sweep(p)
    a, b = sample_inputs(spec, {}), sample_inputs(spec, {})
    gpm = 3.785411784e-3 / 60
    q = a["circuit.pump.flow"] / gpm
    v = a["circuit.volume"] / 0.0254 ** 3
    assert q.min() >= 5 and q.max() <= 30 and np.ptp(q) > 15
    assert v.min() >= 50 and v.max() <= 1000
    assert np.array_equal(a["circuit.pump.flow"], b["circuit.pump.flow"])
    if method == "lhs":   # one sample per stratum
        strata = np.floor((q - 5) / 25 * 64).astype(int)
        assert len(set(strata)) == 64


def test_tolerances_about_the_nominal(write_sweep):
    p = write_sweep("""
        [sweep]
        method = "montecarlo"
        samples = 4000
        [vary]
        "valve.mass" = { distribution = "normal", rel_std = 0.05 }
        "fluid.bulk_modulus" = { distribution = "uniform", half_width = "10000 psi", nominal = "225000 psi" }
    """)
    spec = load_sweep(p)
    x = sample_inputs(spec, {"valve.mass": 0.1})
    m = x["valve.mass"]
    assert abs(m.mean() - 0.1) < 0.001 and abs(m.std() / 0.1 - 0.05) < 0.004
    b = x["fluid.bulk_modulus"] / 6894.757293168
    assert b.min() >= 215000 - 1e-6 and b.max() <= 235000 + 1e-6 and abs(b.mean() - 225000) < 500


BAD = [
    ('"valve.sprng_rate" = { range = ["500 lbf/in", "2000 lbf/in"] }', "valve.sprng_rate", "unknown key"),
    ('"valve.spring_rate" = { range = ["5 gpm", "20 gpm"] }', "valve.spring_rate", "force/length"),
    ('"valve.damping" = { range = ["-1 lbf*s/in", "1 lbf*s/in"] }', "valve.damping", "negative"),
]


@pytest.mark.parametrize("line,key,words", BAD)
def test_bad_vary_entries_name_the_key(write_sweep, line, key, words, capsys, tmp_path):
    p = write_sweep(f"""
        [sweep]
        method = "sobol"
        samples = 8
        [vary]
        {line}
    """)
    with pytest.raises(InputError) as exc:
        load_sweep(p)
    assert key in str(exc.value) and words in str(exc.value)
    code = main(["sweep", str(p), "-o", str(tmp_path / "o"), "-q"])
    err = capsys.readouterr().err
    assert code == 2 and key in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("sweep_table", ['method = "sobol"\nsamples = 0', 'method = "grid"'])
def test_zero_samples_is_an_error(write_sweep, sweep_table, capsys, tmp_path):
    steps = "steps = 0" if "grid" in sweep_table else ""
    p = write_sweep(f"""
        [sweep]
        {sweep_table}
        [vary]
        "valve.damping" = {{ range = ["0 lbf*s/in", "1 lbf*s/in"] {"," if steps else ""} {steps} }}
    """)
    code = main(["sweep", str(p), "-o", str(tmp_path / "o"), "-q"])
    err = capsys.readouterr().err
    assert code == 2
    assert ("sweep.samples" in err or "valve.damping" in err) and "at least 1" in err


def test_an_unreachable_scheduler_fails_fast(write_sweep, capsys, tmp_path):
    import socket
    import time

    with socket.socket() as s:          # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    p = write_sweep("""
        [sweep]
        method = "grid"
        [vary]
        "valve.damping" = { values = ["0 lbf*s/in"] }
    """)
    t0 = time.perf_counter()
    code = main(["sweep", str(p), "-o", str(tmp_path / "o"), "-q", "--scheduler", f"tcp://127.0.0.1:{port}"])
    assert code == 2 and time.perf_counter() - t0 < 10
    assert "--scheduler" in capsys.readouterr().err
