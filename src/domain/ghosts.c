/* Ghost particles: copies of the neighbours owned by other ranks, plus periodic and mirror images.
   Built at every neighbour-list rebuild by the owners: particle j (search radius R_j) goes to rank q, as image T,
   when T(x_j) is within (R_j + Rmax_c)/2 of a cell c of q, Rmax_c being the largest search radius in c. A pair
   interacts when r < (R_i + R_j)/2, so this catches every pair. The receive side is one PetscSF (roots: owned
   particles, leaves: ghost slots), refreshed before every RHS with PetscSFBcast, exchanging only the fields that
   the active physics reads; the image transform (shift, mirror of vectors and tensors) is applied on arrival. */
#include <spall/private/simimpl.h>

PETSC_EXTERN PetscErrorCode SpallDecompCellIndex(SpallSim, const PetscInt64[], PetscInt *);
PETSC_EXTERN PetscErrorCode SpallDecompCellKeyOf(const PetscInt64[], PetscInt64 *);

static inline PetscBool SpallBCIsMirror(SpallBCType t)
{
  return (PetscBool)(t == SPALL_BC_SYMMETRY || t == SPALL_BC_WALL || t == SPALL_BC_NOSLIP);
}

typedef struct {
  PetscInt    index, image;
  PetscMPIInt rank;
} SpallGhostItem;

static int SpallGhostItemCompare(const void *a, const void *b)
{
  const SpallGhostItem *x = (const SpallGhostItem *)a, *y = (const SpallGhostItem *)b;
  if (x->rank != y->rank) return x->rank < y->rank ? -1 : 1;
  if (x->index != y->index) return x->index < y->index ? -1 : 1;
  return x->image < y->image ? -1 : (x->image > y->image);
}

/* Apply image code to a position */
static inline void SpallImagePosition(SpallSim sim, PetscInt code, const PetscReal x[], PetscReal y[])
{
  for (PetscInt d = 0; d < sim->dim; d++) {
    switch (SpallImageAxis(code, d)) {
    case SPALL_IMG_SHIFT_PLUS:
      y[d] = x[d] + (sim->hi[d] - sim->lo[d]);
      break;
    case SPALL_IMG_SHIFT_MINUS:
      y[d] = x[d] - (sim->hi[d] - sim->lo[d]);
      break;
    case SPALL_IMG_MIRROR_LO:
      y[d] = 2 * sim->lo[d] - x[d];
      break;
    case SPALL_IMG_MIRROR_HI:
      y[d] = 2 * sim->hi[d] - x[d];
      break;
    default:
      y[d] = x[d];
    }
  }
}

