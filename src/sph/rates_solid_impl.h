/* Solid pair loop, compiled once per dimension (DIM = 1, 2, 3). Included by rates_solid.c (equations there).
   Per-particle data read by a pair are packed into one record per particle; stresses are stored divided by
   rho^2 and only their in-plane components (1, 3 or 6). */
/* L = M^-1, or the identity where the neighbourhood is degenerate (free corners, isolated particles) */
static void SPALL_FN(SpallInvertCorrection)(PetscReal M[DIM][DIM], PetscReal *L)
{
#if DIM == 1
  L[0] = M[0][0] != 0 ? 1.0 / M[0][0] : 1.0;
#elif DIM == 2
  const PetscReal det = M[0][0] * M[1][1] - M[0][1] * M[1][0];
  if (PetscAbsReal(det) > 1e-3) {
    L[0] = M[1][1] / det;
    L[1] = -M[0][1] / det;
    L[2] = -M[1][0] / det;
    L[3] = M[0][0] / det;
  } else {
    L[0] = L[3] = 1;
    L[1] = L[2] = 0;
  }
#else
  const PetscReal det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) + M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
  if (PetscAbsReal(det) > 1e-4) {
    L[0] = (M[1][1] * M[2][2] - M[1][2] * M[2][1]) / det;
    L[1] = (M[0][2] * M[2][1] - M[0][1] * M[2][2]) / det;
    L[2] = (M[0][1] * M[1][2] - M[0][2] * M[1][1]) / det;
    L[3] = (M[1][2] * M[2][0] - M[1][0] * M[2][2]) / det;
    L[4] = (M[0][0] * M[2][2] - M[0][2] * M[2][0]) / det;
    L[5] = (M[0][2] * M[1][0] - M[0][0] * M[1][2]) / det;
    L[6] = (M[1][0] * M[2][1] - M[1][1] * M[2][0]) / det;
    L[7] = (M[0][1] * M[2][0] - M[0][0] * M[2][1]) / det;
    L[8] = (M[0][0] * M[1][1] - M[0][1] * M[1][0]) / det;
  } else
    for (PetscInt a = 0; a < 9; a++) L[a] = (a % 4 == 0);
#endif
}

/* With -sph_kernel_correction_momentum the pair loop needs L_j of every neighbour: Lm of the owned particles in a
   pre-pass, then one ghost exchange (rates_solid.c). Lm sums over all neighbours, of any body and the rigid-wall
   images, unlike L of the velocity gradient (the own body only, whose velocities it differentiates): a body
   pressed against a wall or another body then has the Lm of a complete neighbourhood at the contact face, and a
   uniform pressure there stays in equilibrium (with the own-body L, the face is corrected as if free while the
   contact force is not, and a compressed block in a walled box started to move at 0.4 p/(rho c)).
   Axisymmetric: the weights of the ring velocity gradient, V_j = m_j/(rho_i r_i) with the signed ring mass m_j of
   the pair loop (the images across the axis carry -m), the same as for L; the energy equation's velocity gradient,
   -(1/(rho_i r_i)) sum_j m_j v_ij (x) Lm_i grad W, is then the corrected ring gradient, and on the lattice Lm = I/g
   (g the lattice factor), with which the ring divergence of a uniform stress balances the hoop force
   sigma_tt/(rho r) of weight 1. */
static PetscErrorCode SPALL_FN(SpallSPHCorrection)(SpallSim sim)
{
  SpallParticles  *P  = &sim->P;
  SpallNeighbours *nb = &sim->nb;
  const PetscInt   n  = P->n;
  const PetscReal *dw, *rr;
  SpallPairChunk   c;

  PetscFunctionBegin;
  PetscCall(SpallPairChunkCreate(sim, &c));
  dw = c.dw;
  rr = c.rr;
  for (PetscInt i0 = 0; i0 < n; i0 = c.i1) {
    PetscCall(SpallPairChunkInteracting(sim, i0, P->x, DIM, P->h, 1, PETSC_TRUE, &c));
    for (PetscInt i = i0; i < c.i1; i++) {
      PetscReal M[DIM][DIM];
#if AXI
      const PetscReal ri = PetscMax(PetscAbsReal(P->x[i * DIM]), 1e-12 * (sim->hi[0] - sim->lo[0])); /* the record's RAX */
#endif
      for (PetscInt a = 0; a < DIM; a++)
        for (PetscInt b = 0; b < DIM; b++) M[a][b] = 0;
      for (PetscInt k = c.start[i - i0]; k < c.start[i - i0 + 1]; k++) {
        const PetscInt j = c.j[k];
        PetscReal      hinv, hd, F, V, dx[DIM];
        hinv = 1.0 / (0.5 * (P->h[i] + P->h[j]));
        hd   = hinv * hinv;
        for (PetscInt d = 1; d < DIM; d++) hd *= hinv;
        F = dw[k] * hd / rr[k];
#if AXI
        V = SpallAxiRecordMass(sim, j) / (P->rho[i] * ri);
#else
        V = P->m[j] / P->rho[j];
#endif
        for (PetscInt d = 0; d < DIM; d++) dx[d] = P->x[i * DIM + d] - P->x[j * DIM + d];
        for (PetscInt a = 0; a < DIM; a++)
          for (PetscInt b = 0; b < DIM; b++) M[a][b] -= V * dx[a] * F * dx[b];
      }
      SPALL_FN(SpallInvertCorrection)
      (M, P->Lm + i * DIM * DIM);
#if AXI
      { /* the axis guard: for r < h, Lm = I/g, the uncorrected ring gradient (g the body's lattice factor, so that
           this is the lattice value of Lm); blended smoothly (w = 3s^2 - 2s^3, s = r/h - 1) into the corrected one
           up to r = 2h. Near the axis the particle's own image lies within the support and the signed ring weights
           V_j ~ r_j/r_i of M vary by O(h/r) across it: M cancels between the body and the images across the axis,
           and Lm becomes hypersensitive to the particles' positions (in the axisymmetric Taylor bar the axis
           particle at the impact corner had Lm ~ I until it moved from r = 0.28 to 0.23 dx, then eigenvalues 0.56
           and 3.0 within 0.1 us, and the corrected momentum ran away along the axis column: e = 9e18 J/kg at
           N = 16, t = 3.5 us). Guarding r < h/2 only (blend up to h: the first lattice column) was enough at N = 8
           to 16 with the cubic spline, not with Wendland C2 at N = 32 (the second column's corner particle went
           first, t = 2.7 us); a partial correction of the first column (w = 0.56) blew up at N = 16, t = 11 us.
           Lm stays one matrix per particle used by both partners of a pair, so the pairs stay antisymmetric
           (momentum and energy as without the guard). On the lattice at h = 1.3 dx: columns r = dx/2 (0.38 h) and
           1.5 dx (1.15 h, w = 0.06) uncorrected, 2.5 dx (1.92 h) w = 0.98. */
        const PetscReal q = ri / P->h[i];
        if (q < 2.0) {
          const PetscReal s = q <= 1.0 ? 0.0 : q - 1.0, w = s * s * (3.0 - 2.0 * s);
          const PetscReal u = (1.0 - w) / (P->body[i] >= 0 ? sim->body_axi_g[P->body[i]] : 1.0);
          PetscReal      *L = P->Lm + i * DIM * DIM;
          L[0]              = w * L[0] + u;
          L[1] *= w;
          L[2] *= w;
          L[3] = w * L[3] + u;
        }
      }
#endif
    }
  }
  PetscCall(SpallPairChunkDestroy(&c));
  PetscCall(PetscLogFlops(20.0 * nb->nnz));
  PetscFunctionReturn(0);
}

