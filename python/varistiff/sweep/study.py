"""Study files: a parameter sweep as TOML (``schema_version = 1``), parsed into a
:class:`Study` (docs/sweeps.md).

Layout (SI units)::

    schema_version = 1
    name = "preset_vs_damping"        # optional (default: the file's stem)
    kind = "simulate"                 # or "robustness" (the Monte-Carlo study)

    [system]
    joint = "qa_joint"                # built-in name or joint file; or
    # robot = "planar_2r"             # built-in robot or URDF, with
    # joints = "vs_joint"             # the joint in every robot joint

    [scenario]                        # the run: preset, reference (hold|step|ramp),
    preset = 0.5                      # amplitude (rad, or rad/s for a ramp), t0,
    duration = 2.0                    # move_duration, duration (s), model, rates...

    [controller]                      # varistiff.ControllerSpec's fields
    kind = "state-feedback"

    [dissipation]                     # varistiff.Dissipation's fields (optional)

    [grid]                            # every combination of the listed values
    "scenario.preset" = [0.25, 0.5, 1.0]
    "controller.damping" = [0.0, 0.05]

    [random]                          # seeded draws (per grid point: ``draws`` cases)
    seed = 0
    draws = 4
    [random.params]
    "joint.inertias.J_q" = { uniform = [0.8, 1.2] }   # or normal = [mean, std],
                                                       # integers = [lo, hi], choice = [...]
    [output]
    trajectories = false              # a parquet file per case in DIR/trajectories/
    metric = "settling_time"          # the metric of DIR/summary.png

Every error is a :class:`StudyError` (a :class:`~varistiff.errors.ParameterError`) naming
the file, the line (where it can be found) or key path, the key and its valid range.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from varistiff.errors import ParameterError, VaristiffError
from varistiff.files import joint_file, toml_file
from varistiff.model.joints import joint as resolve_joint
from varistiff.model.rigid_body import robot_urdf
from varistiff.sweep import fields as F
from varistiff.sweep import kinds

SCHEMA_VERSION = 1
KINDS = ("simulate", "robustness")
SEED_MAX = 2**32 - 1
MAX_CASES = 1_000_000
DISTRIBUTIONS = ("uniform", "normal", "integers", "choice")
_TOP = (
    "schema_version",
    "name",
    "kind",
    "system",
    "scenario",
    "controller",
    "dissipation",
    "grid",
    "random",
    "output",
    "robustness",
)
METRICS = {
    "joint": (
        "settling_time",
        "overshoot",
        "residual_rms",
        "stiffness_variation",
        "bounds_active_fraction",
        "achieved_damping",
        "E_diss_final",
    ),
    "robot": ("settling_time", "overshoot", "residual_rms", "tracking_rms_max"),
    "robustness": ("stable", "settling_time", "residual_rms"),
}


class StudyError(ParameterError):
    """A study file that cannot be used: names the file, line or key, and valid range."""


@dataclass(frozen=True)
class Draw:
    """A seeded random draw of one field: ``dist`` in DISTRIBUTIONS with its ``args``."""

    path: str
    dist: str
    args: tuple


@dataclass(frozen=True)
class Case:
    """One case: its id, the swept fields' values and its seed."""

    case_id: int
    values: dict[str, Any]
    seed: int


