# expect: exit=2 line=10 key=obstacles[1]
# The second obstacle repeats, through an alias, the first one's circle map, not a circle
# obstacle: yaml-cpp places the error at the anchor (line 10), and the message says so.
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable:
  candidates: 120
obstacles:
  - circle: &c {center: [-20, 0], radius: 2.0}
  - *c
