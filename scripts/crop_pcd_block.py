#!/usr/bin/env python3
"""Cuts the block of rows and columns of an organized binary PCD scan that covers a box, as a new
organized PCD with the same header (VIEWPOINT included): an untiled run on a cropped part of a
station too large to load whole (docs/campaign.md, "A station of 100M points").

  scripts/crop_pcd_block.py SCAN.pcd OUT.pcd XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX AZ_MIN EL_MAX STEP

The grid is taken as the simulator writes it: the scanner at the VIEWPOINT with its axes along
the scene's, column c at azimuth AZ_MIN + (c + 0.5) STEP, row r at elevation EL_MAX - (r + 0.5)
STEP (degrees; large_station: -180 75 0.021). The block is the box's rows and columns plus 20
on each side; recognize it with pcl_spinrec_recognize --crop on the same box.
"""
import math
import sys


def main():
    if len(sys.argv) != 7:
        sys.exit(__doc__)
    src, dst = sys.argv[1], sys.argv[2]
    box = [float(v) for v in sys.argv[3].split(",")]
    az_min, el_max, step = (float(v) for v in sys.argv[4:7])
    if len(box) != 6 or not all(box[k] < box[k + 3] for k in range(3)) or step <= 0:
        sys.exit("error: the box is XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX with min < max, STEP > 0")
    with open(src, "rb") as f:
        header = []
        while True:
            line = f.readline().decode("ascii")
            if not line:
                sys.exit(f"error: '{src}': no DATA line in the header")
            header.append(line)
            if line.startswith("DATA"):
                break
        fields = {l.split()[0]: l.split()[1:] for l in header if l.strip() and not l.startswith("#")}
        if fields.get("DATA") != ["binary"] or int(fields["HEIGHT"][0]) < 2:
            sys.exit(f"error: '{src}' is not an organized PCD with DATA binary")
        width, height = int(fields["WIDTH"][0]), int(fields["HEIGHT"][0])
        record = sum(int(s) * int(c) for s, c in zip(fields["SIZE"], fields["COUNT"]))
        origin = [float(v) for v in fields["VIEWPOINT"][:3]]
        body = f.tell()
        # The box's azimuths and elevations from a lattice over it (its extremes lie on it).
        c0 = r0 = math.inf
        c1 = r1 = -math.inf
        n = 40
        for i in range(n + 1):
            for j in range(n + 1):
                for k in range(n + 1):
                    d = [box[a] + (box[a + 3] - box[a]) * t / n - origin[a]
                         for a, t in ((0, i), (1, j), (2, k))]
                    az = math.degrees(math.atan2(d[1], d[0]))
                    el = math.degrees(math.atan2(d[2], math.hypot(d[0], d[1])))
                    c, r = int((az - az_min) / step), int((el_max - el) / step)
                    c0, c1, r0, r1 = min(c0, c), max(c1, c), min(r0, r), max(r1, r)
        margin = 20
        c0, r0 = max(0, c0 - margin), max(0, r0 - margin)
        c1, r1 = min(width - 1, c1 + margin), min(height - 1, r1 + margin)
        w, h = c1 - c0 + 1, r1 - r0 + 1
        with open(dst, "wb") as out:
            for line in header:
                key = line.split()[0] if line.strip() else ""
                if key == "WIDTH":
                    line = f"WIDTH {w}\n"
                elif key == "HEIGHT":
                    line = f"HEIGHT {h}\n"
                elif key == "POINTS":
                    line = f"POINTS {w * h}\n"
                out.write(line.encode("ascii"))
            for r in range(r0, r1 + 1):
                f.seek(body + (r * width + c0) * record)
                out.write(f.read(w * record))
    print(f"rows {r0}-{r1}, columns {c0}-{c1}: {w} x {h}")


if __name__ == "__main__":
    main()
