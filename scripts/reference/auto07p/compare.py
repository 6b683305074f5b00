"""RESULTS.md: the AUTO-07p reference next to whirl's numbers.

Usage: python3 compare.py results.json WHIRL_JSON_DIR RESULTS.md
WHIRL_JSON_DIR holds the outputs of the whirl commands listed in README.md.
"""
import json
import os
import sys

R = json.load(open(sys.argv[1]))
A = R['auto07p']
WD = sys.argv[2]
OUT = sys.argv[3]
DOFS = ['xs', 'ths', 'pss', 'phis', 'xr', 'thr', 'psr', 'yb', 'thb', 'zb',
        'psb', 'ya', 'tha', 'za', 'psa']
MAIN = ['xs', 'phis', 'xr', 'pss', 'psr']


def w(name):
    p = os.path.join(WD, name)
    return json.load(open(p)) if os.path.exists(p) else None


def rel(a, b):
    if a is None or b is None:
        return ''
    if a == 0:
        return ''
    return '%+.2e' % (b / a - 1)


L = []
add = L.append
add('# AUTO-07p reference for whirl (issue 9): results and comparison\n')
add('All AUTO numbers come from `results.json` (this folder). It was produced by the stage scripts '
    'that `run.sh` chains, run one by one (see the caveats in README.md). '
    'whirl numbers come from the commands in `whirl/COMMANDS.txt` (whirl commit 9e732b3, same machine); '
    'their JSON outputs are in `whirl/`. "rel" is whirl/AUTO - 1.\n')

add('''## Summary

- **Same equations.** At 10, 15 and 20 bar, mu0 and the Hopf frequency agree to about 1e-11
  (the number of digits AUTO prints). The equilibrium agrees to all printed digits.
- **Cycles at 1.1 mu0.**
  - 10 and 15 bar: whirl's frequency agrees to 2e-8 and its amplitudes to 1e-4 or better.
    The stability and the largest non-trivial multiplier also agree.
  - 20 bar, primary cycle (the first one reached from the Hopf point, after the fold):
    frequency 7e-6, amplitudes 0.07-0.10 % (within the 0.5 % / 0.1 % criteria). Stability
    agrees: unstable, one real multiplier below -1.
  - 20 bar multiplier: whirl's largest modulus, 1.9546, is 5.6 % off AUTO's -1.85072. An
    independent RK4 integration of the variational equation on the AUTO orbit gives
    -1.8507249 (closure 2e-10).
  - 20 bar, cause: whirl's default 15 harmonics. With `-H 25`, whirl gives 170.7752897 Hz
    (5e-9), amplitudes within 4e-5 and |z| = 1.85073.
- **Several cycles at 20 bar, 1.1 mu0.** Along its first 2000 steps the AUTO branch crosses
  mu = 1.1 mu0 six times. Of those six cycles, #5 is stable (xs half p-p 1.876e-3 m,
  170.8209 Hz). whirl's `limit-cycle` lists one cycle, the primary. Its branch (400 points)
  does not reach the later crossings.
- **Bifurcations.**
  - 10 bar: three period doublings up to 1.5 mu0, and no fold or torus. whirl is within
    6e-6, 7e-5 and 2.6e-4. With `-H 25` it is within 3e-7, 1e-6 and 4e-6; whirl's located
    multipliers are -0.998 and -0.996, which suggests a loose PD tolerance in whirl for
    the last digits.
  - 20 bar: whirl's default H=15 places the folds, tori and PDs of the large-amplitude
    branch up to 3e-4 (fold), 5e-4 (PD) and 6e-4 (torus) away from AUTO. With `-H 25`
    every fold and torus is within 1.5e-6 of AUTO, and every PD within 5e-6 (columns
    "whirl -H 25").
  - 20 bar, AUTO's own gaps: AUTO does not label several PD and torus crossings, which
    this reference locates by bisection (table below). whirl, on the other hand, reports
    Neimark-Sacker points whose multiplier is not on the unit circle, for example
    |z| = 0.92 at mu = 0.394205, 0.409516. These are not bifurcations.
- **Generalised Hopf point.** AUTO: P = 1829230 Pa, mu = 0.39202258, 171.9496 Hz.
  whirl: within 7e-7 in P.
- **Fold of cycles.** whirl's `map --nonlinear` fold curve agrees with AUTO's LP curve in mu:
  about 1e-11 near the GH point (18.33 bar), 9e-7 at 20 bar, 1.1e-5 at 30 bar (whirl H=15;
  the cycle amplitude grows with P).
''')

