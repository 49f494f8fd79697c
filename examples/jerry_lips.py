#!/usr/bin/env python3
"""How examples/jerry.landmarks.json was made. `furrow landmarks` places a human reference's
landmarks on Jerry the Ogre well except on its lips (an ogre's mouth is not a human's; the lip
patches fold). This rebuilds the lip points from four that ICP places well (the two corners,
the middle of the upper and of the lower lip) as smooth curves, the inner lip between them:

  furrow landmarks ../../shared/data/jerry/bs_rest.obj -r ../../shared/data/ict-facekit/generic_neutral_mesh.obj \
      --reference-landmarks ../../shared/data/ict-facekit/vertex_indices.json --scale 0.06 -o jerry.icp.json
  python3 jerry_lips.py jerry.icp.json jerry.landmarks.json
"""
import json
import sys


def curve(a, m, b, t):
    """The quadratic through a (t=0), m (t=0.5) and b (t=1)."""
    return [(1 - t) * (1 - 2 * t) * a[k] + 4 * t * (1 - t) * m[k] + t * (2 * t - 1) * b[k] for k in range(3)]


def mix(a, b, s):
    return [(1 - s) * a[k] + s * b[k] for k in range(3)]


def main(src, dst):
    j = json.load(open(src))
    L = j["landmarks"]
    P = lambda n: L["lip_%02d" % n]["point"]
    left, right, top, bottom = P(48), P(54), P(51), P(57)
    upper = {n: curve(left, top, right, t) for n, t in zip(range(48, 55), [i / 6 for i in range(7)])}
    lower = {n: curve(right, bottom, left, t) for n, t in zip(range(54, 61), [i / 6 for i in range(7)])}
    lower[48] = left
    for n in range(49, 54):
        L["lip_%02d" % n] = {"point": upper[n]}
    for n in range(55, 60):
        L["lip_%02d" % n] = {"point": lower[n]}
    centre = [(top[k] + bottom[k]) / 2 for k in range(3)]
    L["lip_60"] = {"point": mix(left, centre, 0.15)}
    L["lip_64"] = {"point": mix(right, centre, 0.15)}
    # Inner lips: 61-63 above 67-65 (iBUG order), between the outer curves.
    for inner, up, low in [(61, 50, 58), (62, 51, 57), (63, 52, 56)]:
        L["lip_%02d" % inner] = {"point": mix(upper[up], lower[low], 0.35)}
    for inner, up, low in [(67, 50, 58), (66, 51, 57), (65, 52, 56)]:
        L["lip_%02d" % inner] = {"point": mix(upper[up], lower[low], 0.65)}
    j["mesh"] = "../../shared/data/jerry/bs_rest.obj"
    open(dst, "w").write(json.dumps(j, indent=1) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
