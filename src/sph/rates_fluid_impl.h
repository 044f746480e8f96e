/* Fluid pair loop, compiled once per dimension (DIM = 1, 2, 3) so that every loop over components unrolls.
   Included by rates.c (equations there). The data a pair reads of particle j are packed into one record per
   particle, so that a neighbour costs one or two cache lines instead of one per field. */
static PetscErrorCode SPALL_FN(SpallSPHRates_Fluid)(SpallSim sim, SpallStateBlocks *R)
{
  enum { RX = 0,
         RV = DIM,
         RH = 2 * DIM,
         RM,
         RRHO,
         RPR,
         RP,
         RC,
         RE,
         RF,
         RL };
  SpallParticles       *P  = &sim->P;
  SpallNeighbours      *nb = &sim->nb;
  const SpallSPHParams *sp = &sim->sph;
  const PetscInt        n = P->n, nt = P->n + P->ng;
  const PetscReal       alpha = sp->av_alpha, beta = sp->av_beta, eta2 = sp->av_eta * sp->av_eta;
  const PetscReal       acu = sp->ac_alpha, xs = sp->xsph;
  const PetscBool       acp = (PetscBool)(sp->ac_signal == SPALL_AC_SIGNAL_PRESSURE);
  const PetscBool       vol = (PetscBool)(sp->formulation == 1); /* -sph_formulation volume */
  PetscReal            *w, *dw, *rr, *rec, dtc = PETSC_MAX_REAL, dtf = PETSC_MAX_REAL, dtr = PETSC_MAX_REAL;
  PetscInt              ic = -1, jf = -1, ir = -1; /* arg-min of the time-step limits */
  PetscInt64            nint = 0;
  PetscInt             *work = NULL;
  SpallPairChunk        ch;

  PetscFunctionBegin;
  PetscCall(SpallScratchReal(sim, 0, (size_t)RL * (nt + 1), &rec)); /* persistent: no page faults per RHS */
  for (PetscInt i = 0; i < nt; i++) {
    PetscReal *r = rec + (size_t)RL * i;
    for (PetscInt d = 0; d < DIM; d++) {
      r[RX + d] = P->x[i * DIM + d];
      r[RV + d] = P->v[i * DIM + d];
    }
    r[RH]   = P->h[i];
    r[RM]   = P->m[i];
    r[RRHO] = P->rho[i];
    r[RPR]  = P->p[i] / (P->rho[i] * P->rho[i]);
    r[RP]   = P->p[i];
    r[RC]   = P->c[i];
    r[RE]   = P->e[i];
    r[RF]   = P->fbal ? P->fbal[i] : 1.0;
  }
  PetscCall(SpallDecompWorkRows(sim, n, &work));
  PetscCall(SpallPairChunkCreate(sim, &ch));
  w  = ch.w;
  dw = ch.dw;
  rr = ch.rr;
  for (PetscInt i0 = 0; i0 < n;) { /* chunks of the interacting pairs, r and q as the records give them */
    PetscInt i1;
    PetscCall(SpallPairChunkInteracting(sim, i0, rec + RX, RL, rec + RH, RL, PETSC_TRUE, &ch));
    i1 = ch.i1;
    if (work) /* the work of each row, for -partition_weight pairs */
      for (PetscInt i = i0; i < i1; i++) work[i] = ch.start[i - i0 + 1] - ch.start[i - i0];
    for (PetscInt i = i0; i < i1; i++) {
      const PetscReal *ri = rec + (size_t)RL * i;
      const PetscReal  Pi = ri[RPR], ci = ri[RC], rhoi = ri[RRHO], ei = ri[RE], fi = ri[RF], hi = ri[RH];
      PetscReal        acc[DIM], xsph[DIM], drho = 0, de = 0, mumax = 0, a2 = 0;

      for (PetscInt d = 0; d < DIM; d++) acc[d] = xsph[d] = 0;
      for (PetscInt k = ch.start[i - i0]; k < ch.start[i - i0 + 1]; k++) {
        const PetscReal *rj = rec + (size_t)RL * ch.j[k];
        PetscReal        hij, hinv, hd, F, dx[DIM], dv[DIM], vdotr = 0, Pij = 0, coef, vgrad;
        nint++;
        hij  = 0.5 * (hi + rj[RH]);
        hinv = 1.0 / hij;
        hd   = hinv * hinv;
        for (PetscInt d = 1; d < DIM; d++) hd *= hinv;
        F = dw[k] * hd / rr[k]; /* grad_i W_ij = F (x_i - x_j) */
        for (PetscInt d = 0; d < DIM; d++) {
          dx[d] = ri[RX + d] - rj[RX + d];
          dv[d] = ri[RV + d] - rj[RV + d];
          vdotr += dv[d] * dx[d];
        }
        if (vdotr < 0) {
          const PetscReal mu   = hij * vdotr / (rr[k] * rr[k] + eta2 * hij * hij);
          const PetscReal cij  = 0.5 * (ci + rj[RC]);
          const PetscReal rhij = 0.5 * (rhoi + rj[RRHO]);
          const PetscReal fij  = 0.5 * (fi + rj[RF]);
          Pij                  = fij * (-alpha * cij * mu + beta * mu * mu) / rhij;
          mumax                = PetscMax(mumax, -mu);
        }
        vgrad = F * vdotr;
        if (!vol) {
          coef = rj[RM] * ((Pi + rj[RPR]) + Pij) * F;
          drho += rj[RM] * vgrad;
          de += rj[RM] * (Pi + 0.5 * Pij) * vgrad;
        } else { /* (p_i + p_j)/(rho_i rho_j); drho_i = rho_i sum_j (m_j/rho_j) v_ij.grad W; de_i = sum_j m_j p_i/(rho_i rho_j) v_ij.grad W */
          const PetscReal irr = 1.0 / (rhoi * rj[RRHO]);
          coef                = rj[RM] * ((ri[RP] + rj[RP]) * irr + Pij) * F;
          drho += rhoi * rj[RM] / rj[RRHO] * vgrad;
          de += rj[RM] * (ri[RP] * irr + 0.5 * Pij) * vgrad;
        }
        for (PetscInt d = 0; d < DIM; d++) acc[d] -= coef * dx[d];
        if (acu > 0) {
          const PetscReal rhij = 0.5 * (rhoi + rj[RRHO]);
          const PetscReal vsig = acp ? PetscSqrtReal(PetscAbsReal(ri[RP] - rj[RP]) / rhij) : PetscAbsReal(vdotr) / rr[k];
          de += rj[RM] * acu * vsig * (ei - rj[RE]) / rhij * (F * rr[k]);
        }
        if (xs > 0) {
          const PetscReal Wij = w[k] * hd * hij, rhij = 0.5 * (rhoi + rj[RRHO]);
          for (PetscInt d = 0; d < DIM; d++) xsph[d] -= rj[RM] / rhij * dv[d] * Wij;
        }
      }
      for (PetscInt d = 0; d < DIM; d++) {
        R->v[i * DIM + d] = acc[d];
        R->x[i * DIM + d] = ri[RV + d] + xs * xsph[d];
        a2 += acc[d] * acc[d];
      }
      R->e[i] = de;
      if (R->rho) R->rho[i] = drho;
      if (R->h) R->h[i] = SpallSPHBoundHRate(sp, hi, -hi * drho / (DIM * rhoi)); /* Benz 1990: dh/dt = (h/d) div v */
      P->mumax[i] = mumax;
      P->acc[i]   = PetscSqrtReal(a2);
      {
        const PetscReal cs  = P->csig[i];
        const PetscReal den = cs + 1.2 * (alpha * cs + beta * mumax);
        /* arg-min of each limit, ties to the smallest global id (rank-invariant diagnosis) */
        if (den > 0 && SpallDtBetter(hi / den, P->id[i], dtc, ic < 0 ? SPALL_INT64_MAX : P->id[ic])) dtc = hi / den, ic = i;
        if (P->acc[i] > 0 && SpallDtBetter(PetscSqrtReal(hi / P->acc[i]), P->id[i], dtf, jf < 0 ? SPALL_INT64_MAX : P->id[jf])) dtf = PetscSqrtReal(hi / P->acc[i]), jf = i;
        if (drho != 0 && SpallDtBetter(rhoi / PetscAbsReal(drho), P->id[i], dtr, ir < 0 ? SPALL_INT64_MAX : P->id[ir])) dtr = rhoi / PetscAbsReal(drho), ir = i;
      }
    }
    i0 = i1;
  }
  PetscCall(SpallPairChunkDestroy(&ch));
  sim->dt_courant_min = PetscMin(sim->dt_courant_min, dtc);
  sim->dt_force_min   = PetscMin(sim->dt_force_min, dtf);
  sim->dt_density_min = PetscMin(sim->dt_density_min, dtr);
  SpallDtRecordUpdate(sim, SPALL_DTLIM_COURANT, ic, dtc);
  SpallDtRecordUpdate(sim, SPALL_DTLIM_FORCE, jf, dtf);
  SpallDtRecordUpdate(sim, SPALL_DTLIM_DENSITY, ir, dtr);
  sim->npairs = nint;
  PetscCall(PetscLogFlops(60.0 * nb->nnz));
  PetscFunctionReturn(0);
}