# ------------------------------------------------------------------ Hopf
add('## 1. Hopf points (equilibrium, mu continuation at fixed P)\n')
add('| P (Pa) | mu0 AUTO | mu0 whirl | rel | f AUTO (Hz) | f whirl (Hz) | rel | AUTO l1 (GH test fn) | AUTO branch start | whirl criticality |')
add('|---|---|---|---|---|---|---|---|---|---|')
wfile = {'1000000': 'hopf_1e6.json', '1500000': 'hopf_1.5e6.json', '2000000': 'hopf_2e6.json'}
lcfile = {'1000000': 'lc_1e6.json', '1500000': 'lc_15e5.json', '2000000': 'lc_20e5.json'}
for key in ['500000', '1000000', '1500000', '2000000', '3000000']:
    h = A['hopf_points'][key]
    wh = w(wfile[key]) if key in wfile else None
    wl = w(lcfile[key]) if key in lcfile else None
    br = A['branches'].get(key, {})
    add('| %s | %.11f | %s | %s | %.9f | %s | %s | %s | %s | %s |' % (
        key, h['mu0'], '%.11f' % wh['critical_value'] if wh else '-',
        rel(h['mu0'], wh['critical_value']) if wh else '',
        h['frequency_hz'], '%.9f' % wh['frequency_hz'] if wh else '-',
        rel(h['frequency_hz'], wh['frequency_hz']) if wh else '',
        ('%.4g (%s)' % (h['auto_gh_test_function'], h['criticality_from_l1'])) if 'auto_gh_test_function' in h else '-',
        br.get('first_step_direction', '-'),
        ('%s (Re c1 = %.4g)' % (wl['criticality'], wl['lyapunov_coefficient'])) if wl else '-'))
add('\nThe equations agree: at 10 bar the equilibrium displacements printed by `whirl hopf` '
    'and AUTO agree to all printed digits and mu0, f agree to ~1e-11 (AUTO prints 11 digits).\n')

