#!/usr/bin/env python3
"""Random scenes for the accuracy benchmark: boxes, wedges,
spheres, steps, ridges and tilted plates at random poses and heights within the
measurement volume of a 0..40 mm calibration, on the reference plane, lit
area of the thesis head (x -100..100, y -10..140 mm).

    random_scenes.py OUT_DIR N SEED [RIG]

writes OUT_DIR/random_000.yaml ... (scene files including RIG, default
tests/bench/hard_rig.yaml as an absolute path). Deterministic in SEED.
"""
import math
import os
import random
import sys


def obj(r):
    x, y = r.uniform(-70, 70), r.uniform(15, 115)
    yaw = r.uniform(-90, 90)
    kind = r.choice(["box", "wedge", "sphere", "steps", "ridge", "tilted"])
    if kind == "box":
        return "{ type: box, center: [%.1f, %.1f], size: [%.1f, %.1f, %.1f], yaw: %.1f, albedo: %.2f }" % (
            x, y, r.uniform(15, 60), r.uniform(15, 60), r.uniform(3, 60), yaw, r.uniform(0.5, 0.9))
    if kind == "wedge":
        w = r.uniform(20, 60)
        return ("{ type: wedge, center: [%.1f, %.1f], width: %.1f, height: %.1f, length: %.1f, "
                "apex_offset: %.1f, yaw: %.1f, albedo: %.2f }") % (
            x, y, w, r.uniform(5, 45), r.uniform(30, 100), r.uniform(-0.3, 0.3) * w, yaw, r.uniform(0.5, 0.9))
    if kind == "sphere":
        rad = r.uniform(10, 40)
        return "{ type: sphere, center: [%.1f, %.1f, %.1f], radius: %.1f, albedo: %.2f }" % (
            x, y, rad * r.uniform(0.3, 1.0), rad, r.uniform(0.5, 0.9))
    if kind == "steps":
        n = r.randint(1, 3)
        hs = sorted(r.uniform(5, 60) for _ in range(n))
        return ("{ type: steps, origin: [%.1f, %.1f], width: %.1f, run: %.1f, heights: [%s], yaw: %.1f, "
                "albedo: %.2f }") % (x - 30, y, r.uniform(30, 80), r.uniform(15, 35),
                                      ", ".join("%.1f" % h for h in hs), yaw, r.uniform(0.5, 0.9))
    if kind == "ridge":  # a narrow, tall ridge: steep flanks
        return ("{ type: wedge, center: [%.1f, %.1f], width: %.1f, height: %.1f, length: %.1f, "
                "apex_offset: 0, yaw: %.1f, albedo: %.2f }") % (
            x, y, r.uniform(10, 25), r.uniform(10, 30), r.uniform(40, 100), yaw, r.uniform(0.5, 0.9))
    # a plate tilted by 5..25 degrees about a random horizontal axis through a point 10..30 mm up,
    # filling the view (the scene then has no reference plane: heights below 0 are real)
    t = math.radians(r.uniform(5, 25))
    a = math.radians(r.uniform(0, 360))
    return "{ type: plane, point: [0, 66, %.1f], normal: [%.4f, %.4f, %.4f], albedo: %.2f }" % (
        r.uniform(10, 30), math.sin(t) * math.cos(a), math.sin(t) * math.sin(a), math.cos(t), r.uniform(0.6, 0.9))


def main():
    out, n, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    here = os.path.dirname(os.path.abspath(__file__))
    rig = os.path.abspath(sys.argv[4]) if len(sys.argv) > 4 else os.path.join(here, "hard_rig.yaml")
    os.makedirs(out, exist_ok=True)
    r = random.Random(seed)
    for i in range(n):
        objs = [obj(r) for _ in range(r.randint(1, 4))]
        if not any("type: plane" in o for o in objs):
            objs.insert(0, "{ type: plane, name: reference, z: 0, albedo: 0.85 }")
        with open(os.path.join(out, "random_%03d.yaml" % i), "w") as f:
            f.write("%%YAML:1.0\n---\n# random_scenes.py seed %d, scene %d\ninclude: %s\nname: random_%03d\n"
                    "objects:\n" % (seed, i, rig, i))
            for o in objs:
                f.write("  - %s\n" % o)


if __name__ == "__main__":
    main()
