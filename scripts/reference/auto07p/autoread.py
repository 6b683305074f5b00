"""Minimal readers for AUTO-07p output files (b.*, s.*, d.*), plain Python.

b-file rows: dict with BR, PT, TY (int), LAB, and the named columns of the
header (PAR(1), L2-NORM, MAX U(1), ..., PERIOD / PAR(2)).  Solutions (s-file)
are read with AUTO's own parser (python/auto/parseS.py).
"""
import math
import os
import sys

AUTO_DIR = os.environ.get('AUTO_DIR', '/work/auto-ref/auto-07p')
sys.path.insert(0, os.path.join(AUTO_DIR, 'python'))

# AUTO's point types: the last digit (Fortran MOD, sign of the number) is the
# type; 1 BP, 2 LP (equilibria), 3 HB, 4 regular, -4 UZ, 5 LP (cycles),
# 6 BP (cycles), 7 PD, 8 TR, 9 EP, -9 MX; -2 GH on Hopf curves.
TYNAME = {1: 'BP', 2: 'LP', 3: 'HB', 4: 'RG', -4: 'UZ', 5: 'LP', 6: 'BP',
          7: 'PD', 8: 'TR', 9: 'EP', -9: 'MX', -2: 'GH', -1: 'BT'}


def tyname(ty):
    base = int(math.fmod(ty, 10))
    return TYNAME.get(base, str(ty))


def read_b(path):
    rows = []
    names = None
    for line in open(path):
        p = line.split()
        if not p:
            continue
        if p[0] == '0':
            if len(p) > 2 and p[1] == 'PT':
                # header: names may contain blanks ("MAX U(1)", "L2-NORM")
                txt = line[line.index('LAB') + 3:]
                names = [txt[i:i + 19].strip() for i in range(0, len(txt.rstrip('\n')), 19)]
                names = [n for n in names if n]
            continue
        if names is None:
            continue
        r = {'BR': int(p[0]), 'PT': int(p[1]), 'TY': int(p[2]), 'LAB': int(p[3])}
        vals = [float(x.replace('D', 'E')) for x in p[4:]]
        for n, v in zip(names, vals):
            r[n] = v
        r['stable'] = r['PT'] < 0
        r['PT'] = abs(r['PT'])
        r['type'] = tyname(r['TY']) if r['TY'] != 0 else ''
        rows.append(r)
    return rows


def read_s(path):
    from auto import parseS
    return parseS.parseS(path)


def floquet(dfile):
    """Last block of Floquet multipliers written for each point number."""
    blocks = {}
    cur = None
    for line in open(dfile):
        if 'Multipliers:' in line and 'Stable' in line:
            p = line.split()
            pt = abs(int(p[1]))
            cur = []
            blocks[pt] = cur
        elif 'Multiplier' in line and 'Abs' in line and cur is not None:
            p = line.split()
            cur.append(complex(float(p[4].replace('D', 'E')), float(p[5].replace('D', 'E'))))
    return blocks


def gh_function(dfile):
    """First Lyapunov coefficient (AUTO's GH test function) per point number
    (last value written for that point)."""
    out = {}
    for line in open(dfile):
        if 'GH   Function' in line:
            p = line.split()
            out[int(p[1])] = float(p[4])
    return out
