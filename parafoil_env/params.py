"""Parameters of the 9-DOF parafoil-payload model (AIAA 2006-6130, Tables 1-2, Eq. 15).

`ParafoilParams.paper()` returns the reference set shipped in
`data/reference_parameters.json`: the paper's numbers plus one documented choice
for every gap it leaves (see docs/MODEL.md).
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from importlib import resources

import numpy as np

_POSITIVE = (
    "rho", "g", "chord", "span", "thickness", "canopy_area", "payload_area",
    "payload_offset", "cg_to_ac", "payload_mass", "canopy_mass", "lift_scale", "drag_scale",
)
_NON_NEGATIVE = ("included_air_mass", "payload_drag_coefficient", "line_drag_coefficient")
_POSITIVE_TRIPLES = ("payload_inertia", "canopy_inertia", "apparent_inertia")
_NON_NEGATIVE_TRIPLES = ("apparent_mass", "included_air_inertia")
_TABLES = ("CL_table", "CD_table", "Cm_table")


def box_inertia(mass: float, a: float, b: float, c: float) -> tuple[float, float, float]:
    """Principal inertias of a uniform box with edges a (x), b (y), c (z)."""
    return (mass * (b * b + c * c) / 12.0, mass * (a * a + c * c) / 12.0,
            mass * (a * a + b * b) / 12.0)


def apparent_mass_eq15(rho: float, chord: float, span: float, thickness: float):
    """Apparent mass (A, B, C) and inertia (IA, IB, IC) of Eq. 15 (Lissaman and Brown).

    IB is read as rho 0.872 4 c^4 b / (48 pi) (docs/MODEL.md; the other reading gives
    an implausible 415 kg m^2).
    """
    c, b, t = chord, span, thickness
    masses = (rho * 0.913 * math.pi * t**2 * b / 4.0,
              rho * 0.339 * math.pi * t**2 * c / 4.0,
              rho * 0.771 * math.pi * c**2 * b / 4.0)
    inertias = (rho * 0.630 * math.pi * c**2 * b**3 / 48.0,
                rho * 0.872 * 4.0 * c**4 * b / (48.0 * math.pi),
                rho * 1.044 * math.pi * t**2 * b**3 / 48.0)
    return masses, inertias


@dataclass(frozen=True)
class ParafoilParams:
    """Physical parameters, SI units, angles in radians (table knots in degrees).

    Field names follow the paper's symbols where it has one: `rigging_rad` is mu,
    `line_length` is Rp (negative: the canopy lies above C), `payload_offset` is Rb.
    `lift_scale` and `drag_scale` multiply the tables' CL and CD (1 for the paper;
    domain randomisation varies them). The canopy's effective mass and inertia in Eq. 4 are `canopy_mass` +
    `apparent_mass` + `included_air_mass` and `canopy_inertia` + `apparent_inertia`
    + `included_air_inertia` (Sec. II-A).
    """

    rho: float
    g: float
    chord: float
    span: float
    thickness: float
    canopy_area: float
    payload_area: float
    line_length: float
    payload_offset: float
    cg_to_ac: float
    rigging_rad: float
    payload_mass: float
    canopy_mass: float
    included_air_mass: float
    payload_inertia: tuple[float, float, float]
    canopy_inertia: tuple[float, float, float]
    apparent_mass: tuple[float, float, float]
    apparent_inertia: tuple[float, float, float]
    included_air_inertia: tuple[float, float, float]
    payload_drag_coefficient: float
    line_drag_coefficient: float
    # Table 2, beta derivatives per degree, rate derivatives per non-dimensional rate
    CY_beta: float
    CY_r: float
    Cl_beta: float
    Cl_p: float
    Cl_r: float
    Cn_beta: float
    Cn_p: float
    Cn_r: float
    CL_da: float
    CD_da: float
    CY_da: float
    Cm_da: float
    Cl_da: float
    Cn_da: float
    Cm_q: float
    # Longitudinal tables (Fig. 2): rows are brake levels, columns alpha knots (deg)
    table_alpha_deg: tuple[float, ...]
    table_delta_s: tuple[float, ...]
    CL_table: tuple[tuple[float, ...], ...]
    CD_table: tuple[tuple[float, ...], ...]
    Cm_table: tuple[tuple[float, ...], ...]
    lift_scale: float = 1.0
    drag_scale: float = 1.0
    aerodynamics: bool = True
    munk_moment: bool = False

    def __post_init__(self):
        for f in dataclasses.fields(self):
            if f.name in ("aerodynamics", "munk_moment"):
                continue
            arr = np.asarray(getattr(self, f.name), dtype=float)
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"ParafoilParams.{f.name} must be finite, got {getattr(self, f.name)!r}")
        for name in _POSITIVE:
            if not getattr(self, name) > 0:
                raise ValueError(f"ParafoilParams.{name} must be positive, got {getattr(self, name)!r}")
        if not self.line_length < 0:
            raise ValueError("ParafoilParams.line_length (Rp) must be negative: the canopy lies above "
                             f"the joint in its own frame, got {self.line_length!r}")
        for name in _NON_NEGATIVE:
            if getattr(self, name) < 0:
                raise ValueError(f"ParafoilParams.{name} must be non-negative, got {getattr(self, name)!r}")
        for name in _POSITIVE_TRIPLES + _NON_NEGATIVE_TRIPLES:
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != (3,):
                raise ValueError(f"ParafoilParams.{name} must hold 3 principal values, got shape {arr.shape}")
            if name in _POSITIVE_TRIPLES and not np.all(arr > 0):
                raise ValueError(f"ParafoilParams.{name} must be positive, got {tuple(arr)}")
            if name in _NON_NEGATIVE_TRIPLES and not np.all(arr >= 0):
                raise ValueError(f"ParafoilParams.{name} must be non-negative, got {tuple(arr)}")
        alpha = np.asarray(self.table_alpha_deg, dtype=float)
        if alpha.ndim != 1 or alpha.size < 4 or not np.all(np.diff(alpha) > 0):
            raise ValueError("ParafoilParams.table_alpha_deg must be at least 4 strictly increasing knots")
        levels = np.asarray(self.table_delta_s, dtype=float)
        if levels.ndim != 1 or levels[0] != 0.0 or levels[-1] != 1.0 or not np.all(np.diff(levels) > 0):
            raise ValueError("ParafoilParams.table_delta_s must increase strictly from 0 to 1")
        for name in _TABLES:
            tab = np.asarray(getattr(self, name), dtype=float)
            if tab.shape != (levels.size, alpha.size):
                raise ValueError(f"ParafoilParams.{name} must have shape {(levels.size, alpha.size)} "
                                 f"(brake levels x alpha knots), got {tab.shape}")

    @classmethod
    def paper(cls, rigging_deg: float = 9.0) -> ParafoilParams:
        """The reference set of AIAA 2006-6130 at rigging angle `rigging_deg` (degrees)."""
        raw = json.loads(resources.files("parafoil_env").joinpath(
            "data/reference_parameters.json").read_text())
        geo, mass, lat, ctl, tab = (raw["geometry"], raw["mass"], raw["lateral_derivatives"],
                                    raw["control_derivatives"], raw["longitudinal_tables"])
        air = mass["included_air_mass"]
        return cls(
            rho=raw["environment"]["rho"], g=raw["environment"]["g"],
            chord=geo["chord_c"], span=geo["span_b"], thickness=geo["thickness_t"],
            canopy_area=geo["canopy_area_Sp"], payload_area=geo["payload_area_Sb"],
            line_length=geo["line_length_Rp"], payload_offset=geo["payload_offset_Rb"],
            cg_to_ac=geo["cg_to_ac_xpa"], rigging_rad=math.radians(rigging_deg),
            payload_mass=mass["payload_mb"], canopy_mass=mass["canopy_mp"], included_air_mass=air,
            payload_inertia=tuple(mass["payload_inertia_diag"]),
            canopy_inertia=tuple(mass["canopy_rigid_inertia_diag"]),
            apparent_mass=tuple(mass["apparent_mass_ABC"]),
            apparent_inertia=tuple(mass["apparent_inertia_IA_IB_IC"]),
            included_air_inertia=box_inertia(air, geo["chord_c"], geo["span_b"], geo["thickness_t"]),
            payload_drag_coefficient=raw["payload_drag_CDb"],
            line_drag_coefficient=raw["line_drag"]["CD_lines"],
            CY_beta=lat["CY_beta_per_deg"], CY_r=lat["CY_r"], Cl_beta=lat["Cl_beta_per_deg"],
            Cl_p=lat["Cl_p"], Cl_r=lat["Cl_r"], Cn_beta=lat["Cn_beta_per_deg"], Cn_p=lat["Cn_p"],
            Cn_r=lat["Cn_r"], CL_da=ctl["CL_da"], CD_da=ctl["CD_da"], CY_da=ctl["CY_da"],
            Cm_da=ctl["Cm_da"], Cl_da=ctl["Cl_da"], Cn_da=ctl["Cn_da"], Cm_q=raw["pitch_damping_Cmq"],
            table_alpha_deg=tuple(tab["alpha_deg"]), table_delta_s=tuple(tab["delta_s_levels"]),
            CL_table=tuple(map(tuple, tab["CL"])), CD_table=tuple(map(tuple, tab["CD"])),
            Cm_table=tuple(map(tuple, tab["Cm_c4"])),
        )

    @property
    def rigging_deg(self) -> float:
        return math.degrees(self.rigging_rad)

    @property
    def total_mass(self) -> float:
        """Real mass of the system (the included and apparent air carry no weight)."""
        return self.payload_mass + self.canopy_mass

    def replace(self, **changes) -> ParafoilParams:
        """`dataclasses.replace`, validated again."""
        return dataclasses.replace(self, **changes)
