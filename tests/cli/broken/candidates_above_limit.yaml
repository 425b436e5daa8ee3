# expect: exit=2 line=6 key=reachable.candidates
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable:
  candidates: 100001
  radius: 11.01
