# expect: exit=2 line=9 key=obstacles[1].circle.<< says="a YAML merge key ('<<: *anchor') is not supported"
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable:
  candidates: 120
obstacles:
  - circle: &crater {center: [-30.0, 20.0], radius: 8.0}
  - circle: {<<: *crater, center: [-10.0, 30.0]}
