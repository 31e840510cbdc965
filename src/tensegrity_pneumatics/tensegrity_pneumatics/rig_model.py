"""The actuated structure at rest, one model for the dynamics and the statics.

:class:`RigModel` holds what :class:`~tensegrity_pneumatics.plant.Plant` (the dynamics) and
:class:`~tensegrity_pneumatics.kinematics.ActuatedStatics` (the statics and kinematics)
share: the structure's neutral equilibrium (pin-jointed node-centre model, thesis 6.5),
its members, the muscles' fittings (Table 5.4), the node masses and gravity, and the
muscle force law with its slopes (the force table, :meth:`ForceTable.force_and_slopes
<tensegrity_pneumatics.force_table.ForceTable.force_and_slopes>`). Building one form-finds
the structure; it does not eigen-analyse it (only the dynamics needs its highest mode).
"""

from __future__ import annotations

import numpy as np

from tensegrity_formfind.assembly import MemberState, tangent_stiffness
from tensegrity_formfind.solver import form_find
from tensegrity_formfind.structure import Structure
from tensegrity_pneumatics.plant_config import PlantConfig

__all__ = ['RigModel', 'mass_matrix']


def mass_matrix(s: Structure, cfg: PlantConfig) -> np.ndarray:
    """Node masses with each member's consistent mass ``m/6 [[2, 1], [1, 2]]`` (n x n, per
    axis) [kg]: struts and cables from their density and section, muscles ``muscle_mass``,
    the nodes' own masses times ``node_mass_scale``.
    """
    if not (np.isfinite(cfg.node_mass_scale) and cfg.node_mass_scale > 0):
        raise ValueError(f'node_mass_scale must be finite and > 0, got {cfg.node_mass_scale!r}')
    M = np.diag(s.masses.astype(float) * cfg.node_mass_scale)
    a, b = s.connectivity.T
    L = np.linalg.norm(s.positions[b] - s.positions[a], axis=1)
    for i in range(s.num_members):
        if s.kinds[i] == 'strut':
            m = cfg.strut_density * np.pi * cfg.strut_diameter**2 / 4 * L[i]
        elif s.kinds[i] == 'cable':
            m = cfg.cable_density * cfg.cable_side**2 * L[i]
        else:
            m = cfg.muscle_mass
        block = m / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
        idx = [a[i], b[i]]
        M[np.ix_(idx, idx)] += block
    return M


