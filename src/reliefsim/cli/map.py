"""``reliefsim map SWEEP.toml``: a 2-D regime map over two swept parameters."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

HOPF_POINTS = 25


def register(app) -> None:
    import typer

    @app.command("map")
    def map_(
        sweep_file: Path = typer.Argument(..., help="Sweep file (TOML) varying at least two parameters."),
        output: Optional[Path] = typer.Option(None, "-o", "--output",
                                              help="Output directory (default: out/<sweep name>)."),
        x: Optional[str] = typer.Option(None, "--x", help="Key on the horizontal axis (default: x of the "
                                                          "\\[map] table, or the first swept key)."),
        y: Optional[str] = typer.Option(None, "--y", help="Key on the vertical axis (default: y of the "
                                                          "\\[map] table, or the second swept key)."),
        workers: Optional[int] = typer.Option(None, "--workers", help="Embedded Dask LocalCluster of N workers."),
        scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Existing Dask cluster address."),
        resume: bool = typer.Option(False, "--resume", help="Keep the finished chunks of an interrupted sweep."),
        quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar."),
    ) -> None:
        """Run the sweep, then draw its regime map (map.png) and write the data (map.parquet)."""
        from ..errors import InputError
        from ..sweep.spec import load_sweep
        from .common import fail_input
        from .sweep import execute

        try:
            spec = load_sweep(sweep_file)
            xkey, ykey = axes(spec, x, y)
        except InputError as exc:
            fail_input(exc)
        outcome = execute(sweep_file, output, workers=workers, scheduler=scheduler, resume=resume,
                          progress=not quiet)
        png, data = draw(spec, outcome.path, xkey, ykey)
        typer.echo(f"regime map of {outcome.runs} runs -> {png} (data: {data})")


def axes(spec, x, y):
    from ..errors import MISSING, InputError

    keys = spec.keys
    x = x or spec.map.get("x") or (keys[0] if keys else None)
    y = y or spec.map.get("y") or next((k for k in keys if k != x), None)
    if len(keys) < 2 or y is None:
        raise InputError("vary", MISSING, "a map needs at least two swept parameters", spec.path)
    for opt, k in (("--x", x), ("--y", y)):
        if k not in keys:
            raise InputError(opt, k, "expected one of the swept keys: " + ", ".join(keys), spec.path)
    if x == y:
        raise InputError("--y", y, "must differ from --x", spec.path)
    return x, y


def _unit(spec, key):
    """(factor, label) to show SI values of ``key`` in the unit the sweep file used."""
    from ..units import to_si

    d = next(dd for dd in spec.dims if dd.key == key)
    if d.unit_text and d.dim not in ("dimensionless", "angle"):
        try:
            return to_si(f"1 {d.unit_text}", d.dim), f"{key} [{d.unit_text}]"
        except Exception:
            pass
    from ..units import DIMENSIONS

    si = DIMENSIONS.get(d.dim, ("", "", ""))[1]
    return 1.0, f"{key} [{si}]" if si else key


def draw(spec, results_path, xkey, ykey):
    import numpy as np
    import pyarrow as pa
    import pyarrow.parquet as pq

    from ..plotting.maps import hopf_margin, regime_map
    from ..sweep.runner import prepare

    cols = ["run", xkey, ykey, "regime", "dominant_frequency_hz", "peak_pressure_pa", "impacts", "status"]
    df = pq.read_table(results_path, columns=cols).to_pandas()
    df.loc[df["status"] != "ok", "regime"] = "failed"
    outdir = Path(results_path).parent
    data_path = outdir / "map.parquet"
    pq.write_table(pa.Table.from_pandas(df, preserve_index=False), data_path)
    boundary = None
    try:
        _spec, plan, inputs = prepare(spec.path)
        others = {k: float(np.median(np.asarray(v, float))) for k, v in inputs.items() if k not in (xkey, ykey)}
        xs = np.linspace(df[xkey].min(), df[xkey].max(), HOPF_POINTS)
        ys = np.linspace(df[ykey].min(), df[ykey].max(), HOPF_POINTS)
        z = hopf_margin(plan, others, xkey, ykey, xs, ys)
        boundary = (xs, ys, z)
        gx, gy = np.meshgrid(xs, ys)
        pq.write_table(pa.table({xkey: gx.ravel(), ykey: gy.ravel(), "damping_minus_critical_n_s_m": z.ravel()}),
                       outdir / "map_hopf.parquet")
    except Exception:   # no stability analysis for this valve type: no overlay
        boundary = None
    fx, lx = _unit(spec, xkey)
    fy, ly = _unit(spec, ykey)
    fig = regime_map(df[xkey], df[ykey], df["regime"], xlabel=lx, ylabel=ly, xfactor=fx, yfactor=fy,
                     boundary=boundary, title=f"Regime map: {Path(spec.path).stem} ({len(df)} runs)")
    png = outdir / "map.png"
    fig.savefig(png)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return png, data_path
