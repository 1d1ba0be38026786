"""Long runs: a memory estimate and limit before any run, decimated logs (``log_rate``),
Ctrl-C that keeps the partial result, progress, and logs streamed to a file
(docs/reliability.md, "Long runs").

The core logs ``N_SIGNALS`` float64 signals per sample into buffers it reserves before the
run (``try_reserve``: a failed allocation is a :class:`ResourceError`, never an abort);
numpy takes these buffers over without a copy, so a run's log costs
``samples x N_SIGNALS x 8`` bytes.
"""

from __future__ import annotations

import math
import os
import resource
import time
from collections.abc import Callable, Sequence
from typing import Any

from varistiff import _core
from varistiff.errors import ParameterError, ResourceError, SimulationInterrupted
from varistiff.sim.interrupts import FirstSigintStops
from varistiff.sim.log_stream import open_log, open_robot_log
from varistiff.sim.progress import SimulationProgress

RunControl = _core.RunControl

N_SIGNALS = len(_core.SIGNAL_NAMES)  # the core's signal table (sim::N_SIGNALS)
BYTES_PER_SAMPLE = N_SIGNALS * 8
DEFAULT_FRACTION = 0.5  # of the available memory
ENV_LIMIT = "VARISTIFF_MEMORY_LIMIT"
MAX_LOG_EVERY = 10**12  # beyond the core's 1e9 control periods: only t = 0 is logged
STREAM_SEGMENT = 8192  # samples per streamed segment: 1.7 MB of buffer
_UNITS = {"": 1.0, "K": 2.0**10, "M": 2.0**20, "G": 2.0**30, "T": 2.0**40}


def parse_bytes(text: str | float, name: str = "memory_limit") -> float:
    """Bytes from ``text``: a number with an optional binary suffix K, M, G, T (``"2G"``,
    ``"512M"``, ``"1.5e9"``), or ``inf``/``none`` for no limit. Must be > 0."""
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        value = float(text)
    else:
        s = str(text).strip().upper().removesuffix("B").removesuffix("I")
        if s in ("INF", "NONE", "OFF"):
            return math.inf
        unit = s[-1:] if s[-1:] in _UNITS and s[-1:] != "" else ""
        try:
            value = float(s[: len(s) - len(unit)]) * _UNITS[unit]
        except ValueError:
            raise ParameterError(
                f"{name} = {text!r} is not a size in bytes (e.g. 2G, 512M, 1e9, inf)", name
            ) from None
    if not value > 0 or math.isnan(value):
        raise ParameterError(f"{name} = {text!r} must be > 0 bytes", name, value, 0.0)
    return value


def _meminfo_available() -> float:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    return math.inf


def _address_space_headroom() -> float:
    """What ``ulimit -v`` (RLIMIT_AS) still allows this process to map (bytes)."""
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft == resource.RLIM_INFINITY:
        return math.inf
    used = 0.0
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmSize:"):
                    used = float(line.split()[1]) * 1024.0
    except OSError:
        pass
    return max(0.0, soft - used)


#: How long a reading of the available memory is reused (s): two files read per call
#: were most of a short simulate()'s Python cost; memory does not change much in a second.
MEMORY_READING_TTL = 1.0
_reading: tuple[float, float, str] | None = None  # (monotonic time, bytes, source)


def _read_available() -> tuple[float, str]:
    """(available bytes, source), read at most every ``MEMORY_READING_TTL`` s."""
    global _reading
    now = time.monotonic()
    if _reading is None or now - _reading[0] > MEMORY_READING_TTL:
        meminfo, headroom = _meminfo_available(), _address_space_headroom()
        source = "ulimit -v" if headroom < meminfo else "MemAvailable"
        _reading = (now, min(meminfo, headroom), source)
    return _reading[1], _reading[2]


def available_memory() -> float:
    """Memory a run may still use (bytes): MemAvailable of /proc/meminfo, or less when an
    address-space limit (``ulimit -v``) leaves less (a reading at most
    ``MEMORY_READING_TTL`` s old)."""
    return _read_available()[0]


def _available_source() -> str:
    return _read_available()[1]