# ------------------------------------------------------------------ cycles
add('## 2. Cycles at mu = 1.1 mu0 (AUTO: NTST=300, NCOL=4; whirl: `limit-cycle --mu-factor 1.1`)\n')
for key, lab in [('1000000', '10 bar'), ('1500000', '15 bar'), ('2000000', '20 bar')]:
    cyc = A['cycles_at_1.1mu0'].get(key, [])
    wl = w(lcfile[key])
    add('### %s\n' % lab)
    if not cyc:
        add('(no AUTO cycle)\n')
        continue
    add('AUTO finds %d cycle(s) at 1.1 mu0 along the branch (in branch order). whirl reports %s.\n' % (
        len(cyc), ('%d cycle(s); its primary cycle is compared with AUTO cycle #1' % len(wl.get('cycles', [])))
        if wl else 'nothing'))
    head = '| quantity | ' + ' | '.join('AUTO #%d (pt %d)' % (i + 1, c['branch_point']) for i, c in enumerate(cyc)) + ' | whirl | rel (whirl vs AUTO #1) |'
    add(head)
    add('|' + '---|' * (len(cyc) + 3))
    wf = wl['frequency_hz'] if wl else None
    add('| frequency (Hz) | ' + ' | '.join('%.7f' % c['frequency_hz'] for c in cyc) +
        ' | %s | %s |' % ('%.7f' % wf if wf else '-', rel(cyc[0]['frequency_hz'], wf)))
    add('| period (s) | ' + ' | '.join('%.9e' % c['period_s'] for c in cyc) +
        ' | %s | |' % ('%.9e' % (1 / wf) if wf else '-'))
    for d in DOFS:
        wa = wl['half_peak_to_peak'][d] if wl else None
        add('| %s half p-p | ' % d + ' | '.join('%.6e' % c['half_peak_to_peak'][d] for c in cyc) +
            ' | %s | %s |' % ('%.6e' % wa if wa is not None else '-', rel(cyc[0]['half_peak_to_peak'][d], wa)))
    add('| largest non-trivial multiplier | ' + ' | '.join(
        '%.5f%+.5fi' % tuple(sorted([m for m in c['floquet_multipliers']
                                     if abs(complex(*m) - 1) > 1e-6], key=lambda m: -abs(complex(*m)))[0])
        for c in cyc) + ' | |z| = %.5f (largest modulus other than the one closest to 1) | |' % (
        sorted(wl['floquet_moduli'], key=lambda m: abs(m - 1))[1:] and
        max(sorted(wl['floquet_moduli'], key=lambda m: abs(m - 1))[1:]) if wl else float('nan')))
    add('| multipliers outside | ' + ' | '.join(str(c['n_multipliers_outside']) for c in cyc) +
        ' | %s | |' % (wl['cycles'][0].get('unstable_multipliers') if wl and wl.get('cycles') else '-'))
    add('| stable | ' + ' | '.join(str(c['stable']) for c in cyc) + ' | %s | |' % (wl['stable'] if wl else '-'))
    add('')
    w25 = w('lc_20e5_H25.json') if key == '2000000' else None
    if w25:
        c = cyc[0]
        add('whirl with 25 harmonics (`limit-cycle --set P=20e5 --mu-factor 1.1 -H 25`) against AUTO #1:\n')
        add('| quantity | AUTO #1 | whirl -H 25 | rel |')
        add('|---|---|---|---|')
        add('| frequency (Hz) | %.7f | %.7f | %s |' % (c['frequency_hz'], w25['frequency_hz'], rel(c['frequency_hz'], w25['frequency_hz'])))
        for d in MAIN:
            add('| %s half p-p | %.6e | %.6e | %s |' % (d, c['half_peak_to_peak'][d], w25['half_peak_to_peak'][d],
                                                      rel(c['half_peak_to_peak'][d], w25['half_peak_to_peak'][d])))
        add('| largest multiplier modulus | %.5f | %.5f | %s |' % (max(c['floquet_moduli']), max(w25['floquet_moduli']),
                                                                  rel(max(c['floquet_moduli']), max(w25['floquet_moduli']))))
        add('')

# ------------------------------------------------------------------ branches
wb = {'1000000': w('branch_1e6.json'), '2000000': w('branch_2e6.json')}
wb25 = {'1000000': w('branch_1e6_H25.json'), '2000000': w('branch_2e6_H25.json')}


def nearest(lst, typ, mu):
    same = [x for x in lst if x['type'] == typ]
    near = min(same, key=lambda x: abs(x['mu'] - mu)) if same else None
    if near and abs(near['mu'] / mu - 1) > 1e-3:
        near = None
    return near

