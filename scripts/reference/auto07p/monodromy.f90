! Independent check of AUTO's Floquet multipliers: integrate the variational
! equation Phi' = T J(y) Phi along the cycle (RK4, NSTEP steps on [0,1]) from
! the AUTO orbit point at t = 0, and print the eigenvalues of Phi(1).
! Input on stdin: NSTEP, then PAR(1) PAR(2) PAR(11), then the 30 states.
! Build: gfortran brake.f90 monodromy.f90 $AUTO_DIR/lib/*.o (for DGEEV).
PROGRAM MONODROMY
  IMPLICIT NONE
  INTEGER, PARAMETER :: N = 30
  DOUBLE PRECISION :: U(N), PAR(36), PHI(N,N), H, T
  DOUBLE PRECISION :: K1(N), K2(N), K3(N), K4(N), P1(N,N), P2(N,N), P3(N,N), P4(N,N)
  DOUBLE PRECISION :: WR(N), WI(N), VL(1,1), VR(1,1), WORK(10*N), A(N,N), U0(N)
  INTEGER :: NSTEP, I, INFO, J
  PAR = 0.D0
  READ(*,*) NSTEP
  READ(*,*) PAR(1), PAR(2), PAR(11)
  READ(*,*) (U(I), I = 1, N)
  U0 = U
  PHI = 0.D0
  DO I = 1, N
     PHI(I,I) = 1.D0
  END DO
  H = 1.D0/NSTEP
  T = PAR(11)
  DO J = 1, NSTEP
     CALL RHS(U, PHI, K1, P1)
     CALL RHS(U + 0.5D0*H*K1, PHI + 0.5D0*H*P1, K2, P2)
     CALL RHS(U + 0.5D0*H*K2, PHI + 0.5D0*H*P2, K3, P3)
     CALL RHS(U + H*K3, PHI + H*P3, K4, P4)
     U = U + H*(K1 + 2*K2 + 2*K3 + K4)/6.D0
     PHI = PHI + H*(P1 + 2*P2 + 2*P3 + P4)/6.D0
  END DO
  WRITE(*,'(A,ES12.4)') 'closure |U(1)-U(0)|_inf = ', MAXVAL(ABS(U - U0))
  A = PHI
  CALL DGEEV('N', 'N', N, A, N, WR, WI, VL, 1, VR, 1, WORK, 10*N, INFO)
  DO I = 1, N
     WRITE(*,'(3ES22.13)') WR(I), WI(I), SQRT(WR(I)**2 + WI(I)**2)
  END DO
CONTAINS
  SUBROUTINE RHS(Y, PH, F, PF)
    DOUBLE PRECISION, INTENT(IN) :: Y(N), PH(N,N)
    DOUBLE PRECISION, INTENT(OUT) :: F(N), PF(N,N)
    DOUBLE PRECISION :: DFDU(N,N), DFDP(N,2)
    INTEGER :: ICP(2)
    ICP = (/ 1, 11 /)
    CALL FUNC(N, Y, ICP, PAR, 1, F, DFDU, DFDP)
    F = T*F
    PF = T*MATMUL(DFDU, PH)
  END SUBROUTINE RHS
END PROGRAM MONODROMY
