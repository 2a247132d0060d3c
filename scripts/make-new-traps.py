#!/usr/bin/env python3
"""Writes the trap maps of configs/goal_seeking/new-traps.json (issue 33) as ROS map_server
maps (PGM + YAML, 0.04 m per pixel, origin (0, 0)): rooms with walls of rectangles, none of them
used to tune configs/goal_seeking/geodesic.json. Run from the repository root."""
import os

RES = 0.04
OUT = "configs/goal_seeking/maps"


def write(name, size, rects, about):
    w, h = int(round(size[0] / RES)), int(round(size[1] / RES))
    occ = [[False] * w for _ in range(h)]
    # Outer walls 0.2 m thick, then the rectangles [x0, x1] x [y0, y1] (metres).
    t = 0.2
    rects = rects + [(0, size[0], 0, t), (0, size[0], size[1] - t, size[1]), (0, t, 0, size[1]), (size[0] - t, size[0], 0, size[1])]
    for (x0, x1, y0, y1) in rects:
        for iy in range(max(0, int(y0 / RES)), min(h, int(round(y1 / RES)))):
            for ix in range(max(0, int(x0 / RES)), min(w, int(round(x1 / RES)))):
                occ[iy][ix] = True
    with open(os.path.join(OUT, name + ".pgm"), "wb") as f:
        f.write(b"P5\n# %s\n%d %d\n255\n" % (about.encode(), w, h))
        # Image rows run top-down: row 0 is the largest y.
        for row in reversed(occ):
            f.write(bytes(0 if o else 254 for o in row))
    with open(os.path.join(OUT, name + ".yaml"), "w") as f:
        f.write(f"image: {name}.pgm\nresolution: {RES}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
                "occupied_thresh: 0.65\nfree_thresh: 0.196\n")


T = 0.3  # wall thickness
# A deep cup opening away from the goal (7 m deep), the start inside it.
write("deep_cup", (20, 14), [
    (6, 13.3, 3.7, 3.7 + T), (6, 13.3, 10.0, 10.0 + T), (13.0, 13.0 + T, 3.7, 10.3),
], "deep cup")
# A comb: four walls from the floor, 3 m gaps at the top, start and goal at floor level.
write("comb", (24, 10), [
    (x, x + T, 0, 7) for x in (6, 10, 14, 18)
], "comb of walls")
# Nested cups: an inner cup opening towards the goal inside an outer one opening away from it.
write("nested_cups", (22, 14), [
    # outer: back wall on the goal's side (left), opening right
    (4, 4 + T, 2, 11.3), (4, 16, 2, 2 + T), (4, 16, 11, 11 + T),
    # inner: back wall on the right, opening left (towards the goal, blocked by the outer wall)
    (7, 13, 5, 5 + T), (7, 13, 8, 8 + T), (12.7, 13, 5, 8.3),
], "nested cups")
# A zig-zag (serpentine) of walls alternately from the floor and the ceiling.
write("serpentine", (20, 10), [
    (5, 5 + T, 0, 7), (10, 10 + T, 3, 10), (15, 15 + T, 0, 7),
], "serpentine")

# The paper's V_shape mirrored (x -> 24 - x) and transposed (x <-> y), as HouseExpo plans.
import json
v = json.load(open(os.path.join(OUT, "V_shape.json")))
for name, f in (("V_mirrored", lambda p: [24.0 - p[0], p[1]]), ("V_transposed", lambda p: [p[1], p[0]])):
    verts = [f(p) for p in v["verts"]]
    xs, ys = [p[0] for p in verts], [p[1] for p in verts]
    plan = {"verts": verts, "id": name, "room_category": {}, "room_num": 0,
            "bbox": {"min": [min(xs), min(ys)], "max": [max(xs), max(ys)]}}
    with open(os.path.join(OUT, name + ".json"), "w") as fh:
        json.dump(plan, fh)
        fh.write("\n")