/* Contact normals (scenes with two or more groups of bodies), first pass: c_i = sum_{j of i's group} V_j grad_i W_ij,
   the gradient of the own group's colour function (Monaghan 1992 sec. 8), points from a surface particle into its body
   and is ~0 inside. Owned particles here; one ghost exchange follows, then SpallSPHContactSurface. */
static PetscErrorCode SPALL_FN(SpallSPHContactNormals)(SpallSim sim)
{
  SpallParticles  *P  = &sim->P;
  SpallNeighbours *nb = &sim->nb;
  const PetscInt   n  = P->n;
  const PetscReal *dw, *rr;
  SpallPairChunk   ch;

  PetscFunctionBegin;
  PetscCall(SpallPairChunkCreate(sim, &ch));
  dw = ch.dw;
  rr = ch.rr;
  PetscCall(PetscArrayzero(P->cn, (size_t)n * DIM)); /* read only in the rows P->crow (SpallSPHContactRows) */
  for (PetscInt r = 0; r < P->ncrow;) {
    PetscCall(SpallPairChunkInteractingRowSet(sim, P->crow, P->ncrow, &r, P->x, DIM, P->h, 1, PETSC_TRUE, &ch));
    for (PetscInt i = ch.i0; i < ch.i1; i++) {
      const PetscInt gi = sim->body_group[P->body[i]];
      PetscReal      c[DIM];
      for (PetscInt d = 0; d < DIM; d++) c[d] = 0;
      for (PetscInt k = ch.start[i - ch.i0]; k < ch.start[i - ch.i0 + 1]; k++) {
        const PetscInt j = ch.j[k];
        PetscReal      hinv, hd, F, V;
        if (P->body[j] < 0 || sim->body_group[P->body[j]] != gi) continue;
        hinv = 1.0 / (0.5 * (P->h[i] + P->h[j]));
        hd   = hinv * hinv;
        for (PetscInt d = 1; d < DIM; d++) hd *= hinv;
        F = dw[k] * hd / rr[k];
#if AXI
        V = P->m[j] / (P->rho[j] * SpallAxiSourceRadius(sim, j)); /* planar volume of the source */
#else
        V = P->m[j] / P->rho[j];
#endif
        for (PetscInt d = 0; d < DIM; d++) c[d] += V * F * (P->x[i * DIM + d] - P->x[j * DIM + d]);
      }
      for (PetscInt d = 0; d < DIM; d++) P->cn[i * DIM + d] = c[d];
    }
  }
  PetscCall(SpallPairChunkDestroy(&ch));
  PetscCall(PetscLogFlops(10.0 * nb->nnz));
  PetscFunctionReturn(0);
}

/* Contact normals, second pass: s_i = sum_k V_k W_ik (-c_k) over i's neighbours k of the bodies that are master to it
   (another group with more particles, the lower body index on a tie), the SPH interpolant at x_i of the master's
   outward colour gradient. A contact pair takes the normal of its master surface at the slave particle: n_ij =
   s_i/|s_i| when j is the master, -s_j/|s_j| when i is (so n_ji = -n_ij and the pair forces along it stay
   antisymmetric). It is zero inside the master, so the master's particles below its surface layer add nothing, and
   it averages the colour gradients of the ~2 h of master surface that the slave particle sees. Measured on a 10 x 4
   block sliding frictionless over 10 block lengths of a 3-row plate (tests/verification/test_contact_sliding.py),
   speed lost: 0.3 % with s_i; 6.8 % with the master particle's own -c_j (c_i - c_j below the surface layer), whose
   particle-to-particle scatter (|n_x| up to 0.01) turns the sliding speed into a spurious normal approach v.n:
   the contact viscosity then brakes the block, the contact density rate compresses the plate ahead of a tilted
   normal, and the block's front corner ploughs through the pairs with c_i - c_j (its own corner normal); 2.8 % with
   -c_j on the surface layer and s_i below it. One ghost exchange follows. */
