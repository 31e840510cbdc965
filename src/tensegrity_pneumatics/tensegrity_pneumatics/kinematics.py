"""Kinematics of the actuated structure: forward, Jacobian, inverse (thesis 4.5 and 8.2).

The thesis asks for it ("calculating the forward kinematics would be a vital first step
... for actual control, inverse kinematics would be usually required", 8.2); its
controller works in pair-mean differences of muscle displacements (P of eq. 4.16). This
module gives the structure's geometry instead, with the simulated rig's own model
(:class:`~tensegrity_pneumatics.rig_model.RigModel`, the one a
:class:`~tensegrity_pneumatics.plant.Plant` integrates, so that the two cannot differ):
pin-jointed node centres; struts and cables elastic (cables go slack); every muscle pulls
with the force table at its gauge pressure and contraction (thesis 6.3, the plant's law);
gravity on the node masses; the supports fixed.

- **Forward kinematics** (:meth:`ActuatedStatics.forward`): the static equilibrium at
  given muscle pressures, by Newton's method on the tangent stiffness (material plus
  geometric, the stiffness matrix of thesis 3.3 for a pin-jointed assembly), warm-started
  from a previous solution; every node's position, the member forces, each muscle's length
  and displacement, the top plate's pose, and stability (the smallest eigenvalue of the
  tangent stiffness on the free degrees of freedom). A plant whose valves are held comes
  to rest exactly here.
- **Jacobian** (:meth:`ActuatedStatics.jacobian`): of the top plate's pose with respect
  to the pressures, by implicit differentiation of the equilibrium ``R(x, p) = 0``:
  ``dx/dp = K^-1 dR/dp``; and with respect to the muscle lengths along the equilibria,
  ``dpose/dL = dpose/dp (dL/dp)^-1``.
- **Inverse kinematics** (:meth:`ActuatedStatics.inverse`): pressures for a requested
  pose, or some of its coordinates, by bounded least squares
  (:func:`scipy.optimize.least_squares` with that Jacobian), within the muscles' stroke
  and force limit; it says whether the pose is reachable and, if not, gives the nearest
  reachable one.
- **The shape a controller's demands hold** (:meth:`ActuatedStatics.holding`): the
  equilibrium where ``P d`` and ``Q f`` (thesis eqs. 4.16, 4.17) equal a multi-axis
  controller's position and force demands, by the same least squares: what its demands ask
  the structure to become.

The pose of the top plate is six numbers (SI): the displacement of the top nodes'
centroid from the neutral shape [m] and the rotation that best maps the neutral top
nodes onto the present ones (Kabsch, as :meth:`scipy.spatial.transform.Rotation.align_vectors`)
as a rotation vector [rad] -- for small rotations the angles about x, y, z.

Units: SI throughout (Pa gauge, m, N, rad); the CLI shows mm and degrees and says so.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from tensegrity_formfind.structure import Structure
from tensegrity_pneumatics.plant import Plant
from tensegrity_pneumatics.plant_config import PlantConfig
from tensegrity_pneumatics.rig_model import RigModel
from tensegrity_tools.rig.limits import FORCE_LIMIT, MAX_DISPLACEMENT, PRESSURE_LIMIT

__all__ = [
    'POSE_NAMES',
    'ActuatedStatics',
    'StaticEquilibrium',
    'InverseResult',
    'top_plate_pose',
]

#: The pose's coordinates: centroid displacement [m], rotation vector [rad].
POSE_NAMES = ('x', 'y', 'z', 'rx', 'ry', 'rz')
#: Gauge pressures the inverse kinematics searches: below 0.2 bar a muscle hardly pulls
#: (the structure would lose its prestress) [Pa]; and where it starts (about 250 N).
MIN_PRESSURE = 2e4
#: The least muscle force the inverse kinematics allows [N]: a slacker muscle leaves the
#: structure without its prestress (and its stiffness).
MIN_MUSCLE_FORCE = 20.0
OPERATING_PRESSURE = 4e5
#: Least-squares weights of a stroke [1/m] or force limit [1/N] passed: steep, so that
#: the nearest pose stays within the limits; of the mean force's error [m/N] (1 N weighs
#: like 0.01 mm).
STROKE_WEIGHT = 1e3
FORCE_LIMIT_WEIGHT = 1.0
FORCE_ERROR_WEIGHT = 1e-5
#: The mean force counts as met within this [N].
FORCE_TOLERANCE_N = 0.01
#: The demands' residual scales in :meth:`ActuatedStatics.holding`: 1 mm weighs like 1 N.
DEMAND_POSITION_SCALE = 1e-3
DEMAND_FORCE_SCALE = 1.0
#: Newton's stopping test: the out-of-balance force, relative to the largest member force.
FORCE_TOLERANCE = 1e-10
MAX_ITERATIONS = 60
#: Finite-difference step of the pose's derivative with respect to node positions [m]
#: (the pose map is smooth and cheap: central differences, error ~1e-10 relative).
POSE_STEP = 1e-6


def top_plate_pose(positions: ArrayLike, neutral: ArrayLike, top: ArrayLike) -> np.ndarray:
    """Pose of the plate of nodes ``top``: centroid displacement [m], rotation vector [rad].

    Parameters
    ----------
    positions, neutral : array_like, shape (n, 3)
        Node positions now and in the neutral shape [m].
    top : array_like of int
        Indices of the plate's nodes (at least 3, not in a line).

    Returns
    -------
    numpy.ndarray, shape (6,)
        ``[dx, dy, dz, rx, ry, rz]``.
    """
    x = np.asarray(positions, dtype=float)[top]
    x0 = np.asarray(neutral, dtype=float)[top]
    c, c0 = x.mean(axis=0), x0.mean(axis=0)
    return np.concatenate([c - c0, _rotation_vector(_kabsch(x - c, x0 - c0))])


def _kabsch(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The rotation R minimising sum |a_i - R b_i|^2 (Kabsch, by SVD; what
    :meth:`scipy.spatial.transform.Rotation.align_vectors` computes, 4x faster here).
    """
    u, _, vt = np.linalg.svd(a.T @ b)
    d = np.sign(np.linalg.det(u @ vt))
    return (u * [1.0, 1.0, d]) @ vt


