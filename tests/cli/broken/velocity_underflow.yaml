# expect: exit=2 line=4 key=lander.velocity[1] says="within a double's range"
lander:
  position: [0.0, 0.0]
  velocity: [0.0, 1.0e-400, 0.0]
target: [-68.0, 50.0]
reachable:
  candidates: 120
obstacles:
  - circle: {center: [-30.0, 20.0], radius: 8.0}