static PetscErrorCode SPALL_FN(SpallSPHContactSurface)(SpallSim sim)
{
  SpallParticles  *P  = &sim->P;
  SpallNeighbours *nb = &sim->nb;
  const PetscInt   n  = P->n;
  const PetscReal *w;
  SpallPairChunk   ch;

  PetscFunctionBegin;
  PetscCall(SpallPairChunkCreate(sim, &ch));
  w = ch.w;
  /* a row outside P->crow has no neighbour of another group: its sum is empty (0) */
  PetscCall(PetscArrayzero(P->cs, (size_t)n * DIM));
  for (PetscInt r = 0; r < P->ncrow;) {
    /* the interacting pairs (q < kappa), r = 0 included: q, r and W exactly as over all listed pairs */
    PetscCall(SpallPairChunkInteractingRowSet(sim, P->crow, P->ncrow, &r, P->x, DIM, P->h, 1, PETSC_FALSE, &ch));
    for (PetscInt i = ch.i0; i < ch.i1; i++) {
      const PetscInt bi = P->body[i], gi = sim->body_group[bi];
      PetscReal      s[DIM];
      for (PetscInt d = 0; d < DIM; d++) s[d] = 0;
      for (PetscInt k = ch.start[i - ch.i0]; k < ch.start[i - ch.i0 + 1]; k++) {
        const PetscInt j = ch.j[k], bj = P->body[j];
        PetscReal      hinv, hd, V;
        if (bj < 0 || sim->body_group[bj] == gi || !SpallContactMaster_Private(sim, bj, bi)) continue;
        hinv = 1.0 / (0.5 * (P->h[i] + P->h[j]));
        hd   = hinv;
        for (PetscInt d = 1; d < DIM; d++) hd *= hinv;
#if AXI
        V = P->m[j] / (P->rho[j] * SpallAxiSourceRadius(sim, j)); /* planar volume of the source */
#else
        V = P->m[j] / P->rho[j];
#endif
        for (PetscInt d = 0; d < DIM; d++) s[d] -= V * w[k] * hd * P->cn[j * DIM + d];
      }
      for (PetscInt d = 0; d < DIM; d++) P->cs[i * DIM + d] = s[d];
    }
  }
  PetscCall(SpallPairChunkDestroy(&ch));
  PetscCall(PetscLogFlops(8.0 * nb->nnz));
  PetscFunctionReturn(0);
}

static PetscErrorCode SPALL_FN(SpallSPHRates_Solid)(SpallSim sim, SpallStateBlocks *R)
{
#if DIM == 1
  enum { NS = 1 };
  static const PetscInt cidx[1][1] = {{0}}, c6[1] = {0};
#elif DIM == 2
  enum { NS = 3 };
  static const PetscInt cidx[2][2] = {{0, 2}, {2, 1}}, c6[3] = {0, 1, 3};
#else
  enum { NS = 6 };
  static const PetscInt cidx[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}}, c6[6] = {0, 1, 2, 3, 4, 5};
#endif
#if AXI
  /* RM: mass per radian at the record's own (signed) radius, RMP: planar mass m / r of the source, RAX: |r| */
  enum { RX = 0,
         RV = DIM,
         RH = 2 * DIM,
         RM,
         RRHO,
         RP,
         RC,
         RE,
         RF,
         RPC,
         RGRP,
         RSTR,
         RSP,
         RDP,
         RSIG,
         RART = RSIG + NS,
         RMP  = RART + NS,
         RAX,
         RL };
#else
  enum { RX = 0,
         RV = DIM,
         RH = 2 * DIM,
         RM,
         RRHO,
         RP,
         RC,
         RE,
         RF,
         RPC,
         RGRP,
         RSTR,
         RSP,
         RDP,
         RSIG,
         RART = RSIG + NS,
         RL   = RART + NS,
         RMP  = RM };
