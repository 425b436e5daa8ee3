#!/usr/bin/env python3
"""Makes the bundled terrain example's synthetic data (docs/terrain.md): a DEM and a crater
catalog near the lunar south pole. Neither is real terrain: the craters are placed by a seeded
random generator, so that the example can ship without third-party data. Rerun it to rebuild
south_pole_dem.tif and synthetic_craters.csv (needs gdal_translate, from gdal-bin).

    python3 data/terrain/make_example.py
"""
import math
import os
import random
import subprocess
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
R = 1737400.0
FRAME_LAT, FRAME_LON = -88.5, 45.0   # the scenario's frame
N, PX = 1000, 20.0                   # 1000 x 1000 cells of 20 m: 20 km square around the lander


def polar_stereographic(lat, lon):
    """IAU_2015:30135 (south polar stereographic, Moon sphere, k0 = 1) forward, metres."""
    t = math.tan(math.pi / 4 + math.radians(lat) / 2)
    rho = 2 * R * t
    return rho * math.sin(math.radians(lon)), rho * math.cos(math.radians(lon))


def main():
    rng = random.Random(20261215)
    cx, cy = polar_stereographic(FRAME_LAT, FRAME_LON)
    x0, y0 = round(cx / PX) * PX - N * PX / 2, round(cy / PX) * PX + N * PX / 2  # top-left corner
    # Bowl craters (depth 0.2 D, raised rims) and a few boulder fields of rough cells.
    craters = [(rng.uniform(0, N * PX), rng.uniform(0, N * PX), rng.uniform(150, 1400)) for _ in range(22)]
    rough = [(rng.uniform(0, N * PX), rng.uniform(0, N * PX), rng.uniform(80, 250)) for _ in range(6)]
    rows = []
    for r in range(N):
        y = (r + 0.5) * PX
        row = []
        for c in range(N):
            x = (c + 0.5) * PX
            z = 0.01 * x - 0.004 * y  # a gentle regional tilt, under 1 degree
            for (ux, uy, d) in craters:
                q = math.hypot(x - ux, y - uy) / (d / 2)
                if q < 1.0:
                    z += -0.2 * d * (1 - q * q) + 0.04 * d * q ** 6
                elif q < 1.6:
                    z += 0.04 * d * math.exp(-8 * (q - 1))
            for (ux, uy, s) in rough:
                if math.hypot(x - ux, y - uy) < s:
                    z += rng.uniform(-1.5, 1.5)
            row.append(z)
        rows.append(row)
    # Two missing strips (no data), as a real DTM has at its seams.
    for r in range(600, 612):
        for c in range(100, 340):
            rows[r][c] = -32768.0
    with tempfile.TemporaryDirectory() as tmp:
        asc = os.path.join(tmp, "dem.asc")
        with open(asc, "w") as f:
            f.write(f"ncols {N}\nnrows {N}\nxllcorner {x0}\nyllcorner {y0 - N * PX}\ncellsize {PX}\n"
                    "NODATA_value -32768\n")
            for row in rows:
                f.write(" ".join(f"{z:.2f}" for z in row) + "\n")
        subprocess.run(["gdal_translate", "-q", "-of", "GTiff", "-ot", "Float32", "-a_srs", "IAU_2015:30135",
                        "-co", "COMPRESS=DEFLATE", "-co", "PREDICTOR=3", asc,
                        os.path.join(HERE, "south_pole_dem.tif")], check=True)
    # A Robbins-format catalog (the columns lunarsite reads, and a few it does not) of craters
    # scattered over 150 km around the frame, longitudes 0-360 E.
    with open(os.path.join(HERE, "synthetic_craters.csv"), "w") as f:
        f.write("CRATER_ID,LAT_CIRC_IMG,LON_CIRC_IMG,LAT_ELLI_IMG,LON_ELLI_IMG,DIAM_CIRC_IMG,DIAM_CIRC_SD_IMG\n")
        for i in range(400):
            dist = 150e3 * math.sqrt(rng.random())
            brg = rng.uniform(0, 2 * math.pi)
            # a point `dist` along bearing `brg` from the frame centre (spherical trigonometry)
            la, lo, d = math.radians(FRAME_LAT), math.radians(FRAME_LON), dist / R
            lat = math.asin(math.sin(la) * math.cos(d) + math.cos(la) * math.sin(d) * math.cos(brg))
            lon = lo + math.atan2(math.sin(brg) * math.sin(d) * math.cos(la), math.cos(d) - math.sin(la) * math.sin(lat))
            diam = min(12.0, 0.3 / (rng.random() ** 0.7))
            lat_d, lon_d = math.degrees(lat), math.degrees(lon) % 360.0
            f.write(f"SYN-{i:05d},{lat_d:.5f},{lon_d:.5f},{lat_d:.5f},{lon_d:.5f},{diam:.3f},{0.05 * diam:.3f}\n")


if __name__ == "__main__":
    main()
