"""Hypothesis: arbitrary parameter values into the Python API and the CLI give a typed
error or a correct, finite result; never a crash, a traceback or a NaN."""

from __future__ import annotations

import math
import signal

import numpy as np
import pytest
import varistiff as vs
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from varistiff.model.control import GainBounds, Scheduler
from varistiff.model.presets import preset, stiffness_range

from tests.child_signals import default_sigint

ANY = st.floats(allow_nan=True, allow_infinity=True)
WIDE = st.one_of(ANY, st.floats(-1e6, 1e6), st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e300]))


@settings(max_examples=300, deadline=None)
@given(a=WIDE, b=WIDE, lo=WIDE, hi=WIDE, m=WIDE, phi=WIDE, sigma=WIDE)
def test_qa_element_is_a_typed_error_or_finite(a, b, lo, hi, m, phi, sigma):
    try:
        el = vs.ElasticElement.quasi_antagonistic(a, b, lo, hi, m)
        e = el.evaluate(phi, sigma)
    except vs.VaristiffError as exc:
        assert exc.parameter
        return
    assert all(np.all(np.isfinite(v)) for v in e.values())


@settings(max_examples=300, deadline=None)
@given(k=WIDE, rho=WIDE, r=WIDE, lo=WIDE, hi=WIDE, m=WIDE, phi=WIDE, sigma=WIDE)
def test_cam_element_is_a_typed_error_or_finite(k, rho, r, lo, hi, m, phi, sigma):
    try:
        el = vs.ElasticElement.cam_roller_circular(k, rho, r, lo, hi, m)
        e = el.evaluate(phi, sigma)
    except vs.VaristiffError as exc:
        assert exc.parameter
        return
    assert all(np.all(np.isfinite(v)) for v in e.values())


@settings(max_examples=300, deadline=None)
@given(name=st.sampled_from(vs.builtin_joints()), tau=WIDE, k=WIDE)
def test_preset_is_a_typed_error_or_a_true_inverse(name, tau, k):
    j = vs.joint(name)
    try:
        p = preset(j, tau, k)
    except vs.VaristiffError:
        return
    el = j.element
    assert math.isfinite(p.sigma) and math.isfinite(p.phi)
    assert math.isclose(float(el.torque(p.phi, p.sigma)), tau, rel_tol=1e-6, abs_tol=1e-6)
    assert math.isclose(float(el.stiffness(p.phi, p.sigma)), k, rel_tol=1e-6)


@settings(max_examples=200, deadline=None)
@given(name=st.sampled_from(vs.builtin_joints()), tau=WIDE)
def test_stiffness_range_is_a_typed_error_or_ordered(name, tau):
    try:
        lo, hi = stiffness_range(vs.joint(name), tau)
    except vs.VaristiffError:
        return
    assert math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi


@settings(max_examples=300, deadline=None)
@given(jt=WIDE, jq=WIDE, k=WIDE, g=WIDE, hi=st.tuples(WIDE, WIDE, WIDE, WIDE))
def test_scheduler_is_a_typed_error_or_bounded_finite_gains(jt, jq, k, g, hi):
    try:
        s = Scheduler(GainBounds((0.0, 0.0, 0.0, 0.0), hi))
        out = s.schedule(jt, jq, k, g)
    except vs.VaristiffError:
        return
    gains = [out[n] for n in ("kp", "kd", "kt", "ks")]
    assert all(math.isfinite(x) for x in gains)
    assert all(0.0 <= x <= h for x, h in zip(gains, hi, strict=True))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    name=st.sampled_from(vs.builtin_joints()),
    controller=st.sampled_from(["state-feedback", "pd", "fixed-gain", "none"]),
    preset_=st.one_of(ANY, st.floats(0, 1)),
    q1=st.one_of(ANY, st.floats(-2, 2)),
    dur=st.one_of(ANY, st.floats(0.01, 0.3)),
    theta0=st.one_of(st.floats(-0.5, 0.5), ANY),
)
def test_simulate_is_a_typed_error_or_finite(name, controller, preset_, q1, dur, theta0):
    try:
        r = vs.simulate(
            name,
            controller,
            preset=preset_,
            reference=vs.Step(0.0, q1, 0.0, 0.1),
            duration=dur,
            initial=vs.InitialState(theta=theta0),
        )
    except vs.SimulationError as exc:
        r = exc.partial
        assert r is not None
    except vs.VaristiffError as exc:
        assert exc.parameter
        return
    for c in r:
        assert np.all(np.isfinite(r[c])), c