#endif
  SpallParticles       *P  = &sim->P;
  SpallNeighbours      *nb = &sim->nb;
  const SpallSPHParams *sp = &sim->sph;
  const PetscInt        n = P->n, nt = P->n + P->ng;
  const PetscReal       alpha = sp->av_alpha, beta = sp->av_beta, eta2 = sp->av_eta * sp->av_eta;
  const PetscReal       acu = sp->ac_alpha, xs = sp->xsph, nart = sp->artstress_n, kpen = sp->contact_penalty, kwall = sp->wall_penalty, mu_f = sp->contact_friction;
  const PetscBool       acp = (PetscBool)(sp->ac_signal == SPALL_AC_SIGNAL_PRESSURE), art = (PetscBool)(P->Rart != NULL), corr = (PetscBool)(P->L != NULL);
  PetscBool             hasns = PETSC_FALSE; /* a no-slip face: its images' pair work goes to the particle */
  for (PetscInt d = 0; d < DIM; d++) hasns = (PetscBool)(hasns || sim->bc[d][0] == SPALL_BC_NOSLIP || sim->bc[d][1] == SPALL_BC_NOSLIP);
  const PetscBool corrm = (PetscBool)(P->Lm != NULL); /* Lm of all neighbours from the pre-pass */
  PetscReal      *w, *dw, *rr, *qd = NULL, *wd = NULL, *dwd = NULL, *rec, dtc = PETSC_MAX_REAL, dtf = PETSC_MAX_REAL, dtr = PETSC_MAX_REAL;
  PetscInt        ic = -1, jf = -1, ir = -1; /* arg-min of the time-step limits */
  PetscInt64      nint = 0;
  PetscInt       *work = NULL;
  SpallPairChunk  ch;

  PetscFunctionBegin;
  PetscCall(SpallScratchReal(sim, 0, (size_t)RL * (nt + 1), &rec)); /* persistent: no page faults per RHS */
  for (PetscInt i = 0; i < nt; i++) {
    PetscReal      *r    = rec + (size_t)RL * i;
    const PetscReal irh2 = 1.0 / (P->rho[i] * P->rho[i]);
    const PetscInt  b    = P->body[i];
    for (PetscInt d = 0; d < DIM; d++) {
      r[RX + d] = P->x[i * DIM + d];
      r[RV + d] = P->v[i * DIM + d];
    }
    r[RH]   = P->h[i];
    r[RM]   = P->m[i];
    r[RRHO] = P->rho[i];
    r[RP]   = P->p[i];
    r[RC]   = P->c[i];
    r[RE]   = P->e[i];
    r[RF]   = P->fbal ? P->fbal[i] : 1.0;
    r[RPC]  = (P->p[i] > 0 ? P->p[i] : 0.0) * irh2;
    r[RGRP] = b >= 0 ? (PetscReal)sim->body_group[b] : -1.0;
    r[RSTR] = sim->mat[P->mat[i]].strength ? 1.0 : 0.0;
    r[RSP]  = b >= 0 ? sim->body_spacing[b] : 0.0;
    r[RDP]  = DIM == 1 ? P->m[i] / P->rho[i] : (DIM == 2 ? PetscSqrtReal(P->m[i] / P->rho[i]) : PetscCbrtReal(P->m[i] / P->rho[i])); /* current spacing */
    for (PetscInt c = 0; c < NS; c++) {
      r[RSIG + c] = P->sigma[6 * i + c6[c]] * irh2;
      r[RART + c] = art ? P->Rart[6 * i + c6[c]] : 0.0;
    }
#if AXI
    { /* ring formulation (equations in rates_solid.c): masses m_src r / r_src (the images across the axis carry -m),
         stresses sigma / (rho^2 r), both with the record's signed radius r; RMP the planar mass m_src / r_src */
      /* only an image across the axis has a negative radius: an owned particle that has stepped over the axis
         (until the next rebuild reflects it) keeps a positive mass */
      const PetscBool img = (PetscBool)(i >= n && SpallImageAxis(sim->ghosts.image[i - n], 0) == SPALL_IMG_MIRROR_LO);
      const PetscReal rs = SpallAxiSourceRadius(sim, i), fl = 1e-12 * (sim->hi[0] - sim->lo[0]);
      const PetscReal rg = img ? -PetscMax(PetscAbsReal(r[RX]), fl) : PetscMax(PetscAbsReal(r[RX]), fl), irg = 1.0 / rg;
      r[RMP] = P->m[i] / rs;
      r[RM]  = r[RMP] * rg;
      r[RAX] = PetscAbsReal(rg);
      r[RDP] = PetscSqrtReal(r[RMP] / P->rho[i]);
      r[RPC] *= irg;
      for (PetscInt c = 0; c < NS; c++) {
        r[RSIG + c] *= irg;
        r[RART + c] *= irg;
      }
    }
#endif
  }
  PetscCall(SpallDecompWorkRows(sim, n, &work));
  PetscCall(SpallPairChunkCreate(sim, &ch));
  w  = ch.w;
  dw = ch.dw;
  rr = ch.rr;
  if (art) PetscCall(PetscMalloc3(ch.cap, &qd, ch.cap, &wd, ch.cap, &dwd));
  for (PetscInt i0 = 0; i0 < n;) { /* chunks of the interacting pairs, r and q as the records give them */
    PetscInt i1;
    PetscCall(SpallPairChunkInteracting(sim, i0, rec + RX, RL, rec + RH, RL, PETSC_TRUE, &ch));
    i1 = ch.i1;
    if (work) /* the work of each row, for -partition_weight pairs */
      for (PetscInt i = i0; i < i1; i++) work[i] = ch.start[i - i0 + 1] - ch.start[i - i0];
    if (art) {
      for (PetscInt i = i0; i < i1; i++) {
        const PetscReal *ri = rec + (size_t)RL * i;
        for (PetscInt k = ch.start[i - i0]; k < ch.start[i - i0 + 1]; k++) {
          const PetscReal *rj  = rec + (size_t)RL * ch.j[k];
          const PetscReal  hij = 0.5 * (ri[RH] + rj[RH]);
          qd[k]                = 0.5 * (ri[RSP] + (rj[RGRP] >= 0 ? rj[RSP] : ri[RSP])) / hij;
        }
      }
      PetscCall(SpallKernelEvaluate(sim->kernel, ch.start[i1 - i0], qd, wd, dwd));
    }
    if (corr) { /* Randles & Libersky (1996): L_i = (sum_j V_j (x_j - x_i) (x) grad_i W_ij)^-1 over the own group */
      for (PetscInt i = i0; i < i1; i++) {
        const PetscReal *ri = rec + (size_t)RL * i;
        PetscReal        M[DIM][DIM], *Li = P->L + i * DIM * DIM;
        for (PetscInt a = 0; a < DIM; a++)
          for (PetscInt b = 0; b < DIM; b++) M[a][b] = 0;
        for (PetscInt k = ch.start[i - i0]; k < ch.start[i - i0 + 1]; k++) {
          const PetscReal *rj = rec + (size_t)RL * ch.j[k];
          PetscReal        hinv, hd, F, V, dx[DIM];
          if (rj[RGRP] != ri[RGRP]) continue;
          hinv = 1.0 / (0.5 * (ri[RH] + rj[RH]));
          hd   = hinv * hinv;
          for (PetscInt d = 1; d < DIM; d++) hd *= hinv;
          F = dw[k] * hd / rr[k];
#if AXI
          V = rj[RM] / (ri[RRHO] * ri[RAX]);
#else
          V = rj[RM] / rj[RRHO];
#endif
          for (PetscInt d = 0; d < DIM; d++) dx[d] = ri[RX + d] - rj[RX + d];
          for (PetscInt a = 0; a < DIM; a++)
            for (PetscInt b = 0; b < DIM; b++) M[a][b] -= V * dx[a] * F * dx[b];
        }
        SPALL_FN(SpallInvertCorrection)
        (M, Li);
      }
    }
    for (PetscInt i = i0; i < i1; i++) {
      const PetscReal *ri   = rec + (size_t)RL * i;
      const PetscReal  rhoi = ri[RRHO], ci = ri[RC], ei = ri[RE], fi = ri[RF], hi = ri[RH], gi = ri[RGRP], stri = ri[RSTR];
      const PetscInt   bi    = P->body[i];
      const PetscReal  rho0i = sim->mat[P->mat[i]].density;
      PetscReal        acc[DIM], xsph[DIM], gv[DIM][DIM], drho = 0, de = 0, mumax = 0, a2 = 0, drho_plane;
      PetscReal        Ti[DIM][DIM], Tc[DIM][DIM];

      for (PetscInt a = 0; a < DIM; a++) {
        acc[a] = xsph[a] = 0;
        for (PetscInt b = 0; b < DIM; b++) {
          gv[a][b] = 0;
          Ti[a][b] = ri[RSIG + cidx[a][b]];
          Tc[a][b] = (a == b) ? -ri[RPC] : 0.0;
        }
      }
      for (PetscInt k = ch.start[i - i0]; k < ch.start[i - i0 + 1]; k++) {
        const PetscInt   j       = ch.j[k];
        const PetscReal *rj      = rec + (size_t)RL * j;
        const PetscReal  gj      = rj[RGRP];
        const PetscBool  contact = (PetscBool)(gi != gj && (stri > 0 || rj[RSTR] > 0 || gj < 0));
        PetscReal        hij, hinv, hd, F, dx[DIM], dv[DIM], gW[DIM], vdotr = 0, Pij = 0, vgrad = 0, fn = 0, wsym = rj[RM];
        PetscReal        nrm[DIM] = {0}, xn = 0, vnn = 0, Pv = 0, pw = 0;
        PetscBool        nsl = PETSC_FALSE;
        nint++;
        hij  = 0.5 * (hi + rj[RH]);
        hinv = 1.0 / hij;
        hd   = hinv * hinv;
        for (PetscInt d = 1; d < DIM; d++) hd *= hinv;
        F = dw[k] * hd / rr[k];
        for (PetscInt d = 0; d < DIM; d++) {
          dx[d] = ri[RX + d] - rj[RX + d];
          dv[d] = ri[RV + d] - rj[RV + d];
          gW[d] = F * dx[d];
          vdotr += dv[d] * dx[d];
        }
        if (hasns && j >= n) /* an image in a no-slip wall (bonded, at rest) */
          for (PetscInt d = 0; d < DIM; d++) {
            const PetscInt t = SpallImageAxis(sim->ghosts.image[j - n], d);
            if ((t == SPALL_IMG_MIRROR_LO || t == SPALL_IMG_MIRROR_HI) && sim->bc[d][t == SPALL_IMG_MIRROR_HI] == SPALL_BC_NOSLIP) nsl = PETSC_TRUE;
          }
        if (contact) {
          /* contact normal n (from j towards i): a rigid-wall image's is the normal of the wall(s) that mirrored it;
             between bodies that of the master surface (SpallSPHContactNormals); the pair direction where that is
             degenerate */
          PetscReal nn = 0;
          if (gj < 0) {
            const PetscInt code = sim->ghosts.image[j - n];
            for (PetscInt d = 0; d < DIM; d++) {
              const PetscInt t = SpallImageAxis(code, d);
              nrm[d]           = ((t == SPALL_IMG_MIRROR_LO || t == SPALL_IMG_MIRROR_HI) && sim->bc[d][t == SPALL_IMG_MIRROR_HI] == SPALL_BC_WALL) ? dx[d] : 0.0;
            }
          } else if (P->cn) { /* the master surface's normal at the slave particle (SpallSPHContactSurface) */
            const PetscBool  jm = SpallContactMaster_Private(sim, P->body[j], bi);
            const PetscReal *sv = P->cs + (jm ? i : j) * DIM;
            PetscReal        sm = 0, cm = 0;
            for (PetscInt d = 0; d < DIM; d++) sm += sv[d] * sv[d];
            if (sm * hij * hij > 1e-6) /* |s| h > 1e-3, a percent of its value at a slave particle on the surface */
              for (PetscInt d = 0; d < DIM; d++) nrm[d] = jm ? sv[d] : -sv[d];
            else { /* no master surface within reach of the slave particle: the master particle's own colour gradient,
                      or c_i - c_j where that lies below the surface layer */
              for (PetscInt d = 0; d < DIM; d++) {
                nrm[d] = jm ? -P->cn[j * DIM + d] : P->cn[i * DIM + d];
                cm += nrm[d] * nrm[d];
              }
              if (cm * hij * hij < 0.01)
                for (PetscInt d = 0; d < DIM; d++) nrm[d] = P->cn[i * DIM + d] - P->cn[j * DIM + d];
            }
          } else
            for (PetscInt d = 0; d < DIM; d++) nrm[d] = dx[d];
          for (PetscInt d = 0; d < DIM; d++) nn += nrm[d] * nrm[d];
          if (!(nn > 0)) {
            for (PetscInt d = 0; d < DIM; d++) nrm[d] = dx[d];
            nn = rr[k] * rr[k];
          }
          nn = 1.0 / PetscSqrtReal(nn);
          for (PetscInt d = 0; d < DIM; d++) {
            nrm[d] *= nn;
            xn += dx[d] * nrm[d];
            vnn += dv[d] * nrm[d];
          }
          /* contact viscosity on the normal approach only, along n: mu = h (v_ij.n)(x_ij.n)/(r^2 + eta^2 h^2); a
             tangential slide is not damped (with the pair-direction form the pairs ahead of a sliding particle
             approach and brake it: a block lost 25 % of its speed at mu = 0) */
          if (xn * vnn < 0) {
            const PetscReal mu   = hij * xn * vnn / (rr[k] * rr[k] + eta2 * hij * hij);
            const PetscReal cij  = 0.5 * (ci + rj[RC]);
            const PetscReal rhij = 0.5 * (rhoi + rj[RRHO]);
            const PetscReal fij  = 0.5 * (fi + rj[RF]);
            Pv                   = fij * (-alpha * cij * mu + beta * mu * mu) / rhij;
            mumax                = PetscMax(mumax, -mu);
          }
        } else if (vdotr < 0) {
          const PetscReal mu   = hij * vdotr / (rr[k] * rr[k] + eta2 * hij * hij);
          const PetscReal cij  = 0.5 * (ci + rj[RC]);
          const PetscReal rhij = 0.5 * (rhoi + rj[RRHO]);
          const PetscReal fij  = 0.5 * (fi + rj[RF]);
          Pij                  = fij * (-alpha * cij * mu + beta * mu * mu) / rhij;
          mumax                = PetscMax(mumax, -mu);
        }
#if AXI
        /* the axis: its images do not push back on the pressure of their source (r sigma is odd), so the wall
           repulsion keeps particles off the axis (none on the lattice, where the own image is one spacing away) */
        const PetscBool axim = (PetscBool)(rj[RM] < 0);
#else
        const PetscBool axim = PETSC_FALSE;
#endif
        if (contact || axim) { /* short-range repulsion between groups and from rigid walls */
          const PetscReal kp = (gj < 0 || axim) ? kwall : kpen;
          const PetscReal dp = 0.5 * (ri[RDP] + rj[RDP]);
          if (kp > 0 && rr[k] < dp) {
            const PetscReal rhij = 0.5 * (rhoi + rj[RRHO]), cij = 0.5 * (ci + rj[RC]), s = dp / rr[k];
            Pij += kp * cij * cij * (s * s * s * s - 1.0) / rhij;
          }
        }
#if AXI
        { /* viscous and penalty pressures act between rings with the symmetric pair weight m_j / rbar (momentum along z
             and energy conserved); Pij carries the sign of the record mass, which multiplies it below */
          const PetscReal rbar = 0.5 * (ri[RAX] + rj[RAX]);
          wsym                 = rj[RMP] * rj[RAX] / rbar;
          Pij *= (rj[RM] < 0 ? -1.0 : 1.0) / rbar;
          Pv *= (rj[RM] < 0 ? -1.0 : 1.0) / rbar;
        }
#endif
        for (PetscInt d = 0; d < DIM; d++) vgrad += dv[d] * gW[d];
        if (art) { /* f_ij^n, n = 4 by default */
          const PetscReal f = w[k] / wd[k];
          fn                = (nart == 4.0) ? (f * f) * (f * f) : PetscPowReal(f, nart);
        }
        {
          PetscReal ss = 0, sa = 0, pn = contact ? -(ri[RPC] + rj[RPC]) * F * xn : 0.0; /* normal part (friction) */
          if (contact && gj >= 0) {
            /* contact between bodies: the compressive pressures act along the contact normal only, -m_j (P_i (L_i grad W).n +
               P_j (L_j grad W).n) n with P = max(p, 0)/rho^2 (L = I without -sph_kernel_correction_momentum), so that a
               frictionless contact carries no tangential force (the pair-direction form pushes a sliding particle
               back off every lattice bump of the other surface); the pressure work and the density rate take the
               same normal projection (de_i = m_j P_i (v_ij.n)(L_i grad W.n), drho_i = m_j (v_ij.n)(grad W.n)), so the
               pair stays energy-exact and a body sliding past does not compress the particles it passes. The penalty,
               viscosity and artificial stress act as below. Rigid-wall images keep the pair direction: they move
               with their sources (no drag), and with it a uniform pressure stays in equilibrium in a walled corner. */
            PetscReal gin = F * xn, gjn = F * xn;
            if (corrm) {
              const PetscReal *Li = P->Lm + i * DIM * DIM, *Lj = P->Lm + j * DIM * DIM;
              gin = gjn = 0;
              for (PetscInt a = 0; a < DIM; a++)
                for (PetscInt b = 0; b < DIM; b++) {
                  gin += nrm[a] * Li[a * DIM + b] * gW[b];
                  gjn += nrm[a] * Lj[a * DIM + b] * gW[b];
                }
            }
            pn = -ri[RPC] * gin - rj[RPC] * gjn;
            ss = -ri[RPC] * vnn * gin;
            for (PetscInt a = 0; a < DIM; a++) {
              PetscReal s = pn * nrm[a] - Pij * gW[a];
              if (art)
                for (PetscInt b = 0; b < DIM; b++) {
                  const PetscReal ra = (ri[RART + cidx[a][b]] + rj[RART + cidx[a][b]]) * fn;
                  s += ra * gW[b];
                  sa += ra * dv[a] * gW[b];
                }
              acc[a] += rj[RM] * s;
              pw += rj[RM] * s * ri[RV + a];
            }
          } else if (corrm) { /* corrected stress divergence: (T_i L_i + T_j L_j) grad W; the viscosity and the artificial
                          stress keep grad W; de uses Lm_i grad W. Contact pairs (other bodies, rigid-wall images)
                          carry their pressure with the same weights, so that Lm_i (sum_j m_j grad W) + sum_j m_j Lm_j
                          grad W vanishes for a uniform pressure over a complete neighbourhood */
            const PetscReal *Li = P->Lm + i * DIM * DIM, *Lj = P->Lm + j * DIM * DIM;
            PetscReal        gi_[DIM], gj_[DIM];
            for (PetscInt a = 0; a < DIM; a++) {
              gi_[a] = gj_[a] = 0;
              for (PetscInt b = 0; b < DIM; b++) {
                gi_[a] += Li[a * DIM + b] * gW[b];
                gj_[a] += Lj[a * DIM + b] * gW[b];
              }
            }
            for (PetscInt a = 0; a < DIM; a++) {
              PetscReal s = -Pij * gW[a];
              for (PetscInt b = 0; b < DIM; b++) {
                const PetscReal ti = contact ? Tc[a][b] : Ti[a][b], tj = contact ? (a == b ? -rj[RPC] : 0.0) : rj[RSIG + cidx[a][b]];
                s += ti * gi_[b] + tj * gj_[b];
                ss += ti * dv[a] * gi_[b];
                if (art) {
                  const PetscReal ra = (ri[RART + cidx[a][b]] + rj[RART + cidx[a][b]]) * fn;
                  s += ra * gW[b];
                  sa += ra * dv[a] * gW[b];
                }
              }
              acc[a] += rj[RM] * s;
              pw += rj[RM] * s * ri[RV + a];
            }
          } else
            for (PetscInt a = 0; a < DIM; a++) {
              PetscReal s = 0;
              for (PetscInt b = 0; b < DIM; b++) {
                PetscReal tab, ti = contact ? Tc[a][b] : Ti[a][b];
                if (contact) tab = ti + (a == b ? -rj[RPC] : 0.0);
                else tab = ti + rj[RSIG + cidx[a][b]];
                if (a == b) tab -= Pij;
                if (art) {
                  const PetscReal ra = (ri[RART + cidx[a][b]] + rj[RART + cidx[a][b]]) * fn;
                  tab += ra;
                  sa += ra * dv[a] * gW[b];
                }
                s += tab * gW[b];
                ss += ti * dv[a] * gW[b];
              }
              acc[a] += rj[RM] * s;
              pw += rj[RM] * s * ri[RV + a];
            }
          if (Pv != 0) { /* the normal contact viscosity: a_i = -m_j Pi (grad W.n) n, heat m_j Pi/2 (grad W.n)(v_ij.n) */
            const PetscReal gWn = F * xn;
            for (PetscInt a = 0; a < DIM; a++) {
              acc[a] -= rj[RM] * Pv * gWn * nrm[a];
              pw -= rj[RM] * Pv * gWn * nrm[a] * ri[RV + a];
            }
            if (!nsl) de += rj[RM] * 0.5 * Pv * gWn * vnn;
          }
          if (contact && mu_f > 0) { /* Coulomb friction: |a_t| = mu |a_n| against the tangential relative velocity */
            PetscReal an, vn = vnn, vt[DIM], vtn = 0;
            an = rj[RM] * (pn - (Pij + Pv) * F * xn); /* normal acceleration along n: > 0 when repulsive */
            if (an > 0) {
              /* a rigid wall is at rest: the sliding velocity is the particle's own (its mirror image carries the
                 source's tangential velocity, which is not the wall's); between bodies it is v_i - v_j */
              const PetscBool wallpair = (PetscBool)(gj < 0);
              if (wallpair) {
                vn = 0;
                for (PetscInt d = 0; d < DIM; d++) vn += ri[RV + d] * nrm[d];
              }
              for (PetscInt d = 0; d < DIM; d++) {
                vt[d] = (wallpair ? ri[RV + d] : dv[d]) - vn * nrm[d];
                vtn += vt[d] * vt[d];
              }
              vtn = PetscSqrtReal(vtn);
              if (vtn > 0) {
                /* Coulomb law regularised near sticking over the sliding speed that the friction acceleration
                   builds up in one signal time h/c: the damping rate mu a_n/reg then stays below c/h, so an
                   explicit step (Courant < 1) cannot reverse the sliding direction (no chatter, no spurious heat) */
                const PetscReal cij = 0.5 * (ci + rj[RC]);
                const PetscReal reg = vtn + mu_f * an * hij / cij + 1e-6 * cij;
                for (PetscInt d = 0; d < DIM; d++) acc[d] -= mu_f * an * vt[d] / reg;
                /* frictional heat: half to each side of a body pair; all of it to the particle on a rigid wall, whose
                   friction force does work -mu a_n |v_t| on the particle alone */
                de += (wallpair ? 1.0 : 0.5) * mu_f * an * vtn * vtn / reg;
              }
            }
          }
          /* energy: -(sigma_i/rho_i^2) : (v_ij (x) grad W) + Pi/2 v_ij . grad W, and half the work of the symmetric
             artificial-stress pair force (so that total energy is conserved with it too) */
          /* a no-slip image stands for a wall at rest, which does no work: the whole work of the pair force on the
             particle goes to its heat, so that the energy is exact (the split above assumes that the partner
             receives the other half, which an image does not) */
          if (nsl) de -= pw;
          else de += rj[RM] * (-ss - 0.5 * sa + 0.5 * Pij * vgrad);
        }
        if (contact && gj >= 0) {
          /* the contact's density rate along the normal unloads a particle back to its material's reference density
             but cannot take it below: like the pressure, the contact transmits compression only, and a gap that
             opens must not expand the particles beside it (which, with h from the density, fed a runaway of a
             particle jetting along the other body's surface: the axisymmetric Nakamura scene) */
          const PetscReal dr = vnn * F * xn;
          if (dr > 0 || rhoi > rho0i) drho += rj[RM] * dr;
        } else drho += rj[RM] * vgrad;
        if (!contact) { /* velocity gradient from the own continuum */
          if (corr) {
#if AXI
            const PetscReal *L = P->L + i * DIM * DIM, V = rj[RM] / (rhoi * ri[RAX]);
#else
            const PetscReal *L = P->L + i * DIM * DIM, V = rj[RM] / rj[RRHO];
#endif
            PetscReal cg[DIM];
            for (PetscInt a = 0; a < DIM; a++) {
              cg[a] = 0;
              for (PetscInt b = 0; b < DIM; b++) cg[a] += L[a * DIM + b] * gW[b];
            }
            for (PetscInt a = 0; a < DIM; a++)
              for (PetscInt b = 0; b < DIM; b++) gv[a][b] -= V * dv[a] * cg[b];
          } else
            for (PetscInt a = 0; a < DIM; a++)
#if AXI /* the velocity gradient adjoint to the ring divergence: -(1/(rho_i r_i)) sum_j m_j v_ij (x) grad W */
              for (PetscInt b = 0; b < DIM; b++) gv[a][b] -= rj[RM] * dv[a] * gW[b] / (rhoi * ri[RAX]);
#else
              for (PetscInt b = 0; b < DIM; b++) gv[a][b] -= rj[RM] * dv[a] * gW[b] / rhoi;
#endif
        }
        if (acu > 0) {
          const PetscReal rhij = 0.5 * (rhoi + rj[RRHO]);
          const PetscReal vsig = acp ? PetscSqrtReal(PetscAbsReal(ri[RP] - rj[RP]) / rhij) : PetscAbsReal(vdotr) / rr[k];
          de += wsym * acu * vsig * (ei - rj[RE]) / rhij * (F * rr[k]);
        }
        if (xs > 0 && !contact) {
          const PetscReal Wij = w[k] * hd * hij, rhij = 0.5 * (rhoi + rj[RRHO]);
          for (PetscInt d = 0; d < DIM; d++) xsph[d] -= rj[RMP] / rhij * dv[d] * Wij;
        }
      }
      drho_plane = drho;
#if AXI
      { /* hoop terms: d(theta theta) = g v_r / r; dv_r/dt gets -g sigma_tt/(rho r), de/dt gets g sigma_tt v_r/(rho r) (the
           two cancel in the total energy), drho/dt = -rho (tr grad v + g v_r / r) with the ring gradient. g is the body's
           lattice factor of that gradient (SpallLatticeFactor_Private; 1 with the kernel correction), so that a uniform
           stress is in equilibrium and a homogeneous expansion isotropic on the lattice. */
        const PetscReal ri_ = ri[RAX], gr = corr ? 1.0 : sim->body_axi_g[bi], hoop = gr * ri[RV + 0] / ri_, stt = P->sigma[6 * i + 2];
        acc[0] -= gr * stt / (rhoi * ri_);
        de += stt * hoop / rhoi;
        drho /= ri_;
        drho_plane = drho;
        drho -= rhoi * hoop;
        P->hoop[i] = hoop;
      }
#endif
      if (sim->body[bi].prescribed) { /* driven particles: the velocity follows the prescription */
        const SpallBody *B = &sim->body[bi];
        for (PetscInt d = 0; d < DIM; d++) {
          acc[d]  = (B->ramp_time > 0 && sim->t_rhs < B->ramp_time) ? B->velocity[d] / B->ramp_time : 0.0;
          xsph[d] = 0;
        }
        if (B->has_omega) { /* prescribed rigid rotation about a fixed centre: a = omega x (omega x (x - c)) */
          PetscReal y[3] = {0, 0, 0}, wy[3];
          for (PetscInt d = 0; d < DIM; d++) y[d] = ri[RX + d] - B->rot_center[d];
          wy[0] = B->omega[1] * y[2] - B->omega[2] * y[1];
          wy[1] = B->omega[2] * y[0] - B->omega[0] * y[2];
          wy[2] = B->omega[0] * y[1] - B->omega[1] * y[0];
          acc[0] += B->omega[1] * wy[2] - B->omega[2] * wy[1];
          if (DIM > 1) acc[1] += B->omega[2] * wy[0] - B->omega[0] * wy[2];
          if (DIM > 2) acc[DIM - 1] += B->omega[0] * wy[1] - B->omega[1] * wy[0];
        }
      }
      for (PetscInt d = 0; d < DIM; d++) {
        R->v[i * DIM + d] = acc[d];
        R->x[i * DIM + d] = ri[RV + d] + xs * xsph[d];
        a2 += acc[d] * acc[d];
      }
      for (PetscInt a = 0; a < DIM; a++)
        for (PetscInt b = 0; b < DIM; b++) P->gradv[(i * DIM + a) * DIM + b] = gv[a][b];
      R->e[i] = de;
      if (R->rho) R->rho[i] = drho;
      if (R->h) R->h[i] = SpallSPHBoundHRate(&sim->sph, hi, -hi * drho_plane / (DIM * rhoi)); /* the kernel lives in the plane: h follows the area */
      P->mumax[i] = mumax;
      P->acc[i]   = PetscSqrtReal(a2);
      {
        const PetscReal cs = P->csig[i], den = cs + 1.2 * (alpha * cs + beta * mumax);
        /* arg-min of each limit, ties to the smallest global id (rank-invariant diagnosis) */
        if (den > 0 && SpallDtBetter(hi / den, P->id[i], dtc, ic < 0 ? SPALL_INT64_MAX : P->id[ic])) dtc = hi / den, ic = i;
        if (P->acc[i] > 0 && SpallDtBetter(PetscSqrtReal(hi / P->acc[i]), P->id[i], dtf, jf < 0 ? SPALL_INT64_MAX : P->id[jf])) dtf = PetscSqrtReal(hi / P->acc[i]), jf = i;
        if (drho != 0 && SpallDtBetter(rhoi / PetscAbsReal(drho), P->id[i], dtr, ir < 0 ? SPALL_INT64_MAX : P->id[ir])) dtr = rhoi / PetscAbsReal(drho), ir = i;
      }
    }
    i0 = i1;
  }
  PetscCall(SpallPairChunkDestroy(&ch));
  if (art) PetscCall(PetscFree3(qd, wd, dwd));
  sim->dt_courant_min = PetscMin(sim->dt_courant_min, dtc);
  sim->dt_force_min   = PetscMin(sim->dt_force_min, dtf);
  sim->dt_density_min = PetscMin(sim->dt_density_min, dtr);
  SpallDtRecordUpdate(sim, SPALL_DTLIM_COURANT, ic, dtc);
  SpallDtRecordUpdate(sim, SPALL_DTLIM_FORCE, jf, dtf);
  SpallDtRecordUpdate(sim, SPALL_DTLIM_DENSITY, ir, dtr);
  sim->npairs = nint;
  PetscCall(PetscLogFlops(150.0 * nb->nnz));
  PetscFunctionReturn(0);
}
