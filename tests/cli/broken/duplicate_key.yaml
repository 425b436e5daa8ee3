# expect: exit=2 line=7 key=reachable.radius
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable:
  radius: 11.01
  radius: 5.0
  candidates: 120
