# expect: exit=2 line=7 key=reachable.footprint_tolerance
lander:
  position: [0.0, 0.0]
  velocity: [30.0, 0.0, 0.0]
target: [5.0, 5.0]
reachable:
  footprint_tolerance: 0
  candidates: 12
