"""The Result of a transient: time series, events, summary."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

# time-series columns and the quantity (for units) each one is
SERIES_QUANTITIES = {
    "time": "time",
    "lift": "length",
    "velocity": "velocity",
    "acceleration": "acceleration",
    "pressure": "pressure",
    "valve_flow": "flow",
    "flow_area": "area",
    "load_flow": "flow",
    "pump_flow": "flow",
}


@dataclass
class Result:
    """Outcome of :func:`reliefsim.simulate`.

    Attributes
    ----------
    series : dict of str -> ndarray
        Time series in SI: ``time`` [s], ``lift`` [m], ``velocity`` [m/s],
        ``acceleration`` [m/s²], ``pressure`` [Pa], ``valve_flow``,
        ``load_flow``, ``pump_flow`` [m³/s], ``flow_area`` [m²], plus
        ``mode`` and ``is_event`` (rows added at events). Models with more
        bodies or pressures add their own columns.
    events : list of EventRecord
    summary : dict
        Scalars in SI (see ``docs/outputs.md``).
    scenario : Scenario or None
    """

    series: dict[str, np.ndarray]
    events: list
    summary: dict[str, Any]
    scenario: Any = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def complete(self) -> bool:
        return bool(self.summary.get("complete", False))

    def __getattr__(self, name: str):
        series = self.__dict__.get("series")
        if series is not None and name in series:
            return series[name]
        raise AttributeError(name)

    def to_dataframe(self, units: str = "si"):
        """Time series as a :class:`pandas.DataFrame` with unit-suffixed columns."""
        import pandas as pd

        from .output import series_table

        cols, data = series_table(self, units)
        return pd.DataFrame(dict(zip(cols, data)))

    def events_dataframe(self):
        import pandas as pd

        return pd.DataFrame([e.as_dict() for e in self.events],
                            columns=["time", "kind", "body", "contact", "velocity_before",
                                     "velocity_after", "lift", "pressure"])

    def __repr__(self) -> str:
        s = self.summary
        return (f"Result(regime={s.get('regime')!r}, peak_pressure_pa={s.get('peak_pressure_pa', float('nan')):.6g}, "
                f"impacts={s.get('impacts')}, rows={len(self.series.get('time', []))}, complete={s.get('complete')})")
