# A landing-site decision on lunar coordinates (docs/terrain.md). The terrain is SYNTHETIC:
# data/terrain/make_example.py made the DEM and the Robbins-format catalog with a seeded
# generator, so the example ships without third-party data. Swap in a LOLA DTM and the
# Robbins (2018) database to plan on the real Moon.
frame: {lat: -88.5, lon: 45.0}          # the map's centre: planetocentric degrees
lander:
  position: {lat: -88.5, lon: 45.0}     # hovering above the frame centre
target: {lat: -88.1, lon: 25.0}         # the rover's work site, 16 km away
reachable:
  candidates: 72
terrain:
  craters:
    - file: terrain/synthetic_craters.csv
      format: robbins
      min_diameter_km: 1.0
      within_km: 60
  dem:
    file: terrain/south_pole_dem.tif
    max_slope_deg: 12
    max_roughness_m: 0.8
    baseline_m: 60
rover:
  clearance: 0.05
