"""Flight logs whose drones' clocks disagree slightly (fsapio.flight_log.match_timestamps):
rows within ``time_tolerance`` are one instant, a drone off by more is reported by an
UnmatchedRowsWarning with the count of its rows, never silently scored as alone."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import fsapio
from fsapio import flight_log
from fsapio.cli.score import score_log
from fsapio.flight_log import UnmatchedRowsWarning, match_timestamps, read_flight_log
from fsapio.indicators import INDICATOR_NAMES

from .test_flight_log import PARAMETERS

DEGREE = INDICATOR_NAMES.index("degree")
FRAME = fsapio.SafetyModel.fit(
    np.random.default_rng(0).uniform(0, 1, (50, 9))
)  # 8 + closest_approach


def log_text(offsets: list[float], steps: int = 10, dt: float = 0.5) -> str:
    """Drones 40 m apart flying along x at 2 m/s, sampled every ``dt`` s; drone i's
    clock reads ``offsets[i]`` s ahead. Positions are the true ones, whatever the clock."""
    lines = ["t,id,x,y,z"]
    for k in range(steps):
        for i, offset in enumerate(offsets):
            lines.append(f"{k * dt + offset!r},{i},{2.0 * k * dt},{40.0 * i},60")
    return "\n".join(lines) + "\n"


def write(tmp_path: Path, text: str, name: str = "log.csv") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def read_quietly(path: Path, **kwargs) -> flight_log.FlightLog:
    """Reads ``path``, failing on any warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return read_flight_log(path, **kwargs)


def test_a_clock_off_by_a_millisecond_is_scored_with_the_others(tmp_path: Path) -> None:
    exact = read_quietly(write(tmp_path, log_text([0.0] * 4), "exact.csv"))
    offset = read_quietly(write(tmp_path, log_text([0.0, 0.0, 0.001, 0.0]), "offset.csv"))
    assert offset.time_tolerance == pytest.approx(0.125)  # a quarter of the 0.5 s step
    assert offset.complete and offset.unmatched_rows == 0 and offset.aligned_rows == 10
    np.testing.assert_array_equal(offset.times, exact.times)
    np.testing.assert_array_equal(offset.positions, exact.positions)
    np.testing.assert_array_equal(offset.velocities, exact.velocities)
    scored, _ = score_log(offset, PARAMETERS, FRAME)
    reference, _ = score_log(exact, PARAMETERS, FRAME)
    assert (scored.indicators[:, 2, DEGREE] == 3).all()  # the three others within 300 m
    np.testing.assert_array_equal(scored.scores, reference.scores)


def test_a_clock_off_by_more_than_the_tolerance_is_counted_and_warned(tmp_path: Path) -> None:
    path = write(tmp_path, log_text([0.0, 0.0, 0.001, 0.0]))
    with pytest.warns(UnmatchedRowsWarning) as caught:
        log = read_flight_log(path, time_tolerance=0.0005)
    assert len(caught) == 1
    message = str(caught[0].message)
    assert message.startswith(f"{path}: 10 of 40 rows match no other drone's timestamp")
    assert "time_tolerance = 0.0005 s" in message and "'2': 10" in message
    assert log.unmatched_rows == 10 and log.aligned_rows == 0 and len(log.times) == 20
    # what the warning announces: drone 2 alone at its own instants, degree 0
    scored, _ = score_log(log, PARAMETERS, FRAME)
    alone = log.present[:, 2]
    assert (scored.indicators[alone, 2, DEGREE] == 0).all()


def test_exact_matching_is_time_tolerance_zero(tmp_path: Path) -> None:
    path = write(tmp_path, log_text([0.0, 0.0, 1e-9, 0.0]))
    with pytest.warns(UnmatchedRowsWarning, match="10 of 40 rows"):
        assert read_flight_log(path, time_tolerance=0).unmatched_rows == 10
    assert read_quietly(path).unmatched_rows == 0


def test_the_default_follows_the_logs_sampling_interval(tmp_path: Path) -> None:
    # the same 0.2 s offset: matched at a 1 s step (tolerance 0.25 s), not at 0.5 s
    slow = read_quietly(write(tmp_path, log_text([0.0, 0.2, 0.0], dt=1.0), "slow.csv"))
    assert slow.time_tolerance == pytest.approx(0.25) and slow.unmatched_rows == 0
    with pytest.warns(UnmatchedRowsWarning, match="'1': 10"):
        fast = read_flight_log(write(tmp_path, log_text([0.0, 0.2, 0.0], dt=0.5), "fast.csv"))
    assert fast.time_tolerance == pytest.approx(0.125) and fast.unmatched_rows == 10


