/* Deviatoric stress with the Jaumann rate, common to all strength models (Libersky et al. 1993, eq. 8;
   Benz & Asphaug 1994 eq. 6):
       dS/dt = 2G (eps_dot - tr(eps_dot) I/3) + Omega S + S Omega^T,
       eps_dot = (grad v + grad v^T)/2,  Omega = (grad v - grad v^T)/2,  (grad v)_ab = dv_a/dx_b.
   (The seed notes observe that Luna's thesis writes the rotation terms with wrong indices; with the definitions
   above a rigid rotation v = w x x gives dS/dt = Omega S - S Omega, i.e. S co-rotates and its invariants stay
   constant; tests/verification checks this.)
   Plasticity by radial return (Wilkins 1964): if the von Mises stress sqrt(3/2 S:S) exceeds the flow stress Y,
   S is scaled back onto the yield surface and the plastic strain grows by (sigma_vm - Y)/(3G). The RHS uses the
   returned stress of its stage; the accepted state is returned after every step (SpallStrengthPostStep).
   The flow stress uses the equivalent strain rate sqrt(2/3 e':e') of the last RHS stage of the previous step, a
   particle field ("strain_rate") updated once per step, so that results do not depend on the output schedule. */
#include <spall/private/simimpl.h>

static inline PetscReal SpallSDotS(const PetscReal S[6])
{
  return S[0] * S[0] + S[1] * S[1] + S[2] * S[2] + 2.0 * (S[3] * S[3] + S[4] * S[4] + S[5] * S[5]);
}

