!----------------------------------------------------------------------
! AUTO-07p user file: the 15-DOF rotor/stator brake "brake-sinou2004"
! exactly as defined by docs/model.md (+ docs/errata.md) of the repository and
! models/brake-sinou2004.toml.  Independent implementation (written from
! the spec, not from whirl's sources).
!
!   M q'' + C q' + (K_s + K_rod) q = F_hyd e_xs + Q_contact(q; mu)
!
! Scaled first-order form (30 states):
!   q_i = S_i y_i        S_i = 1e-4 m (displacements), 1e-3 rad (rotations)
!   t   = tau / WREF     WREF = 1000 rad/s
!   U(1:15) = y,  U(16:30) = dy/dtau
! so the AUTO period PAR(11) is in units of 1/WREF s:  T[s] = PAR(11)/1000.
!
! PAR(1) = mu (friction coefficient), PAR(2) = P (pressure, Pa).
! STPNT solves the static equilibrium by Newton at PAR(1), PAR(2).
! Contact integrals: tensor quadrature (4-pt Gauss-Legendre in r, 8-pt
! trapezoid in theta), exact for the integrands (degree <= 5 in r,
! trigonometric degree <= 4 in theta); Jacobian analytic (JAC=1).
!----------------------------------------------------------------------
MODULE brake_model
  IMPLICIT NONE
  INTEGER, PARAMETER :: ND = 15
  DOUBLE PRECISION, PARAMETER :: PI = 3.14159265358979323846D0
  DOUBLE PRECISION, PARAMETER :: WREF = 1000.D0
  ! geometry
  DOUBLE PRECISION, PARAMETER :: R_o=0.076D0, R_i=0.024D0, n_piston=6.D0, &
       R_po=0.015D0, R_pi=0.0075D0, d_e=0.01D0, R_e=0.064D0, alpha=0.005D0
  ! contact law
  DOUBLE PRECISION, PARAMETER :: K1=4.6D8, K2=4.8D11, K3=9.5D16
  ! inertias
  DOUBLE PRECISION, PARAMETER :: ms=5.D0, mr=5.D0, I_ths=0.28D0, I_pss=0.28D0, &
       I_phis=0.35D0, I_thr=0.35D0, I_psr=0.35D0, ma=67.5D0, mb=185.D0, &
       Ia=1.2D0, Ib=0.7D0
  ! stiffness
  DOUBLE PRECISION, PARAMETER :: K_ths=2.25D6, K_pss=2.25D6, K_as=3.3D8, &
       K_br=3.3D8, K_rr=1.2D7, K_thab=4.5D6, K_psab=4.5D6, K_yab=3.25D8, &
       K_zab=3.25D8, K_a11=1.8D9, K_a12=2.1D8, K_a22=4.3D7, K_b11=8.9D7, &
       K_b12=2.5D7, K_b22=9.6D6, K_rod=1.0D8
  ! damping
  DOUBLE PRECISION, PARAMETER :: C_xs=60.D0, C_xr=120.D0, C_phis=15.D0, &
       C_as=1200.D0, C_br=1500.D0, C_thab=1.D0, C_psab=1.D0, C_yab=1500.D0, &
       C_zab=1500.D0, C_a11=6900.D0, C_a22=2.D0, C_b11=6900.D0, C_b22=2.D0
  ! DOF indices
  INTEGER, PARAMETER :: IXS=1,ITHS=2,IPSS=3,IPHIS=4,IXR=5,ITHR=6,IPSR=7, &
       IYB=8,ITHB=9,IZB=10,IPSB=11,IYA=12,ITHA=13,IZA=14,IPSA=15

  DOUBLE PRECISION :: KM(ND,ND), CM(ND,ND), MASS(ND), SC(ND)
  DOUBLE PRECISION :: QR(32), QS(32), QC(32), QW(32)   ! quadrature points
  LOGICAL :: READY = .FALSE.

CONTAINS

  SUBROUTINE SETUP()
    DOUBLE PRECISION :: g(ND), xg(4), wg(4), rr, th, h, xscale
    INTEGER :: i, j, k, len_env, stat_env
    CHARACTER(LEN=64) :: env
    IF (READY) RETURN
    KM = 0.D0; CM = 0.D0
    MASS = (/ ms, I_ths, I_pss, I_phis, mr, I_thr, I_psr, mb, Ib, mb, Ib, &
              ma, Ia, ma, Ia /)
    SC = 1.D-3
    SC(IXS)=1.D-4; SC(IXR)=1.D-4; SC(IYB)=1.D-4; SC(IZB)=1.D-4
    SC(IYA)=1.D-4; SC(IZA)=1.D-4
    ! optional extra scale factor (environment BRAKE_SCALE, default 1).  Used
    ! only for the Hopf-curve run: AUTO's first Lyapunov coefficient (GH test
    ! function) uses finite differences with a step relative to max|U|; the
    ! model is a cubic polynomial in q, so central differences have no
    ! truncation error and a large physical step (large scale) only removes
    ! round-off noise.
    CALL GET_ENVIRONMENT_VARIABLE('BRAKE_SCALE', env, len_env, stat_env)
    IF (stat_env == 0 .AND. len_env > 0) THEN
       READ(env,*) xscale
       SC = SC*xscale
    END IF
    ! springs / dampers to ground
    CM(IXS,IXS) = CM(IXS,IXS) + C_xs
    KM(ITHS,ITHS) = KM(ITHS,ITHS) + K_ths
    KM(IPSS,IPSS) = KM(IPSS,IPSS) + K_pss
    CM(IPHIS,IPHIS) = CM(IPHIS,IPHIS) + C_phis
    KM(IXR,IXR) = KM(IXR,IXR) + K_rr
    CM(IXR,IXR) = CM(IXR,IXR) + C_xr
    ! two-DOF springs
    CALL PAIR(ITHS,ITHA,K_as,C_as)
    CALL PAIR(IPSS,IPSA,K_as,C_as)
    CALL PAIR(ITHR,ITHB,K_br,C_br)
    CALL PAIR(IPSR,IPSB,K_br,C_br)
    CALL PAIR(IYA,IYB,K_yab,C_yab)
    CALL PAIR(IZA,IZB,K_zab,C_zab)
    CALL PAIR(ITHA,ITHB,K_thab,C_thab)
    CALL PAIR(IPSA,IPSB,K_psab,C_psab)
    ! shaft bending blocks
    CALL BLOCK(IYB,ITHB,K_b11,K_b12,K_b22,C_b11,C_b22)
    CALL BLOCK(IZB,IPSB,K_b11,K_b12,K_b22,C_b11,C_b22)
    CALL BLOCK(IYA,ITHA,K_a11,K_a12,K_a22,C_a11,C_a22)
    CALL BLOCK(IZA,IPSA,K_a11,K_a12,K_a22,C_a11,C_a22)
    ! brake rod K_rod g g^T
    g = 0.D0
    g(IPHIS) = R_e*COS(alpha)
    g(IPSS)  = -d_e*COS(alpha)
    g(IXS)   = SIN(alpha)
    g(ITHS)  = -R_e*SIN(alpha)
    DO i = 1, ND
       DO j = 1, ND
          KM(i,j) = KM(i,j) + K_rod*g(i)*g(j)
       END DO
    END DO
    ! quadrature: 4-point Gauss-Legendre in r, 8-point trapezoid in theta
    xg = (/ -0.8611363115940526D0, -0.3399810435848563D0, &
             0.3399810435848563D0,  0.8611363115940526D0 /)
    wg = (/ 0.3478548451374538D0, 0.6521451548625461D0, &
            0.6521451548625461D0, 0.3478548451374538D0 /)
    h = 0.5D0*(R_o-R_i)
    k = 0
    DO i = 1, 4
       rr = 0.5D0*(R_o+R_i) + h*xg(i)
       DO j = 0, 7
          th = 2.D0*PI*j/8.D0
          k = k + 1
          QR(k) = rr
          QS(k) = rr*SIN(th)
          QC(k) = rr*COS(th)
          QW(k) = wg(i)*h*(2.D0*PI/8.D0)*rr      ! includes dA = r dr dtheta
       END DO
    END DO
    READY = .TRUE.
  END SUBROUTINE SETUP

  SUBROUTINE PAIR(i,j,k,c)
    INTEGER, INTENT(IN) :: i,j
    DOUBLE PRECISION, INTENT(IN) :: k,c
    KM(i,i)=KM(i,i)+k; KM(j,j)=KM(j,j)+k; KM(i,j)=KM(i,j)-k; KM(j,i)=KM(j,i)-k
    CM(i,i)=CM(i,i)+c; CM(j,j)=CM(j,j)+c; CM(i,j)=CM(i,j)-c; CM(j,i)=CM(j,i)-c
  END SUBROUTINE PAIR

  SUBROUTINE BLOCK(i,j,k11,k12,k22,c11,c22)
    INTEGER, INTENT(IN) :: i,j
    DOUBLE PRECISION, INTENT(IN) :: k11,k12,k22,c11,c22
    KM(i,i)=KM(i,i)+k11; KM(i,j)=KM(i,j)+k12; KM(j,i)=KM(j,i)+k12
    KM(j,j)=KM(j,j)+k22
    CM(i,i)=CM(i,i)+c11; CM(j,j)=CM(j,j)+c22
  END SUBROUTINE BLOCK

  ! generalised contact forces Q(q) (SI), their Jacobian dQ/dq and dQ/dmu
  SUBROUTINE CONTACT(qq, mu, FQ, DFQ, DFQMU)
    DOUBLE PRECISION, INTENT(IN) :: qq(ND), mu
    DOUBLE PRECISION, INTENT(OUT) :: FQ(ND), DFQ(ND,ND), DFQMU(ND)
    DOUBLE PRECISION :: a, b, c, x, N, Np, dx(6), w
    INTEGER :: k, i, j, idx(6)
    idx = (/ IXS, ITHS, IPSS, IXR, ITHR, IPSR /)
    a = qq(IXS)-qq(IXR); b = qq(ITHS)-qq(ITHR); c = qq(IPSS)-qq(IPSR)
    FQ = 0.D0; DFQ = 0.D0; DFQMU = 0.D0
    DO k = 1, 32
       x  = a - QS(k)*b - QC(k)*c
       N  = x*(K1 + x*(K2 + x*K3))
       Np = K1 + x*(2.D0*K2 + 3.D0*K3*x)
       w  = QW(k)
       dx = (/ 1.D0, -QS(k), -QC(k), -1.D0, QS(k), QC(k) /)
       DO i = 1, 6
          FQ(idx(i)) = FQ(idx(i)) - w*N*dx(i)
          DO j = 1, 6
             DFQ(idx(i),idx(j)) = DFQ(idx(i),idx(j)) - w*Np*dx(i)*dx(j)
          END DO
          DFQ(IPHIS,idx(i)) = DFQ(IPHIS,idx(i)) + mu*w*Np*QR(k)*dx(i)
       END DO
       FQ(IPHIS)    = FQ(IPHIS) + mu*w*N*QR(k)
       DFQMU(IPHIS) = DFQMU(IPHIS) + w*N*QR(k)
    END DO
  END SUBROUTINE CONTACT

  DOUBLE PRECISION FUNCTION FHYD(P)
    DOUBLE PRECISION, INTENT(IN) :: P
    FHYD = P*n_piston*PI*(R_po**2 - R_pi**2)
  END FUNCTION FHYD

  ! static equilibrium (SI) by Newton from q = 0
  SUBROUTINE EQUILIBRIUM(mu, P, q)
    DOUBLE PRECISION, INTENT(IN) :: mu, P
    DOUBLE PRECISION, INTENT(OUT) :: q(ND)
    DOUBLE PRECISION :: Q0(ND), DQ(ND,ND), DQMU(ND), RES(ND), AM(ND,ND), DEL(ND)
    INTEGER :: it
    CALL SETUP()
    q = 0.D0
    DO it = 1, 100
       CALL CONTACT(q, mu, Q0, DQ, DQMU)
       RES = MATMUL(KM,q) - Q0
       RES(IXS) = RES(IXS) - FHYD(P)
       AM = KM - DQ
       DEL = -RES
       CALL GAUSS(ND, AM, DEL)
       q = q + DEL
       IF (MAXVAL(ABS(DEL/SC)) < 1.D-14) EXIT
    END DO
  END SUBROUTINE EQUILIBRIUM

  SUBROUTINE GAUSS(n, A, b)      ! solve A x = b in place (partial pivoting)
    INTEGER, INTENT(IN) :: n
    DOUBLE PRECISION, INTENT(INOUT) :: A(n,n), b(n)
    DOUBLE PRECISION :: t, row(n)
    INTEGER :: i, k, p
    DO k = 1, n
       p = k - 1 + MAXLOC(ABS(A(k:n,k)),1)
       IF (p /= k) THEN
          row = A(k,:); A(k,:) = A(p,:); A(p,:) = row
          t = b(k); b(k) = b(p); b(p) = t
       END IF
       DO i = k+1, n
          t = A(i,k)/A(k,k)
          A(i,k:n) = A(i,k:n) - t*A(k,k:n)
          b(i) = b(i) - t*b(k)
       END DO
    END DO
    DO k = n, 1, -1
       b(k) = (b(k) - DOT_PRODUCT(A(k,k+1:n),b(k+1:n)))/A(k,k)
    END DO
  END SUBROUTINE GAUSS

