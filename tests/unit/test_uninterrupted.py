"""fsapio._uninterrupted: SIGINT and SIGTERM held back by a section, delivered after it."""

from __future__ import annotations

import os
import signal
import threading
import time
from collections.abc import Iterator
from types import FrameType

import pytest

from fsapio._uninterrupted import uninterrupted


@pytest.fixture(autouse=True)
def restore_handlers() -> Iterator[None]:
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield
    for s, handler in saved.items():
        signal.signal(s, handler)


def deliver(signum: int) -> None:
    """A process-directed signal (any thread may take it), then time for Python to
    run the handler."""
    os.kill(os.getpid(), signum)
    for _ in range(20):
        time.sleep(0.005)


def test_sigint_is_raised_after_the_block_not_inside() -> None:
    signal.signal(signal.SIGINT, signal.default_int_handler)
    reached_end = False
    with pytest.raises(KeyboardInterrupt):
        with uninterrupted():
            deliver(signal.SIGINT)
            reached_end = True
    assert reached_end
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_custom_handler_runs_once_after_the_block() -> None:
    calls: list[int] = []

    def handler(signum: int, frame: FrameType | None) -> None:
        calls.append(signum)

    signal.signal(signal.SIGTERM, handler)
    with uninterrupted():
        deliver(signal.SIGTERM)
        deliver(signal.SIGTERM)
        assert calls == []
    assert calls == [signal.SIGTERM]
    assert signal.getsignal(signal.SIGTERM) is handler


def test_held_even_while_another_thread_could_take_the_signal() -> None:
    """A thread that does not block the signals (as rayon's workers do not) may take a
    process-directed signal; a per-thread mask on the main thread would not hold it."""
    calls: list[int] = []
    signal.signal(signal.SIGTERM, lambda signum, frame: calls.append(signum))
    stop = threading.Event()
    other = threading.Thread(target=stop.wait)
    other.start()
    try:
        with uninterrupted():
            for _ in range(5):
                deliver(signal.SIGTERM)
            assert calls == []
    finally:
        stop.set()
        other.join()
    assert calls == [signal.SIGTERM]


def test_nested_sections_deliver_after_the_outer_one() -> None:
    calls: list[int] = []
    signal.signal(signal.SIGINT, lambda signum, frame: calls.append(signum))
    with uninterrupted():
        with uninterrupted():
            deliver(signal.SIGINT)
        assert calls == []
    assert calls == [signal.SIGINT]


def test_two_signals_are_delivered_in_the_order_they_came() -> None:
    calls: list[int] = []
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, lambda signum, frame: calls.append(signum))
    with uninterrupted():
        deliver(signal.SIGTERM)
        deliver(signal.SIGINT)
    assert calls == [signal.SIGTERM, signal.SIGINT]


def test_an_ignored_signal_stays_ignored() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with uninterrupted():
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        deliver(signal.SIGINT)
    assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN


def test_an_error_in_the_block_restores_the_handlers() -> None:
    signal.signal(signal.SIGINT, signal.default_int_handler)
    with pytest.raises(ZeroDivisionError):
        with uninterrupted():
            raise ZeroDivisionError
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_off_the_main_thread_the_block_runs_unchanged() -> None:
    seen: list[object] = []

    def body() -> None:
        with uninterrupted():
            seen.append(signal.getsignal(signal.SIGINT))

    signal.signal(signal.SIGINT, signal.default_int_handler)
    worker = threading.Thread(target=body)
    worker.start()
    worker.join()
    assert seen == [signal.default_int_handler]