def memory_limit(explicit: float | str | None = None) -> tuple[float, str]:
    """The limit (bytes) and where it comes from: ``explicit``, else the environment
    variable ``VARISTIFF_MEMORY_LIMIT``, else ``DEFAULT_FRACTION`` of
    :func:`available_memory`."""
    if explicit is not None:
        return parse_bytes(explicit), "memory_limit"
    env = os.environ.get(ENV_LIMIT)
    if env:
        return parse_bytes(env, ENV_LIMIT), ENV_LIMIT
    return (
        DEFAULT_FRACTION * available_memory(),
        f"{DEFAULT_FRACTION:.0%} of the available memory, {_available_source()}",
    )


def log_samples(duration: Any, control_rate: Any, log_every: Any) -> int | None:
    """Samples the core will log (as its ``SimConfig``: floor(duration / control_dt) periods,
    every ``log_every``-th logged, plus t = 0); None when the inputs are invalid (the core
    then reports them with a typed error)."""
    try:
        d, rate, k = float(duration), float(control_rate), int(log_every)
    except (TypeError, ValueError, OverflowError):
        return None
    if not (math.isfinite(d) and d >= 0 and math.isfinite(rate) and rate > 0 and k >= 1):
        return None
    exact = d / (1.0 / rate)
    if not exact < 1e9:  # also an overflow to infinity (d near the largest float)
        return None  # beyond the core's bound: its typed error says so
    periods = math.floor(exact + 1e-9)
    return periods // k + 1


def _size(b: float) -> str:
    for unit in ("B", "KB", "MB", "GB", "TB"):
        if abs(b) < 1024 or unit == "TB":
            return f"{b:.3g} {unit}"
        b /= 1024.0
    return f"{b:.3g} TB"


def check_memory(
    samples: int, limit: float | str | None, what: str = "simulate", signals: int = N_SIGNALS
) -> float:
    """Raises :class:`ResourceError` when ``samples`` logged samples of ``signals`` float64
    signals each need more than the limit; returns the estimate (bytes)."""
    need = float(samples) * signals * 8
    if limit is None and ENV_LIMIT not in os.environ:  # the default: no source text built
        if need <= DEFAULT_FRACTION * available_memory():
            return need
    lim, source = memory_limit(limit)
    if need > lim:
        raise ResourceError(
            f"{what} needs about {_size(need)} for its log ({samples} samples x {signals} "
            f"signals x 8 bytes), beyond the memory limit {_size(lim)} ({source}): shorten "
            f"the duration, log fewer samples (log_rate / --log-rate) or stream the log to a "
            f"file (stream= / --stream); the limit is set by memory_limit= / {ENV_LIMIT} / "
            f"--memory-limit",
            "memory",
            need,
            0.0,
            lim,
        )
    return need


def log_every_for(log_rate: Any, control_rate: Any, log_every: Any) -> int:
    """The decimation ``log_every`` (every k-th control step is logged) from ``log_rate``
    (samples per second, Hz; must divide the control rate) or ``log_every`` itself."""
    if log_rate is None:
        if (
            isinstance(log_every, bool)
            or not isinstance(log_every, int)
            or not 1 <= log_every <= MAX_LOG_EVERY
        ):
            raise ParameterError(
                f"log_every = {log_every!r} must be an integer in [1, {MAX_LOG_EVERY:.0e}] "
                "(every k-th control step)",
                "log_every",
            )
        return log_every
    if not isinstance(log_rate, (int, float)) or isinstance(log_rate, bool):
        raise ParameterError(f"log_rate = {log_rate!r} must be a number (Hz)", "log_rate")
    rate = float(control_rate) if isinstance(control_rate, (int, float)) else math.nan
    if not (math.isfinite(log_rate) and log_rate > 0 and math.isfinite(rate) and rate > 0):
        raise ParameterError(
            f"log_rate = {log_rate} must be a finite number in (0, control_rate] (Hz)",
            "log_rate",
            float(log_rate),
            0.0,
            rate if math.isfinite(rate) else None,
        )
    k = rate / log_rate
    if k > MAX_LOG_EVERY:
        raise ParameterError(
            f"log_rate = {log_rate} Hz is below control_rate / {MAX_LOG_EVERY:.0e}",
            "log_rate",
            float(log_rate),
            rate / MAX_LOG_EVERY,
            rate,
        )
    kr = round(k)
    if kr < 1 or abs(k - kr) > 1e-9 * max(kr, 1):
        raise ParameterError(
            f"log_rate = {log_rate} Hz must divide the control rate {rate:g} Hz "
            f"(log_rate = control_rate / k, k = 1, 2, ...)",
            "log_rate",
            float(log_rate),
            0.0,
            rate,
        )
    return int(kr)


