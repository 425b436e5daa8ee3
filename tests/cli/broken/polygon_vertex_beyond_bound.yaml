# expect: exit=2 line=9 key=obstacles[0].polygon[1][0]
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable:
  radius: 11.01
  candidates: 120
obstacles:
  - polygon: [[-50, 30], [-4.5e+12, 28], [-44, 35]]
