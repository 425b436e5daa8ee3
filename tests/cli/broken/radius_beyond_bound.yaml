# expect: exit=2 line=6 key=reachable.radius
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable:
  radius: 1.0e+300
  candidates: 120
