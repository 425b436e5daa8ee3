# expect: exit=2 line=8 key=obstacles
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable:
  radius: 11.01
  candidates: 120
obstacles: {circle: {center: [0, 0], radius: 1}}
