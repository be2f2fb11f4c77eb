"""Time-domain simulation of the 3-DOF platform (the paper's Section V).

Planar rigid-body motion x, y, psi of the base under the three actuators (eq. 3), normal
reactions from :mod:`vibro_design.statics` at every instant, Coulomb friction with true stick
and slip at each support (:mod:`.integrator`), ideal or DC motors (:mod:`.motor`).

>>> from vibro_design.design import paper_design
>>> from vibro_design.simulate import simulate, segment
>>> res = simulate(paper_design(), [segment(None, "translation", 235.62, 0.1)])
>>> round(res.steady()["step"].mean() * 1e6, 2)  # um per cycle at 2250 rpm
4.25
"""

from __future__ import annotations

import math
import time

import numpy as np

from ..errors import InputError
from .motor import DCKinematics, DCMotor, IdealKinematics, identify_table1
from .result import Event, SimResult, build_cycles, build_trace
from .schedule import Segment, segment, speed_profile

__all__ = [
    "simulate",
    "Segment",
    "segment",
    "speed_profile",
    "DCMotor",
    "identify_table1",
    "SimResult",
    "Event",
]

TWO_PI = 2.0 * math.pi


def _revolutions(kin, t0, t1, i_ref, n_fine=64):
    """Times at which motor i_ref has turned by whole revolutions since t0."""
    th0 = kin.scalar(t0)[0][i_ref]
    if isinstance(kin, IdealKinematics) and not kin.ramp:
        w = abs(kin.w0[i_ref])
        n = int(math.floor((t1 - t0) * w / TWO_PI + 1e-9))
        return [t0 + k * TWO_PI / w for k in range(1, n + 1)]
    from ..roots import brent

    ts = np.linspace(t0, t1, max(2, n_fine * 64))
    turned = np.abs(kin(ts)[0][:, i_ref] - th0) / TWO_PI
    out = []
    for k in range(1, int(turned.max() + 1e-12) + 1):
        j = int(np.argmax(turned >= k))
        if j == 0:
            continue
        out.append(
            brent(
                lambda t, k=k: abs(kin.scalar(t)[0][i_ref] - th0) / TWO_PI - k,
                ts[j - 1],
                ts[j],
                xtol=1e-15,
            )
        )
    return out


