"""Post-processing of a solved field: flux density and stored energy (per metre of length).

``B = curl(A_z e_z) = (dA/dy, -dA/dx)`` is constant on each first-order triangle. The
stored energy is ``W = sum_e area_e w_e`` (J/m) with ``w = |B|^2 / (2 mu0 mu_r)`` in air and
linear iron, ``w = int_0^B H dB`` on the B-H curve, and ``w = |B - Br|^2 / (2 mu0 mu_r)`` in
magnets; with the magnets' remanence held fixed the torque is ``T = -dW/d theta`` (virtual
work), a check on the Arkkio torque.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mesh import ROTOR, triangles
from .solver import Model, Solution


@dataclass(frozen=True)
class ElementField:
    """Per-triangle field: centroids ``x``, ``y`` (m, global frame), ``bx``, ``by`` (T,
    global frame), ``br``, ``bt`` (radial and tangential components, T)."""

    x: np.ndarray
    y: np.ndarray
    bx: np.ndarray
    by: np.ndarray
    br: np.ndarray
    bt: np.ndarray


def grad_a(model: Model, sol: Solution) -> np.ndarray:
    """``grad A_z`` per triangle (T), in each triangle's own frame, shape (n, 2)."""
    tri = triangles(model.mesh, sol.k)
    return np.einsum("eki,ei->ek", model.grad, sol.a[tri])


def element_field(model: Model, sol: Solution) -> ElementField:
    """Flux density per triangle (T) in the global frame, with its polar components."""
    mesh = model.mesh
    g = grad_a(model, sol)
    bx, by = g[:, 1], -g[:, 0]  # own frame
    c = mesh.xy[mesh.tri].mean(axis=1)  # own-frame centroids (band: global)
    th = np.arctan2(c[:, 1], c[:, 0])
    br = bx * np.cos(th) + by * np.sin(th)
    bt = -bx * np.sin(th) + by * np.cos(th)
    rot = mesh.side == ROTOR
    a = sol.k * mesh.cell_angle
    ca, sa = np.cos(a), np.sin(a)
    x, y = c[:, 0].copy(), c[:, 1].copy()
    x[rot], y[rot] = ca * c[rot, 0] - sa * c[rot, 1], sa * c[rot, 0] + ca * c[rot, 1]
    gx, gy = bx.copy(), by.copy()
    gx[rot], gy[rot] = ca * bx[rot] - sa * by[rot], sa * bx[rot] + ca * by[rot]
    return ElementField(x, y, gx, gy, br, bt)


def energy_density(model: Model, sol: Solution) -> np.ndarray:
    """Stored energy density per triangle (J/m^3); see the module docstring."""
    g = grad_a(model, sol)
    b = np.stack([g[:, 1], -g[:, 0]], axis=1)
    d = b - model.br  # br is zero outside magnets
    w = 0.5 * model.nu * np.einsum("ek,ek->e", d, d)
    for i, curve in enumerate(model.curves):
        sel = model.curve_id == i
        w[sel] = curve.energy_density(np.einsum("ek,ek->e", b[sel], b[sel]))
    return w


def stored_energy(model: Model, sol: Solution) -> float:
    """Total stored energy per metre of axial length (J/m)."""
    return float(np.sum(model.area * energy_density(model, sol)))