@dataclass(frozen=True)
class Study:
    """A parsed study. ``joint_tables``/``robot_urdf`` carry the system itself (not a path),
    so that a worker on another machine needs no access to the study's files."""

    name: str
    kind: str
    source: str
    system: str  # "joint" or "robot"
    system_label: str
    joint_tables: dict[str, Any] | None
    robot_urdf: str | None
    base: dict[str, dict[str, Any]]
    grid: tuple[tuple[str, tuple], ...] = ()
    draws_spec: tuple[Draw, ...] = ()
    draws: int = 1
    seed: int = 0
    trajectories: bool = False
    metric: str = "settling_time"
    #: kind "robustness": its scenario, preset, controllers and error sources
    #: (:class:`varistiff.sweep.robustness_kind.Options`)
    robustness: Any = None
    text: str = field(default="", repr=False, compare=False)

    @property
    def n_cases(self) -> int:
        """Number of cases: grid points x random draws (x controllers, or the collision
        scenario's reactions, for robustness)."""
        if self.kind == "robustness":
            return len(self.robustness.names) * self.draws
        return math.prod(len(v) for _, v in self.grid) * self.draws

    @property
    def swept(self) -> list[str]:
        """The swept fields' paths (the parameter columns of cases.parquet)."""
        if self.kind == "robustness":
            return ["controller", "draw"]
        return [p for p, _ in self.grid] + [d.path for d in self.draws_spec]

    @property
    def metrics(self) -> tuple[str, ...]:
        """The metric columns every case of this study records in cases.parquet."""
        if self.kind == "robustness":
            return self.robustness.metrics
        return METRICS[self.system]

    def run_order(self, ids) -> list[int]:
        """Case ids in the order to run them (robustness: draw by draw, all controllers of
        a draw together; otherwise as given)."""
        if self.kind == "robustness":
            return self.robustness.run_order(self.draws, ids)
        return list(ids)

    def case(self, case_id: int) -> Case:
        """Case ``case_id`` (0 <= id < n_cases); the same whatever else runs."""
        if not 0 <= case_id < self.n_cases:
            raise IndexError(case_id)
        if self.kind == "robustness":
            k, i = divmod(case_id, self.draws)
            return Case(case_id, {"controller": self.robustness.names[k], "draw": i}, self.seed)
        g = case_id // self.draws  # grid point (C order: the last grid key varies fastest)
        values: dict[str, Any] = {}
        sizes = [len(v) for _, v in self.grid]
        index = np.unravel_index(g, sizes) if sizes else ()
        for (path, vals), idx in zip(self.grid, index, strict=True):
            values[path] = vals[int(idx)]
        seed = int(np.random.SeedSequence([self.seed, case_id]).generate_state(1)[0])
        rng = np.random.default_rng(seed)
        for dr in self.draws_spec:
            values[dr.path] = _draw(rng, dr)
        return Case(case_id, values, seed)

    def digest(self) -> str:
        """A hash of everything that decides the cases' results (for --resume)."""
        blob = json.dumps(
            {
                "kind": self.kind,
                "joint": self.joint_tables,
                "urdf": self.robot_urdf,
                "base": self.base,
                "grid": self.grid,
                "seed": self.seed,
                "draws": self.draws,
                "random": [(d.path, d.dist, d.args) for d in self.draws_spec],
                "trajectories": self.trajectories,
                "metrics": self.metrics,
                **({"robustness": self.robustness.to_dict()} if self.robustness else {}),
            },
            sort_keys=True,
            default=list,
        )
        return hashlib.sha256(blob.encode()).hexdigest()


def _draw(rng: np.random.Generator, d: Draw) -> Any:
    if d.dist == "uniform":
        return float(rng.uniform(d.args[0], d.args[1]))
    if d.dist == "normal":
        return float(rng.normal(d.args[0], d.args[1]))
    if d.dist == "integers":
        return int(rng.integers(d.args[0], d.args[1], endpoint=True))
    return d.args[int(rng.integers(0, len(d.args)))]


# Parsing ---------------------------------------------------------------------------------
def _line_of(text: str, path: str) -> int | None:
    """The line (1-based) where ``path`` (dotted) is set or its table opens; best effort,
    since tomllib does not report positions of keys."""

    def parts(s: str) -> str:
        return ".".join(p.strip().strip('"').strip("'") for p in s.split("."))

    table, header_line = "", None
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if line.startswith("["):
            table = parts(line.strip("[]"))
            if table == path:
                header_line = header_line or n
            continue
        if "=" in line:
            key = parts(line.split("=", 1)[0])
            full = f"{table}.{key}" if table else key
            if full == path:
                return n
    return header_line


class _Ctx:
    def __init__(self, source: str, text: str) -> None:
        self.source, self.text = source, text

    def fail(self, key: str, msg: str, value: Any = None, f: F.Field | None = None) -> StudyError:
        line, k = _line_of(self.text, key), key
        while line is None and "." in k:  # a missing key: the line of its table
            k = k.rsplit(".", 1)[0]
            line = _line_of(self.text, k)
        where = f"{self.source}:{line}" if line else self.source
        valid = f"; valid: {f.range_text()}" if f is not None else ""
        shown = "" if value is None else f" = {value!r}"
        v = value if isinstance(value, (int, float)) and not isinstance(value, bool) else None
        lo = None if f is None or f.lo == -F.INF else f.lo
        hi = None if f is None or f.hi == F.INF else f.hi
        text = toml_file.printable(f"{where}: {key}{shown} {msg}{valid}")
        return StudyError(text, key, v, lo, hi)


