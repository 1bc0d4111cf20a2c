"""A prepared configuration for the script tests (scene.positions): some
particles on a square lattice at a given gap above the lower wall, some
touching doublets (bonded at the start), the rest at random, every other
pair at least 0.05 R apart and 0.05 R from the walls."""
import math

import numpy as np


def box_length(n, phi, radius):
    return (n * 4 / 3 * math.pi * radius**3 / phi) ** (1 / 3)


def placement(n, phi, radius, near_wall, wall_gap, seed, doublets=0):
    """(L, [(x, y, z), ...]): near_wall particles at surface gap wall_gap (m)
    from the lower wall, `doublets` touching pairs, the rest at random."""
    L = box_length(n, phi, radius)
    rng = np.random.default_rng(seed)
    side = int(math.ceil(math.sqrt(near_wall))) if near_wall else 1
    pts = [((a + 0.5) * L / side, radius + wall_gap, (b + 0.5) * L / side)
           for a in range(side) for b in range(side)][:near_wall]
    def free(p):
        d = np.array(pts) - np.array(p) if pts else np.zeros((0, 3))
        for c in (0, 2):
            d[:, c] -= L * np.round(d[:, c] / L)
        return not pts or np.min(np.sum(d**2, axis=1)) >= (2.05 * radius) ** 2

    def inside(p):
        return 1.05 * radius <= p[1] <= L - 1.05 * radius

    made = 0
    while made < doublets:
        a = (rng.uniform(0, L), rng.uniform(1.05 * radius, L - 1.05 * radius), rng.uniform(0, L))
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        b = tuple((np.array(a) + (2 * radius - 1e-12) * u) % [L, 2 * L, L])
        if inside(b) and free(a) and free(b):
            pts += [a, b]
            made += 1
    while len(pts) < n:
        p = (rng.uniform(0, L), rng.uniform(1.05 * radius, L - 1.05 * radius), rng.uniform(0, L))
        if free(p):
            pts.append(p)
    return L, pts


def write_positions(path, pts):
    with open(path, "w") as f:
        f.write("x,y,z\n" + "".join(f"{x!r},{y!r},{z!r}\n" for x, y, z in pts))
