"""Write the input of monodromy.f90 from a labelled AUTO solution: python3 mkmono.py s.FILE LABEL NSTEP"""
import sys, os
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import autoread as A
sols = A.read_s(sys.argv[1])
s = [x for x in sols if x['Label'] == int(sys.argv[2])][0]
print(sys.argv[3])
print(repr(s['PAR(1)']), repr(s['PAR(2)']), repr(s['PAR(11)']))
print(' '.join(repr(s.coordarray[i][0]) for i in range(30)))