def _rotation_vector(R: np.ndarray) -> np.ndarray:
    """Rotation vector of R (angle below pi: a plate's rotations)."""
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    angle = np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))
    return 0.5 * w / np.sinc(angle / np.pi)  # angle / (2 sin angle) w, exact at 0


@dataclass
class StaticEquilibrium:
    """The structure at rest at given muscle pressures (SI)."""

    pressures: np.ndarray  # gauge [Pa], per muscle
    positions: np.ndarray  # (n, 3) node centres [m]
    member_forces: np.ndarray  # tension positive [N], per member
    muscle_forces: np.ndarray  # [N]
    muscle_lengths: np.ndarray  # the muscles themselves (without fittings) [m]
    displacement: np.ndarray  # from mid-stroke, contraction positive [m] (the sensors')
    pose: np.ndarray  # top plate [m, rad] (POSE_NAMES)
    stiffness: np.ndarray  # tangent stiffness on the free DOFs [N/m]
    min_eigenvalue: float  # of ``stiffness`` [N/m]
    iterations: int
    residual: float  # largest out-of-balance force [N]

    @property
    def stable(self) -> bool:
        """Positive definite tangent stiffness: a stable equilibrium (thesis 3.3)."""
        return self.min_eigenvalue > 0.0


@dataclass
class InverseResult:
    """Pressures for a requested pose (or the nearest reachable), and whether it is reached."""

    pressures: np.ndarray  # gauge [Pa]
    equilibrium: StaticEquilibrium  # at those pressures
    requested: np.ndarray  # the requested coordinates (NaN: free)
    error: np.ndarray  # achieved - requested on the requested coordinates (0 elsewhere)
    reachable: bool
    message: str


