# expect: exit=2 line=4 key=lander.velocity
lander:
  position: [0.0, 0.0]
  velocity: [30.0, 0.0]
target: [5.0, 5.0]
reachable: {candidates: 12}
