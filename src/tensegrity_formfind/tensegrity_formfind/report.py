"""A form-finding result as plain data (for YAML/JSON output and the service)."""

from __future__ import annotations

from tensegrity_formfind.analysis import equilibrium_counts, stiffness_eigenvalues
from tensegrity_formfind.frames import describe_frame
from tensegrity_formfind.solver import FormFindResult

__all__ = ['result_summary']

#: Structures up to this many DOFs get the full eigenvalue list in the summary.
FULL_EIGEN_DOFS = 3000


def result_summary(r: FormFindResult, frame: str | None = None) -> dict:
    """Converged flag, residuals, the frame of the positions (``frame``, default
    :func:`~tensegrity_formfind.frames.describe_frame`), node positions and angles,
    member lengths and forces, stiffness eigenvalues, stability, and mechanism /
    self-stress counts.
    """
    s = r.structure
    st = stiffness_eigenvalues(r, count=None if r.free.sum() <= FULL_EIGEN_DOFS else 12)
    counts = equilibrium_counts(s, r.positions) if s.num_nodes <= 2000 else None
    return {
        'structure': s.name,
        'model': 'finite nodes' if r.finite else 'pin-jointed',
        'converged': r.converged,
        'message': r.message,
        'iterations': r.iterations,
        'residual_force_N': r.residual_force,
        'residual_moment_over_length_N': r.residual_moment,
        'frame': frame or describe_frame(r),
        'stable': st.stable,
        'stability': st.verdict,
        'stiffness_eigenvalues': [float(x) for x in st.eigenvalues],
        'mechanisms': None if counts is None else counts.mechanisms,
        'self_stress_states': None if counts is None else counts.self_stress,
        'nodes': {
            lab: {
                'position_m': [float(x) for x in r.positions[k]],
                'angles_rad': [float(x) for x in r.angles[k]],
            }
            for k, lab in enumerate(s.node_labels)
        },
        'members': {
            lab: {
                'kind': str(s.kinds[i]),
                'length_m': float(r.lengths[i]),
                'force_N': float(r.forces[i]),
                'force_density_N_per_m': float(r.force_densities[i]),
                'slack': bool(r.slack[i]),
                'wrong_sense': bool(r.wrong_sense[i]),
            }
            for i, lab in enumerate(s.member_labels)
        },
    }
