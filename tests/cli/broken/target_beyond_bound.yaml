# expect: exit=2 line=4 key=target[1]
lander:
  position: [0.0, 0.0]
target: [-68.0, -2.0e+9]
reachable:
  radius: 11.01
  candidates: 120
