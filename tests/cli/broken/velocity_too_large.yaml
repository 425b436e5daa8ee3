# expect: exit=2 line=4 key=lander.velocity[0]
lander:
  position: [0.0, 0.0]
  velocity: [2.0e4, 0.0, 0.0]
target: [5.0, 5.0]
reachable: {candidates: 12}