PetscErrorCode SpallGhostsBuild(SpallSim sim)
{
  SpallGhosts    *G   = &sim->ghosts;
  SpallDecomp    *dc  = &sim->decomp;
  const PetscInt  dim = sim->dim, n = sim->nlocal;
  PetscReal      *x, *h, *sk;
  SpallGhostItem *send  = NULL;
  PetscInt        nsend = 0, capsend = 0;
  PetscMPIInt    *scount, *rcount, *sdispl, *rdispl, nrecv;
  PetscInt       *sbuf, *rbuf;
  PetscSFNode    *remote;

  SpallHash  interior = {0};
  PetscInt64 W, lastcc[3] = {0, 0, 0};
  PetscInt   lastst = -1;

  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(SPALL_GhostBuild, 0, 0, 0, 0));
  {
    PetscReal emin = dc->edge[0];
    for (PetscInt d = 1; d < dim; d++) emin = PetscMin(emin, dc->edge[d]);
    W = (PetscInt64)PetscCeilReal(dc->rmax_global / emin);
  }
  PetscCall(SpallHashReserveExternal(&interior, 1024));
  PetscCall(DMSwarmGetField(sim->sw, "position", NULL, NULL, (void **)&x));
  PetscCall(DMSwarmGetField(sim->sw, "smoothing_length", NULL, NULL, (void **)&h));
  PetscCall(DMSwarmGetField(sim->sw, "skin", NULL, NULL, (void **)&sk));
  for (PetscInt i = 0; i < n; i++) {
    const PetscReal Ri      = SpallSearchRadiusOf(sim, h[i], sk[i]); /* per-particle Verlet skin */
    const PetscReal reach   = 0.5 * (Ri + dc->rmax_global);
    PetscInt        nopt[3] = {1, 1, 1}, opt[3][3], ncomb = 1;
    PetscInt        first = nsend;

    for (PetscInt d = 0; d < dim; d++) {
      const PetscReal xd = x[i * dim + d];
      opt[d][0]          = SPALL_IMG_NONE;
      if (sim->periodic[d]) {
        if (xd - sim->lo[d] < reach) opt[d][nopt[d]++] = SPALL_IMG_SHIFT_PLUS;
        if (sim->hi[d] - xd < reach) opt[d][nopt[d]++] = SPALL_IMG_SHIFT_MINUS;
      } else {
        if (SpallBCIsMirror(sim->bc[d][0]) && xd - sim->lo[d] < reach) opt[d][nopt[d]++] = SPALL_IMG_MIRROR_LO;
        if (SpallBCIsMirror(sim->bc[d][1]) && sim->hi[d] - xd < reach) opt[d][nopt[d]++] = SPALL_IMG_MIRROR_HI;
      }
      ncomb *= nopt[d];
    }
    for (PetscInt cmb = 0; cmb < ncomb; cmb++) {
      PetscInt   code = 0, t = cmb;
      PetscReal  y[3]   = {0, 0, 0};
      PetscInt64 clo[3] = {0, 0, 0}, chi[3] = {0, 0, 0}, c[3];
      PetscBool  done = PETSC_FALSE;
      for (PetscInt d = 0; d < dim; d++) {
        code |= opt[d][t % nopt[d]] << (3 * d);
        t /= nopt[d];
      }
      if (code == SPALL_IMG_NONE) { /* interior cells (every cell within reach is ours or empty) send nothing */
        PetscInt64 cc[3] = {0, 0, 0}, key;
        PetscInt   st;
        for (PetscInt d = 0; d < dim; d++) cc[d] = (PetscInt64)PetscFloorReal((x[i * dim + d] - dc->origin[d]) / dc->edge[d]);
        if (lastst > 0 && cc[0] == lastcc[0] && cc[1] == lastcc[1] && cc[2] == lastcc[2]) st = lastst; /* the cell of the previous particle */
        else {
          PetscCall(SpallDecompCellKeyOf(cc, &key)); /* exact key: the cache must not alias cells */
          st = SpallHashFind(&interior, key);
        }
        if (st < 0) {
          PetscInt64 b[3] = {0, 0, 0}, cn[3];
          PetscBool  in   = PETSC_TRUE;
          for (b[2] = (dim > 2 ? -W : 0); b[2] <= (dim > 2 ? W : 0) && in; b[2]++)
            for (b[1] = (dim > 1 ? -W : 0); b[1] <= (dim > 1 ? W : 0) && in; b[1]++)
              for (b[0] = -W; b[0] <= W && in; b[0]++) {
                PetscInt kc;
                for (PetscInt d = 0; d < 3; d++) cn[d] = cc[d] + b[d];
                PetscCall(SpallDecompCellIndex(sim, cn, &kc));
                if (kc >= 0 && dc->count[kc] > 0 && dc->owner[kc] != sim->rank) in = PETSC_FALSE;
              }
          st = in ? 1 : 2;
          if (2 * (interior.n + 1) > interior.cap) { /* grow: rebuild from scratch is fine, it is a cache */
            const PetscInt cap = interior.cap;
            PetscCall(SpallHashDestroy(&interior));
            PetscCall(SpallHashReserveExternal(&interior, PetscMax(cap, 64))); /* room for cap entries: 2x the old */
          }
          PetscCall(SpallHashInsert(&interior, key, st));
        }
        lastst = st;
        for (PetscInt d = 0; d < 3; d++) lastcc[d] = cc[d];
        if (st == 1) continue;
      }
      SpallImagePosition(sim, code, x + i * dim, y);
      for (PetscInt d = 0; d < dim; d++) {
        clo[d] = (PetscInt64)PetscFloorReal((y[d] - reach - dc->origin[d]) / dc->edge[d]);
        chi[d] = (PetscInt64)PetscFloorReal((y[d] + reach - dc->origin[d]) / dc->edge[d]);
        if (sim->periodic[d]) {
          clo[d] = PetscMax(clo[d], 0);
          chi[d] = PetscMin(chi[d], dc->nper[d] - 1);
        }
      }
      /* the cells within reach of the image: the distance to the box of a cell against the largest radius first
         (no look-up), then against the cell's own; on one rank every cell is ours, so the first hit settles it */
      for (c[2] = clo[2]; c[2] <= chi[2] && !done; c[2]++)
        for (c[1] = clo[1]; c[1] <= chi[1] && !done; c[1]++)
          for (c[0] = clo[0]; c[0] <= chi[0] && !done; c[0]++) {
            PetscInt  k;
            PetscReal d2 = 0, lim;
            for (PetscInt d = 0; d < dim; d++) {
              const PetscReal a = dc->origin[d] + c[d] * dc->edge[d], b = a + dc->edge[d];
              if (y[d] < a) d2 += SpallSqr(a - y[d]);
              else if (y[d] > b) d2 += SpallSqr(y[d] - b);
            }
            if (d2 >= reach * reach) continue; /* reach = (R_i + the largest R)/2 >= lim below */
            PetscCall(SpallDecompCellIndex(sim, c, &k));
            if (k < 0 || dc->count[k] == 0) continue;
            if (dc->owner[k] == sim->rank && code == SPALL_IMG_NONE) continue;
            lim = 0.5 * (Ri + dc->rmax[k]);
            if (d2 >= lim * lim) continue;
            {
              PetscBool dup = PETSC_FALSE;
              for (PetscInt q = first; q < nsend; q++)
                if (send[q].rank == dc->owner[k] && send[q].image == code) dup = PETSC_TRUE;
              if (dup) continue;
            }
            if (nsend == capsend) {
              capsend = 2 * capsend + 1024;
              PetscCall(PetscRealloc(sizeof(SpallGhostItem) * capsend, &send));
            }
            send[nsend].index = i;
            send[nsend].image = code;
            send[nsend].rank  = dc->owner[k];
            nsend++;
            if (sim->size == 1) done = PETSC_TRUE;
          }
    }
  }
  PetscCall(DMSwarmRestoreField(sim->sw, "skin", NULL, NULL, (void **)&sk));
  PetscCall(DMSwarmRestoreField(sim->sw, "smoothing_length", NULL, NULL, (void **)&h));
  PetscCall(DMSwarmRestoreField(sim->sw, "position", NULL, NULL, (void **)&x));
  PetscCall(SpallHashDestroy(&interior));
  SpallSortNearlySorted(send, nsend, sizeof(SpallGhostItem), SpallGhostItemCompare); /* generated in index order */

  /* who receives what: counts, then (index, image) pairs */
  PetscCall(PetscCalloc4(sim->size, &scount, sim->size, &rcount, sim->size + 1, &sdispl, sim->size + 1, &rdispl));
  for (PetscInt q = 0; q < nsend; q++) scount[send[q].rank] += 2;
  PetscCallMPI(MPI_Alltoall(scount, 1, MPI_INT, rcount, 1, MPI_INT, sim->comm));
  for (PetscMPIInt r = 0; r < sim->size; r++) {
    sdispl[r + 1] = sdispl[r] + scount[r];
    rdispl[r + 1] = rdispl[r] + rcount[r];
  }
  nrecv = rdispl[sim->size];
  PetscCall(PetscMalloc2(2 * nsend + 1, &sbuf, nrecv + 1, &rbuf));
  for (PetscInt q = 0; q < nsend; q++) {
    sbuf[2 * q]     = send[q].index;
    sbuf[2 * q + 1] = send[q].image;
  }
  PetscCallMPI(MPI_Alltoallv(sbuf, scount, sdispl, MPIU_INT, rbuf, rcount, rdispl, MPIU_INT, sim->comm));
  PetscCall(PetscFree(send));

  G->ng = nrecv / 2;
  PetscCall(PetscFree(G->image));
  PetscCall(PetscMalloc1(G->ng + 1, &G->image));
  PetscCall(PetscMalloc1(G->ng + 1, &remote));
  for (PetscMPIInt r = 0, g = 0; r < sim->size; r++)
    for (PetscMPIInt q = rdispl[r]; q < rdispl[r + 1]; q += 2, g++) {
      remote[g].rank  = r;
      remote[g].index = rbuf[q];
      G->image[g]     = rbuf[q + 1];
    }
  G->nremote  = (nrecv - rcount[sim->rank]) / 2;
  G->nsources = 0;
  for (PetscMPIInt r = 0; r < sim->size; r++) G->nsources += (r != sim->rank && rcount[r] > 0);
  PetscCall(PetscFree2(sbuf, rbuf));
  PetscCall(PetscFree4(scount, rcount, sdispl, rdispl));
  PetscCall(PetscSFDestroy(&G->sf));
  PetscCall(PetscSFCreate(sim->comm, &G->sf));
  PetscCall(PetscSFSetGraph(G->sf, n, G->ng, NULL, PETSC_COPY_VALUES, remote, PETSC_OWN_POINTER));
  PetscCall(PetscSFSetUp(G->sf));
  PetscCall(PetscLogEventEnd(SPALL_GhostBuild, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* Transform ghost values of one field according to the image codes */
static void SpallGhostTransform_Private(SpallSim sim, const SpallExchangeItem *it)
{
  const PetscInt  dim = sim->dim, n = sim->P.n, ng = sim->ghosts.ng, bs = it->bs;
  const PetscInt *img = sim->ghosts.image;

  if (it->kind == SPALL_FIELD_SCALAR) return;
  for (PetscInt g = 0; g < ng; g++) {
    PetscReal *a    = it->data + (size_t)(n + g) * bs;
    PetscInt   code = img[g];
    if (!code) continue;
    if (it->position) {
      SpallImagePosition(sim, code, a, a);
      continue;
    }
    for (PetscInt d = 0; d < dim; d++) {
      PetscInt t = SpallImageAxis(code, d);
      if (t != SPALL_IMG_MIRROR_LO && t != SPALL_IMG_MIRROR_HI) continue;
      if (it->kind == SPALL_FIELD_DIRECTION) a[d] = -a[d]; /* a geometric direction mirrors at every mirror */
      else if (it->kind == SPALL_FIELD_VECTOR) {
        const SpallBCType bc = sim->bc[d][t == SPALL_IMG_MIRROR_HI];
        if (bc == SPALL_BC_NOSLIP)
          for (PetscInt e = 0; e < dim; e++) a[e] = -a[e];
        else a[d] = -a[d];
      } else if (it->kind == SPALL_FIELD_MATRIX) { /* R A R: the entries with exactly one index along the normal flip */
        for (PetscInt e = 0; e < dim; e++)
          if (e != d) {
            a[d * dim + e] = -a[d * dim + e];
            a[e * dim + d] = -a[e * dim + d];
          }
      } else if (it->kind == SPALL_FIELD_TENSOR && sim->bc[d][t == SPALL_IMG_MIRROR_HI] != SPALL_BC_NOSLIP) {
        /* xx,yy,zz,xy,xz,yz: R S R with R = I - 2 n n^T (a no-slip image, v' = -v, keeps the tensor: the shear
           rate across the wall is even there, so the shear stress is continuous) */
        if (d == 0) {
          a[3] = -a[3];
          a[4] = -a[4];
        } else if (d == 1) {
          a[3] = -a[3];
          a[5] = -a[5];
        } else {
          a[4] = -a[4];
          a[5] = -a[5];
        }
      }
    }
  }
}

/* Refresh the ghost copies of the given owned+ghost arrays: one PetscSFBcast per array, straight from the owned
   part to the ghost part (PetscSF packs only the roots that some rank needs, and copies rank-local images directly),
   all in flight together; then the image transforms. */
PetscErrorCode SpallGhostsExchange(SpallSim sim, PetscInt nitems, const SpallExchangeItem items[])
{
  SpallGhosts   *G = &sim->ghosts;
  const PetscInt n = sim->P.n;

  PetscFunctionBegin;
  if (!nitems) PetscFunctionReturn(0);
  PetscCall(PetscLogEventBegin(SPALL_GhostExchange, 0, 0, 0, 0));
  for (PetscInt f = 0; f < nitems; f++) {
    const PetscInt bs = items[f].bs;
    PetscCheck(bs >= 1 && bs < 10, PETSC_COMM_SELF, PETSC_ERR_SUP, "Exchange of %" PetscInt_FMT " components", bs);
    G->nreals += bs;
    G->bytes_remote += (PetscInt64)G->nremote * bs * (PetscInt64)sizeof(PetscReal);
    G->messages_remote += G->nsources;
    if (bs > 1 && !G->unit_made[bs]) {
      PetscCallMPI(MPI_Type_contiguous((PetscMPIInt)bs, MPIU_REAL, &G->unit[bs]));
      PetscCallMPI(MPI_Type_commit(&G->unit[bs]));
      G->unit_made[bs] = PETSC_TRUE;
    }
  }
  for (PetscInt f = 0; f < nitems; f++) {
    const PetscInt bs = items[f].bs;
    PetscCall(PetscSFBcastBegin(G->sf, bs > 1 ? G->unit[bs] : MPIU_REAL, items[f].data, items[f].data + (size_t)n * bs, MPI_REPLACE));
  }
  for (PetscInt f = 0; f < nitems; f++) {
    const PetscInt bs = items[f].bs;
    PetscCall(PetscSFBcastEnd(G->sf, bs > 1 ? G->unit[bs] : MPIU_REAL, items[f].data, items[f].data + (size_t)n * bs, MPI_REPLACE));
  }
  for (PetscInt f = 0; f < nitems; f++) SpallGhostTransform_Private(sim, &items[f]);
  PetscCall(PetscLogEventEnd(SPALL_GhostExchange, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* At a rebuild: fill the work arrays of owned particles from the swarm and send the per-rebuild constants
   (id, material, body, mass, h, reference position) to the ghosts. Ghosts of rigid-wall images get body -1,
   which the pair loop treats as contact with a different body. */
PetscErrorCode SpallGhostsExchangeConstants(SpallSim sim)
{
  SpallParticles *P = &sim->P;
  SpallGhosts    *G = &sim->ghosts;
  const PetscInt  n = sim->nlocal, dim = sim->dim;
  PetscReal      *a;
  PetscInt       *ia;
  PetscInt64     *pid;

  PetscFunctionBegin;
  PetscCall(SpallParticlesReserve(sim, n, G->ng));
  PetscCall(DMSwarmGetField(sim->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(PetscArraycpy(P->id, pid, n));
  PetscCall(DMSwarmRestoreField(sim->sw, DMSwarmField_pid, NULL, NULL, (void **)&pid));
  PetscCall(DMSwarmGetField(sim->sw, "material", NULL, NULL, (void **)&ia));
  PetscCall(PetscArraycpy(P->mat, ia, n));
  PetscCall(DMSwarmRestoreField(sim->sw, "material", NULL, NULL, (void **)&ia));
  PetscCall(DMSwarmGetField(sim->sw, "body", NULL, NULL, (void **)&ia));
  PetscCall(PetscArraycpy(P->body, ia, n));
  PetscCall(DMSwarmRestoreField(sim->sw, "body", NULL, NULL, (void **)&ia));
  PetscCall(DMSwarmGetField(sim->sw, "mass", NULL, NULL, (void **)&a));
  PetscCall(PetscArraycpy(P->m, a, n));
  PetscCall(DMSwarmRestoreField(sim->sw, "mass", NULL, NULL, (void **)&a));
  PetscCall(DMSwarmGetField(sim->sw, "smoothing_length", NULL, NULL, (void **)&a));
  PetscCall(PetscArraycpy(P->h, a, n));
  PetscCall(DMSwarmRestoreField(sim->sw, "smoothing_length", NULL, NULL, (void **)&a));
  PetscCall(DMSwarmGetField(sim->sw, "skin", NULL, NULL, (void **)&a));
  PetscCall(PetscArraycpy(P->skin, a, n));
  PetscCall(DMSwarmRestoreField(sim->sw, "skin", NULL, NULL, (void **)&a));
  PetscCall(DMSwarmGetField(sim->sw, "position", NULL, NULL, (void **)&a));
  PetscCall(PetscArraycpy(P->x, a, n * dim));
  PetscCall(DMSwarmRestoreField(sim->sw, "position", NULL, NULL, (void **)&a));

  PetscCall(PetscLogEventBegin(SPALL_GhostExchange, 0, 0, 0, 0));
  PetscCall(PetscSFBcastBegin(G->sf, MPIU_INT64, P->id, P->id + n, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(G->sf, MPIU_INT64, P->id, P->id + n, MPI_REPLACE));
  PetscCall(PetscSFBcastBegin(G->sf, MPIU_INT, P->mat, P->mat + n, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(G->sf, MPIU_INT, P->mat, P->mat + n, MPI_REPLACE));
  PetscCall(PetscSFBcastBegin(G->sf, MPIU_INT, P->body, P->body + n, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(G->sf, MPIU_INT, P->body, P->body + n, MPI_REPLACE));
  G->bytes_remote += (PetscInt64)G->nremote * (PetscInt64)(sizeof(PetscInt64) + 2 * sizeof(PetscInt));
  G->messages_remote += 3 * G->nsources;
  PetscCall(PetscLogEventEnd(SPALL_GhostExchange, 0, 0, 0, 0));
  {
    SpallExchangeItem it[4] = {
        {P->m, 1, SPALL_FIELD_SCALAR, PETSC_FALSE},
        {P->h, 1, SPALL_FIELD_SCALAR, PETSC_FALSE},
        {P->skin, 1, SPALL_FIELD_SCALAR, PETSC_FALSE},
        {P->x, dim, SPALL_FIELD_VECTOR, PETSC_TRUE}};
    PetscCall(SpallGhostsExchange(sim, 4, it));
  }
  for (PetscInt g = 0; g < G->ng; g++) {
    PetscInt code = G->image[g];
    for (PetscInt d = 0; d < dim; d++) {
      PetscInt t = SpallImageAxis(code, d);
      if (t == SPALL_IMG_MIRROR_LO || t == SPALL_IMG_MIRROR_HI) {
        SpallBCType bc = sim->bc[d][t == SPALL_IMG_MIRROR_HI];
        if (bc == SPALL_BC_WALL) P->body[n + g] = -1; /* contact; noslip images stay bonded to their body */
      }
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SpallGhostsDestroy(SpallSim sim)
{
  SpallGhosts *G = &sim->ghosts;

  PetscFunctionBegin;
  PetscCall(PetscSFDestroy(&G->sf));
  PetscCall(PetscFree(G->image));
  for (PetscInt bs = 0; bs < 10; bs++)
    if (G->unit_made[bs]) {
      PetscCallMPI(MPI_Type_free(&G->unit[bs]));
      G->unit_made[bs] = PETSC_FALSE;
    }
  G->ng = 0;
  PetscFunctionReturn(0);
}
