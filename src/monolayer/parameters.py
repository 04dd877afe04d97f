"""Model parameters: dimensionless groups and the physical quantities behind them.

The dimensionless model (paper, Sec. 2) has four groups

.. math::

    \\Lambda = \\ell / L_c, \\quad \\beta = \\xi \\ell^2 / \\mu, \\quad
    \\alpha = \\zeta h / (\\ell T), \\quad \\mathrm{Ca} = \\gamma h / (\\ell^2 T),

lengths scaled by the initial half-width :math:`\\ell`, velocities by
:math:`\\ell^2 T / (\\mu h)` and times by :math:`\\mu h / (\\ell T)` (paper eq. scaling).

Both parameter classes are frozen dataclasses that validate on construction: a bad value
raises :class:`ValueError` naming the field and its allowed range before any work is done.
Values outside the ranges of the paper's Table 1 only warn
(:class:`ParameterRangeWarning`).
"""

from __future__ import annotations

import math
import numbers
import tomllib
import warnings
from dataclasses import MISSING, asdict, dataclass, fields
from pathlib import Path
from typing import Any

__all__ = [
    "Parameters",
    "PhysicalParameters",
    "ParameterRangeWarning",
    "load_parameters",
]


class ParameterRangeWarning(UserWarning):
    """A parameter is valid but outside the range the paper's Table 1 considers."""


def _check_real(name: str, value: Any) -> float:
    """Return ``value`` as a finite float or raise a ``ValueError`` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(
            f"parameter {name!r} must be a real number, got {type(value).__name__} {value!r}"
        )
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"parameter {name!r} must be finite, got {value!r}")
    return value


def _check_bound(name: str, value: float, *, lower: float, strict: bool, unit: str = "") -> None:
    bad = value <= lower if strict else value < lower
    if bad:
        relation = ">" if strict else ">="
        suffix = f" {unit}" if unit else ""
        raise ValueError(f"parameter {name!r} must be {relation} {lower:g}{suffix}, got {value!r}")


def _warn_range(name: str, value: float, low: float, high: float, unit: str) -> None:
    if not (low <= value <= high):
        warnings.warn(
            f"{name} = {value:g} {unit} is outside the paper's Table 1 range "
            f"[{low:g}, {high:g}] {unit}; the model still applies but is untested there",
            ParameterRangeWarning,
            stacklevel=4,
        )


def _read_toml(path: str | Path) -> dict[str, Any]:
    """The TOML document of ``path``; every problem is a ``ValueError`` naming the file."""
    path = Path(path)
    name = repr(str(path))
    if not str(path).strip():
        raise ValueError("parameter file: empty file name")
    try:
        with path.open("rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise ValueError(f"parameter file {name} does not exist") from None
    except IsADirectoryError:
        raise ValueError(f"parameter file {name} is a directory, not a TOML file") from None
    except OSError as exc:
        raise ValueError(f"parameter file {name} cannot be read: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ValueError(f"parameter file {name} is not a text (UTF-8 TOML) file") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"parameter file {name} is not valid TOML: {exc}") from None
    if not data:
        raise ValueError(
            f"parameter file {name} is empty: expected a [parameters] table (Lambda, beta, "
            "alpha, Ca) or a [physical] table"
        )
    return data


def _only_known(cls: type, data: dict[str, Any], where: str) -> dict[str, Any]:
    """``data`` if its keys are fields of ``cls`` and every required field is there."""
    if not isinstance(data, dict):
        raise ValueError(f"{where} must be a table of values, got {type(data).__name__}")
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ValueError(
            f"unknown parameter(s) {', '.join(map(repr, unknown))} in {where}; "
            f"allowed: {', '.join(sorted(known))}"
        )
    required = [f.name for f in fields(cls) if f.default is MISSING]
    missing = [n for n in required if n not in data]
    if missing:
        raise ValueError(
            f"missing parameter(s) {', '.join(map(repr, missing))} in {where} "
            f"(required: {', '.join(required)})"
        )
    return data


@dataclass(frozen=True)
class Parameters:
    """Dimensionless parameters of the spreading-monolayer model.

    Parameters
    ----------
    Lambda : float
        :math:`\\Lambda = \\ell/L_c >= 0`, initial half-width over nematic (polarity) length.
    beta : float
        :math:`\\beta = \\xi\\ell^2/\\mu >= 0`, substrate friction over viscous forces.
    alpha : float
        :math:`\\alpha = \\zeta h/(\\ell T)`, active stress over active traction; contractile
        tissues have ``alpha < 0``. ``alpha > 0`` (extensile) is allowed and warns.
    Ca : float, default 0
        :math:`\\mathrm{Ca} = \\gamma h/(\\ell^2 T) >= 0`, active capillary number (edge tension).
    """

    Lambda: float
    beta: float
    alpha: float
    Ca: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, _check_real(f.name, getattr(self, f.name)))
        _check_bound("Lambda", self.Lambda, lower=0.0, strict=False)
        _check_bound("beta", self.beta, lower=0.0, strict=False)
        _check_bound("Ca", self.Ca, lower=0.0, strict=False)
        if self.alpha > 0:
            warnings.warn(
                f"alpha = {self.alpha:g} > 0 describes an extensile active stress; "
                "epithelia are contractile (alpha < 0). Proceeding as asked.",
                ParameterRangeWarning,
                stacklevel=3,
            )

    def to_dict(self) -> dict[str, float]:
        """Plain ``{name: value}`` mapping (round-trips through :meth:`from_dict`)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Parameters:
        """Build from a mapping of dimensionless values; unknown keys are an error."""
        return cls(**_only_known(cls, dict(data), "dimensionless parameters"))

    @classmethod
    def from_toml(cls, path: str | Path) -> Parameters:
        """Read a TOML file.

        The file holds either dimensionless keys (``Lambda``, ``beta``, ``alpha``, ``Ca``),
        at top level or in a ``[parameters]`` table, or a ``[physical]`` table of
        :class:`PhysicalParameters` fields, which is converted.
        """
        return load_parameters(path)[0]

    def to_toml(self, path: str | Path) -> None:
        """Write the parameters as a ``[parameters]`` TOML table."""
        import tomli_w

        Path(path).write_text(tomli_w.dumps({"parameters": self.to_dict()}))

    def __str__(self) -> str:
        return f"Lambda={self.Lambda:g}, beta={self.beta:g}, alpha={self.alpha:g}, Ca={self.Ca:g}"


