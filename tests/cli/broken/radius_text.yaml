# expect: exit=2 line=6 key=reachable.radius says="must be a number, got 'eleven'"
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable:
  radius: eleven
  candidates: 120
obstacles:
  - circle: {center: [-30.0, 20.0], radius: 8.0}
  - polygon: [[-50, 30], [-45, 28], [-44, 35]]