/* Eigen-decomposition of a symmetric 3x3 matrix (cyclic Jacobi): A = Q diag(lam) Q^T */
static void SpallSymEig3(const PetscReal S[6], PetscReal lam[3], PetscReal Q[3][3])
{
  PetscReal A[3][3] = {
      {S[0], S[3], S[4]},
      {S[3], S[1], S[5]},
      {S[4], S[5], S[2]}};
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++) Q[i][j] = (i == j);
  for (int sweep = 0; sweep < 50; sweep++) {
    PetscReal off = A[0][1] * A[0][1] + A[0][2] * A[0][2] + A[1][2] * A[1][2];
    if (off <= 1e-30 * (A[0][0] * A[0][0] + A[1][1] * A[1][1] + A[2][2] * A[2][2]) || off == 0) break;
    for (int p = 0; p < 2; p++)
      for (int q = p + 1; q < 3; q++) {
        PetscReal theta, t, c, s;
        if (A[p][q] == 0) continue;
        theta = (A[q][q] - A[p][p]) / (2 * A[p][q]);
        t     = (theta >= 0 ? 1.0 : -1.0) / (PetscAbsReal(theta) + PetscSqrtReal(theta * theta + 1));
        c     = 1 / PetscSqrtReal(t * t + 1);
        s     = t * c;
        for (int k = 0; k < 3; k++) { /* A <- J^T A J */
          PetscReal akp = A[k][p], akq = A[k][q];
          A[k][p] = c * akp - s * akq;
          A[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; k++) {
          PetscReal apk = A[p][k], aqk = A[q][k];
          A[p][k] = c * apk - s * aqk;
          A[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; k++) {
          PetscReal qkp = Q[k][p], qkq = Q[k][q];
          Q[k][p] = c * qkp - s * qkq;
          Q[k][q] = s * qkp + c * qkq;
        }
      }
  }
  for (int i = 0; i < 3; i++) lam[i] = A[i][i];
}

/* Monaghan (2000) / Gray, Monaghan & Swift (2001) eq. 25-26 artificial stress: in the principal frame
   R'_kk = -eps sigma'_kk / rho^2 where sigma'_kk > 0 (tension), 0 otherwise; rotated back. */
static void SpallArtificialStress(PetscInt dim, PetscReal eps, const PetscReal sig[6], PetscReal rho, PetscReal R[6])
{
  PetscReal lam[3], Q[3][3], Rp[3];
  PetscReal s[6] = {sig[0], sig[1], sig[2], sig[3], sig[4], sig[5]};

  if (dim < 3) { /* only the in-plane (or axial) part moves particles */
    s[2] = 0;
    s[4] = 0;
    s[5] = 0;
    if (dim < 2) {
      s[1] = 0;
      s[3] = 0;
    }
  }
  SpallSymEig3(s, lam, Q);
  for (int k = 0; k < 3; k++) Rp[k] = lam[k] > 0 ? -eps * lam[k] / (rho * rho) : 0.0;
  {
    const int ia[6] = {0, 1, 2, 0, 0, 1}, ib[6] = {0, 1, 2, 1, 2, 2};
    for (int c = 0; c < 6; c++) {
      PetscReal v = 0;
      for (int k = 0; k < 3; k++) v += Q[ia[c]][k] * Rp[k] * Q[ib[c]][k];
      R[c] = v;
    }
  }
}

/* sigma = -p I + S* for the owned particles (S* = S returned onto the yield surface), and the artificial stress */
PetscErrorCode SpallStrengthAssembleStress(SpallSim sim)
{
  SpallParticles *P   = &sim->P;
  const PetscInt  dim = sim->dim;
  PetscReal      *edot, *T;

  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(SPALL_Strength, 0, 0, 0, 0));
  PetscCall(DMSwarmGetField(sim->sw, "strain_rate", NULL, NULL, (void **)&edot));
  PetscCall(PetscMalloc1(sim->nlocal + 1, &T));
  for (PetscInt k = 0; k < sim->nmat; k++) {
    const PetscInt s = sim->mat_start[k], e = sim->mat_start[k + 1];
    SpallStrength  str = sim->mat[k].strength;
    if (str && str->plastic) {
      PetscCall(SpallStrengthTemperature(str, e - s, P->e + s, T + s));
      PetscCall(SpallStrengthYield(str, e - s, P->epsp + s, edot + s, T + s, P->Y + s));
      for (PetscInt i = s; i < e; i++) {
        PetscReal *S = P->S + 6 * i, J = PetscSqrtReal(1.5 * SpallSDotS(S));
        if (J > P->Y[i]) {
          const PetscReal f = P->Y[i] / J;
          for (PetscInt c = 0; c < 6; c++) S[c] *= f;
        }
      }
    } else if (!str)
      for (PetscInt i = s; i < e; i++)
        for (PetscInt c = 0; c < 6; c++) P->S[6 * i + c] = 0;
    for (PetscInt i = s; i < e; i++) {
      PetscReal *sg = P->sigma + 6 * i;
      for (PetscInt c = 0; c < 6; c++) sg[c] = P->S[6 * i + c];
      sg[0] -= P->p[i];
      sg[1] -= P->p[i];
      sg[2] -= P->p[i];
    }
    if (sim->mat[k].damage) PetscCall(SpallDamageApply(sim, s, e));
  }
  if (P->Rart)
    for (PetscInt i = 0; i < sim->nlocal; i++) SpallArtificialStress(dim, sim->sph.artstress_eps, P->sigma + 6 * i, P->rho[i], P->Rart + 6 * i);
  PetscCall(PetscFree(T));
  PetscCall(DMSwarmRestoreField(sim->sw, "strain_rate", NULL, NULL, (void **)&edot));
  PetscCall(PetscLogEventEnd(SPALL_Strength, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* dS/dt from the velocity gradient of the rate pass (P->gradv, dim x dim), per material; the equivalent strain
   rate of this stage goes to P->epsdot. */
PetscErrorCode SpallStrengthRates(SpallSim sim, SpallStateBlocks *R)
{
  SpallParticles *P   = &sim->P;
  const PetscInt  dim = sim->dim;

  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(SPALL_Strength, 0, 0, 0, 0));
  for (PetscInt k = 0; k < sim->nmat; k++) {
    const PetscInt s = sim->mat_start[k], e = sim->mat_start[k + 1];
    SpallStrength  str = sim->mat[k].strength;
    if (!str) {
      for (PetscInt i = s; i < e; i++) {
        for (PetscInt c = 0; c < 6; c++) R->S[6 * i + c] = 0;
        P->epsdot[i] = 0;
      }
      continue;
    }
    for (PetscInt i = s; i < e; i++) {
      const PetscReal *g       = P->gradv + i * dim * dim;
      const PetscReal *Sv      = P->S + 6 * i;
      PetscReal        L[3][3] = {{0}}, ed[3][3], W[3][3], S[3][3], dS[3][3], tr, dev2 = 0;
      const PetscReal  twoG = 2.0 * str->G;
      for (PetscInt a = 0; a < dim; a++)
        for (PetscInt b = 0; b < dim; b++) L[a][b] = g[a * dim + b];
      if (P->hoop) L[2][2] = P->hoop[i]; /* axisymmetric: d(theta theta) = v_r / r */
      S[0][0] = Sv[0];
      S[1][1] = Sv[1];
      S[2][2] = Sv[2];
      S[0][1] = S[1][0] = Sv[3];
      S[0][2] = S[2][0] = Sv[4];
      S[1][2] = S[2][1] = Sv[5];
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
          ed[a][b] = 0.5 * (L[a][b] + L[b][a]);
          W[a][b]  = 0.5 * (L[a][b] - L[b][a]);
        }
      tr = ed[0][0] + ed[1][1] + ed[2][2];
      for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
          PetscReal       ws  = 0;
          const PetscReal dev = ed[a][b] - (a == b ? tr / 3.0 : 0.0);
          for (int c = 0; c < 3; c++) ws += W[a][c] * S[c][b] + S[a][c] * W[b][c]; /* Omega S + S Omega^T */
          dS[a][b] = twoG * dev + ws;
          dev2 += dev * dev;
        }
      R->S[6 * i + 0] = dS[0][0];
      R->S[6 * i + 1] = dS[1][1];
      R->S[6 * i + 2] = dS[2][2];
      R->S[6 * i + 3] = dS[0][1];
      R->S[6 * i + 4] = dS[0][2];
      R->S[6 * i + 5] = dS[1][2];
      P->epsdot[i]    = PetscSqrtReal(2.0 / 3.0 * dev2);
    }
  }
  if (R->epsp)
    for (PetscInt i = 0; i < sim->nlocal; i++) R->epsp[i] = 0; /* plastic strain grows in the post-step return */
  PetscCall(PetscLogEventEnd(SPALL_Strength, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* After an accepted step: radial return of the state, plastic strain increment, strain-rate field update.
   *modified tells the caller that X changed (TSRestartStep needed for FSAL schemes). */
PetscErrorCode SpallStrengthPostStep(SpallSim sim, PetscReal dt, PetscBool *modified)
{
  SpallParticles  *P = &sim->P;
  PetscScalar     *x;
  SpallStateBlocks S;
  PetscReal       *edot, *T, *Y;
  const PetscInt   n = sim->nlocal;

  PetscFunctionBegin;
  *modified = PETSC_FALSE;
  if (!sim->has_strength) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(SPALL_Strength, 0, 0, 0, 0));
  PetscCall(VecGetArray(sim->X, &x));
  PetscCall(SpallStateBlocksGet(sim, x, &S));
  PetscCall(DMSwarmGetField(sim->sw, "strain_rate", NULL, NULL, (void **)&edot));
  PetscCall(PetscMalloc2(n + 1, &T, n + 1, &Y));
  for (PetscInt k = 0; k < sim->nmat; k++) {
    const PetscInt s = sim->mat_start[k], e = sim->mat_start[k + 1];
    SpallStrength  str = sim->mat[k].strength;
    if (!str || !str->plastic) continue;
    *modified = PETSC_TRUE;
    PetscCall(SpallStrengthTemperature(str, e - s, S.e + s, T + s));
    PetscCall(SpallStrengthYield(str, e - s, S.epsp + s, edot + s, T + s, Y + s));
    for (PetscInt i = s; i < e; i++) {
      PetscReal *Si = S.S + 6 * i, J = PetscSqrtReal(1.5 * SpallSDotS(Si)), depsp = 0;
      if (str->rate_consistent && str->hardening && dt > 0) {
        /* Consistent return of the rate-dependent yield: the plastic increment d solves
             J - 3 G d = Y(eps_p + d, d/dt, T)      (Simo & Hughes 1998, sec. 3.3 and 3.7, with the JC rate term)
           so that the flow stress sees the plastic strain rate of THIS step, not the previous one's
           (-strain_rate_measure consistent). The lagged rate (plastic) is an explicit fixed-point iteration
           Y_n+1 = Y(d_n/dt) with d_n = (J - Y_n)/(3G) whose gain Y C/(3 G epsdot_p dt) is >> 1 at hydrocode steps
           (JC copper, 1e4/s, dt 2e-8 s: ~300), so it does not converge in dt (examples/taylor_bar/README.md,
           "One-factor study"). f(d) = J - 3Gd - Y is
           strictly decreasing; f(0) > 0 iff the static yield (rate below the reference) is exceeded; bracket
           [0, (J - Y(eps_p, 0))/(3G)], Illinois false position to a relative 1e-12 of the bracket. */
        const PetscReal zero = 0, ep0 = S.epsp[i];
        PetscReal       y0;
        PetscCall(SpallStrengthYield(str, 1, &ep0, &zero, T + i, &y0));
        if (J > y0) {
          PetscReal a = 0, fa = J - y0, b = (J - y0) / (3.0 * str->G), fb, d = b, fd;
          {
            const PetscReal ep = ep0 + b, rt = b / dt;
            PetscReal       yb;
            PetscCall(SpallStrengthYield(str, 1, &ep, &rt, T + i, &yb));
            fb = J - 3.0 * str->G * b - yb;
          }
          if (fb < 0) {
            int side = 0;
            for (int it = 0; it < 100 && b - a > 1e-12 * (J - y0) / (3.0 * str->G); it++) {
              PetscReal yd, epd, rtd;
              d   = (a * fb - b * fa) / (fb - fa);
              epd = ep0 + d;
              rtd = d / dt;
              PetscCall(SpallStrengthYield(str, 1, &epd, &rtd, T + i, &yd));
              fd = J - 3.0 * str->G * d - yd;
              if (fd == 0) break;
              if (fd > 0) {
                a  = d;
                fa = fd;
                if (side == 1) fb *= 0.5;
                side = 1;
              } else {
                b  = d;
                fb = fd;
                if (side == -1) fa *= 0.5;
                side = -1;
              }
            }
          } else d = b; /* no hardening and no rate term: the ordinary radial return */
          depsp = d;
          {
            const PetscReal f = (J - 3.0 * str->G * d) / J;
            for (PetscInt c = 0; c < 6; c++) Si[c] *= f;
          }
          S.epsp[i] += depsp;
        }
      } else if (J > Y[i]) {
        const PetscReal f = Y[i] / J;
        for (PetscInt c = 0; c < 6; c++) Si[c] *= f;
        depsp = (J - Y[i]) / (3.0 * str->G);
        S.epsp[i] += depsp;
      }
      /* the rate the next step's yield stress sees: equivalent plastic strain rate of this step (JC's epsdot_p) */
      if (str->rate_plastic) P->epsdot[i] = dt > 0 ? depsp / dt : 0.0;
    }
  }
  for (PetscInt i = 0; i < n; i++) edot[i] = P->epsdot[i];
  PetscCall(PetscFree2(T, Y));
  PetscCall(DMSwarmRestoreField(sim->sw, "strain_rate", NULL, NULL, (void **)&edot));
  PetscCall(VecRestoreArray(sim->X, &x));
  PetscCall(PetscLogEventEnd(SPALL_Strength, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* von Mises stress of the state for output */
PetscErrorCode SpallStrengthVonMises(SpallSim sim, PetscReal vm[])
{
  const PetscScalar *x;
  SpallStateBlocks   S;

  PetscFunctionBegin;
  PetscCall(VecGetArrayRead(sim->X, &x));
  PetscCall(SpallStateBlocksGet(sim, (PetscScalar *)x, &S));
  for (PetscInt i = 0; i < sim->nlocal; i++) {
    const PetscReal f = S.D ? 1.0 - S.D[i] * S.D[i] * S.D[i] : 1.0; /* the stress the particle carries: (1 - D) S */
    vm[i]             = f * PetscSqrtReal(1.5 * SpallSDotS(S.S + 6 * i));
  }
  PetscCall(VecRestoreArrayRead(sim->X, &x));
  PetscFunctionReturn(0);
}