def _keys(ctx: _Ctx, data: dict, allowed, where: str) -> None:
    for k in data:
        if k not in allowed:
            key = f"{where}.{k}" if where else k
            raise ctx.fail(key, f"is an unknown key: valid keys are {', '.join(allowed)}")


def _table(ctx: _Ctx, data: dict, key: str, required: bool = False) -> dict:
    v = data.get(key)
    if v is None:
        if required:
            raise ctx.fail(key, f"is missing (a table [{key}] is required)")
        return {}
    if not isinstance(v, dict):
        raise ctx.fail(key, f"has the wrong type: a table [{key}] is required")
    return v


def _checked(ctx: _Ctx, key: str, f: F.Field, value: Any) -> Any:
    why = F.check_value(f, value)
    if why is not None:
        raise ctx.fail(key, why, value, f)
    return float(value) if f.kind == "float" else value


def _int(ctx: _Ctx, data: dict, key: str, where: str, lo: int, hi: int, default: int | None):
    full = f"{where}.{key}"
    if key not in data:
        if default is None:
            raise ctx.fail(full, f"is missing (an integer in [{lo}, {hi}] is required)")
        return default
    return _checked(ctx, full, F.Field("int", lo, hi), data[key])


def _flatten(node: dict, prefix: str, leaf) -> dict[str, Any]:
    """Nested tables as dotted paths (``controller.damping = [...]`` and
    ``"controller.damping" = [...]`` are the same field)."""
    out: dict[str, Any] = {}
    for k, v in node.items():
        path = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict) and not leaf(v):
            out.update(_flatten(v, path, leaf))
        else:
            out[path] = v
    return out


def _resolve_system(ctx: _Ctx, sysd: dict, base_dir: Path | None):
    _keys(ctx, sysd, ("joint", "robot", "joints"), "system")
    if ("joint" in sysd) == ("robot" in sysd):
        raise ctx.fail("system", "must name exactly one of joint or robot")

    def load_joint(key: str, name: Any):
        if not isinstance(name, str):
            raise ctx.fail(key, "has the wrong type: a joint name or joint file path", name)
        p = Path(name)
        if base_dir is not None and joint_file.looks_like_path(name) and not p.is_absolute():
            name = str(base_dir / p)
        try:
            return joint_file.to_dict(resolve_joint(name))
        except VaristiffError as exc:
            raise ctx.fail(key, f"cannot be used: {exc}") from None

    if "joint" in sysd:
        if "joints" in sysd:
            raise ctx.fail("system.joints", "is for a robot: give system.robot")
        return "joint", sysd["joint"], load_joint("system.joint", sysd["joint"]), None
    name = sysd["robot"]
    if not isinstance(name, str):
        raise ctx.fail("system.robot", "has the wrong type: a robot name or URDF path", name)
    if base_dir is not None and name.endswith(".urdf") and not Path(name).is_absolute():
        name = str(base_dir / name)
    try:
        urdf = Path(robot_urdf(name)).read_text(encoding="utf-8")
    except (VaristiffError, OSError) as exc:
        raise ctx.fail("system.robot", f"cannot be used: {exc}") from None
    tables = load_joint("system.joints", sysd.get("joints", "vs_joint"))
    return "robot", sysd["robot"], tables, urdf


def _section(ctx: _Ctx, data: dict, name: str, spec: dict[str, F.Field]) -> dict[str, Any]:
    tab = _table(ctx, data, name)
    allowed = (*spec, "bounds") if name == "controller" else tuple(spec)
    _keys(ctx, tab, allowed, name)
    out = {}
    for k, v in tab.items():
        if k == "bounds":
            b = _table(ctx, tab, "bounds")
            _keys(ctx, b, tuple(F.BOUNDS), "controller.bounds")
            out["bounds"] = {
                bk: _checked(ctx, f"controller.bounds.{bk}", F.BOUNDS[bk], bv)
                for bk, bv in b.items()
            }
        else:
            out[k] = _checked(ctx, f"{name}.{k}", spec[k], v)
    return out