END MODULE brake_model

!----------------------------------------------------------------------
SUBROUTINE FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)
  USE brake_model
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), IJAC
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,NDIM), DFDP(NDIM,*)
  DOUBLE PRECISION :: q(ND), v(ND), Q0(ND), DQ(ND,ND), DQMU(ND), acc(ND), fac
  DOUBLE PRECISION :: mu, P
  INTEGER :: i, j
  CALL SETUP()
  mu = PAR(1); P = PAR(2)
  q = SC*U(1:ND)
  v = SC*U(ND+1:2*ND)*WREF             ! dq/dt
  CALL CONTACT(q, mu, Q0, DQ, DQMU)
  acc = Q0 - MATMUL(KM,q) - MATMUL(CM,v)
  acc(IXS) = acc(IXS) + FHYD(P)
  F(1:ND) = U(ND+1:2*ND)
  DO i = 1, ND
     F(ND+i) = acc(i)/(MASS(i)*SC(i)*WREF**2)
  END DO
  IF (IJAC == 0) RETURN
  DFDU(1:NDIM,1:NDIM) = 0.D0
  DO i = 1, ND
     DFDU(i,ND+i) = 1.D0
     fac = 1.D0/(MASS(i)*SC(i)*WREF**2)
     DO j = 1, ND
        DFDU(ND+i,j)    = fac*(DQ(i,j) - KM(i,j))*SC(j)
        DFDU(ND+i,ND+j) = -fac*CM(i,j)*SC(j)*WREF
     END DO
  END DO
  IF (IJAC == 1) RETURN
  DFDP(1:NDIM,1) = 0.D0
  DFDP(1:NDIM,2) = 0.D0
  DO i = 1, ND
     DFDP(ND+i,1) = DQMU(i)/(MASS(i)*SC(i)*WREF**2)
  END DO
  DFDP(ND+IXS,2) = n_piston*PI*(R_po**2 - R_pi**2)/(MASS(IXS)*SC(IXS)*WREF**2)
END SUBROUTINE FUNC

!----------------------------------------------------------------------
SUBROUTINE STPNT(NDIM,U,PAR,T)
  USE brake_model
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: T
  DOUBLE PRECISION :: q(ND)
  ! Start point: mu = 0.3, P = 10 bar (the model file's values).  AUTO
  ! applies constants-file PAR overrides only after STPNT, so other pressures
  ! are reached by continuation in P (run 'eqP' in brake.auto).
  PAR(1) = 0.3D0
  PAR(2) = 1.0D6
  CALL EQUILIBRIUM(PAR(1), PAR(2), q)
  U(1:ND) = q/SC
  U(ND+1:2*ND) = 0.D0
END SUBROUTINE STPNT

SUBROUTINE BCND
END SUBROUTINE BCND
SUBROUTINE ICND
END SUBROUTINE ICND
SUBROUTINE FOPT
END SUBROUTINE FOPT
SUBROUTINE PVLS(NDIM,U,PAR)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: PAR(*)
END SUBROUTINE PVLS