add('## 3. Bifurcations on the cycle branches (AUTO: NTST=150, NCOL=4, ISP=2)\n')
for key, lab in [('1000000', '10 bar'), ('2000000', '20 bar')]:
    b = A['branches'][key]
    add('### %s (mu0 = %.9f)\n' % (lab, b['mu0']))
    add('AUTO branch: %d points, start %s, mu range reached [%.6f, %.6f] (x mu0: [%.4f, %.4f]).\n' % (
        b['points'], b['first_step_direction'], b['mu_range_reached'][0], b['mu_range_reached'][1],
        b['mu_range_reached'][0] / b['mu0'], b['mu_range_reached'][1] / b['mu0']))
    add('AUTO labelled special points (LP, PD, TR located by AUTO):\n')
    add('| # | AUTO type | pt | mu | mu/mu0 | f (Hz) | critical multiplier | whirl (H=15) nearest same type within 0.1 %: mu | rel | whirl -H 25 | rel |')
    add('|---|---|---|---|---|---|---|---|---|---|---|')
    w25 = wb25[key]['bifurcations'] if wb25.get(key) else []
    wbi = wb[key]['bifurcations'] if wb.get(key) else []
    wmap = {'LP': 'fold', 'PD': 'period-doubling', 'TR': 'neimark-sacker'}
    k = 0
    for s in b['special_points']:
        if s['type'] not in ('LP', 'PD', 'TR'):
            continue
        k += 1
        same = [x for x in wbi if x['type'] == wmap[s['type']]]
        near = min(same, key=lambda x: abs(x['mu'] - s['mu'])) if same else None
        if near and abs(near['mu'] / s['mu'] - 1) > 1e-3:
            near = None          # nothing of that type within 0.1 % (beyond whirl's 400 points)
        cm = s.get('critical_multiplier')
        n25 = nearest(w25, wmap[s['type']], s['mu'])
        add('| %d | %s | %d | %.9f | %.6f | %.6f | %s | %s | %s | %s | %s |' % (
            k, s['type'], s['point'], s['mu'], s['mu_over_mu0'], s['frequency_hz'],
            '%.4f%+.4fi' % tuple(cm) if cm else '', '%.9f' % near['mu'] if near else '-',
            rel(s['mu'], near['mu']) if near else '',
            '%.9f' % n25['mu'] if n25 else '-', rel(s['mu'], n25['mu']) if n25 else ''))
    bis = A.get('bisect20', []) if key == '2000000' else []
    if bis:
        add('\nStability changes that AUTO does **not** label (its test function only watches the '
            'multiplier closest to the unit circle and ignores it when it is real positive, which is '
            'the case next to a fold), located here by bisection in mu on the count of multipliers '
            'outside the circle (AUTO continuation runs, same mesh):\n')
        add('| type | mu | mu/mu0 | f (Hz) | outside before -> after | AUTO labels met in the small-step bisection runs | whirl (H=15) nearest: mu | rel | whirl -H 25 | rel |')
        add('|---|---|---|---|---|---|---|---|---|---|')
        for e in bis:
            if 'mu' not in e:
                continue
            t = {'PD': 'period-doubling', 'TR': 'neimark-sacker'}.get(e['kind'])
            same = [x for x in wbi if x['type'] == t]
            near = min(same, key=lambda x: abs(x['mu'] - e['mu'])) if same else None
            if near and abs(near['mu'] / e['mu'] - 1) > 1e-3:
                near = None
            n25 = nearest(w25, t, e['mu'])
            labs = ', '.join('%s mu=%.9f' % (x[0], x[1]) for x in e.get('auto_labels_in_bisection_runs', []))
            add('| %s | %.9f | %.6f | %s | %s -> %s | %s | %s | %s | %s | %s |' % (
                e['kind'], e['mu'], e['mu_over_mu0'],
                '%.5f' % e['frequency_hz'] if 'frequency_hz' in e else '-',
                e['n_outside_before'], e['n_outside_after'], labs,
                '%.9f' % near['mu'] if near else '-', rel(e['mu'], near['mu']) if near else '',
                '%.9f' % n25['mu'] if n25 else '-', rel(e['mu'], n25['mu']) if n25 else ''))
    add('\nAll changes of the number of multipliers outside the unit circle between consecutive AUTO '
        'points (brackets; "LP/BP" entries without an AUTO label next to a fold are the '
        'tolerance 1e-5 of the count, the multiplier being 1 +- 1e-5 there):\n')
    add('| between pts | mu interval | n out | kind | AUTO label |')
    add('|---|---|---|---|---|')
    for e in b['stability_changes']:
        add('| %d-%d | [%.6f, %.6f] | %d -> %d | %s | %s |' % (
            e['between_points'][0], e['between_points'][1], e['mu_interval'][0], e['mu_interval'][1],
            e['n_outside_before'], e['n_outside_after'], e['kind'], ', '.join(e['auto_label'])))
    if wbi:
        add('\nwhirl `branch --to-factor 1.5` bifurcations (for reference):\n')
        add('| whirl type | mu | mu/mu0 | f (Hz) | multiplier |')
        add('|---|---|---|---|---|')
        for x in wbi:
            m = x.get('multiplier', [0, 0])
            add('| %s | %.9f | %.6f | %.5f | %.4f%+.4fi (abs %.4f) |' % (
                x['type'], x['mu'], x['factor'], x['frequency_hz'], m[0], m[1], abs(complex(*m))))
    add('')

