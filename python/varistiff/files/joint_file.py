"""Joint files: a joint's parameters as TOML (``schema_version = 1``).

Layout (SI units; see docs/identify.md for an example)::

    schema_version = 1
    name = "my_joint"                 # optional

    [element]
    kind = "quasi_antagonistic"       # an element kind: varistiff.model.elements.KINDS
    a = 0.5                           # the kind's own parameters (the core's element
                                      # spec, see KIND_KEYS and docs/elements.md)
    ...
    [element.profile]                 # cam_roller only
    kind = "spline"                   # circular_groove (rho, radius), polynomial (coeffs),
    phi_samples = [0.0, 0.1, ...]     # spline: inline samples, or
    f_samples = [0.0, 1e-4, ...]      #   csv = "cam.csv" (columns phi,f; path relative
                                      #   to the joint file)
    [inertias]
    J_theta = 0.5                     # kg m^2 (required), J_q (required), J_c, J_r,
    ...                               # J_sigma, gear_ratio, tau_theta_max, dtheta_max,
                                      # dsigma_max (optional; the limits default to none)

    [dissipation]                     # optional: varistiff.Dissipation's fields
    tau_f_phi = 0.05

Every error is a :class:`~varistiff.errors.ParameterError` naming the file, the key and
the valid range; unknown keys, a wrong ``schema_version`` and text that is not TOML are
errors too.

The format itself is :mod:`varistiff.files.joint_toml`, which takes the joint class as an
argument so that ``Joint.from_file`` can use it; this module is its functions for
:class:`~varistiff.model.joints.Joint` (it imports :mod:`varistiff.model.joints`, never the
reverse).
"""

from __future__ import annotations

from pathlib import Path

from varistiff.files import joint_toml
from varistiff.files.joint_toml import (  # noqa: F401 - the format's names, public here
    INERTIA_KEYS,
    KIND_KEYS,
    PROFILE_KEYS,
    SCHEMA_VERSION,
    SPEED_KEYS,
    dumps,
    looks_like_path,
    save,
    to_dict,
)
from varistiff.model.joints import Joint


def from_dict(
    data: dict,
    source: str = "<joint>",
    base: Path | None = None,
    text: str | None = None,
    prefix: str = "",
) -> Joint:
    """A :class:`~varistiff.model.joints.Joint` from the parsed TOML tables of a joint file.
    ``text``: the file's text (errors then give line numbers); ``prefix``: the key path of
    these tables inside a larger file (``joints.elbow.`` in a robot file)."""
    return joint_toml.from_dict(Joint, data, source, base, text, prefix)


def loads(text: str, source: str = "<string>", base: Path | None = None) -> Joint:
    """A joint from the text of a joint file."""
    return joint_toml.loads(Joint, text, source, base)


def load(path: str | Path) -> Joint:
    """A joint from a joint file at ``path``."""
    return joint_toml.load(Joint, path)
