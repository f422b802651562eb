#!/usr/bin/env python3
"""Writes the sewn garment meshes of the shipped scenes (issue 14), as a garment tool stores
them: one `v` per world point, one `vt` per panel corner, panels counter-clockwise in material
space and facing outwards. Run from this folder: python3 garments.py

skirt.obj: a flared skirt, a cone frustum (axis z) from a waist of radius 0.12 m at z = 0.35 to a
  hem of radius 0.3 m at z = 0, made of two panels, front and back, sewn along both sides. Each
  panel is the exact development of half the frustum (an annular sector in material space, the
  chords scaled so that the polygonal skirt starts at rest), a coarse 4 x 4 grid of quads that
  the remesher refines.
shirt.obj: a sleeveless shirt of a front and a back panel, each a 0.5 x 0.6 m rectangle (10 x 12
  quads), sewn along the sides from the hem up to the armholes (the top 0.2 m of each side stays
  open) and along the shoulders (the top edge outside a 0.2 m neck opening). It starts as a
  pinched tube around the z axis: the panels bulge 0.12 m from the plane y = 0 in the middle and
  meet at the sewn edges, so it starts with some strain near the armholes and the neck.
tube.obj: a tube of radius 0.15 m and height 0.4 m (axis z, bottom at z = 0) of two rectangular
  panels sewn along both sides, 4 x 4 quads each (tests and fuzzing use the same shape).
"""
import math


def panel_faces(v_of, nu, nv, mirrored=False):
    """`f v/vt` lines, two triangles per quad, of both panels' nu x nv grids. v_of(p, i, j) is the
    `v` number of panel p's grid point (i, j); the `vt` are numbered panel by panel, row by row.
    Triangles are counter-clockwise in material space; mirrored: the grid's (i, j) axes are a
    left-handed frame there (the skirt: i turns the sector's angle, j runs outwards)."""
    def t(p, i, j):
        return p * (nu + 1) * (nv + 1) + j * (nu + 1) + i + 1

    lines = []
    for p in range(2):
        for j in range(nv):
            for i in range(nu):
                c = lambda di, dj: "%d/%d" % (v_of(p, i + di, j + dj), t(p, i + di, j + dj))
                if mirrored:
                    lines.append("f %s %s %s" % (c(0, 0), c(0, 1), c(1, 1)))
                    lines.append("f %s %s %s" % (c(0, 0), c(1, 1), c(1, 0)))
                else:
                    lines.append("f %s %s %s" % (c(0, 0), c(1, 0), c(1, 1)))
                    lines.append("f %s %s %s" % (c(0, 0), c(1, 1), c(0, 1)))
    return lines


def tube(radius, height, nu, nv, gap=0.1):
    cols = 2 * nu  # world columns around the tube
    # one panel's width: nu chords of the polygon, so the tube starts exactly at rest
    half = nu * 2 * radius * math.sin(math.pi / cols)
    lines = ["# two panels sewn along both sides into a tube (experiments/scenes/meshes/garments.py)"]
    for j in range(nv + 1):
        for c in range(cols):
            a = 2 * math.pi * c / cols
            lines.append("v %.17g %.17g %.17g" % (radius * math.cos(a), radius * math.sin(a), height * j / nv))
    for p in range(2):
        for j in range(nv + 1):
            for i in range(nu + 1):
                lines.append("vt %.17g %.17g" % (p * (half + gap) + half * i / nu, height * j / nv))

    lines += panel_faces(lambda p, i, j: j * cols + (p * nu + i) % cols + 1, nu, nv)
    return "\n".join(lines) + "\n"


def skirt(r_waist, r_hem, height, nu, nv, gap=0.1):
    cols = 2 * nu
    slant = math.hypot(height, r_hem - r_waist)
    rho_waist = r_waist * slant / (r_hem - r_waist)  # radii of the developed annulus
    # the panel's sector angle, with chords matching the world polygon's on every ring
    step = 4 * math.asin(r_waist / rho_waist * math.sin(math.pi / cols))  # angle per column, both sides
    lines = ["# a flared skirt of two sewn panels (experiments/scenes/meshes/garments.py)"]
    for j in range(nv + 1):  # j = 0 at the waist
        r = r_waist + (r_hem - r_waist) * j / nv
        z = height * (1 - j / nv)
        for c in range(cols):
            a = 2 * math.pi * c / cols
            lines.append("v %.17g %.17g %.17g" % (r * math.cos(a), r * math.sin(a), z))
    for p in range(2):
        for j in range(nv + 1):
            rho = rho_waist + slant * j / nv
            for i in range(nu + 1):
                a = step / 2 * i
                lines.append("vt %.17g %.17g" % (p * (2 * (rho_waist + slant) + gap) + rho * math.cos(a), rho * math.sin(a)))

    lines += panel_faces(lambda p, i, j: j * cols + (p * nu + i) % cols + 1, nu, nv, mirrored=True)
    return "\n".join(lines) + "\n"


def shirt(width=0.5, height=0.6, nu=10, nv=12, neck=0.2, armhole=0.2, depth=0.12, neck_depth=0.04,
          armhole_depth=0.05, gap=0.1):
    def smooth(a):
        a = min(max(a, 0.0), 1.0)
        return a * a * (3 - 2 * a)

    def bulge(x, t):  # distance from the plane y = 0 (both panels, mirrored)
        top = (t - (height - armhole)) / armhole
        s, a = smooth(top), math.sin(math.pi * top) if 0 < top < 1 else 0.0
        n = max(0.0, 1 - (2 * x / neck) ** 2)
        return depth * (1 - (2 * x / width) ** 2) * (1 - s) + armhole_depth * a * (2 * x / width) ** 4 + neck_depth * n * s

    j_arm = round(nv * (height - armhole) / height)
    lines = ["# a sleeveless shirt of two sewn panels (experiments/scenes/meshes/garments.py)"]
    index = {}  # (panel, i, j) -> v number; sewn points share the front panel's
    for p in range(2):
        for j in range(nv + 1):
            for i in range(nu + 1):
                s_coord = width * i / nu
                x = width / 2 - s_coord if p == 0 else s_coord - width / 2  # both panels face outwards
                t = height * j / nv
                on_side = (i == 0 or i == nu) and j <= j_arm
                on_shoulder = j == nv and abs(x) >= neck / 2 - 1e-12
                if p == 1 and (on_side or on_shoulder):
                    index[(p, i, j)] = index[(0, nu - i, j)]
                    continue
                y = bulge(x, t) if p == 0 else -bulge(x, t)
                if on_side or on_shoulder:
                    y = 0.0
                lines.append("v %.17g %.17g %.17g" % (x, y, t))
                index[(p, i, j)] = sum(1 for l in lines if l.startswith("v "))
    for p in range(2):
        for j in range(nv + 1):
            for i in range(nu + 1):
                lines.append("vt %.17g %.17g" % (p * (width + gap) + width * i / nu, height * j / nv))

    lines += panel_faces(lambda p, i, j: index[(p, i, j)], nu, nv)
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    with open("shirt.obj", "w") as f:
        f.write(shirt())
    with open("tube.obj", "w") as f:
        f.write(tube(0.15, 0.4, 4, 4))
    with open("skirt.obj", "w") as f:
        f.write(skirt(0.12, 0.3, 0.35, 4, 4))
