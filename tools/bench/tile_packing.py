#!/usr/bin/python3
"""Tiles a periodic particle CSV (pardem-mpi's particles-*.csv: '# box Lx Ly Lz', then
id,radius,x,y,z,...) k x k x k times into a box k times larger: the same local structure (contacts,
overlaps, rebuild rate) at k^3 times the particles. For the flat-cost question of docs/performance.md:
a per-particle cost that rises from the packing to its tiling comes from the memory hierarchy, not
from the physics. N = 9261 tiled 3 x 3 x 3 is N = 250047.

usage: tools/bench/tile_packing.py IN.csv OUT.csv [--k 3]
"""
import argparse


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--k", type=int, default=3)
    a = ap.parse_args()
    lines = open(a.src).read().split("\n")
    box = [float(x) for x in lines[0].split()[2:5]]
    rows = [l.split(",") for l in lines[2:] if l.strip()]
    with open(a.dst, "w") as out:
        out.write("# box %r %r %r\n" % tuple(a.k * b for b in box))
        out.write(lines[1] + "\n")
        n = 0
        for ix in range(a.k):
            for iy in range(a.k):
                for iz in range(a.k):
                    shift = (ix * box[0], iy * box[1], iz * box[2])
                    for r in rows:
                        xyz = [repr(float(r[2 + c]) + shift[c]) for c in range(3)]
                        out.write(",".join([str(n), r[1]] + xyz + r[5:]) + "\n")
                        n += 1
    print("%d particles -> %d in %s" % (len(rows), n, a.dst))


if __name__ == "__main__":
    main()