class ActuatedStatics:
    """Statics of the simulated rig's structure (the plant's model, at rest).

    Parameters
    ----------
    model : RigModel or Plant
        The actuated structure (a plant's own :attr:`~Plant.model`); build one with
        :meth:`from_structure` where no dynamics are needed.
    top : sequence of str or int, optional
        The top plate's nodes (labels or indices); default: the structure file's ``top``,
        else the free nodes farthest against gravity (the rig's A2, B2, C2).
    stroke : float
        Largest muscle displacement either way from mid-stroke [m] (Table 5.4: 36.25 mm).
    force_limit : float
        Largest muscle force [N] (the controller's ``force_limit``, 450 N: a pose that
        needs more is one the controller refuses).
    pressure_limit : float
        Largest gauge pressure [Pa] (the controller's ``pressure_limit``, 6 bar).
    loads : mapping of str to (3,) array_like, optional
        External forces [N] on nodes (by label), besides gravity: a payload on the plate,
        a wind load. Every solution (forward, inverse, workspace) carries them.

    Examples
    --------
    >>> from tensegrity_formfind.structure import Structure
    >>> from tensegrity_formfind.structure_library import resolve_structure
    >>> statics = ActuatedStatics.from_structure(Structure.load(resolve_structure('rig.yaml')))
    >>> eq = statics.forward([2e5, 2e5, 2e5, 2e5])
    >>> bool(eq.stable), eq.pose.shape
    (True, (6,))
    """

    def __init__(
        self,
        model: RigModel | Plant,
        top=None,
        stroke: float = MAX_DISPLACEMENT,
        force_limit: float = FORCE_LIMIT,
        pressure_limit: float = PRESSURE_LIMIT,
        loads=None,
    ):
        self.model = model = model.model if isinstance(model, Plant) else model
        s = self.structure = model.structure
        self.external = model.g_force.copy()  # gravity on the node masses, plus the loads
        for label, force in (loads or {}).items():
            f = np.asarray(force, dtype=float)
            if f.shape != (3,) or not np.all(np.isfinite(f)):
                raise ValueError(f'load on {label}: expected 3 finite numbers [N], got {force}')
            self.external[s.node_index(label)] += f
        self.muscle_members = model.muscle_members
        self.free = model.free
        self.neutral = model.neutral
        self.stroke, self.force_limit, self.pressure_limit = stroke, force_limit, pressure_limit
        self.top = self._top_nodes(top)
        self.labels = [s.node_labels[i] for i in self.top] if s.node_labels else []
        n = s.num_nodes
        #: The free nodes' coordinates in the stacked (3n) vector, in order.
        self.free_dofs = (3 * self.free[:, None] + np.arange(3)).ravel()
        self._ndof = 3 * n

    @classmethod
    def from_structure(
        cls, structure: Structure, config: PlantConfig | None = None, **kwargs
    ) -> 'ActuatedStatics':
        """The statics of ``structure`` (its :class:`RigModel` with ``config``), without
        the dynamics' mass and eigen-analysis; ``kwargs`` as for the constructor.
        """
        return cls(RigModel(structure, config), **kwargs)

    @classmethod
    def from_files(
        cls, structure_file: str, plant_file: str = '', table_file: str = '', **kwargs
    ) -> 'ActuatedStatics':
        """The statics of a node's ``structure_file`` (a path or a packaged structure),
        ``plant_file`` ('' = Tables 6.2, 6.3) and ``table_file`` ('' = the packaged force
        table): the parameters of the plant, shape and view nodes.

        Raises
        ------
        ValueError, OSError
            A file that is missing or not valid (the message says which).
        """
        from tensegrity_formfind.structure_library import resolve_structure
        from tensegrity_pneumatics.force_table import DEFAULT_TABLE_FILE, ForceTable
        from tensegrity_pneumatics.plant_config import plant_config_from_file

        structure = Structure.load(resolve_structure(structure_file))
        table = ForceTable.from_csv(table_file or DEFAULT_TABLE_FILE)
        if plant_file:
            config = plant_config_from_file(plant_file, table=table)
        else:
            config = PlantConfig(table=table)
        return cls.from_structure(structure, config, **kwargs)

    # --- set-up ---------------------------------------------------------------------------
    def _top_nodes(self, top) -> np.ndarray:
        s = self.structure
        top = top if top is not None else (s.actuation.top or None)  # the file's ``top``
        if top is not None:
            idx = np.array([s.node_index(t) if isinstance(t, str) else int(t) for t in top])
        else:
            up = -self.model.gravity
            up /= np.linalg.norm(up)
            height = self.neutral @ up
            span = height.max() - height.min()
            free_height = height[self.free]
            idx = self.free[free_height > free_height.max() - 0.01 * span]  # the top layer
        if idx.size < 3:
            raise ValueError(f'the top plate needs at least 3 nodes, got {idx.size}')
        return idx

    # --- the model ------------------------------------------------------------------------
    def _balance(self, e, tension) -> np.ndarray:
        """Out-of-balance force on every node [N]: gravity, the loads, the members' pulls."""
        a, b = self.model.conn.T
        R = self.external.copy()
        pull = tension[:, None] * e
        np.add.at(R, a, pull)
        np.add.at(R, b, -pull)
        return R

    # --- forward --------------------------------------------------------------------------
    def forward(
        self, pressures: ArrayLike, start: StaticEquilibrium | np.ndarray | None = None
    ) -> StaticEquilibrium:
        """The equilibrium at muscle gauge ``pressures`` [Pa] (Newton, from ``start``).

        Raises
        ------
        ValueError
            Pressures of the wrong size, non-finite or negative; no convergence (a
            structure that collapses: a muscle slack or beyond the table).
        """
        p = self._check_pressures(pressures)
        X = self._start(start)
        dofs = self.free_dofs
        for iteration in range(1, MAX_ITERATIONS + 1):
            e, L, tension, axial, _ = self.model.members(X, p)
            R = self._balance(e, tension).ravel()[dofs]
            scale = max(np.abs(tension).max(), 1.0)
            if np.abs(R).max() <= FORCE_TOLERANCE * scale and iteration > 1:
                break
            K = self.model.tangent_stiffness(e, L, tension, axial)[np.ix_(dofs, dofs)]
            step = np.linalg.solve(K, R)
            X.reshape(-1)[dofs] += self._damped(step)
        else:
            raise ValueError(
                f'no equilibrium at pressures {p.tolist()} Pa after {MAX_ITERATIONS} '
                f'iterations (out of balance {np.abs(R).max():.3g} N)'
            )
        return self._equilibrium(X, p, iteration, (e, L, tension, axial), R)

    @staticmethod
    def _damped(step: np.ndarray, largest: float = 0.01) -> np.ndarray:
        """A Newton step of at most ``largest`` [m] at any node (far from the solution)."""
        big = np.abs(step).max()
        return step if big <= largest else step * (largest / big)

    def _check_pressures(self, pressures: ArrayLike) -> np.ndarray:
        p = np.asarray(pressures, dtype=float)
        a = self.muscle_members.size
        if p.shape != (a,):
            raise ValueError(f'expected {a} pressures, got shape {p.shape}')
        if not np.all(np.isfinite(p)) or np.any(p < 0):
            raise ValueError(f'pressures must be finite and >= 0 Pa (gauge), got {p.tolist()}')
        return p

    def _start(self, start) -> np.ndarray:
        if start is None:
            return self.neutral.copy()
        X = start.positions if isinstance(start, StaticEquilibrium) else start
        return np.array(X, dtype=float)

    def _equilibrium(self, X, p, iteration, members, R) -> StaticEquilibrium:
        """The result at Newton's last state (``members``: unit vectors, lengths,
        tensions, axial stiffnesses at X; ``R`` its out-of-balance forces).
        """
        e, L, tension, axial = members
        dofs = self.free_dofs
        K = self.model.tangent_stiffness(e, L, tension, axial)[np.ix_(dofs, dofs)]
        m = self.muscle_members
        lengths = L[m] - self.model.fitting
        return StaticEquilibrium(
            pressures=p.copy(),
            positions=X.copy(),
            member_forces=tension,
            muscle_forces=tension[m].copy(),
            muscle_lengths=lengths,
            displacement=self.model.cfg.muscle_zero_length - lengths,
            pose=self.pose(X),
            stiffness=K,
            min_eigenvalue=float(np.linalg.eigvalsh(K)[0]),
            iterations=iteration,
            residual=float(np.abs(R).max()),
        )

    def plate_radius(self) -> float:
        """Mean distance of the top nodes from their centroid, neutral shape [m]."""
        x0 = self.neutral[self.top]
        return float(np.linalg.norm(x0 - x0.mean(axis=0), axis=1).mean())

    def pose(self, positions: ArrayLike) -> np.ndarray:
        """The top plate's pose at node ``positions`` (see :func:`top_plate_pose`)."""
        return top_plate_pose(positions, self.neutral, self.top)

    # --- Jacobian -------------------------------------------------------------------------
    def pose_derivative(self, positions: np.ndarray) -> np.ndarray:
        """D pose / d x on the free DOFs (6 x f), by central differences of the pose."""
        X = np.array(positions, dtype=float)
        dofs = self.free_dofs
        J = np.zeros((6, dofs.size))
        flat = X.reshape(-1)
        for col, dof in enumerate(dofs):
            if dof // 3 not in self.top:
                continue  # the pose depends on the top nodes only
            keep = flat[dof]
            flat[dof] = keep + POSE_STEP
            plus = self.pose(X)
            flat[dof] = keep - POSE_STEP
            minus = self.pose(X)
            flat[dof] = keep
            J[:, col] = (plus - minus) / (2 * POSE_STEP)
        return J

    def jacobian(self, eq: StaticEquilibrium) -> tuple[np.ndarray, np.ndarray]:
        """D pose / d pressures (6 x a) [m/Pa, rad/Pa] and d pose / d muscle lengths (6 x a)
        [m/m, rad/m] at ``eq``, by implicit differentiation of the equilibrium.

        ``R(x, p) = 0`` gives ``K dx = (dR/dp) dp`` with ``dR/dp`` the unit pulls of each
        muscle scaled by its force's pressure slope; the lengths follow as ``dL = E dx``
        (E: the muscles' rows of the compatibility matrix), so ``dpose/dL = dpose/dp
        (dL/dp)^-1`` along the equilibria.
        """
        dx_dp, dL_dp = self._sensitivities(eq)
        J_p = self.pose_derivative(eq.positions) @ dx_dp
        return J_p, J_p @ np.linalg.inv(dL_dp)

    def _sensitivities(self, eq: StaticEquilibrium) -> tuple[np.ndarray, np.ndarray]:
        """dx/dp on the free DOFs (f x a) and the muscle lengths' dL/dp (a x a)."""
        e, _, _, _, df_dp = self.model.members(eq.positions, eq.pressures)
        m = self.muscle_members
        dR_dp = np.zeros((self._ndof, m.size))
        E = np.zeros((m.size, self._ndof))
        for j, member in enumerate(m):
            a, b = self.model.conn[member]
            dR_dp[3 * a : 3 * a + 3, j] = df_dp[j] * e[member]
            dR_dp[3 * b : 3 * b + 3, j] = -df_dp[j] * e[member]
            E[j, 3 * a : 3 * a + 3] = -e[member]
            E[j, 3 * b : 3 * b + 3] = e[member]
        dx_dp = np.linalg.solve(eq.stiffness, dR_dp[self.free_dofs])
        return dx_dp, E[:, self.free_dofs] @ dx_dp

    # --- inverse --------------------------------------------------------------------------
    def inverse(
        self,
        requested: ArrayLike,
        mean_force: float | None = None,
        start: StaticEquilibrium | None = None,
        weights: ArrayLike = (1.0, 1.0, 1.0, 0.1, 0.1, 0.1),
        position_tolerance: float = 1e-5,
        angle_tolerance: float = 1e-4,
    ) -> InverseResult:
        """Pressures that give the top plate the ``requested`` pose (NaN: a free coordinate).

        Parameters
        ----------
        requested : array_like, shape (6,)
            ``[x, y, z, rx, ry, rz]`` [m, rad] (see :data:`POSE_NAMES`); NaN leaves a
            coordinate free.
        mean_force : float, optional
            The muscles' mean force [N] as well (the controller's force demand, ``Q f`` of
            thesis eq. 4.17): with 4 muscles, three coordinates and the mean force make a
            square problem.
        start : StaticEquilibrium, optional
            Where to start (e.g. the previous solution of a path); default: every muscle
            at :data:`OPERATING_PRESSURE`.
        weights : array_like, shape (6,)
            Of each coordinate's error in the least squares, per metre and per radian (the
            defaults weigh 1 mm like 0.01 rad = 0.57 degrees).
        position_tolerance, angle_tolerance : float
            Reached: every requested coordinate within these [m], [rad].

        Returns
        -------
        InverseResult
            Reachable: the request met within the tolerances, every muscle within its
            stroke and force limit, and the equilibrium stable. Otherwise the nearest pose
            within the limits (in the weighted norm) and ``reachable`` False.

        Notes
        -----
        Bounded least squares (:func:`scipy.optimize.least_squares`, 'trf') on the gauge
        pressures in [:data:`MIN_PRESSURE`, ``pressure_limit``] with the implicit
        Jacobian; the stroke and force limits enter as steep penalties that vanish inside
        them.
        """
        want = np.asarray(requested, dtype=float)
        if want.shape != (6,):
            raise ValueError(f'a pose has 6 coordinates {POSE_NAMES}, got shape {want.shape}')
        mask = ~np.isnan(want)
        if not mask.any() and mean_force is None:
            raise ValueError('request at least one pose coordinate (or a mean force)')
        if not np.all(np.isfinite(want[mask])):
            raise ValueError(f'requested pose coordinates must be finite, got {want.tolist()}')
        if mean_force is not None and not 0 < mean_force <= self.force_limit:
            raise ValueError(f'mean_force must be in (0, {self.force_limit:g}] N')
        a = self.muscle_members.size
        w = np.asarray(weights, dtype=float)[mask]

        def residual(eq):
            parts = [w * (eq.pose[mask] - want[mask])]
            if mean_force is not None:
                parts.append([FORCE_ERROR_WEIGHT * (eq.muscle_forces.mean() - mean_force)])
            parts.append(self._violations(eq))
            return np.concatenate(parts)

        def jac(eq):
            dx_dp, dL_dp = self._sensitivities(eq)  # one solve with K for all the rows
            J_p = self.pose_derivative(eq.positions) @ dx_dp
            df_dp = self._force_slopes(eq, dL_dp)
            rows = [w[:, None] * J_p[mask]]
            if mean_force is not None:
                rows.append(FORCE_ERROR_WEIGHT * df_dp.mean(axis=0)[None, :])
            rows.append(self._violation_slopes(eq, df_dp, dL_dp))
            return np.vstack(rows)

        size = mask.sum() + (mean_force is not None) + 3 * a
        eq = self._fit_pressures(residual, jac, size, start)
        return self._verdict(eq, want, mask, mean_force, position_tolerance, angle_tolerance)

    def _fit_pressures(self, residual, jacobian, size: int, start) -> StaticEquilibrium:
        """The equilibrium at the gauge pressures in [:data:`MIN_PRESSURE`,
        ``pressure_limit``] that minimise ``residual(eq)`` (``size`` entries; its
        Jacobian ``jacobian(eq)`` with respect to the pressures): bounded least squares
        (:func:`scipy.optimize.least_squares`, 'trf'), each forward solve warm-started from
        the last, from ``start`` (default: every muscle at :data:`OPERATING_PRESSURE`).
        Where a step finds no equilibrium (a muscle slack) the residual is large.
        """
        from scipy.optimize import least_squares  # here: 0.35 s of import the plant node skips

        a = self.muscle_members.size
        state = {'eq': start or self.forward(np.full(a, OPERATING_PRESSURE))}

        def solve(p):
            if not np.array_equal(p, state['eq'].pressures):
                state['eq'] = self.forward(p, start=state['eq'])
            return state['eq']

        def residual_at(p):
            try:
                eq = solve(p)
            except ValueError:  # no equilibrium there (a muscle slack): a step too far
                return np.full(size, 1e3)
            return residual(eq)

        lower, upper = np.full(a, MIN_PRESSURE), np.full(a, self.pressure_limit)
        p0 = np.clip(state['eq'].pressures, lower + 1.0, upper - 1.0)
        fit = least_squares(
            residual_at,
            p0,
            jac=lambda p: jacobian(solve(p)),
            bounds=(lower, upper),
            x_scale=np.full(a, 1e5),
            xtol=1e-12,
            ftol=1e-12,
            gtol=1e-12,
        )
        return solve(fit.x)

    def _verdict(self, eq, want, mask, mean_force, position_tolerance, angle_tolerance):
        error = np.where(mask, eq.pose - np.where(mask, want, 0.0), 0.0)
        tol = np.array([position_tolerance] * 3 + [angle_tolerance] * 3)
        within = bool(np.all(np.abs(error) <= tol))
        if mean_force is not None:
            within = within and abs(eq.muscle_forces.mean() - mean_force) <= FORCE_TOLERANCE_N
        inside = self.within_limits(eq)
        if within and inside and eq.stable:
            message = 'reachable'
        else:
            message = 'unreachable: the nearest pose within the limits is returned' + (
                '' if inside else ' (a muscle still past its stroke or force limit)'
            )
            if within and inside:
                message = 'unreachable: the pose is an unstable equilibrium'
        within = within and eq.stable
        return InverseResult(eq.pressures.copy(), eq, want, error, within and inside, message)

    # --- the shape a controller's demands hold ---------------------------------------------
    def holding(
        self,
        P: ArrayLike,
        Q: ArrayLike,
        position: ArrayLike,
        force: ArrayLike,
        start: StaticEquilibrium | None = None,
        position_tolerance: float = 1e-6,
        force_tolerance: float = FORCE_TOLERANCE_N,
    ) -> InverseResult:
        """The equilibrium a controller holding its demands brings the structure to.

        A multi-axis controller (thesis Fig. 4.18) holds ``P d = position`` (eq. 4.16: the
        workspace displacements of the muscle displacements ``d``) and ``Q f = force``
        (eq. 4.17: the virtual forces of the muscle forces ``f``): with d position rows and
        a - d force rows, a conditions on the a pressures. This is the shape its demands
        ask for (the view's ghost), before any dead band.

        Parameters
        ----------
        P, Q : array_like, shapes (d, a), (a - d, a)
            The controller's transforms.
        position : array_like, shape (d,)
            The workspace position demand [m].
        force : array_like, shape (a - d,)
            The virtual force demand [N].
        start : StaticEquilibrium, optional
            Where to start (the last demand's shape); default: every muscle at
            :data:`OPERATING_PRESSURE`.
        position_tolerance, force_tolerance : float
            Reached: every demand met within these [m], [N].

        Returns
        -------
        InverseResult
            ``requested`` and ``error`` hold the position demands then the force demands;
            reachable as for :meth:`inverse` (met, within the limits, stable), otherwise
            the nearest equilibrium within the limits.

        Raises
        ------
        ValueError
            Transforms for another number of muscles, demands of the wrong size or not
            finite.
        """
        a = self.muscle_members.size
        P, Q, want = self._demand_problem(P, Q, position, force)
        d = P.shape[0]
        scale = np.r_[np.full(d, DEMAND_POSITION_SCALE), np.full(a - d, DEMAND_FORCE_SCALE)]

        def achieved(eq):
            return np.r_[P @ eq.displacement, Q @ eq.muscle_forces]

        def residual(eq):
            return np.r_[(achieved(eq) - want) / scale, self._violations(eq)]

        def jac(eq):
            _, dL_dp = self._sensitivities(eq)
            df_dp = self._force_slopes(eq, dL_dp)
            rows = np.vstack([-P @ dL_dp, Q @ df_dp])  # displacement = zero length - L
            return np.vstack([rows / scale[:, None], self._violation_slopes(eq, df_dp, dL_dp)])

        eq = self._fit_pressures(residual, jac, a + 3 * a, start)
        error = achieved(eq) - want
        tol = np.r_[np.full(d, position_tolerance), np.full(a - d, force_tolerance)]
        met, inside = bool(np.all(np.abs(error) <= tol)), self.within_limits(eq)
        reachable = met and inside and eq.stable
        if reachable:
            message = 'reachable'
        elif met and inside:
            message = 'unreachable: the demands hold an unstable equilibrium'
        else:
            message = 'unreachable: the nearest equilibrium within the limits is returned'
        return InverseResult(eq.pressures.copy(), eq, want, error, reachable, message)

    def _demand_problem(self, P, Q, position, force):
        """The transforms and the stacked demands, checked (see :meth:`holding`)."""
        a = self.muscle_members.size
        P, Q = np.atleast_2d(np.asarray(P, float)), np.atleast_2d(np.asarray(Q, float))
        if P.shape[1] != a or Q.shape != (a - P.shape[0], a):
            raise ValueError(
                f'transforms P {P.shape}, Q {Q.shape} do not fit {a} muscles '
                f'(need (d, {a}) and ({a} - d, {a}))'
            )
        want = np.r_[np.ravel(np.asarray(position, float)), np.ravel(np.asarray(force, float))]
        if want.size != a:
            raise ValueError(
                f'{P.shape[0]} position and {a - P.shape[0]} force demands expected, '
                f'got {np.size(position)} and {np.size(force)}'
            )
        if not np.all(np.isfinite(want)) or not np.all(np.isfinite(np.r_[P.ravel(), Q.ravel()])):
            raise ValueError(f'demands and transforms must be finite, got demands {want.tolist()}')
        return P, Q, want

    def within_limits(self, eq: StaticEquilibrium, margin: float = 1e-6) -> bool:
        """Whether no limit is exceeded (:meth:`limits_exceeded` is empty)."""
        return not self.limits_exceeded(eq, margin)

    def limits_exceeded(self, eq: StaticEquilibrium, margin: float = 1e-6) -> list[str]:
        """What in ``eq`` passes a limit, one line per muscle and limit (empty: none).

        The limits: each muscle's gauge pressure at most ``pressure_limit`` (to 1 Pa),
        within its stroke (+ ``margin`` [m]) and pulling between :data:`MIN_MUSCLE_FORCE`
        and ``force_limit`` (to 1e-3 N). A pressure beyond the force table's last row
        is said so too: the model's force there is the table's edge, not a measurement.
        """
        out = []
        top = float(self.model.table.pressures[-1])
        for i, (p, d, f) in enumerate(zip(eq.pressures, eq.displacement, eq.muscle_forces)):
            if p > self.pressure_limit + 1.0:
                beyond = f' (beyond the force table, {top:.4g} Pa)' if p > top else ''
                out.append(
                    f'muscle {i}: pressure {p:.4g} Pa above the limit '
                    f'{self.pressure_limit:.4g} Pa{beyond}'
                )
            if abs(d) > self.stroke + margin:
                out.append(f'muscle {i}: displacement {d:.4g} m beyond the stroke {self.stroke} m')
            if f > self.force_limit + 1e-3:
                out.append(f'muscle {i}: force {f:.4g} N above the limit {self.force_limit:g} N')
            if f < MIN_MUSCLE_FORCE - 1e-3:
                out.append(f'muscle {i}: force {f:.4g} N below {MIN_MUSCLE_FORCE:g} N')
        return out

    def length_slopes(self, eq: StaticEquilibrium) -> np.ndarray:
        """d(muscle lengths)/d(pressures) along the equilibria (a x a) [m/Pa]; the
        displacements' (contraction positive) are its negative.
        """
        return self._sensitivities(eq)[1]

    def force_slopes(self, eq: StaticEquilibrium) -> np.ndarray:
        """d(muscle forces)/d(pressures) along the equilibria (a x a) [N/Pa]."""
        return self._force_slopes(eq, self._sensitivities(eq)[1])

    def _force_slopes(self, eq: StaticEquilibrium, dL_dp: np.ndarray) -> np.ndarray:
        _, _, _, axial, df_dp = self.model.members(eq.positions, eq.pressures)
        # The force law at the member's length: dF = dF/dp dp + dF/dL dL.
        return np.diag(df_dp) + axial[self.muscle_members][:, None] * dL_dp

    def _violations(self, eq: StaticEquilibrium) -> np.ndarray:
        over = np.maximum(np.abs(eq.displacement) - self.stroke, 0.0)
        too_much = np.maximum(eq.muscle_forces - self.force_limit, 0.0)
        too_little = np.maximum(MIN_MUSCLE_FORCE - eq.muscle_forces, 0.0)
        return np.concatenate(
            [STROKE_WEIGHT * over, FORCE_LIMIT_WEIGHT * too_much, FORCE_LIMIT_WEIGHT * too_little]
        )

    def _violation_slopes(self, eq, df_dp: np.ndarray, dL_dp: np.ndarray) -> np.ndarray:
        """d(violations)/dp where a limit is passed (zero inside)."""
        over = (np.abs(eq.displacement) > self.stroke)[:, None]
        # displacement = zero length - L, so d|displacement| = -sign dL
        stroke = np.where(over, -np.sign(eq.displacement)[:, None] * dL_dp, 0.0)
        too_much = (eq.muscle_forces > self.force_limit)[:, None]
        too_little = (eq.muscle_forces < MIN_MUSCLE_FORCE)[:, None]
        return np.vstack(
            [
                STROKE_WEIGHT * stroke,
                FORCE_LIMIT_WEIGHT * np.where(too_much, df_dp, 0.0),
                FORCE_LIMIT_WEIGHT * np.where(too_little, -df_dp, 0.0),
            ]
        )
