"""Ctrl-C and SIGTERM around CasADi calls (`vibro_design.interrupts`): noted inside a held
block, handed to the signal's own handler when the outermost block ends, untouched outside.
The end-to-end check (a long simulation stopped by either signal: one line, exit 130/143) is
`tests/test_study_reliability.py::test_a_long_simulation_stops_cleanly_on_a_signal`."""

import os
import signal

import pytest

from vibro_design.interrupts import Terminated, held, on_sigterm, through


def _send(sig):
    os.kill(os.getpid(), sig)


def test_a_signal_inside_waits_for_the_block_to_end():
    """SIGINT inside a (nested) held block raises nothing there; KeyboardInterrupt comes
    when the outermost block ends, once."""
    reached = []
    with pytest.raises(KeyboardInterrupt):
        with held():
            with held():
                _send(signal.SIGINT)
                reached.append("inner")
            reached.append("outer")  # the inner block's end is not the outermost
    assert reached == ["inner", "outer"]
    with held():  # nothing left over from the last one
        pass


def test_through_hands_sigterm_to_its_handler_and_returns_nothing_lost():
    old = signal.signal(signal.SIGTERM, on_sigterm)
    try:
        with pytest.raises(Terminated):
            through(_send, signal.SIGTERM)
        assert through(lambda a, b=0: a + b, 2, b=3) == 5
    finally:
        signal.signal(signal.SIGTERM, old)


def test_outside_a_block_a_signal_goes_straight_to_its_handler():
    with held():
        pass  # the noting handler is in front now
    with pytest.raises(KeyboardInterrupt):
        _send(signal.SIGINT)
        for _ in range(1000):  # the handler runs at the next bytecode boundary
            pass


def test_a_user_handler_installed_later_is_honoured():
    got = []
    old = signal.signal(signal.SIGINT, lambda s, f: got.append(s))
    try:
        with held():
            _send(signal.SIGINT)
            assert got == []
        assert got == [signal.SIGINT]
    finally:
        signal.signal(signal.SIGINT, old)


def test_a_checkpoint_hands_a_noted_signal_on_inside_the_block():
    """Between two CasADi calls of a long held block (an optimisation's starts) a noted
    Ctrl-C is raised at the checkpoint, not only when the block ends."""
    from vibro_design.interrupts import checkpoint

    reached = []
    with pytest.raises(KeyboardInterrupt):
        with held():
            _send(signal.SIGINT)
            reached.append("noted")
            checkpoint()
            reached.append("past the checkpoint")
    assert reached == ["noted"]
    checkpoint()  # nothing noted: nothing happens


@pytest.mark.parametrize(
    "signal_exc, code, word",
    [(Terminated, 143, "terminated"), (KeyboardInterrupt, 130, "interrupted"), (None, 1, "")],
)
def test_a_signal_raised_inside_a_c_callback_is_still_that_signal(
    monkeypatch, capsys, signal_exc, code, word
):
    """A handler that raises while C code calls back into Python (numpy taking a CasADi
    matrix) surfaces as SystemError "returned a result with an exception set", chained to
    the signal's exception: the command still ends with the signal's line and status; a
    SystemError of any other cause stays an internal error."""
    import vibro_design.metrics as metrics
    from vibro_design.cli import main

    def boom(*args, **kwargs):
        text = "<function DM.__array__> returned a result with an exception set"
        if signal_exc is None:
            raise SystemError(text)
        try:
            raise signal_exc()
        except KeyboardInterrupt as exc:
            raise SystemError(text) from exc

    monkeypatch.setattr(metrics, "performance", boom)
    with pytest.raises(SystemExit) as exc:
        main(["range", "--json"])
    assert exc.value.code == code
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    if signal_exc is None:
        assert len(err) == 1 and "internal error: SystemError" in err[0], err
    else:
        assert err == [f"vibro-design: {word}"], err
