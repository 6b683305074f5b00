#!/bin/sh
# Reproduce the AUTO-07p reference for whirl issue 9 from an AUTO install.
#
#   AUTO_DIR=/path/to/auto-07p ./run.sh [WORKDIR]
#
# AUTO-07p: github.com/auto-07p/auto-07p, commit 44cc1c42a888179bdbd608a40613caee9cbc4675
# (0.9.4 development line), built with ./configure && make (gfortran 12).
# WORKDIR (default ./auto07p-work) receives one sub-directory per stage, so
# that no two AUTO runs share a directory.  Single-threaded (OMP_NUM_THREADS=1).
# Total CPU time: about 40 min on this machine (the 20 bar branch dominates).
# Then results.json and RESULTS.md are rewritten in this folder (RESULTS.md
# needs the whirl JSON outputs in ./whirl/, see README.md).
set -e
: "${AUTO_DIR:?set AUTO_DIR to the AUTO-07p directory}"
REF=$(cd "$(dirname "$0")" && pwd)
W=${1:-$PWD/auto07p-work}
export AUTO_DIR REFDIR="$REF" OMP_NUM_THREADS=1 PATH="$AUTO_DIR/bin:$PATH"
NICE="nice -n 10"
mkdir -p "$W"
stage() {  # stage NAME FILES... : fresh directory with the user file and constants
    d="$W/$1"; shift
    mkdir -p "$d"
    cp "$REF/brake.f90" "$REF"/c.brake.* "$d/"
    for f in "$@"; do cp "$f" "$d/"; done
    cd "$d"
}

# 1. equilibria and Hopf points (5, 10, 15, 20, 30 bar)
stage hopf
$NICE auto "$REF/hopf.auto" > log.txt 2>&1

# 2. Hopf curve in (mu, P) from 5 to 30 bar with the GH (Bautin) point
stage gh
BRAKE_SCALE=1e4 $NICE auto "$REF/gh.auto" > log.txt 2>&1

# 3. cycle branches at 10, 20 (to 1.5 mu0 / NMX) and 15 bar (to 1.1 mu0)
stage po "$W"/hopf/[bsd].hb10 "$W"/hopf/[bsd].hb15 "$W"/hopf/[bsd].hb20
$NICE auto "$REF/branches.auto" > log.txt 2>&1

# 4. every cycle at 1.1 mu0 recomputed with NTST=300
stage refine "$W"/po/[bsd].po10 "$W"/po/[bsd].po15 "$W"/po/[bsd].po20
$NICE auto "$REF/refine.auto" > log.txt 2>&1

# 4b. mesh check: LP / PD / TR labels located again with NTST=300
stage reloc "$W"/po/[bsd].po10 "$W"/po/[bsd].po20
$NICE auto "$REF/relocate.auto" > log.txt 2>&1

# 5. fold-of-cycles curve from the first fold of the 20 bar branch
stage lpc "$W"/po/[bsd].po20
$NICE auto "$REF/lpc.auto" > log.txt 2>&1

# 6. stability changes on the 20 bar branch that AUTO does not label: bisection
stage bis "$W"/hopf/[bsd].hb20
python3 "$REF/post.py" "$W" "$W/partial.json" --events20 events20.json
$NICE auto "$REF/bisect20.auto" > log.txt 2>&1

# 7. independent Floquet check: monodromy matrix by RK4 integration of the
#    variational equation along the 20 bar cycles at 1.1 mu0
stage floq
gfortran -O2 -fopenmp -o mono brake.f90 "$REF/monodromy.f90" $(ls "$AUTO_DIR"/lib/*.o | grep -v main.o)
for f in "$W"/refine/b.po20_uz*_fine "$W"/refine/b.po15_uz*_fine "$W"/refine/b.po10_uz4_fine; do
    t=$(basename "$f" | sed 's/^b\.//')
    lab=$(awk '$1!=0 && $3==-4 {print $4; exit}' "$f")
    python3 "$REF/mkmono.py" "$W/refine/s.$t" "$lab" 20000 > "in.$t"
    $NICE ./mono < "in.$t" > "out.$t"
done

# 8. timing of the 10 bar branch alone (ISP=2, same constants as stage 3)
stage timing "$W"/hopf/[bsd].hb10
$NICE auto "$REF/timing.auto" > log.txt 2>&1
$NICE auto "$REF/timing_mid.auto" > log_mid.txt 2>&1
$NICE auto "$REF/timing_fast.auto" > log_fast.txt 2>&1

cd "$REF"
python3 "$REF/post.py" "$W" "$REF/results.json"
if [ -d "$REF/whirl" ]; then python3 "$REF/compare.py" "$REF/results.json" "$REF/whirl" "$REF/RESULTS.md"; fi