def periods(duration: float, control_rate: float) -> int:
    """Control periods of a (valid) run."""
    return int(math.floor(float(duration) * float(control_rate) + 1e-9))


INTERRUPTED = "SimulationInterrupted"  # the error class of an interrupted core outcome


def _interrupted(out: tuple, hit: bool) -> tuple:
    """The outcome marked interrupted when SIGINT arrived although the run finished."""
    if hit and out[2] != INTERRUPTED:
        return (out[0], "interrupted at the end of the run", INTERRUPTED, out[3])
    return out


def _stream_sink(stream: Any):
    """(callable for the core, closer) for ``stream``: a path (CSV / Parquet writer) or a
    callable receiving each segment (a dict of numpy arrays, all core signals)."""
    if stream is None:
        return None, None, None
    if callable(stream):
        return stream, None, None
    writer = open_log(stream)
    return writer.write, writer.close, writer


def _inline(cfg: dict[str, Any], total: int) -> bool:
    """Whether the glue runs a built-in controller's run of ``total`` control periods on
    the calling thread (at most ``_core.INLINE_STEPS`` physics steps: a few ms)."""
    try:
        n_sub = round(float(cfg["control_dt"]) / float(cfg["physics_dt"]))
    except (KeyError, TypeError, ValueError, ZeroDivisionError, OverflowError):
        return False
    return 0 < total and (total + 1) * n_sub <= _core.INLINE_STEPS


def run_simulate(
    core_joint: Any,
    spec: dict[str, Any],
    controller_joint: Any,
    py_controller: Any,
    *,
    memory_limit: float | str | None = None,
    stream: Any = None,
    progress: bool | None = None,
    control: Any = None,
    label: str = "simulating",
    params: dict[str, Any] | None = None,
    parsed: Any = None,
    buffer: bool = False,
) -> tuple:
    """``_core.simulate`` after the memory check, with Ctrl-C, progress and streaming. A
    streamed run hands its last samples to the stream too; the outcome keeps them.
    ``parsed``: ``spec`` as ``_core.parse_spec`` parsed it (the core then reads it, not the
    dict); ``buffer``: the outcome's signals as the one buffer (``_core.simulate``)."""
    cfg = spec["config"]
    rate = 1.0 / cfg["control_dt"]
    samples = log_samples(cfg["duration"], rate, cfg["log_every"])
    if samples is not None:
        # streamed: the core's buffer, one segment in the channel and one being written
        check_memory(
            min(samples, 3 * STREAM_SEGMENT) if stream is not None else samples, memory_limit
        )
    sink, close, writer = _stream_sink(stream)
    control = control if control is not None else RunControl()
    total = periods(cfg["duration"], rate) if samples is not None else 0
    if progress is None and sink is None and py_controller is None and _inline(cfg, total):
        # the glue runs it on this thread within milliseconds: a bar (shown after 0.5 s at
        # the earliest) never would be, and asking whether stderr is a terminal costs more
        progress = False
    try:
        with (
            SimulationProgress(control, total, rate, label, progress),
            FirstSigintStops(control.cancel) as sigint,
        ):
            out = _core.simulate(
                core_joint,
                spec if parsed is None else parsed,
                controller_joint,
                py_controller,
                control,
                None if sink is None else (STREAM_SEGMENT, sink),
                buffer,
            )
            if sink is not None:
                sink(out[0])  # the last, incomplete segment
        out = _interrupted(out, sigint.hit)
    finally:
        if close is not None:
            close()
    if writer is not None and params is not None:
        params["stream"] = {"path": str(writer.path), "samples": writer.samples}
    return out


def run_batch(
    joints: list,
    specs: list[dict[str, Any]],
    controller_joints: list,
    *,
    memory_limit: float | str | None = None,
    progress: bool | None = None,
    control: Any = None,
    label: str = "batch",
) -> tuple[list, bool]:
    """``_core.simulate_batch`` after the memory check (sum over the cases), with Ctrl-C
    and progress. Returns (outcomes, stopped)."""
    counts, total, rate = [], 0, 1000.0
    for spec in specs:
        cfg = spec["config"]
        r = 1.0 / cfg["control_dt"]
        n = log_samples(cfg["duration"], r, cfg["log_every"])
        counts.append(n)
        if n is not None:
            total += periods(cfg["duration"], r)
            rate = r
    batch_memory(counts, memory_limit)
    control = control if control is not None else RunControl()
    with (
        SimulationProgress(control, total, rate, label, progress),
        FirstSigintStops(control.cancel) as sigint,
    ):
        outs, stopped = _core.simulate_batch(joints, specs, controller_joints, control)
    return outs, stopped or sigint.hit