# ------------------------------------------------------------------ GH
add('## 4. Generalised Hopf (Bautin) point\n')
wc = w('hopfcurve.json')
add('| | P (Pa) | mu | f (Hz) |')
add('|---|---|---|---|')
for g in A['hopf_curve']['generalized_hopf']:
    add('| AUTO GH | %.2f | %.11f | %.6f |' % (g['P'], g['mu'], g['frequency_hz']))
if wc:
    for g in wc['generalized_hopf']:
        gg = A['hopf_curve']['generalized_hopf'][0]
        add('| whirl hopf-curve | %.2f (rel %s) | %.11f (rel %s) | %.6f (rel %s) |' % (
            g['P'], rel(gg['P'], g['P']), g['mu'], rel(gg['mu'], g['mu']),
            g['frequency_hz'], rel(gg['frequency_hz'], g['frequency_hz'])))
for t in A['hopf_curve'].get('turning_points_in_mu', []):
    add('| AUTO: minimum of mu0 along the Hopf curve | %.2f | %.11f | %.6f |' % (t['P'], t['mu'], t['frequency_hz']))
add('')

# ------------------------------------------------------------------ fold of cycles
add('## 5. Fold-of-cycles curve (LP of cycles continued in (mu, P), AUTO ISW=2)\n')
fc = A['fold_of_cycles']['points']
wm = w('map_nonlinear.json')
wfold = wm.get('fold_of_cycles', []) if wm else []


def winterp(P):
    pts = sorted([(q['P'], q['mu']) for q in wfold if 'P' in q and 'mu' in q])
    for (p0, m0), (p1, m1) in zip(pts, pts[1:]):
        if p0 <= P <= p1 and p1 > p0:
            return m0 + (m1 - m0) * (P - p0) / (p1 - p0)
    return None


add('| P (Pa) | mu (AUTO) | period (s) | f (Hz) | max xs (m) | whirl fold-of-cycles mu (interpolated) | rel |')
add('|---|---|---|---|---|---|---|')
for q in fc:
    if not q['user_point']:
        continue
    wmu = winterp(q['P'])
    add('| %.0f | %.10f | %.9e | %.6f | %.4e | %s | %s |' % (
        q['P'], q['mu'], q['period_s'], q['frequency_hz'], q['max_xs_m'],
        '%.10f' % wmu if wmu else '-', rel(q['mu'], wmu) if wmu else ''))
if fc:
    lo = min(fc, key=lambda q: q['P'])
    add('\nClosest approach to the GH point reached by the AUTO fold curve: P = %.1f Pa, mu = %.10f, '
        'f = %.6f Hz (the curve ends at the GH point, where the cycle shrinks to the equilibrium).\n' % (
            lo['P'], lo['mu'], lo['frequency_hz']))

# ------------------------------------------------------------------ timing
add('## 6. Wall time\n')
t = A.get('timing', {})
add('10 bar branch from the Hopf point to 1.5 mu0 with Floquet multipliers (ISP=2):\n')
add('| AUTO setting | points | wall (s) | CPU (s) | PD labelled |')
add('|---|---|---|---|---|')
for k in ['reference_settings', 'NTST60_DSMAX0.05', 'NTST60_DSMAX0.2']:
    v = t.get(k)
    if not v:
        continue
    add('| %s | %s | %.1f | %.1f | %s |' % (
        v.get('settings', k), v.get('branch_10bar_points', v.get('points')),
        v.get('branch_10bar_wall_s', v.get('wall_s')), v.get('branch_10bar_cpu_s', v.get('cpu_s')),
        len(v['PD_mu']) if 'PD_mu' in v else 3))
if 'note' in t:
    add('\n' + t['note'])
wbt = w('branch_1e6.json')
if wbt:
    tt = wbt.get('timings', {})
    add('\nwhirl `branch --set P=1e6 --to-factor 1.5`: total %.2f s (of which branch %.2f s, Floquet %.2f s, '
        'time-integration checks %.2f s), measured under the same load; 8.9 s wall / 3.0 s user by /usr/bin/time.' % (
            tt.get('total_s', 0), tt.get('branch_s', 0), tt.get('floquet_s', 0), tt.get('checks_s', 0)))
add('')
open(OUT, 'w').write('\n'.join(L) + '\n')
print('wrote', OUT)
