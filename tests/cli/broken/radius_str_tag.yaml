# expect: exit=2 line=6 key=reachable.radius
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable:
  radius: !!str 11.01
  candidates: 120
