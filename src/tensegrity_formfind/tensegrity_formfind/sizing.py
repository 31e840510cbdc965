"""Sizing of tubular struts and cables, and the iterative resizing under load. Thesis 3.6.

- sheet (local) buckling of a thin-walled tube (ESDU 83034), eq. (3.39)-(3.40):
  ``Fs = Ks t^2``, ``Ks = 2 pi kappa p Es / sqrt(3 (1 - nu^2))``;
- Euler buckling (3.41)-(3.42): ``Fe = pi^2 Es I / L^2``, ``I = pi D^3 t / 8`` (thin wall);
- the lightest strut for a compression Fc has ``Fs = Fe = Fc`` (3.44)-(3.46):
  ``t = sqrt(Fc / Ks)``, ``D = (8 Fc L^2 / (pi^3 Es t))^(1/3)``;
- a tube of fixed cross-section A (fixed mass): ``t = A / (pi D)`` and the optimum
  diameter equates the two, ``D^4 = 8 Ks A L^2 / (pi^4 Es)`` (3.43);
- a cable for a tension Ft: ``Dc = sqrt(4 Ft / (pi sigma))`` (3.47).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from tensegrity_formfind.analysis import equivalent_stiffness
from tensegrity_formfind.solver import form_find
from tensegrity_formfind.structure import Structure

__all__ = [
    'sheet_buckling_coefficient',
    'sheet_buckling_load',
    'euler_buckling_load',
    'optimum_strut',
    'optimum_tube_fixed_area',
    'cable_diameter',
    'strut_with_min_wall',
    'STEEL_WIRE_ROPE',
    'MATERIALS',
    'tube_stiffness_to_mass',
    'TubeSize',
    'Material',
    'CARBON_FIBRE',
    'ALUMINIUM',
    'ResizeResult',
    'resize_under_load',
]


@dataclass(frozen=True)
class Material:
    """Strut and cable material (SI)."""

    youngs_modulus: float
    poisson_ratio: float = 0.3
    density: float = 1600.0
    strength: float = 1.2e9  # allowable tensile stress (after a safety factor) [Pa]
    kappa: float = 0.85  # end-condition coefficient (simply supported)
    probability: float = 0.4  # probability factor p for wall irregularities (0.2-0.4)


#: Table 3.2 (carbon fibre) and section 3.6.1's aluminium example.
CARBON_FIBRE = Material(youngs_modulus=135e9, density=1600.0, strength=1.2e9)
ALUMINIUM = Material(youngs_modulus=69e9, density=2700.0, strength=2.0e8)
#: Steel wire rope (the rig's 3 mm cables): its modulus on the metallic area (about 120
#: GPa, Table 5.4's estimate), and 400 MPa allowed (a 1770 MPa wire's rope at about half
#: its breaking stress over a factor of 2). Ours, for the design family's cables.
STEEL_WIRE_ROPE = Material(youngs_modulus=120e9, density=7850.0, strength=4.0e8)
#: The materials a design spec may name.
MATERIALS = {
    'carbon_fibre': CARBON_FIBRE,
    'aluminium': ALUMINIUM,
    'steel_wire_rope': STEEL_WIRE_ROPE,
}


@dataclass(frozen=True)
class TubeSize:
    """A tube: outer diameter and wall thickness [m]."""

    diameter: float  # D [m]
    thickness: float  # t [m]
    load: float  # the buckling load it carries [N]

    @property
    def area(self) -> float:
        """Cross-section area [m^2]."""
        return np.pi * self.diameter * self.thickness


def sheet_buckling_coefficient(m: Material) -> float:
    """Ks [Pa] of eq. (3.40)."""
    return (
        2
        * np.pi
        * m.kappa
        * m.probability
        * m.youngs_modulus
        / np.sqrt(3 * (1 - m.poisson_ratio**2))
    )


def sheet_buckling_load(thickness: float, m: Material) -> float:
    """Fs = Ks t^2 [N]. Eq. (3.39)."""
    return sheet_buckling_coefficient(m) * thickness**2


def euler_buckling_load(diameter: float, thickness: float, length: float, m: Material) -> float:
    """Fe = pi^2 Es I / L^2 with I = pi D^3 t / 8 [N]. Eqs. (3.41)-(3.42)."""
    return np.pi**2 * m.youngs_modulus * (np.pi * diameter**3 * thickness / 8) / length**2


def optimum_strut(compression: float, length: float, m: Material = CARBON_FIBRE) -> TubeSize:
    """Lightest thin-walled tube with Fs = Fe = Fc. Eqs. (3.44)-(3.46).

    Examples
    --------
    >>> s = optimum_strut(3562.0, 0.2278)      # Table 3.3
    >>> round(s.diameter * 1e3, 2), round(s.thickness * 1e3, 2)
    (13.52, 0.14)
    """
    if compression <= 0 or length <= 0:
        raise ValueError('compression and length must be > 0')
    t = np.sqrt(compression / sheet_buckling_coefficient(m))
    D = (8 * compression * length**2 / (np.pi**3 * m.youngs_modulus * t)) ** (1 / 3)
    return TubeSize(float(D), float(t), float(compression))


def optimum_tube_fixed_area(area: float, length: float, m: Material) -> TubeSize:
    """Tube of given cross-section with the largest buckling load (Fs = Fe). Eq. (3.43).

    Examples
    --------
    >>> tube = optimum_tube_fixed_area(0.2 / (2700 * 0.2), 0.2, ALUMINIUM)   # 0.2 kg, 0.2 m
    >>> round(tube.diameter * 1e3, 1), round(tube.thickness * 1e3, 1), round(tube.load / 1e6, 2)
    (35.4, 3.3, 0.99)
    """
    if area <= 0 or length <= 0:
        raise ValueError('area and length must be > 0')
    Ks = sheet_buckling_coefficient(m)
    D = (8 * Ks * area * length**2 / (np.pi**4 * m.youngs_modulus)) ** 0.25
    t = area / (np.pi * D)
    return TubeSize(float(D), float(t), float(sheet_buckling_load(t, m)))


def strut_with_min_wall(
    compression: float, length: float, m: Material = CARBON_FIBRE, min_wall: float = 0.0
) -> TubeSize:
    """The lightest tube for ``compression`` whose wall is at least ``min_wall`` [m]
    (what can be made and handled): :func:`optimum_strut` (Fs = Fe = Fc, eqs. 3.44-3.46)
    where its wall is thick enough, else the ``min_wall`` tube that Euler buckling alone
    sizes (eq. 3.42 at ``Fe = Fc``: ``D = (8 Fc L^2 / (pi^3 Es t))^(1/3)``), which sheet
    buckling (eq. 3.39) then no longer limits.

    Examples
    --------
    >>> tube = strut_with_min_wall(500.0, 0.65, ALUMINIUM, min_wall=1e-3)
    >>> round(tube.thickness * 1e3, 2), round(tube.diameter * 1e3, 1)
    (1.0, 9.2)
    >>> bool(euler_buckling_load(tube.diameter, tube.thickness, 0.65, ALUMINIUM) >= 499.9)
    True
    """
    if min_wall < 0:
        raise ValueError(f'min_wall must be >= 0, got {min_wall}')
    tube = optimum_strut(compression, length, m)
    if tube.thickness >= min_wall:
        return tube
    D = (8 * compression * length**2 / (np.pi**3 * m.youngs_modulus * min_wall)) ** (1 / 3)
    return TubeSize(float(D), float(min_wall), float(compression))


def tube_stiffness_to_mass(load: float, length: float, m: Material = CARBON_FIBRE) -> float:
    """Axial stiffness over mass [N/(m kg)] of the lightest tube carrying ``load`` (3.6.2).

    ``k = E A / L`` and ``mass = rho A L``, so the ratio is ``E / (rho L^2)`` whatever the
    size: 331.8 MN/(m kg) for the 0.5043 m carbon tube (Table 3.4: 331.74).

    Examples
    --------
    >>> round(tube_stiffness_to_mass(9000.0, 0.5043) / 1e6, 1)
    331.8
    """
    tube = optimum_strut(load, length, m)
    stiffness = m.youngs_modulus * tube.area / length
    return float(stiffness / (m.density * tube.area * length))


def cable_diameter(tension: float, m: Material = CARBON_FIBRE) -> float:
    """Dc = sqrt(4 Ft / (pi sigma)) [m]. Eq. (3.47).

    Examples
    --------
    >>> round(cable_diameter(3090.6) * 1e3, 2)   # Table 3.3
    1.81
    """
    if tension <= 0:
        raise ValueError('tension must be > 0')
    return float(np.sqrt(4 * tension / (np.pi * m.strength)))


@dataclass
class ResizeResult:
    """Outcome of :func:`resize_under_load`."""

    strut: TubeSize
    cable_diameter: float
    cable_rest_length: float
    max_compression: float
    max_tension: float
    iterations: int
    history: list[tuple[float, float]] = field(default_factory=list)
    structure: Structure | None = None
    mass: float = 0.0
    axial_stiffness: float = 0.0

    @property
    def stiffness_to_mass(self) -> float:
        """Axial stiffness per unit mass, E A / (rho A) [m^2/s^2]."""
        return self.axial_stiffness / self.mass if self.mass > 0 else float('nan')


def _resized(
    s: Structure, strut: TubeSize, dc: float, cable_rest: float, m: Material
) -> Structure:
    stiff = s.stiffness.copy()
    rest = s.rest_lengths.copy()
    struts = s.compressive
    stiff[struts] = m.youngs_modulus * strut.area / s.rest_lengths[struts]
    cables = ~struts
    rest[cables] = cable_rest
    stiff[cables] = m.youngs_modulus * np.pi * dc**2 / 4 / rest[cables]
    return replace(s, stiffness=stiff, rest_lengths=rest)


#: Load increments of the continuation from the unloaded to the loaded equilibrium.
LOAD_STEPS = 5


def _loaded_equilibrium(s: Structure, forces: np.ndarray, unloaded):
    """Ramp the load in LOAD_STEPS increments, each starting from the last equilibrium."""
    result = unloaded
    for step in range(1, LOAD_STEPS + 1):
        result = form_find(
            replace(s, forces=forces * step / LOAD_STEPS), max_iterations=200, start=result
        )
        if not result.converged:
            break
    return result


def resize_under_load(
    structure: Structure,
    load_nodes: dict[str, np.ndarray],
    stiffness_nodes: list[str],
    direction: np.ndarray,
    material: Material = CARBON_FIBRE,
    tolerance: float = 50.0,
    max_iterations: int = 100,
    cable_step: float = 2e-4,
    min_tension: float = 1.0,
) -> ResizeResult:
    """Resize struts and cables until the largest forces settle (thesis 3.6.1).

    Each iteration form-finds the structure unloaded and under ``load_nodes`` (node ->
    force [N]), takes the largest compression and tension of the two states, sizes every
    strut (:func:`optimum_strut`) and every cable (:func:`cable_diameter`) for them,
    and sets the member stiffnesses from the sizes. While a cable goes slack (below
    ``min_tension``) under the load, the cable rest length is shortened by ``cable_step``
    (more pre-stress). Stops when both largest forces change by less than ``tolerance``.
    """
    s = structure
    cable_rest = float(np.mean(s.rest_lengths[~s.compressive]))
    strut_len = float(np.mean(s.rest_lengths[s.compressive]))
    history: list[tuple[float, float]] = []
    strut, dc = None, None
    loaded = s.with_loads(load_nodes)
    for it in range(1, max_iterations + 1):
        if strut is None:  # not sized yet: the given members, the current cable length
            rest = s.rest_lengths.copy()
            rest[~s.compressive] = cable_rest
            current = replace(s, rest_lengths=rest)
        else:
            current = _resized(s, strut, dc, cable_rest, material)
        r0 = form_find(current)
        if not r0.converged:
            raise RuntimeError(f'form-finding failed in iteration {it}: {r0.message}')
        r1 = _loaded_equilibrium(current, loaded.forces, r0)
        cables = ~s.compressive
        if not r1.converged:
            # No loaded equilibrium (a cable goes slack and the structure folds): more
            # pre-stress first.
            cable_rest -= cable_step
            history.clear()
            continue
        fc = float(max(-r0.forces[s.compressive].min(), -r1.forces[s.compressive].min()))
        ft = float(max(r0.forces[cables].max(), r1.forces[cables].max()))
        strut = optimum_strut(fc, strut_len, material)
        dc = cable_diameter(ft, material)
        if np.min(r1.forces[cables]) < min_tension:
            cable_rest -= cable_step  # a cable went slack under the load: more pre-stress
            history.clear()
            continue
        history.append((fc, ft))
        if (
            len(history) >= 2
            and abs(history[-1][0] - history[-2][0]) < tolerance
            and abs(history[-1][1] - history[-2][1]) < tolerance
        ):
            break
    if len(history) < 2:
        raise RuntimeError(f'resizing did not settle in {max_iterations} iterations')
    final = _resized(s, strut, dc, cable_rest, material)
    r0 = form_find(final)
    mass = float(
        material.density
        * (
            np.sum(strut.area * final.rest_lengths[final.compressive])
            + np.sum(np.pi * dc**2 / 4 * final.rest_lengths[~final.compressive])
        )
    )
    k = equivalent_stiffness(r0, stiffness_nodes, direction)
    return ResizeResult(
        strut, dc, cable_rest, history[-1][0], history[-1][1], it, history, final, mass, k
    )