def run_robot(
    call: Callable[[Any], tuple],
    *,
    duration: float,
    control_rate: float,
    log_every: int,
    signals: int,
    memory_limit: float | str | None = None,
    progress: bool | None = None,
    control: Any = None,
    label: str = "simulating robot",
    stream: Any = None,
    n_joints: int | None = None,
    params: dict[str, Any] | None = None,
    extra_columns: Sequence[str] = (),
) -> tuple:
    """A robot run ``call(control, stream)`` (``_core.simulate_robot``) after the memory
    check of its log (samples x ``signals`` x 8 bytes), with Ctrl-C, progress and
    streaming, as :func:`run_simulate` for one joint: ``stream`` is a path (the robot's CSV
    or Parquet columns, see :func:`varistiff.sim.log_stream.open_robot_log`; needs
    ``n_joints``; ``extra_columns``: the observer's, after the robot's) or a callable
    receiving each segment; the last, incomplete segment goes
    to it too and stays in the outcome. Returns the core's outcome (marked interrupted
    when SIGINT arrived)."""
    samples = log_samples(duration, control_rate, log_every)
    if samples is not None:
        # streamed: the core's buffer, one segment in the channel and one being written
        check_memory(
            min(samples, 3 * STREAM_SEGMENT) if stream is not None else samples,
            memory_limit,
            "simulate (robot)",
            signals,
        )
    sink, close, writer = None, None, None
    if callable(stream):
        sink = stream
    elif stream is not None:
        writer = open_robot_log(stream, int(n_joints or 0), extra=extra_columns)
        sink, close = writer.write, writer.close
    control = control if control is not None else RunControl()
    total = periods(duration, control_rate) if samples is not None else 0
    try:
        with (
            SimulationProgress(control, total, control_rate, label, progress),
            FirstSigintStops(control.cancel) as sigint,
        ):
            out = call(control, None if sink is None else (STREAM_SEGMENT, sink))
            if sink is not None:
                sink(out[0])  # the last, incomplete segment
    finally:
        if close is not None:
            close()
    if writer is not None and params is not None:
        params["stream"] = {"path": str(writer.path), "samples": writer.samples}
    if sigint.hit and out[3] != INTERRUPTED:
        return (out[0], out[1], "interrupted at the end of the run", INTERRUPTED, *out[4:])
    return out


def finish_single(out: tuple, make: Callable[..., Any], params: dict, raise_on_error: bool):
    """The result of one outcome; an interrupted run raises :class:`SimulationInterrupted`
    carrying its partial result."""
    if out[2] == INTERRUPTED:
        raise SimulationInterrupted(out[1], make(out, dict(params, interrupted=True), False))
    return make(out, params, raise_on_error)


def finish_batch(
    outs: list, stopped: bool, make: Callable[..., Any], params: list, raise_on_error: bool
) -> list:
    """The results of a batch; when it was interrupted, :class:`SimulationInterrupted`
    carries the list of results (finished runs complete, the others partial or empty)."""
    interrupted = stopped or any(o[2] == INTERRUPTED for o in outs)
    results = [
        make(o, dict(p, interrupted=True) if o[2] == INTERRUPTED else p, False)
        if interrupted
        else make(o, p, raise_on_error)
        for o, p in zip(outs, params, strict=True)
    ]
    if interrupted:
        done = sum(r.completed for r in results)
        raise SimulationInterrupted(
            f"batch interrupted: {done} of {len(results)} runs finished", results
        )
    return results


def batch_memory(samples: Sequence[int | None], limit: float | str | None) -> float:
    """The memory check of a batch: the sum over its cases."""
    return check_memory(sum(s or 0 for s in samples), limit, "simulate_batch")


def work_dict(counts: tuple) -> dict[str, int | float]:
    """The work of a run from the core's counts (end-stop hits, plant evaluations,
    accepted steps, rejected steps, the largest accepted step in s)."""
    _hits, evaluations, accepted, rejected, h_max = counts
    return {"evaluations": int(evaluations), "accepted": int(accepted),
            "rejected": int(rejected), "h_max": float(h_max)}  # fmt: skip
