"""Print where the count of Floquet multipliers outside the unit circle changes
along an AUTO-07p diagnostics file (d.*): python3 floquet.py d.FILE"""
import sys

import autoread

if __name__ == '__main__':
    blocks = autoread.floquet(sys.argv[1])
    prev = None
    for pt, zs in blocks.items():
        out = [z for z in zs if abs(z) > 1 + 1e-5]
        if len(out) != prev:
            print(pt, len(out), [(round(z.real, 5), round(z.imag, 5)) for z in out])
        prev = len(out)
