#!/usr/bin/env python3
"""Writes the synthetic example routes in examples/routes/ (run once; the outputs are committed).

The profiles are made up. They are shaped like published grade profiles of Alpine pass
descents (long stretches of 6-9 %, short easier pieces at hairpins and villages) but follow
no real road. The GPX track adds GPS-like elevation noise (+-1.5 m) so that the smoothing of
route.smoothing_window_m has something to do.
"""
import math, random

R = 6371008.8

def pass_profile():
    # (length_m, grade_percent) pieces of a 14 km descent from 1650 m.
    pieces = [(1200, -3.0), (3300, -7.5), (800, -2.0), (4500, -8.0), (1200, -4.0), (3000, -6.5)]
    pts, x, z = [(0.0, 1650.0)], 0.0, 1650.0
    for length, g in pieces:
        n = int(length / 50)
        for k in range(n):
            dx = length / n
            # A gentle ripple of +-0.6 % around the piece's grade (road following the terrain).
            local = g + 0.6 * math.sin(2 * math.pi * (x + dx / 2) / 700.0)
            x += dx
            z += local / 100.0 * dx
            pts.append((x, z))
    return pts

def write_csv(path, pts):
    with open(path, "w") as f:
        f.write("# Synthetic pass descent (made up, shaped like published Alpine pass profiles)\n")
        f.write("distance_m,elevation_m\n")
        for x, z in pts:
            f.write(f"{x:.1f},{z:.2f}\n")

def write_gpx(path):
    random.seed(7)
    lat, lon = 46.55, 8.56
    heading = 0.3
    z = 1180.0
    with open(path, "w") as f:
        f.write('<?xml version="1.0" encoding="UTF-8"?>\n')
        f.write('<gpx version="1.1" creator="retarder tools/make_example_routes.py" xmlns="http://www.topografix.com/GPX/1/1">\n')
        f.write('  <metadata><name>Synthetic valley descent (made up)</name></metadata>\n  <trk><name>valley descent</name><trkseg>\n')
        s = 0.0
        while s <= 9000.0:
            g = -5.0 - 1.5 * math.sin(2 * math.pi * s / 2600.0) + (2.5 if 4200 < s < 4900 else 0.0)
            noisy = z + random.uniform(-1.5, 1.5)
            f.write(f'    <trkpt lat="{lat:.7f}" lon="{lon:.7f}"><ele>{noisy:.1f}</ele></trkpt>\n')
            step = 10.0
            heading += 0.02 * math.sin(s / 400.0)
            dlat = step * math.cos(heading) / R
            dlon = step * math.sin(heading) / (R * math.cos(math.radians(lat)))
            lat += math.degrees(dlat)
            lon += math.degrees(dlon)
            z += g / 100.0 * step
            s += step
        f.write("  </trkseg></trk>\n</gpx>\n")

if __name__ == "__main__":
    write_csv("examples/routes/pass-descent.csv", pass_profile())
    write_gpx("examples/routes/valley-descent.gpx")
