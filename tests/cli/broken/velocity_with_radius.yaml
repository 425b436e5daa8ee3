# expect: exit=2 line=7 key=reachable.radius
lander:
  position: [0.0, 0.0]
  velocity: [30.0, 0.0, 0.0]
target: [5.0, 5.0]
reachable:
  radius: 11.0
  candidates: 12
