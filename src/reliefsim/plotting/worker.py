"""A plot worker process: matplotlib loads on the second core while the run computes.

``reliefsim run`` starts the worker first; the worker imports matplotlib at
once, then waits on its standard input for one pickled job (the data to draw
and the path). Importing matplotlib is half the time of a cold run, and this
takes it off the critical path. If the worker fails for any reason, the plot
is drawn in-process instead, so the file is never lost.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
from types import SimpleNamespace


_EARLY: "PlotWorker | None" = None


def start_early() -> None:
    """Start a worker now, for the next :meth:`PlotWorker.start` to take over."""
    global _EARLY
    if _EARLY is None:
        _EARLY = PlotWorker._spawn()


class PlotWorker:
    """Handle of a started worker (``None``-safe: ``start()`` may return None)."""

    def __init__(self, proc: subprocess.Popen):
        self.proc = proc

    @classmethod
    def start(cls) -> "PlotWorker | None":
        """A running worker: the one started early, if any, else a new one."""
        global _EARLY
        early, _EARLY = _EARLY, None
        if early is not None and early.proc.poll() is None:
            return early
        return cls._spawn()

    @classmethod
    def _spawn(cls) -> "PlotWorker | None":
        try:
            proc = subprocess.Popen([sys.executable, "-m", "reliefsim.plotting.worker"], stdin=subprocess.PIPE,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        except OSError:
            return None
        return cls(proc)

    def cancel(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()

    def plot(self, result, path, units: str) -> bool:
        """Send the job and wait for the PNG; False if the worker did not make it."""
        return self.submit(result, path, units) and self.wait()

    def submit(self, result, path, units: str) -> bool:
        """Send the job without waiting; False if the worker cannot take it."""
        job = {
            "path": str(path), "units": units,
            "series": result.extra.get("fine") or result.series,
            "summary": {k: result.summary.get(k) for k in ("regime", "cracking_pressure_pa")},
            "events": [(e.time, e.kind, e.lift) for e in result.events],
            "name": result.scenario.name if result.scenario is not None else "",
            "max_lift": getattr(getattr(result.scenario, "valve", None), "max_lift", None),
        }
        try:
            self.proc.stdin.write(pickle.dumps(job, protocol=pickle.HIGHEST_PROTOCOL))
            self.proc.stdin.close()
            return True
        except OSError:
            self.cancel()
            return False

    def wait(self) -> bool:
        """Wait for the submitted plot; True if the worker wrote it."""
        try:
            return self.proc.wait(timeout=120) == 0
        except subprocess.TimeoutExpired:
            self.cancel()
            return False


def _serve() -> int:
    import io

    from matplotlib.figure import Figure  # the point: load matplotlib while the parent computes

    from .transient import plot_transient

    # warm up fonts, text layout and the PNG writer on a throw-away figure, also while waiting
    fig = Figure(figsize=(2, 2))
    ax = fig.subplots(2, 1, sharex=True)
    ax[0].plot([0, 1], [0, 1], label="warm-up")
    ax[0].legend(fontsize=8)
    ax[1].set_xlabel("time [ms]")
    fig.suptitle("warm-up")
    fig.tight_layout()
    fig.savefig(io.BytesIO(), format="png", dpi=20)

    data = sys.stdin.buffer.read()
    if not data:
        return 0
    job = pickle.loads(data)
    events = [SimpleNamespace(time=t, kind=k, lift=x) for t, k, x in job["events"]]
    scenario = SimpleNamespace(name=job["name"], valve=SimpleNamespace(max_lift=job["max_lift"])) \
        if job["max_lift"] is not None else None
    result = SimpleNamespace(series=job["series"], extra={}, events=events, summary=job["summary"], scenario=scenario)
    plot_transient(result, job["path"], units=job["units"])   # the PNG is written and closed here
    os._exit(0)   # skip the interpreter's teardown of matplotlib: the parent is waiting on our exit


if __name__ == "__main__":
    raise SystemExit(_serve())
