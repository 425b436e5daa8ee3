# expect: exit=2 line=10 key=obstacles[0].circle.radius
# The centre is within the bound; the circle reaches past it.
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable:
  radius: 11.01
  candidates: 120
obstacles:
  - circle: {center: [-30.0, 20.0], radius: 999999990.0}
