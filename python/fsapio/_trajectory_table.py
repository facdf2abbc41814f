"""A run's recorded arrays as one long table: one row per recorded step and drone."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from fsapio.indicators import INDICATOR_NAMES, OBSTACLE_INDICATOR_NAMES

if TYPE_CHECKING:
    from fsapio.sim_result import SimResult


def indicator_columns(width: int, names: tuple[str, ...] = ()) -> tuple[str, ...]:
    """The column names of an indicator row of ``width`` columns: ``names`` (the
    scenario's [`Scenario.indicator_names`][fsapio.Scenario.indicator_names]) when given, else the
    eight indicators, then the two obstacle columns when there are ten."""
    if not names:
        names = INDICATOR_NAMES + (OBSTACLE_INDICATOR_NAMES if width > len(INDICATOR_NAMES) else ())
    if len(names) != width:
        raise ValueError(f"indicator rows have {width} columns; expected {len(names)}")
    return tuple(names)


def trajectory_table(result: SimResult) -> Any:
    """The ``pyarrow.Table`` of [`fsapio.SimResult.to_arrow`][fsapio.SimResult.to_arrow]."""
    import pyarrow as pa

    steps, drones = len(result.times), result.scenario.n_drones
    columns: dict[str, Any] = {
        "t": pa.array(np.repeat(result.times, drones), type=pa.float64()),
        "id": pa.array(np.tile(np.arange(drones, dtype=np.int64), steps), type=pa.int64()),
    }
    for name, array in (("", result.positions), ("v", result.velocities)):
        if array is not None:
            flat = array.reshape(steps * drones, 3)
            for k, axis in enumerate("xyz"):
                columns[name + axis] = pa.array(flat[:, k], type=pa.float64())
    if result.scores is not None:
        columns["score"] = pa.array(result.scores.reshape(-1), type=pa.float64())
    if result.zones is not None:
        columns["zone"] = pa.array(result.zones.reshape(-1), type=pa.int8())
    if result.indicators is not None:
        width = result.indicators.shape[-1]
        flat = result.indicators.reshape(steps * drones, width)
        for k, name in enumerate(indicator_columns(width, result.scenario.indicator_names)):
            columns[name] = pa.array(flat[:, k], type=pa.float64())
    return pa.table(columns)
