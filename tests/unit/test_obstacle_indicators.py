"""The two obstacle indicator columns against an analytic cylinder clearance (NumPy)."""

import numpy as np

import fsapio


def analytic_clearance_and_normal(p, cylinder):
    """Signed clearance to a vertical cylinder on the ground, and the outward normal,
    for points outside it (written from geometry, not from parry)."""
    cx, cy, r, h = cylinder
    radial = np.array([p[0] - cx, p[1] - cy, 0.0])
    rho = np.linalg.norm(radial)
    beyond_side = max(rho - r, 0.0)
    above = max(p[2] - h, 0.0)
    below = max(-p[2], 0.0)
    vertical = above if above > 0 else -below
    distance = np.hypot(beyond_side, vertical)
    normal = radial / rho * beyond_side + np.array([0.0, 0.0, vertical])
    return distance, normal / distance


def reference_obstacle_columns(positions, cylinders, R=300.0, tau=2.0, k_r=15.0, d0=200.0):
    energy = np.zeros(len(positions))
    force = np.zeros(len(positions))
    for i, p in enumerate(positions):
        total = np.zeros(3)
        for c in cylinders:
            d, n = analytic_clearance_and_normal(p, c)
            floored = max(d, 0.1)
            if d <= R:
                energy[i] += max(0.0, 1 / floored - 1 / R) ** tau
            if d < d0:
                total += k_r * (1 / floored - 1 / d0) / floored**2 * n
        force[i] = np.linalg.norm(total)
    return energy, force


def test_obstacle_columns_match_the_analytic_reference():
    rng = np.random.default_rng(5)
    cylinders = [(0.0, 0.0, 30.0, 100.0), (250.0, 40.0, 15.0, 60.0), (-150.0, 200.0, 40.0, 150.0)]
    positions = []
    while len(positions) < 150:
        p = rng.uniform([-400, -300, -20], [500, 500, 220])
        inside = any(
            np.hypot(p[0] - c[0], p[1] - c[1]) <= c[2] and 0 <= p[2] <= c[3] for c in cylinders
        )
        if not inside and min(analytic_clearance_and_normal(p, c)[0] for c in cylinders) > 1.0:
            positions.append(p)
    positions = np.array(positions)
    ind = fsapio.indicators(
        positions, np.zeros_like(positions), obstacles=[fsapio.Cylinder(*c) for c in cylinders]
    )
    assert ind.names == fsapio.INDICATOR_NAMES + fsapio.OBSTACLE_INDICATOR_NAMES
    assert ind.matrix().shape == (150, 10)
    energy, force = reference_obstacle_columns(positions, cylinders)
    np.testing.assert_allclose(ind.obstacle_potential_energy, energy, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(ind.obstacle_repulsive_force, force, rtol=1e-7, atol=1e-12)
    assert np.count_nonzero(force) > 20  # the sample does probe the repulsion range


def test_without_obstacles_there_are_eight_columns():
    ind = fsapio.indicators(np.array([[0.0, 0, 0], [10, 0, 0], [0, 10, 0]]), np.zeros((3, 3)))
    assert ind.names == fsapio.INDICATOR_NAMES and ind.matrix().shape == (3, 8)
