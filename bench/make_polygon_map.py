#!/usr/bin/env python3
"""Writes a polygon-only scenario with N disjoint convex polygons of K vertices in general
position (no collinear sides), for the extremitypathfinder comparison."""
import math, random, sys
n, k = int(sys.argv[1]), int(sys.argv[2])
rng = random.Random(1234 + n)
side = 10.0 * math.sqrt(n)
lander, target, R = (0.5 * side, 0.5 * side), (0.03 * side, 0.96 * side), 0.2 * side
centers = []
print(f"# {n} disjoint random convex {k}-gons (synthetic benchmark map)")
print(f"lander:\n  position: [{lander[0]:.6f}, {lander[1]:.6f}]\ntarget: [{target[0]:.6f}, {target[1]:.6f}]")
print(f"reachable:\n  radius: {R:.6f}\n  candidates: 120\nobstacles:")
while len(centers) < n:
    c = (rng.uniform(0, side), rng.uniform(0, side))
    r = rng.uniform(1.0, 3.0)
    if math.dist(c, target) < r + 1 or abs(math.dist(c, lander) - R) < r + 0.5:
        continue
    if any(math.dist(c, d) < r + s + 0.5 for d, s in centers):
        continue
    centers.append((c, r))
    a = sorted(rng.uniform(0, 2 * math.pi) for _ in range(k))
    pts = ", ".join(f"[{c[0] + r * math.cos(t):.9f}, {c[1] + r * math.sin(t):.9f}]" for t in a)
    print(f"  - polygon: [{pts}]")