def test_a_tolerance_wider_than_a_drones_period_is_refused(tmp_path: Path) -> None:
    path = write(tmp_path, log_text([0.0, 0.0], steps=3, dt=0.5))
    with pytest.raises(fsapio.ConfigError) as caught:
        read_flight_log(path, time_tolerance=0.6)
    assert str(caught.value) == (
        f"{path}: line 4: drone '0' has two rows in one frame (t = 0.0 at line 2 and "
        "t = 0.5): time_tolerance = 0.6 s is not below its logging period; give a smaller "
        "time_tolerance (--time-tolerance; 0 for exact times)"
    )


@pytest.mark.parametrize(
    ("value", "error"),
    [(-0.1, ValueError), (float("nan"), ValueError), (float("inf"), ValueError),
     ("0.1", TypeError), (True, TypeError)],
)  # fmt: skip
def test_bad_tolerances_are_refused_by_name(tmp_path: Path, value, error) -> None:
    path = write(tmp_path, log_text([0.0, 0.0]))
    for reader in (read_flight_log, flight_log.read_flight_log_python):
        with pytest.raises(error, match=r"^time_tolerance must be"):
            reader(path, time_tolerance=value)


def test_a_single_drone_is_never_unmatched(tmp_path: Path) -> None:
    assert read_quietly(write(tmp_path, log_text([0.3]))).unmatched_rows == 0


def test_frames_span_at_most_the_tolerance() -> None:
    # 0, 0.1, 0.2, 0.3 chained by 0.1 s gaps: frames of at most 0.15 s, from the earliest
    t = np.array([0.0, 0.1, 0.2, 0.3, 0.3])
    times, frame, tolerance = match_timestamps(t, np.arange(5), 0.15)
    assert tolerance == 0.15 and frame.tolist() == [0, 0, 1, 1, 1]
    # the frame's time is the timestamp most rows carry
    assert times.tolist() == [0.0, 0.3]


# ------------------------------------------------------------------ properties
DRONES = st.integers(3, 6)


@given(
    n=DRONES,
    steps=st.integers(2, 8),
    dt=st.sampled_from([0.05, 0.1, 0.5, 1.0, 2.0]),
    fractions=st.lists(st.floats(-0.1, 0.1), min_size=6, max_size=6),
)
def test_offsets_within_the_default_tolerance_change_nothing_but_the_times(
    tmp_path_factory, n: int, steps: int, dt: float, fractions: list[float]
) -> None:
    """Clocks off by up to a tenth of a step (frames span at most a quarter): the same
    frames, positions and presence as the synchronous log, times within the offsets."""
    offsets = [f * dt for f in fractions[:n]]
    folder = tmp_path_factory.mktemp("clocks")
    exact = read_quietly(write(folder, log_text([0.0] * n, steps, dt), "exact.csv"))
    log = read_quietly(write(folder, log_text(offsets, steps, dt), "offset.csv"))
    assert log.complete and log.unmatched_rows == 0 and log.present.shape == (steps, n)
    np.testing.assert_array_equal(log.positions, exact.positions)
    assert np.abs(log.times - exact.times).max() <= max(map(abs, offsets)) + 1e-12
    assert log.time_tolerance == pytest.approx(dt / 4)


@given(
    n=DRONES,
    steps=st.integers(2, 8),
    dt=st.sampled_from([0.05, 0.1, 0.5, 1.0, 2.0]),
    late=st.integers(0, 5),
    fraction=st.floats(0.3, 0.45),
)
def test_a_clock_off_by_more_than_the_tolerance_is_always_reported(
    tmp_path_factory, n: int, steps: int, dt: float, late: int, fraction: float
) -> None:
    """One drone off by 0.3–0.45 of a step (beyond the quarter-step default): every one
    of its rows is counted, the warning says how many, and nothing else is unmatched."""
    offsets = [0.0] * n
    offsets[late % n] = fraction * dt
    path = write(tmp_path_factory.mktemp("clocks"), log_text(offsets, steps, dt))
    with pytest.warns(UnmatchedRowsWarning) as caught:
        log = read_flight_log(path)
    assert log.unmatched_rows == steps
    assert f": {steps} of {steps * n} rows" in str(caught[0].message)
    assert f"'{late % n}': {steps}" in str(caught[0].message)
