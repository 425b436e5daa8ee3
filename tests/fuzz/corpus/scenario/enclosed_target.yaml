# Enclosed target: a ring of overlapping craters surrounds the original site, so no
# rover path leaves it. site_decider reports 'target_enclosed' and exits with code 3.
lander:
  position: [0.0, 0.0]
target: [-30.0, 20.0]
reachable:
  radius: 11.0
  candidates: 120
obstacles:
  - circle: {center: [-24.0000, 20.0000], radius: 1.7}
  - circle: {center: [-24.5942, 22.6033], radius: 1.7}
  - circle: {center: [-26.2591, 24.6910], radius: 1.7}
  - circle: {center: [-28.6649, 25.8496], radius: 1.7}
  - circle: {center: [-31.3351, 25.8496], radius: 1.7}
  - circle: {center: [-33.7409, 24.6910], radius: 1.7}
  - circle: {center: [-35.4058, 22.6033], radius: 1.7}
  - circle: {center: [-36.0000, 20.0000], radius: 1.7}
  - circle: {center: [-35.4058, 17.3967], radius: 1.7}
  - circle: {center: [-33.7409, 15.3090], radius: 1.7}
  - circle: {center: [-31.3351, 14.1504], radius: 1.7}
  - circle: {center: [-28.6649, 14.1504], radius: 1.7}
  - circle: {center: [-26.2591, 15.3090], radius: 1.7}
  - circle: {center: [-24.5942, 17.3967], radius: 1.7}