def _field(ctx: _Ctx, key: str, path: str, joint_tables):
    """The field at ``path`` of a study's ``key`` (else a :class:`StudyError` naming the
    valid paths)."""
    f = F.lookup(path, joint_tables)
    if f is None:
        raise ctx.fail(key, "names no field: valid are " + ", ".join(F.valid_paths(joint_tables)))
    return f


def _grid(ctx: _Ctx, data: dict, joint_tables) -> tuple[tuple[str, tuple], ...]:
    flat = _flatten(_table(ctx, data, "grid"), "", lambda v: False)
    out = []
    for path, values in flat.items():
        key = f"grid.{path}"
        f = _field(ctx, key, path, joint_tables)
        if not isinstance(values, list) or not values:
            raise ctx.fail(key, "has the wrong type: a non-empty array of values is required")
        out.append((path, tuple(_checked(ctx, key, f, v) for v in values)))
    return tuple(out)


def _random(ctx: _Ctx, data: dict, joint_tables, robustness: bool):
    tab = _table(ctx, data, "random")
    _keys(ctx, tab, ("seed", "draws") if robustness else ("seed", "draws", "params"), "random")
    seed = _int(ctx, tab, "seed", "random", 0, SEED_MAX, 0)
    hi = 100_000 if robustness else MAX_CASES
    draws = _int(ctx, tab, "draws", "random", 1, hi, None if robustness else 1)
    params = tab.get("params", {})
    if not isinstance(params, dict):
        raise ctx.fail("random.params", "has the wrong type: a table is required")
    # a table is a draw when it names a distribution or holds no further tables
    flat = _flatten(
        params,
        "",
        lambda v: (
            any(k in DISTRIBUTIONS for k in v) or not any(isinstance(x, dict) for x in v.values())
        ),
    )
    out = []
    for path, spec in flat.items():
        key = f"random.params.{path}"
        f = _field(ctx, key, path, joint_tables)
        if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in DISTRIBUTIONS:
            raise ctx.fail(
                key, "has the wrong type: a table with one of " + ", ".join(DISTRIBUTIONS)
            )
        dist, args = next(iter(spec.items()))
        dkey = f"{key}.{dist}"
        if not isinstance(args, list) or not args:
            raise ctx.fail(dkey, "has the wrong type: a non-empty array is required")
        if dist == "choice":
            out.append(Draw(path, dist, tuple(_checked(ctx, dkey, f, a) for a in args)))
            continue
        if len(args) != 2:
            raise ctx.fail(dkey, "has the wrong type: an array of two numbers is required")
        if dist == "normal":
            mean = _checked(ctx, dkey, f, args[0])
            std = _checked(ctx, dkey, F.Field("float", 0.0, F.INF), args[1])
            out.append(Draw(path, dist, (mean, std)))
            continue
        if dist == "integers" and f.kind != "int":
            raise ctx.fail(dkey, f"does not fit {path}: integers are for integer fields")
        if dist == "uniform" and f.kind != "float":
            raise ctx.fail(dkey, f"does not fit {path}: uniform is for number fields")
        lo, hi_ = (_checked(ctx, dkey, f, a) for a in args)
        if lo > hi_:
            raise ctx.fail(dkey, "is not an interval: the first bound exceeds the second", args)
        out.append(Draw(path, dist, (lo, hi_)))
    return seed, draws, tuple(out)


