"""``reliefsim map``: PNG, the data behind it, the Hopf overlay, bad axes."""

from __future__ import annotations

import pyarrow.parquet as pq

from reliefsim.cli import main


def _sweep(write_sweep):
    return write_sweep("""
        [sweep]
        method = "grid"
        [set]
        "simulation.duration" = "20 ms"
        "simulation.rtol" = 1e-6
        [vary]
        "circuit.pump.flow" = { range = ["5 gpm", "30 gpm"], steps = 3 }
        "valve.damping" = { range = ["0 lbf*s/in", "0.4 lbf*s/in"], steps = 4 }
        [map]
        x = "circuit.pump.flow"
        y = "valve.damping"
    """)


def test_map_writes_png_and_data(write_sweep, tmp_path):
    out = tmp_path / "m"
    assert main(["map", str(_sweep(write_sweep)), "-o", str(out), "-q"]) == 0
    png = (out / "map.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 5000
    data = pq.read_table(out / "map.parquet").to_pandas()
    assert len(data) == 12 and {"circuit.pump.flow", "valve.damping", "regime"} <= set(data.columns)
    res = pq.read_table(out / "results.parquet").to_pandas()
    assert list(data["regime"]) == list(res["regime"])
    hopf = pq.read_table(out / "map_hopf.parquet").to_pandas()
    z = hopf["damping_minus_critical_n_s_m"]
    assert (z < 0).any() and (z > 0).any()      # the boundary crosses this map


def test_map_rejects_an_axis_that_is_not_swept(write_sweep, tmp_path, capsys):
    code = main(["map", str(_sweep(write_sweep)), "-o", str(tmp_path / "m"), "-q", "--x", "valve.mass"])
    assert code == 2 and "--x" in capsys.readouterr().err
