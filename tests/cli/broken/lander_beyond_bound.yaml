# expect: exit=2 line=4 key=lander.position[0]
# Beyond the 1e9 km bound the planner refuses a point (geometry/tolerance.hpp): the file is refused where it is.
lander:
  position: [1.0e+308, 0.0]
target: [-68.0, 50.0]
reachable:
  radius: 11.01
  candidates: 120