# Text a command line can carry: no NUL (the OS rejects it before our CLI runs), no lone
# surrogates (not encodable as an argument).
ARG_TEXT = st.text(
    alphabet=st.characters(blacklist_characters="\x00", blacklist_categories=("Cs",)), max_size=8
)


@pytest.mark.slow
@settings(max_examples=25, deadline=None)
@given(
    cmd=st.sampled_from(["preset", "gains"]),
    a=st.one_of(ARG_TEXT, st.floats().map(repr)),
    b=st.one_of(ARG_TEXT, st.floats().map(repr)),
)
def test_cli_never_prints_a_traceback(cmd, a, b):
    if cmd == "preset":
        args = ["preset", "--joint", "qa_joint", "--torque", a, "--stiffness", b]
    else:
        args = ["gains", "--joint", "vs_joint", "--preset", a, "--torque", b]
    # in-process (the CLI's main prints what a user sees; the subprocess start cost 0.5 s
    # per example): the timer only guards against a hang
    rc, err, fired = _run_main(args, 60.0)
    assert not fired, args
    assert rc in (0, 2), err
    assert "Traceback" not in err
    if rc == 2:
        assert len(err.strip().splitlines()) == 1, err


# --- every sub-command, every option, arbitrary values (issue 18) ---------------------------
#
# The argument lists are built from the parser itself, so a new option is fuzzed too. Each
# example either gives every chosen option a sensible value (to reach the runs, the outputs
# and the memory checks) or an arbitrary one (to reach the validation). Runs happen
# in-process (``varistiff.cli.main``, fast) for the short commands and in a subprocess for
# `bench` and `reproduce`, in a temporary working directory. A valid but long run is stopped
# by a timer that acts as Ctrl-C (SIGALRM raising KeyboardInterrupt in-process, SIGINT to
# the subprocess): exit 130 is then the correct answer; without the timer only 0 and 2 are.

_SPECIAL = ["0", "-0", "1", "-1", "0.5", "2", "1e3", "1e9", "1e20", "1e300", "1e-300", "5e-324"]
_SPECIAL += ["-1e-300", "nan", "inf", "-inf", "", " ", "1_0", "0x10", "+1", "1e"]
NUMBERISH = st.one_of(
    ARG_TEXT,
    st.floats().map(repr),
    st.integers(-(10**20), 10**20).map(str),
    st.sampled_from(_SPECIAL),
)
# relative paths only (never outside the temporary directory), and some unwritable ones
PATHS = st.one_of(
    st.sampled_from(["o", "o/p", "x.png", "x.xyz", "x.svg", "/dev/null/x", "/proc/1/x"]),
    ARG_TEXT.filter(lambda s: not s.startswith(("/", "-")) and ".." not in s),
)
JOINTS = st.sampled_from(vs.builtin_joints())
_ARBITRARY = {
    "joint": st.one_of(JOINTS, ARG_TEXT),
    "name": st.one_of(JOINTS, ARG_TEXT),
    "out": PATHS,
    "plot": PATHS,
    "memory_limit": st.one_of(st.sampled_from(["1", "1K", "64M", "2G", "inf", "x"]), NUMBERISH),
}


def _num(lo, hi):
    return st.floats(lo, hi).map(repr)


_SENSIBLE = {
    "joint": JOINTS,
    "name": JOINTS,
    "out": st.sampled_from(["o", "o/p", "x"]),
    "plot": st.sampled_from(["x.png", "p/x.svg"]),
    "preset": _num(0, 1),
    "amplitude": _num(-1, 1),
    "duration": _num(0, 0.3),
    "control_rate": st.sampled_from(["500", "1000", "2000"]),
    "physics_rate": st.sampled_from(["10000", "20000", "1e5"]),
    "log_rate": st.sampled_from(["1", "10", "100", "250", "1000", "300"]),
    "memory_limit": st.sampled_from(["1K", "100K", "1G", "inf", "5e5"]),
    "cases": st.integers(1, 3).map(str),
    "seed": st.integers(0, 2**32 - 1).map(str),
    "torque": _num(-60, 60),
    "stiffness": _num(1, 3000),
    "link_inertia": _num(1e-3, 10),
    "dg_dq": _num(-20, 20),
}


def _leaf_commands():
    """(argv prefix, actions) of every leaf sub-command of the CLI."""
    import argparse

    from varistiff.cli import build_parser

    out = []

    def walk(parser, prefix):
        subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        if not subs:
            acts = [a for a in parser._actions if not isinstance(a, argparse._HelpAction)]
            out.append((prefix, acts))
        for s in subs:
            for name, sp in s.choices.items():
                walk(sp, [*prefix, name])

    walk(build_parser(), [])
    return out


_LEAVES = _leaf_commands()


