# expect: exit=2 line=7 key=
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable:
  radius: [11.01
  candidates: 120
obstacles:
  - circle: {center: [-30.0, 20.0], radius: 8.0}
  - polygon: [[-50, 30], [-45, 28], [-44, 35]]
