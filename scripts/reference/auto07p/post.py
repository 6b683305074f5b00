"""Collect the AUTO-07p reference numbers into results.json.

Usage: python3 post.py WORKDIR OUT.json
WORKDIR holds the sub-directories written by run.sh (hopf/, gh/, po/, refine/,
lpc/, timing/).  Units: SI, frequencies in Hz, periods in s.
"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import autoread as A  # noqa: E402

WREF = 1000.0                     # time scale of brake.f90: T[s] = PAR(11)/WREF
DOFS = ['xs', 'ths', 'pss', 'phis', 'xr', 'thr', 'psr', 'yb', 'thb', 'zb',
        'psb', 'ya', 'tha', 'za', 'psa']
SCALE = [1e-4 if d in ('xs', 'xr', 'yb', 'zb', 'ya', 'za') else 1e-3 for d in DOFS]
TOL = 1e-5                        # AUTO's tolerance for |z| > 1 (periodic.f90)

W = sys.argv[1]
OUT = sys.argv[2]
EVENTS = sys.argv[4] if len(sys.argv) > 4 and sys.argv[3] == '--events20' else None


def p(*parts):
    return os.path.join(W, *parts)


def freq(T):
    return WREF / T


def nontrivial(zs):
    """multipliers without the trivial one (the one closest to +1)."""
    k = min(range(len(zs)), key=lambda i: abs(zs[i] - 1))
    return [z for i, z in enumerate(zs) if i != k]


def classify_out(zs):
    out = [z for z in nontrivial(zs) if abs(z) > 1 + TOL]
    n_pd = sum(1 for z in out if abs(z.imag) < 1e-8 and z.real < 0)
    n_lp = sum(1 for z in out if abs(z.imag) < 1e-8 and z.real > 0)
    n_c = sum(1 for z in out if abs(z.imag) >= 1e-8)
    return len(out), n_pd, n_lp, n_c


res = {'units': {'mu': '-', 'P': 'Pa', 'frequency': 'Hz', 'period': 's',
                 'half_peak_to_peak': 'm for displacements, rad for rotations'},
       'auto07p': {}}

# ---------------------------------------------------------------- Hopf points
hopf = {}
for tag, P in [('hb05', 5e5), ('hb10', 1e6), ('hb15', 1.5e6), ('hb20', 2e6), ('hb30', 3e6)]:
    rows = [r for r in A.read_b(p('hopf', 'b.' + tag)) if r['type'] == 'HB']
    r = rows[0]
    sol = [s for s in A.read_s(p('hopf', 's.' + tag)) if s['Label'] == r['LAB']][0]
    T = sol['PAR(11)']
    hopf[str(int(P))] = {'P': sol['PAR(2)'], 'mu0': sol['PAR(1)'], 'period_s': T / WREF,
                         'frequency_hz': freq(T),
                         'equilibrium': {d: sol.coordarray[i][0] * SCALE[i]
                                         for i, d in enumerate(DOFS)}}
# first Lyapunov coefficient along the Hopf curve (AUTO's GH test function)
ghf = A.gh_function(p('gh', 'd.hopfP'))
hrows = A.read_b(p('gh', 'b.hopfP'))
for r in hrows:
    if r['type'] == 'UZ':
        key = str(int(round(r['PAR(2)'])))
        l1 = ghf.get(r['PT'])
        if key in hopf and l1 is not None:
            hopf[key]['auto_gh_test_function'] = l1
            hopf[key]['criticality_from_l1'] = 'subcritical' if l1 > 0 else 'supercritical'
res['auto07p']['hopf_points'] = hopf

# ------------------------------------------------------------- Hopf curve, GH
gh = [r for r in hrows if r['type'] == 'GH']
hsols = A.read_s(p('gh', 's.hopfP'))
gh_out = []
for r in gh:
    sol = [s for s in hsols if s['Label'] == r['LAB']][0]
    gh_out.append({'P': sol['PAR(2)'], 'mu': sol['PAR(1)'], 'period_s': sol['PAR(11)'] / WREF,
                   'frequency_hz': freq(sol['PAR(11)'])})
hopf_curve_lp = []
for r in hrows:
    if r['type'] == 'LP':
        sol = [s for s in hsols if s['Label'] == r['LAB']][0]
        hopf_curve_lp.append({'P': sol['PAR(2)'], 'mu': sol['PAR(1)'],
                              'frequency_hz': freq(sol['PAR(11)']),
                              'meaning': 'minimum of mu0 along the Hopf curve (AUTO LP label w.r.t. mu)'})
    if r['type'] == 'UZ':
        sol = [s for s in hsols if s['Label'] == r['LAB']][0]
        key = str(int(round(sol['PAR(2)'])))
        if key in hopf:
            hopf[key]['hopf_curve_check'] = {'mu0': sol['PAR(1)'],
                                             'frequency_hz': freq(sol['PAR(11)'])}
curve = []
for r in hrows:
    if 5e5 - 1 <= r['PAR(2)'] <= 3e6 + 1:
            curve.append({'P': r['PAR(2)'], 'mu0': r['PAR(1)'],
                      'auto_gh_test_function': ghf.get(r['PT'])})
res['auto07p']['hopf_curve'] = {
    'note': 'Hopf point continued in (mu, P), ISW=2, IPS=1, from the HB at P=5 bar; '
            'GH test function = first Lyapunov coefficient (Kuznetsov normalisation, '
            'finite differences inside AUTO; run with BRAKE_SCALE=1e4 so that the '
            'finite differences of this cubic model are free of round-off noise). '
            'Its sign: <0 supercritical, >0 subcritical; its magnitude depends on the '
            'state scaling.',
    'generalized_hopf': gh_out,
    'turning_points_in_mu': hopf_curve_lp,
    'points': curve}

# ------------------------------------------------------------ cycle branches
def branch(tag, mu0):
    rows = A.read_b(p('po', 'b.' + tag))
    fl = A.floquet(p('po', 'd.' + tag))
    special = []
    for r in rows:
        if r['type'] in ('LP', 'PD', 'TR', 'BP', 'UZ', 'EP'):
            zs = fl.get(r['PT'])
            d = {'type': r['type'], 'point': r['PT'], 'label': r['LAB'],
                 'mu': r['PAR(1)'], 'mu_over_mu0': r['PAR(1)'] / mu0,
                 'period_s': r['PERIOD'] / WREF, 'frequency_hz': freq(r['PERIOD']),
                 'max_xs_m': r['MAX U(1)'] * SCALE[0]}
            if zs and r['type'] in ('LP', 'PD', 'TR', 'BP'):
                crit = sorted(nontrivial(zs), key=lambda z: abs(abs(z) - 1))[0]
                d['critical_multiplier'] = [crit.real, crit.imag]
                if r['type'] == 'TR':
                    d['torus_angle_rad'] = abs(math.atan2(crit.imag, crit.real))
            special.append(d)
    # stability changes from the multipliers themselves (all of them, also
    # those AUTO's test function does not flag: AUTO tests only the
    # multiplier closest to the unit circle, and ignores it if real positive)
    events = []
    prev = None
    pts = {r['PT']: r for r in rows}
    for r in rows:
        zs = fl.get(r['PT'])
        if not zs:
            continue
        c = classify_out(zs)
        if prev is not None and c[0] != prev[1][0]:
            r0 = pts[prev[0]]
            dn = [c[i] - prev[1][i] for i in range(4)]
            if dn[0] == dn[1]:
                kind = 'PD'        # a real negative multiplier crossed -1
            elif dn[0] == dn[3]:
                kind = 'TR'        # a complex pair crossed the unit circle
            elif dn[0] == dn[2]:
                kind = 'LP/BP'     # a real positive multiplier crossed +1
            else:
                kind = 'mixed'
            labelled = [s for s in special if prev[0] - 1 <= s['point'] <= r['PT'] + 1
                        and s['type'] in ('LP', 'PD', 'TR', 'BP')]
            events.append({'between_points': [prev[0], r['PT']],
                           'mu_interval': [r0['PAR(1)'], r['PAR(1)']],
                           'mu_over_mu0_interval': [r0['PAR(1)'] / mu0, r['PAR(1)'] / mu0],
                           'period_s_interval': [r0['PERIOD'] / WREF, r['PERIOD'] / WREF],
                           'l2norm_before': r0['L2-NORM'],
                           'n_outside_before': prev[1][0], 'n_outside_after': c[0],
                           'kind': kind,
                           'auto_label': [s['type'] + ' mu=%.9f' % s['mu'] for s in labelled]})
        prev = (r['PT'], c)
    stab = []
    for r in rows:
        zs = fl.get(r['PT'])
        if zs:
            stab.append((r['PT'], r['PAR(1)'], classify_out(zs)[0]))
    return {'mu0': mu0, 'points': len(rows), 'first_step_direction':
            'mu decreasing (subcritical)' if rows[min(10, len(rows) - 1)]['PAR(1)'] < rows[0]['PAR(1)']
            else 'mu increasing (supercritical)',
            'mu_range_reached': [min(r['PAR(1)'] for r in rows), max(r['PAR(1)'] for r in rows)],
            'special_points': special, 'stability_changes': events}


res['auto07p']['branches'] = {}
for tag, key in [('po10', '1000000'), ('po20', '2000000'), ('po15', '1500000')]:
    if os.path.exists(p('po', 'b.' + tag)):
        res['auto07p']['branches'][key] = branch(tag, hopf[key]['mu0'])

if EVENTS:
    # input of bisect20.auto: unlabelled PD / TR stability changes on the 20 bar branch
    ev = [[e['between_points'][0], e['between_points'][1], e['mu_interval'][0],
           e['mu_interval'][1], e['kind'], e['l2norm_before']]
          for e in res['auto07p']['branches']['2000000']['stability_changes']
          if not e['auto_label'] and e['kind'] in ('PD', 'TR') and e['between_points'][1] < 900]
    json.dump(ev, open(EVENTS, 'w'))
    print('wrote', EVENTS)
    sys.exit(0)

rf = p('reloc', 'relocate.json')
if os.path.exists(rf):
    res['auto07p']['mesh_check_ntst300'] = {
        'note': 'each LP/PD/TR label of the 10 and 20 bar branches located again with NTST=300 '
                '(PAR(11) is the period in ms); an empty list means the short rerun did not '
                'flag it again',
        'points': json.load(open(rf))}

bf = p('bis', 'bisect20.json')
if os.path.exists(bf):
    res['auto07p']['bisect20'] = json.load(open(bf))

# --------------------------------------------------- cycles at 1.1 mu0 (fine)
cycles = {}
for tag, key in [('po10', '1000000'), ('po15', '1500000'), ('po20', '2000000')]:
    mu0 = hopf[key]['mu0']
    lst = []
    brows = A.read_b(p('po', 'b.' + tag))
    for r in brows:
        if r['type'] != 'UZ' or abs(r['PAR(1)'] / mu0 - 1.1) > 1e-6:
            continue
        fine = p('refine', 'b.%s_uz%d_fine' % (tag, r['LAB']))
        if not os.path.exists(fine):
            continue
        frows = [x for x in A.read_b(fine) if x['type'] == 'UZ']
        if not frows:
            continue
        fr = frows[0]
        sols = A.read_s(p('refine', 's.%s_uz%d_fine' % (tag, r['LAB'])))
        sol = [s for s in sols if s['Label'] == fr['LAB']][0]
        c = sol.coordarray
        hpp = {}
        mean = {}
        for i, d in enumerate(DOFS):
            hpp[d] = (max(c[i]) - min(c[i])) / 2 * SCALE[i]
        fl = A.floquet(p('refine', 'd.%s_uz%d_fine' % (tag, r['LAB'])))
        zs = fl.get(fr['PT'], [])
        mods = sorted((abs(z) for z in zs), reverse=True)
        nout = classify_out(zs)[0] if zs else None
        mono = None
        mf = p('floq', 'out.%s_uz%d_fine' % (tag, r['LAB']))
        if os.path.exists(mf):
            lines = open(mf).read().split('\n')
            zz = [complex(float(l.split()[0]), float(l.split()[1])) for l in lines[1:] if l.strip()]
            mono = {'method': 'RK4 integration of the variational equation over one period '
                              '(20000 steps) from the AUTO orbit point; eigenvalues by LAPACK DGEEV',
                    'closure': lines[0].strip(),
                    'multipliers': [[z.real, z.imag] for z in sorted(zz, key=lambda z: -abs(z))[:6]]}
        lst.append({'branch_point': r['PT'], 'branch_label': r['LAB'],
                    'mu': sol['PAR(1)'], 'mu_over_mu0': sol['PAR(1)'] / mu0,
                    'P': sol['PAR(2)'],
                    'period_s': sol['PAR(11)'] / WREF, 'frequency_hz': freq(sol['PAR(11)']),
                    'frequency_hz_ntst150': freq(r['PERIOD']),
                    'half_peak_to_peak': hpp,
                    'floquet_multipliers': [[z.real, z.imag] for z in
                                            sorted(zs, key=lambda z: -abs(z))],
                    'floquet_moduli': mods,
                    'n_multipliers_outside': nout,
                    'stable': nout == 0,
                    'floquet_check_monodromy': mono,
                    'ntst': 300})
    cycles[key] = lst
res['auto07p']['cycles_at_1.1mu0'] = cycles

# ------------------------------------------------------- fold-of-cycles curve
fold = []
for f in ['b.lpc_start', 'b.lpc_dn', 'b.lpc_dn_strict', 'b.lpc_up']:
    if not os.path.exists(p('lpc', f)):
        continue
    for r in A.read_b(p('lpc', f)):
        if f == 'b.lpc_start':
            r['type'] = 'UZ' if r['PT'] == 1 else ''     # the starting fold at 20 bar
            if r['PT'] != 1:
                continue
        fold.append({'P': r['PAR(2)'], 'mu': r['PAR(1)'], 'period_s': r['PERIOD'] / WREF,
                     'frequency_hz': freq(r['PERIOD']), 'max_xs_m': r['MAX U(1)'] * SCALE[0],
                     'user_point': r['type'] == 'UZ', 'file': f})
fold.sort(key=lambda d: d['P'])
# remove duplicates (restart points)
uniq = []
for d in fold:
    if not uniq or abs(d['P'] - uniq[-1]['P']) > 1e-3:
        uniq.append(d)
res['auto07p']['fold_of_cycles'] = {
    'note': 'LP of cycles continued in (mu, P) with the period free (ISW=2, IPS=2), '
            'from the first fold of the 20 bar branch, down towards the GH point and up '
            'to 30 bar. user_point marks the tabulated pressures (UZR).',
    'points': uniq}

# -------------------------------------------------------------------- timing
tf = p('timing', 'timing.json')
for extra in [p('po', 'branches_wall.json'), p('lpc', 'lpc_wall.json')]:
    if os.path.exists(extra):
        res['auto07p'].setdefault('wall_times_s', {}).update(json.load(open(extra)))
if os.path.exists(tf):
    res['auto07p']['timing'] = {'reference_settings': json.load(open(tf))}
    for name, f in [('NTST60_DSMAX0.05', 'timing_mid.json'), ('NTST60_DSMAX0.2', 'timing_fast.json')]:
        if os.path.exists(p('timing', f)):
            res['auto07p']['timing'][name] = json.load(open(p('timing', f)))
    res['auto07p']['timing']['note'] = (
        'one thread, nice 10, on 2 cores shared with two C++ builds (load average 6-7): '
        'wall times are inflated, cpu_s is the AUTO process time. With NTST=60, DSMAX=0.2 '
        'AUTO steps over all three period doublings (the multiplier count changes, no PD '
        'label); DSMAX=0.05 finds them.')

json.dump(res, open(OUT, 'w'), indent=1)
print('wrote', OUT)