def from_dict(data: dict, source: str, text: str = "", base_dir: Path | None = None) -> Study:
    """A :class:`Study` from the parsed tables of a study file."""
    ctx = _Ctx(source, text)
    _keys(ctx, data, _TOP, "")
    if "schema_version" not in data:
        raise ctx.fail("schema_version", f"is missing (must be {SCHEMA_VERSION})")
    sv = data["schema_version"]
    if isinstance(sv, bool) or not isinstance(sv, int) or sv != SCHEMA_VERSION:
        raise ctx.fail("schema_version", "is not supported", sv, F.Field("int", 1, 1))
    name = data.get("name", Path(source).stem)
    if not isinstance(name, str):
        raise ctx.fail("name", "has the wrong type: a string is required", name)
    kind = _checked(ctx, "kind", F.Field("str", choices=KINDS), data.get("kind", "simulate"))
    robustness = kind == "robustness"
    system, label, joint_tables, urdf = _resolve_system(
        ctx, _table(ctx, data, "system", required=True), base_dir
    )
    if robustness:
        for k in ("scenario", "controller", "dissipation", "grid"):
            if k in data:
                raise ctx.fail(
                    k,
                    "is not used by a robustness study (set its scenario, preset, "
                    "controllers and sources in [robustness])",
                )
    elif "robustness" in data:
        raise ctx.fail("robustness", 'is for kind = "robustness" only')
    base = {s: _section(ctx, data, s, spec) for s, spec in F.SECTIONS.items()}
    base["scenario"] = {**F.SCENARIO_DEFAULTS, **base["scenario"]}
    ctrl_kind = base["controller"].get("kind", "pd" if system == "robot" else "state-feedback")
    if system == "joint" and ctrl_kind == "modal":
        raise ctx.fail("controller.kind", "is for robots only", ctrl_kind, F.CONTROLLER["kind"])
    grid = () if robustness else _grid(ctx, data, joint_tables)
    seed, draws, dspec = _random(ctx, data, joint_tables, robustness)
    dup = {p for p, _ in grid} & {d.path for d in dspec}
    if dup:
        raise ctx.fail(f"random.params.{sorted(dup)[0]}", "is swept in [grid] as well")
    out = _table(ctx, data, "output")
    _keys(ctx, out, ("trajectories", "metric"), "output")
    trajectories = _checked(
        ctx, "output.trajectories", F.Field("bool"), out.get("trajectories", False)
    )
    # a kind's own table, parsed by the kind (varistiff.sweep.kinds)
    options = kinds.parser(kind)(ctx, data, system) if robustness else None
    metric_f = F.Field("str", choices=options.metrics if robustness else METRICS[system])
    default_metric = options.default_metric if robustness else "settling_time"
    metric = _checked(ctx, "output.metric", metric_f, out.get("metric", default_metric))
    study = Study(
        name=name,
        kind=kind,
        source=source,
        system=system,
        system_label=label,
        joint_tables=joint_tables,
        robot_urdf=urdf,
        base=base,
        grid=grid,
        draws_spec=dspec,
        draws=draws,
        seed=seed,
        trajectories=trajectories,
        metric=metric,
        robustness=options,
        text=text,
    )
    if study.n_cases > MAX_CASES:
        raise ctx.fail("grid", f"makes {study.n_cases} cases: at most {MAX_CASES}")
    return study


def loads(text: str, source: str = "<study>", base_dir: Path | None = None) -> Study:
    """A study from the text of a study file."""
    return from_dict(toml_file.parse(text, source, StudyError), source, text, base_dir)


def load(path: str | Path) -> Study:
    """A study from the study file at ``path`` (relative joint/URDF paths in it are
    relative to the file)."""
    text, p, name = toml_file.read(path, "study", StudyError)
    return loads(text, name, p.parent)


def to_dict(study: Study) -> dict[str, Any]:
    """The tables of a study file for ``study`` (``loads(dumps(s))`` gives the same cases;
    the system is written as its joint file tables are not, so it keeps the name)."""
    out: dict[str, Any] = {"schema_version": SCHEMA_VERSION, "name": study.name, "kind": study.kind}
    out["system"] = {study.system: study.system_label}
    if study.kind == "robustness":
        out["robustness"] = study.robustness.to_dict()
    if study.kind == "simulate":
        for s in F.SECTIONS:
            if study.base[s]:
                out[s] = dict(study.base[s])
        if study.grid:
            out["grid"] = {p: list(v) for p, v in study.grid}
    rnd: dict[str, Any] = {"seed": study.seed, "draws": study.draws}
    if study.draws_spec:
        rnd["params"] = {d.path: {d.dist: list(d.args)} for d in study.draws_spec}
    out["random"] = rnd
    out["output"] = {"trajectories": study.trajectories, "metric": study.metric}
    return out


def dumps(study: Study) -> str:
    """The study file text of ``study``."""
    return tomli_w.dumps(to_dict(study))


__all__ = ["Case", "Draw", "Study", "StudyError", "dumps", "load", "loads"]
