# expect: exit=2 line=7 key=vehicle.m0
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable:
  candidates: 120
vehicle: {m0: !kg 400}
