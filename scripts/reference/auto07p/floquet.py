"""Parse Floquet multipliers from an AUTO-07p diagnostics file (d.*).
Keeps, for each point number, the last block written (the converged one)."""
import collections

def multipliers(dfile):
    blocks = collections.OrderedDict()
    cur = None
    for line in open(dfile):
        if 'Multipliers:' in line and 'Stable' in line:
            p = line.split()
            pt = abs(int(p[1]))
            cur = []
            blocks[pt] = cur
        elif 'Multiplier' in line and 'Abs' in line and cur is not None:
            p = line.split()
            cur.append(complex(float(p[4]), float(p[5])))
    return blocks

if __name__ == '__main__':
    import sys
    m = multipliers(sys.argv[1])
    prev = None
    for pt, zs in m.items():
        out = [z for z in zs if abs(z) > 1 + 1e-5]
        if len(out) != prev:
            print(pt, len(out), [(round(z.real, 5), round(z.imag, 5)) for z in out])
        prev = len(out)