# Table 1 of the paper: (low, high, unit) of each physical parameter.
TABLE1_RANGES: dict[str, tuple[float, float, str]] = {
    "ell": (100.0, 400.0, "um"),
    "mu": (1e4, 1e6, "Pa min"),
    "h": (5.0, 5.0, "um"),
    "T": (0.1, 0.5, "kPa"),
    "Lc": (20.0, 100.0, "um"),
    "zeta": (-20.0, -5.0, "kPa"),
    "xi": (0.2, 4.0, "Pa min um^-2"),
    "gamma": (1.0, 10.0, "mN m^-1"),
}


@dataclass(frozen=True)
class PhysicalParameters:
    """Physical parameters in the units of the paper's Table 1.

    Parameters
    ----------
    ell : float
        Initial monolayer half-width :math:`\\ell` [um], > 0.
    mu : float
        Shear viscosity :math:`\\mu` [Pa min], > 0.
    h : float
        Tissue height :math:`h` [um], > 0.
    T : float
        Active traction coefficient :math:`T` [kPa], > 0.
    Lc : float
        Nematic (polarity decay) length :math:`L_c` [um], > 0.
    zeta : float
        Intercellular active stress :math:`\\zeta` [kPa] (contractile < 0).
    xi : float
        Cell-substrate friction :math:`\\xi` [Pa min um^-2], >= 0.
    gamma : float, default 0
        Edge (surface) tension :math:`\\gamma` [mN m^-1], >= 0.
    """

    ell: float
    mu: float
    h: float
    T: float
    Lc: float
    zeta: float
    xi: float
    gamma: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            object.__setattr__(self, f.name, _check_real(f.name, getattr(self, f.name)))
        for name in ("ell", "mu", "h", "T", "Lc"):
            _check_bound(
                name, getattr(self, name), lower=0.0, strict=True, unit=TABLE1_RANGES[name][2]
            )
        for name in ("xi", "gamma"):
            _check_bound(
                name, getattr(self, name), lower=0.0, strict=False, unit=TABLE1_RANGES[name][2]
            )
        for name, (low, high, unit) in TABLE1_RANGES.items():
            if name == "gamma" and self.gamma == 0.0:
                continue  # no edge tension is the paper's own default
            _warn_range(name, getattr(self, name), low, high, unit)

    # --- scales -------------------------------------------------------------------------
    @property
    def length_scale(self) -> float:
        """Length unit :math:`\\ell` in um."""
        return self.ell

    @property
    def time_scale(self) -> float:
        """Time unit :math:`\\mu h/(\\ell T)` in hours.

        Pa min * um / (um * kPa) = 1e-3 min, hence the factor 1e-3/60.
        """
        return self.mu * self.h / (self.ell * self.T) * 1e-3 / 60.0

    @property
    def velocity_scale(self) -> float:
        """Velocity unit :math:`\\ell^2 T/(\\mu h)` in um/h (= length_scale / time_scale)."""
        return self.ell / self.time_scale

    # --- conversion ---------------------------------------------------------------------
    def to_dimensionless(self) -> Parameters:
        """The dimensionless groups (Lambda, beta, alpha, Ca) of these physical values.

        ``Ca = gamma h/(ell^2 T)`` is unit-consistent as written: 1 mN/m = 1e3 Pa um and
        1 kPa = 1e3 Pa, so the factors cancel.
        """
        return Parameters(
            Lambda=self.ell / self.Lc,
            beta=self.xi * self.ell**2 / self.mu,
            alpha=self.zeta * self.h / (self.ell * self.T),
            Ca=self.gamma * self.h / (self.ell**2 * self.T),
        )

    def to_dict(self) -> dict[str, float]:
        """Plain ``{name: value}`` mapping (round-trips through :meth:`from_dict`)."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> PhysicalParameters:
        """Build from a mapping of physical values; unknown keys are an error."""
        return cls(**_only_known(cls, dict(data), "physical parameters"))

    @classmethod
    def from_toml(cls, path: str | Path) -> PhysicalParameters:
        """Read the ``[physical]`` table (or top-level physical keys) of a TOML file."""
        data = _read_toml(path)
        table = data.get("physical", data)
        return cls.from_dict_in(table, f"[physical] of {str(path)!r}")

    @classmethod
    def from_dict_in(cls, data: Any, where: str) -> PhysicalParameters:
        """:meth:`from_dict` with ``where`` (e.g. the file) in every error message."""
        return cls(**_only_known(cls, data, where))

    def to_toml(self, path: str | Path) -> None:
        """Write a ``[physical]`` TOML table."""
        import tomli_w

        Path(path).write_text(tomli_w.dumps({"physical": self.to_dict()}))


def load_parameters(path: str | Path) -> tuple[Parameters, PhysicalParameters | None]:
    """Read dimensionless parameters from TOML, converting a ``[physical]`` table if present.

    Returns
    -------
    (Parameters, PhysicalParameters or None)
        The dimensionless groups, and the physical values they came from (or ``None``).
    """
    data = _read_toml(path)
    name = repr(str(path))
    if "physical" in data and "parameters" in data:
        raise ValueError(
            f"parameter file {name} has both [parameters] and [physical]; give one of them"
        )
    try:
        if "physical" in data:
            _only_tables(data, "physical", name)
            physical = PhysicalParameters(
                **_only_known(PhysicalParameters, data["physical"], f"[physical] of {name}")
            )
            return physical.to_dimensionless(), physical
        if "parameters" in data:
            _only_tables(data, "parameters", name)
            table, where = data["parameters"], f"[parameters] of {name}"
        else:
            table, where = data, f"parameter file {name}"
        return Parameters(**_only_known(Parameters, table, where)), None
    except ValueError as exc:
        message = str(exc)
        if name not in message:
            message = f"parameter file {name}: {message}"
        raise ValueError(message) from None


def _only_tables(data: dict[str, Any], table: str, name: str) -> None:
    """Nothing but ``[table]`` in the file (other keys would be silently ignored)."""
    other = sorted(k for k in data if k != table)
    if other:
        raise ValueError(
            f"parameter file {name}: unexpected key(s) {', '.join(map(repr, other))} "
            f"next to [{table}]"
        )
