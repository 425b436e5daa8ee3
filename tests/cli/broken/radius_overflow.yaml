# expect: exit=2 line=6 key=reachable.radius says="must be a number within a double's range (magnitude 2.2e-308 to 1.8e308, or 0), got '1e400'"
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable:
  radius: 1e400
  candidates: 120
obstacles:
  - circle: {center: [-30.0, 20.0], radius: 8.0}
