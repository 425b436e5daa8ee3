# expect: exit=2 line=8 key=vehicle.h0
# The reach solve is scaled by h0; below 1 m it is not dependable (at 1e-12 m it "converged" on a zero reach).
lander:
  position: [0.0, 0.0]
target: [-68.0, 50.0]
reachable: {candidates: 120}
vehicle:
  h0: 1.0e-12