#: Options left out: a valid value starts a Dask LocalCluster (processes, seconds) or
#: connects to a scheduler, beyond this in-process fuzz with its 3 s timer; their bad
#: values are tested in tests/test_robustness_engine.py (exit 2, one line).
_NOT_FUZZED = {("robustness", "workers"), ("robustness", "scheduler")}


@st.composite
def _argv(draw, leaf):
    prefix, actions = leaf
    sensible = draw(st.booleans())
    argv = list(prefix)
    for a in actions:
        if prefix and (prefix[0], a.dest) in _NOT_FUZZED:
            continue
        if not a.required and not draw(st.booleans()):
            continue
        if a.nargs == 0:
            argv.append(a.option_strings[0])
            continue
        if a.choices:
            values = st.sampled_from(list(a.choices))
            if not sensible:
                values = st.one_of(values, NUMBERISH)
        elif sensible and a.dest in _SENSIBLE:
            values = _SENSIBLE[a.dest]
        else:
            values = _ARBITRARY.get(a.dest, NUMBERISH)
        v = draw(values)
        if a.option_strings:
            argv.append(f"{a.option_strings[0]}={v}")  # '=' so that '-1' stays a value
        else:
            argv.append(v)
    return argv


def _run_main(argv, seconds):
    import contextlib
    import io
    import signal

    from varistiff.cli import main

    fired = []

    def alarm(signum, frame):
        fired.append(True)
        raise KeyboardInterrupt

    old = signal.signal(signal.SIGALRM, alarm)
    out, err = io.StringIO(), io.StringIO()
    try:
        signal.setitimer(signal.ITIMER_REAL, seconds)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main(argv)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    return rc, err.getvalue(), bool(fired)


def _run_subprocess(argv, seconds):
    import signal
    import subprocess
    import sys

    p = subprocess.Popen(
        [sys.executable, "-m", "varistiff.cli", *argv],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=default_sigint,
    )
    try:
        _, err = p.communicate(timeout=seconds)
        fired = False
    except subprocess.TimeoutExpired:
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=120)
        fired = True
    return p.returncode, err, fired


def _without_unraisable(err: str) -> str:
    """``err`` without Python's "Exception ignored in ..." reports: the timer's
    KeyboardInterrupt may land in a garbage-collector callback, which Python reports there
    itself (not the CLI's output; it happens only because the test interrupts)."""
    out, skipping = [], False
    for line in err.splitlines():
        if line.startswith("Exception ignored in"):
            skipping = True
            continue
        if skipping and (line.startswith((" ", "Traceback")) or line == "KeyboardInterrupt"):
            continue
        skipping = False
        out.append(line)
    return "\n".join(out)


_IN_SUBPROCESS = {"bench", "reproduce"}  # long by design; their imports must not be cut
_EXAMPLES = {
    "bench": 5,
    "reproduce": 5,
    "simulate": 100,
    "robustness": 40,
    "optimize": 10,
    "mujoco": 10,  # contact runs MuJoCo for seconds: each example ends at its time box
}


@pytest.mark.slow
@pytest.mark.parametrize("leaf", _LEAVES, ids=lambda leaf: " ".join(leaf[0]))
def test_cli_fuzz_every_subcommand_every_option(leaf, tmp_path):
    import os

    # imports done here, so that the timer never cuts one half-way (a module left
    # half-initialised would break the next examples, an artefact of running in-process)
    import matplotlib.pyplot  # noqa: F401
    import varistiff.results.plots  # noqa: F401
    import varistiff.sim.log_stream  # noqa: F401
    import varistiff.sim.stream_metrics  # noqa: F401
    import varistiff.studies.robustness  # noqa: F401

    name = leaf[0][0]
    run = _run_subprocess if name in _IN_SUBPROCESS else _run_main
    seconds = 6.0 if name in _IN_SUBPROCESS else 3.0

    @settings(
        max_examples=_EXAMPLES.get(name, 40),
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
    )
    @given(argv=_argv(leaf))
    def check(argv):
        rc, err, fired = run(argv, seconds)
        if fired:
            err = _without_unraisable(err)
        assert "Traceback" not in err, (argv, err)
        # fired: 130 from the CLI's handler, or -SIGINT when the signal lands while the
        # interpreter starts or finalises (its handler is not installed then; the shell
        # shows 130 either way)
        allowed = (0, 2, 130, -signal.SIGINT) if fired else (0, 2)
        assert rc in allowed, (argv, rc, err)
        if rc == 2:
            assert len(err.strip().splitlines()) == 1, (argv, err)

    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        check()
    finally:
        os.chdir(cwd)