class RigModel:
    """The actuated structure: members, neutral shape, fittings, masses, force law.

    Parameters
    ----------
    structure : Structure
        A supported structure with at least one actuated member (a muscle).
    config : PlantConfig, optional
        Masses, gravity, the muscles' zero length and length offsets, the force table.

    Raises
    ------
    ValueError
        An unsupported structure, one without muscles, or no neutral equilibrium.
    """

    def __init__(self, structure: Structure, config: PlantConfig | None = None):
        self.cfg = cfg = config or PlantConfig()
        s = structure
        if not s.has_supports:
            raise ValueError('the plant needs a supported structure (e.g. the rig\'s fixed base)')
        self.structure = s
        self.muscle_members = np.flatnonzero(s.kinds == 'actuated')
        self.num_muscles = self.muscle_members.size
        if self.num_muscles == 0:
            raise ValueError('the structure has no actuated members (muscles)')
        eq = form_find(s, finite=False)
        if not eq.converged:
            raise ValueError(f'no neutral equilibrium: {eq.message}')
        #: The neutral equilibrium (its stiffness matrix gives the dynamics' highest mode).
        self.equilibrium = eq
        self.fixed = s.fixed[:, :3].all(axis=1)
        self.free = np.flatnonzero(~self.fixed)
        self.mass_matrix = mass_matrix(s, cfg)
        self.node_mass = np.diag(self.mass_matrix)
        #: Gravity [m/s^2]: the config's, else the structure's (Structure.gravity_vector).
        self.gravity = np.asarray(
            cfg.gravity if cfg.gravity is not None else s.gravity_vector(), dtype=float
        )
        self.g_force = np.outer(self.node_mass, self.gravity)
        self.conn = s.connectivity.astype(np.int64)
        self.kind = np.where(s.kinds == 'strut', 0, np.where(s.kinds == 'cable', 1, 2)).astype(
            np.int64
        )
        p = s.as_pin_jointed()
        self.rest = p.rest_lengths.astype(float).copy()
        self.stiff = p.stiffness.astype(float).copy()
        self.table = cfg.table
        self.nominal_length = cfg.pneumatics.muscle.nominal_length
        self._neutral = eq.positions.copy()
        self.fitting = self.fittings(eq.positions)
        self._check_fittings()

    def _check_fittings(self) -> None:
        """A muscle member shorter than the muscle itself cannot hold one (ValueError)."""
        short = np.flatnonzero(self.fitting < 0)
        if short.size:
            s, m = self.structure, self.muscle_members[short]
            lengths = self.fitting[short] + self.cfg.muscle_zero_length
            names = ', '.join(
                f'{s.member_labels[i]} ({length * 1e3:.1f} mm)' for i, length in zip(m, lengths)
            )
            raise ValueError(
                f'muscle member(s) {names} between their joints, shorter than the muscle '
                f'at mid-stroke ({self.cfg.muscle_zero_length * 1e3:.2f} mm) without its '
                'fittings: lengthen the member or set muscle_zero_length'
            )

    @property
    def neutral(self) -> np.ndarray:
        """The neutral equilibrium's node positions (n, 3) [m] (a copy)."""
        return self._neutral.copy()

    def fittings(self, positions: np.ndarray) -> np.ndarray:
        """Each muscle's clevises, rod eyes and node halves [m]: its member's length at
        ``positions`` less the muscle's zero length and its length offset (Table 5.4:
        524.8 mm assembly, 253.75 mm muscle).
        """
        c = self.conn[self.muscle_members]
        neutral = np.linalg.norm(positions[c[:, 1]] - positions[c[:, 0]], axis=1)
        offsets = np.zeros(self.num_muscles)
        if self.cfg.muscle_length_offsets:
            offsets[:] = self.cfg.muscle_length_offsets  # (a, ) or a ValueError
        return neutral - self.cfg.muscle_zero_length - offsets

    def muscle_law(self, pressures: np.ndarray, lengths: np.ndarray):
        """Muscle tension [N] and its slopes d/dp [N/Pa], d/dL [N/m] at gauge ``pressures``
        and member ``lengths`` [m]: the force table's law at the muscle's own length (the
        member less its fittings).
        """
        contraction = 1.0 - (lengths - self.fitting) / self.nominal_length
        f, df_dp, df_dc = self.table.force_and_slopes(pressures, contraction)
        return f, df_dp, -df_dc / self.nominal_length

    def members(self, X: np.ndarray, pressures: np.ndarray):
        """Each member's unit vector, length, tension and axial stiffness dT/dL at node
        positions ``X`` and muscle ``pressures``; and the muscles' dT/dp.
        """
        a, b = self.conn.T
        d = X[b] - X[a]
        L = np.linalg.norm(d, axis=1)
        e = d / L[:, None]
        stretch = L - self.rest
        tension = self.stiff * stretch
        axial = self.stiff.copy()
        slack = (self.kind == 1) & (stretch < 0.0)
        tension[slack], axial[slack] = 0.0, 0.0
        m = self.muscle_members
        f, df_dp, df_dL = self.muscle_law(pressures, L[m])
        tension[m], axial[m] = f, df_dL
        return e, L, tension, axial, df_dp

    def tangent_stiffness(self, e, L, tension, axial) -> np.ndarray:
        """Tangent stiffness (material + geometric) on every DOF, dense (3n x 3n): the
        form-finding's own assembly (:func:`tensegrity_formfind.assembly.tangent_stiffness`,
        pin-jointed) with these tensions and axial stiffnesses (the muscles': dF/dL).
        """
        zero = np.zeros_like(e)
        members = MemberState(
            zero, zero, e * L[:, None], L, e, tension, np.zeros(L.size, dtype=bool), axial
        )
        return tangent_stiffness(self.structure, members, finite=False, sparse=False)
