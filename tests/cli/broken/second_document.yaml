# expect: exit=2 line=6 key=
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable: {radius: 11.01, candidates: 12}
---
lander: {position: [1.0, 1.0]}
