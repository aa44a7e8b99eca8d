#!/usr/bin/env python3
"""Writes default.obj: the built-in scene's mesh (a torus around a sphere, on a tilted ring of
colour), smooth enough that Phong's highlight and Gouraud's faceting differ visibly.
Run from this folder: python3 make_default.py"""
import math

verts, faces = [], []

def colour(u, v, base):
    return [max(0.0, min(1.0, base[k] + 0.12 * math.sin(3 * u + k) * math.cos(2 * v))) for k in range(3)]

def torus(R, r, nu, nv, base):
    o = len(verts)
    for i in range(nu):
        u = 2 * math.pi * i / nu
        for j in range(nv):
            v = 2 * math.pi * j / nv
            x = (R + r * math.cos(v)) * math.cos(u)
            y = r * math.sin(v)
            z = (R + r * math.cos(v)) * math.sin(u)
            # tilt 25 degrees about x
            t = math.radians(25)
            y, z = y * math.cos(t) - z * math.sin(t), y * math.sin(t) + z * math.cos(t)
            verts.append(([x, y, z], colour(u, v, base)))
    for i in range(nu):
        for j in range(nv):
            a = o + i * nv + j
            b = o + ((i + 1) % nu) * nv + j
            c = o + ((i + 1) % nu) * nv + (j + 1) % nv
            d = o + i * nv + (j + 1) % nv
            faces.append([a, d, c])
            faces.append([a, c, b])

def sphere(rad, nlat, nlon, base):
    o = len(verts)
    verts.append(([0, rad, 0], base))
    for i in range(1, nlat):
        th = math.pi * i / nlat
        for j in range(nlon):
            ph = 2 * math.pi * j / nlon
            p = [rad * math.sin(th) * math.cos(ph), rad * math.cos(th), rad * math.sin(th) * math.sin(ph)]
            verts.append((p, colour(ph, th, base)))
    verts.append(([0, -rad, 0], base))
    top, bot = o, len(verts) - 1
    ring = lambda i, j: o + 1 + (i - 1) * nlon + (j % nlon)
    for j in range(nlon):
        faces.append([top, ring(1, j + 1), ring(1, j)])
        faces.append([bot, ring(nlat - 1, j), ring(nlat - 1, j + 1)])
    for i in range(1, nlat - 1):
        for j in range(nlon):
            a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j)
            faces.append([a, b, c])
            faces.append([a, c, d])

torus(2.2, 0.55, 64, 20, [0.85, 0.35, 0.25])
sphere(1.2, 18, 32, [0.3, 0.55, 0.9])

with open("default.obj", "w") as f:
    f.write("# fixshade built-in scene: torus around a sphere (made by make_default.py)\n")
    for p, c in verts:
        f.write("v %.6f %.6f %.6f %.4f %.4f %.4f\n" % (*p, *c))
    for a, b, c in faces:
        f.write("f %d %d %d\n" % (a + 1, b + 1, c + 1))
print(len(verts), "vertices", len(faces), "triangles")