def simulate(
    design,
    schedule,
    *,
    motor="ideal",
    on_event: str = "stop",
    pose0=(0.0, 0.0, 0.0),
    record: bool = True,
    rtol: float = 1e-10,
    samples_per_cycle: int = 100,
    samples_per_rev: int = 96,
    glide: bool = True,
    speed_control=None,
    progress=None,
    closed_form: bool = True,
    repeat: bool = True,
) -> SimResult:
    """Simulate the platform under a motor schedule.

    Parameters
    ----------
    design : Design
    schedule : list of Segment
        Run one after the other (a single Segment is accepted too).
    motor : "ideal" or DCMotor
        ``"ideal"``: the speeds follow the schedule instantly. A :class:`DCMotor`: the shaft
        speeds follow the motor dynamics from rest; a segment without ``voltage`` is driven
        at the steady voltage of its speeds (:meth:`DCMotor.voltage_for`).
    on_event : {"stop", "continue"}
        What to do when a normal reaction reaches zero (tipping, lift-off): stop the run, or
        record the event and go on (with the lifted supports carrying no load).
    pose0 : (x [m], y [m], psi [rad])
    record : bool
        Build the trace DataFrame (``samples_per_cycle`` rows per revolution).
    rtol : float
        Relative tolerance of the glide phases (DOP853; the general slip uses max(rtol, 1e-9)).
    samples_per_rev : int
        Stick phases: samples of the friction utilisation per revolution.
    glide : bool
        Allow the exact 1-DOF glide phases (default). False sends every slip through the
        general 3-DOF integration (slower; for cross-checks and benchmarks).
    speed_control : SpeedControl or None
        With ``motor=DCMotor``: drive the motors in closed loop (:mod:`.control`). The
        segments' speeds (and ramps, ``omega_end``) are then the shared reference the
        motors follow, continuous from one segment to the next; the first segment's
        ``phase`` gives the start angles (at rest). ``SimResult.control`` carries the
        loop's figures (:func:`.loopfigures.loop_figures`).
    progress : callable or None
        Called with the simulated time [s] as the run advances (a progress bar).
    closed_form : bool
        Run pure commands of ideal motors at constant speed in closed form (default,
        :mod:`.closedform`: the kernel's phase integrals, no integration). False integrates
        their glides (DOP853) as any other kinematics (cross-checks, benchmarks).
    repeat : bool
        Ideal motors at constant speeds, event-driven phases: re-use a stretch of motion
        from rest that starts at the motor angles (to 1e-9 rad) of one integrated before,
        moved to the pose (the floor is uniform; :mod:`.repeat`). Default; False integrates
        every stretch (cross-checks, benchmarks). ``stats["repeats"]`` counts the re-used.

    Returns
    -------
    SimResult
    """
    from .dynamics import PlatformModel
    from .integrator import Integrator
    from .states import State

    if isinstance(schedule, Segment):
        schedule = [schedule]
    if not schedule:
        raise InputError("schedule: needs at least one segment")
    if on_event not in ("stop", "continue"):
        raise InputError(f"on_event: must be 'stop' or 'continue' (got {on_event!r})")
    if not (motor == "ideal" or isinstance(motor, DCMotor)):
        raise InputError("motor: must be 'ideal' or a DCMotor")
    pose0 = np.asarray(pose0, float)
    if pose0.shape != (3,) or not np.all(np.isfinite(pose0)):
        raise InputError("pose0: needs three finite numbers x [m], y [m], psi [rad]")
    for seg in schedule:
        if seg.voltage is not None:
            if not isinstance(motor, DCMotor):
                raise InputError("voltage: a voltage input needs motor=DCMotor(...)")
            if speed_control is not None:
                raise InputError(
                    "voltage: a closed-loop drive sets the voltages itself (give speeds)",
                    "voltage",
                )
            motor.check(seg.voltage)
    if speed_control is not None and not isinstance(motor, DCMotor):
        raise InputError("speed_control: needs motor=DCMotor(...)", "speed_control")
    loop = _Loop(motor, design, speed_control, schedule) if speed_control else None

    wall = time.perf_counter()
    model = PlatformModel(design)
    integ = Integrator(model, on_event=on_event, rtol=rtol, samples_per_rev=samples_per_rev)
    integ.general = not glide
    integ.progress = progress
    integ.closed_form = closed_form
    if not repeat:
        integ.repeats = None
    state = State("stick", np.r_[pose0, 0.0, 0.0, 0.0])
    t = 0.0
    theta = np.zeros(3)
    omega = np.zeros(3)
    bounds = []
    sample_t = []
    for iseg, seg in enumerate(schedule):
        t1 = t + seg.duration
        if loop is not None:
            kin = loop.segment(seg, t, t1)
            wmax = np.maximum(np.abs(kin.reference.w0), np.abs(kin.reference.w1))
            i_ref = int(np.argmax(wmax))
            w_per = max(wmax.max(), np.abs(kin.omega_end).max())
        elif isinstance(motor, DCMotor):
            V = seg.voltage
            if V is None:
                V = tuple(motor.voltage_for(w) if w != 0 else 0.0 for w in seg.omega)
                motor.check(V)
            th0 = np.asarray(seg.phase, float) if iseg == 0 else theta
            kin = DCKinematics(motor, design, t, seg.duration, th0, omega, V)
            wref = np.array([abs(motor.steady_speed(v)) for v in V])
            i_ref = int(np.argmax(np.abs(V)))
            w_per = max(wref.max(), np.abs(omega).max())
        else:
            th0 = theta if seg.continuous else np.asarray(seg.phase, float)
            kin = IdealKinematics(t, seg.duration, th0, seg.omega, seg.omega_end)
            wmax = np.maximum(np.abs(kin.w0), np.abs(kin.w1))
            i_ref = int(np.argmax(wmax))
            w_per = wmax.max()
        period = TWO_PI / w_per if w_per > 0 else seg.duration
        period = min(period, seg.duration) if w_per == 0 else period
        state = integ.run_segment(kin, t, t1, state, period)
        t_end = integ.phases[-1].t1 if integ.stopped else t1
        if w_per > 0:
            revs = [t] + [tr for tr in _revolutions(kin, t, t1, i_ref) if tr <= t_end + 1e-15]
            axis = seg.axis()
            for a, b in zip(revs[:-1], revs[1:]):
                bounds.append((iseg, a, b, axis))
        if record:
            n = max(2, int(math.ceil((t_end - t) / period * samples_per_cycle)) + 1)
            sample_t.append(np.linspace(t, t_end, n))
        th_end, om_end = kin.scalar(t_end)
        theta, omega = np.array(th_end), np.array(om_end)
        t = t_end
        if integ.stopped:
            break
    trace = None
    if record:
        # uniform samples plus every phase boundary (so stick-slip switches show sharply)
        edges = [ph.t1 for ph in integ.phases] + [ph.t0 for ph in integ.phases]
        ts = np.unique(np.concatenate(sample_t + [np.asarray(edges, float)]))
        trace = build_trace(integ, ts)
    cycles = build_cycles(integ, bounds)
    y_end = state.y
    events = [Event(e.t, e.kind, e.supports, e.theta) for e in integ.events]
    stats = {
        "phases": len(integ.phases),
        "rhs_evaluations": integ.n_rhs,
        "repeats": integ.repeats.hits if integ.repeats is not None else 0,
        "held_support_s": integ.held_s,
        "slip_fallbacks": integ.fallbacks,
        "wall_s": time.perf_counter() - wall,
        "t_end_s": t,
        "motor": "ideal" if motor == "ideal" else "dc closed loop" if loop else "dc",
    }
    control = None
    if loop is not None:
        from .loopfigures import loop_figures

        control = loop_figures(loop.kins, loop.ctrl, t_end=t, log=loop.state.log, V_max=motor.V_max)
    return SimResult(
        trace=trace,
        events=events,
        cycles=cycles,
        pose=(float(y_end[0]), float(y_end[1]), float(y_end[2])),
        stopped=integ.stopped,
        stats=stats,
        control=control,
        design_name=getattr(design, "name", None) or None,
    )


class _Loop:
    """The closed-loop drive of one simulation: the shared reference, carried over from
    segment to segment, and the loop state (:mod:`.servo`)."""

    def __init__(self, motor, design, speed_control, schedule):
        from .control import Law, initial_state
        from .servo import Reference
        from .tune import mismatch

        self.J = motor.inertia(design)
        self.mgr = design.m * design.g * design.r
        self.ctrl = speed_control.resolved(motor, self.J)
        self.law = Law(motor, self.J, self.mgr, self.ctrl)
        # the motor the drive turns: the controller's model, or off it by model_error
        self.motor, self.J_plant, self.mgr_plant = mismatch(
            motor, self.J, self.mgr, self.ctrl.model_error
        )
        self.reference = Reference(schedule, schedule[0].phase)
        self.state = initial_state(self.ctrl, schedule[0].phase)
        self.kins = []

    def plant(self, V, th, om):
        return self.motor.accel(V, th, om, self.J_plant, self.mgr_plant)

    def segment(self, seg, t0, t1):
        from .servo import run_loop

        kin, self.state = run_loop(self.plant, self.law, self.reference, t0, t1, self.state)
        kin.segment = seg
        self.kins.append(kin)
        return kin
