"""The LDL^T factorisation with one symbolic analysis per mesh (ams.fem.factor): at every
rotor angle it solves the same systems as a direct sparse solve of the assembled matrix."""

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from ams.fem import factor
from ams.fem.geometry import reference_spring
from ams.fem.materials import load_bh_curve
from ams.fem.mesh import MeshSpec, build_mesh, triangles
from ams.fem.solver import prepare


def _assembled(model, k, ke):
    """The global matrix assembled from scratch (COO sum) at rotor step ``k``."""
    d = model.dof[triangles(model.mesh, k)]
    rows, cols = np.repeat(d, 3, axis=1).ravel(), np.tile(d, (1, 3)).ravel()
    keep = (rows >= 0) & (cols >= 0)
    return sp.csc_matrix((ke.ravel()[keep], (rows[keep], cols[keep])),
                         shape=(model.n_dof, model.n_dof))


@pytest.mark.parametrize("n_theta", [72, 75])  # even: two pattern classes; odd: one per k
def test_factorised_solves_match_a_direct_solve_at_every_angle(n_theta):
    model = prepare(build_mesh(reference_spring(iron=load_bh_curve()),
                               MeshSpec(n_theta, 2e-3, 0.5, 3)))
    rng = np.random.default_rng(0)
    cache = factor.new_cache()
    for k in (0, 1, 2, 5, 36, 71, 3):  # revisits a class after others: numerical refactor
        # SPD element matrices that differ from angle to angle (a nonlinear tangent)
        ke = model.kloc * (1.0 + rng.uniform(0.0, 5.0, model.kloc.shape[0]))[:, None, None]
        f = factor.factorise(cache, model.mesh, model.dof, model.n_dof, k, ke)
        b = rng.normal(size=model.n_dof)
        ref = spsolve(_assembled(model, k, ke), b)
        np.testing.assert_allclose(f.solve(b), ref, rtol=1e-8, atol=1e-12 * np.abs(ref).max())
    classes = 2 if n_theta % 2 == 0 else 7
    assert len(cache.patterns) == classes
