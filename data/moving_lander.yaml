# A moving lander (docs/moving-lander.md): the paper's map and target, with the default
# vehicle (absolute attitude fuel, g = 1.62) moving at 30 m/s toward the north-west, roughly
# toward the original site, when it decides. Its reachable region is the footprint: about
# 17.6 km ahead, 8.3 km to either side and 3.9 km behind, instead of the 10.9 km circle at
# rest. The footprint's interpolation tolerance is loosened to 1e-3 of r so that the bundled
# run takes 5 bearing solves (3-8 s on two cores) instead of 13 (6-15 s); the library's
# default is 1e-4.
lander:
  position: [0.0, 0.0]
  velocity: [-24.0, 18.0, 0.0]   # m/s: east, north, up
target: [-68.0, 50.0]
reachable:
  candidates: 120
  footprint_tolerance: 1.0e-3
obstacles:
  # a chain of overlapping craters across the direct route
  - circle: {center: [-24.0, 17.0], radius: 11.0}
  - circle: {center: [-36.0, 30.0], radius: 9.0}
  - circle: {center: [-14.0, 27.0], radius: 7.5}
  - circle: {center: [-47.0, 41.0], radius: 5.5}
  - circle: {center: [-4.0, 36.0], radius: 6.0}
  # rocks closing the northern detour
  - polygon: [[-30.0, 44.0], [-22.0, 40.0], [-12.0, 46.0], [-16.0, 55.0], [-28.0, 54.0]]
  - polygon: [[-58.0, 58.0], [-50.0, 50.0], [-44.0, 53.0], [-43.0, 64.0], [-52.0, 66.0]]
  # small craters and rocks near the lander
  - circle: {center: [-9.5, 6.0], radius: 2.2}
  - circle: {center: [-12.5, 2.5], radius: 1.6}
  - polygon: [[-21.0, -0.6], [-14.5, 0.2], [-12.8, 7.0], [-17.0, 12.0], [-22.5, 6.0]]
  - polygon: [[-7.0, 11.0], [-3.5, 9.5], [-2.0, 12.5], [-5.0, 14.5]]
  - polygon: [[4.0, 10.0], [8.0, 8.5], [9.0, 12.0]]
  - circle: {center: [11.0, -1.0], radius: 1.2}
  - polygon: [[-3.0, -12.5], [1.5, -10.0], [0.0, -14.0]]
  # a crater field to the south-west that the path skirts
  - circle: {center: [-30.0, -6.0], radius: 6.5}
  - circle: {center: [-21.0, -12.0], radius: 4.0}
  - polygon: [[-44.0, 4.0], [-38.0, 1.0], [-35.0, 8.0], [-40.0, 11.0], [-46.0, 9.0]]
  - polygon: [[-58.0, 20.0], [-52.0, 16.0], [-50.0, 24.0], [-54.0, 27.0]]
  - circle: {center: [-62.0, 36.0], radius: 3.0}
