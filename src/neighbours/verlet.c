/* Neighbour lists over owned + ghost particles.
   Search radius R_i = kappa h_i (1 + skin); i and j are listed as neighbours when r_ij < (R_i + R_j)/2, which
   holds every pair that interacts with the symmetric h_ij = (h_i + h_j)/2 while no particle has moved more
   than the skin allows (see SpallNeighboursNeedRebuild).
   Hierarchical hashed grid: particle i lives at level L_i, the smallest L with c0 2^L >= R_i (c0 = the median R of
   the owned particles), in a row of half-size cells (L, iy, iz) found through a hash table; a row holds its
   particles sorted by ix. Every owned particle scans, at every occupied level L, the rows within
   (R_i + max R at L)/2 of it, each over the x range that this reach allows, so smoothing lengths that differ by
   orders of magnitude cost nothing extra and no array spans the bounding box of the debris. The owned particles
   are kept in the row-major order of the cells of level 0 (SpallNeighboursOrderKeys, applied at migration), so a
   row of the list is written once, in place, in the order of the particles.
   Up to SPALL_NB_GROUP consecutive owned particles of one row and level, close in x, scan together: the rows within
   reach of their bounding box once, each slot of a row's x window tested against every member with the same exact
   expression as alone, so the lists are those of a scan per particle at a fraction of the walking of the rows.
   Each row is sorted by (global id, image code) so that every sum over neighbours is taken in an order that
   does not depend on the partition: results are bitwise identical on any number of ranks. The scan lists the
   neighbours by their rank in that order (one radix sort of the keys per build), so a row sorts plain integers. */
#include <spall/private/simimpl.h>
#include <math.h>

typedef struct {
  PetscInt64 c[4]; /* level, ix, iy, iz */
} SpallNKey;

typedef struct {
  SpallNKey *keys;
  PetscInt  *vals;
  PetscInt   cap, n;
} SpallNHash;

static inline unsigned long long SpallNKeyHash(const SpallNKey *k)
{
  unsigned long long h = 1469598103934665603ULL;
  for (int i = 0; i < 4; i++) {
    h ^= (unsigned long long)k->c[i] + 0x9E3779B97F4A7C15ULL + (h << 6) + (h >> 2);
    h *= 1099511628211ULL;
  }
  return SpallMix64(h); /* the table reads the low bits: fold the high ones in */
}

static inline PetscBool SpallNKeyEqual(const SpallNKey *a, const SpallNKey *b)
{
  return (PetscBool)(a->c[0] == b->c[0] && a->c[1] == b->c[1] && a->c[2] == b->c[2] && a->c[3] == b->c[3]);
}

static inline PetscInt SpallNHashFind(const SpallNHash *h, const SpallNKey *k)
{
  PetscInt i = (PetscInt)(SpallNKeyHash(k) & (unsigned long long)(h->cap - 1));
  while (h->vals[i] >= 0) {
    if (SpallNKeyEqual(&h->keys[i], k)) return h->vals[i];
    i = (i + 1) & (h->cap - 1);
  }
  return -1;
}

/* insert if absent; returns the value */
static inline PetscInt SpallNHashInsert(SpallNHash *h, const SpallNKey *k, PetscInt val)
{
  PetscInt i = (PetscInt)(SpallNKeyHash(k) & (unsigned long long)(h->cap - 1));
  while (h->vals[i] >= 0) {
    if (SpallNKeyEqual(&h->keys[i], k)) return h->vals[i];
    i = (i + 1) & (h->cap - 1);
  }
  h->keys[i] = *k;
  h->vals[i] = val;
  h->n++;
  return val;
}

/* k-th smallest of a[0..n) (Hoare's selection; a is reordered) */
static PetscReal SpallSelectReal(PetscInt n, PetscReal a[], PetscInt k)
{
  PetscInt lo = 0, hi = n - 1;
  while (lo < hi) {
    const PetscReal p = a[lo + (hi - lo) / 2];
    PetscInt        i = lo, j = hi;
    while (i <= j) {
      while (a[i] < p) i++;
      while (a[j] > p) j--;
      if (i <= j) {
        const PetscReal t = a[i];
        a[i++]            = a[j];
        a[j--]            = t;
      }
    }
    if (k <= j) hi = j;
    else if (k >= i) lo = i;
    else break;
  }
  return a[k];
}

/* Level size c0 of the grid: the median search radius of the owned particles (times 1 + 1e-12), so that the bulk
   of the particles sits in cells that fit it. The same on both sides of a rebuild: the local order of the owned
   particles (SpallNeighboursOrderKeys) and the lists are made with the same grid. */
static PetscErrorCode SpallNeighboursLevelSize_Private(SpallSim sim, PetscInt n, const PetscReal h[], const PetscReal skin[], PetscReal *c0)
{
  PetscReal *r;

  PetscFunctionBegin;
  *c0 = 1.0;
  if (!n) PetscFunctionReturn(0);
  PetscCall(PetscMalloc1(n, &r));
  for (PetscInt i = 0; i < n; i++) r[i] = SpallSearchRadiusOf(sim, h[i], skin[i]);
  *c0 = SpallSelectReal(n, r, n / 2) * (1.0 + 1e-12);
  PetscCall(PetscFree(r));
  PetscFunctionReturn(0);
}

/* the smallest L (of either sign) with c0 2^L >= R */
static inline PetscInt SpallNeighboursLevel(PetscReal c0, PetscReal R)
{
  PetscInt L = 0;
  while (L < 60 && ldexp(c0, (int)L) < R) L++;
  while (L > -60 && ldexp(c0, (int)L - 1) >= R) L--;
  return L;
}

#define SPALL_NB_BANDS 4    /* the rows of level L are bands of width c0 2^L / SPALL_NB_BANDS across (y, z) */
#define SPALL_ROWCACHE 4096 /* direct-mapped cache of row look-ups (a power of two) */

/* Sort keys of the local order (used by the decomposition after migration): row-major (z, y, x) along the bands
   of level 0 of the neighbour grid, x quantised to c0/16, so that consecutive owned particles share the rows of
   the grid (the search below walks the rows along with them) and the pair loops touch neighbours that are close in
   memory. 21 bits per axis relative to the lowest cell; a key collision only costs locality. */
PetscErrorCode SpallNeighboursOrderKeys(SpallSim sim, PetscInt n, const PetscReal x[], const PetscReal h[], const PetscReal skin[], PetscInt64 key[])
{
  const PetscInt dim = sim->dim;
  PetscReal      c0, s[3];
  PetscInt64     cmin[3] = {PETSC_MAX_INT, PETSC_MAX_INT, PETSC_MAX_INT};

  PetscFunctionBegin;
  PetscCall(SpallNeighboursLevelSize_Private(sim, n, h, skin, &c0));
  s[0] = c0 / 16;
  s[1] = s[2] = c0 / SPALL_NB_BANDS;
  for (PetscInt i = 0; i < n; i++)
    for (PetscInt d = 0; d < dim; d++) cmin[d] = PetscMin(cmin[d], (PetscInt64)PetscFloorReal(x[i * dim + d] / s[d]));
  for (PetscInt i = 0; i < n; i++) {
    PetscInt64 k = 0;
    for (PetscInt d = dim - 1; d >= 0; d--) {
      PetscInt64 c = (PetscInt64)PetscFloorReal(x[i * dim + d] / s[d]) - cmin[d];
      k            = (k << 21) | PetscMin(c, (PetscInt64)((1 << 21) - 1));
    }
    key[i] = k;
  }
  PetscFunctionReturn(0);
}

/* Sorts of nearly ordered short arrays: insertion sort (the rows and lists come out of the search nearly ordered),
   falling back to a heap sort when the array is far from ordered (more than 16 n + 64 moves). NAME(n, a, b) sorts
   a[0..n) ascending; with CARRY it moves b[] along with a[] (b may be NULL without). The keys are distinct in every
   use, so the order is that of any correct sort. */
#define SPALL_DEFINE_NEARLY_SORTED(NAME, KEY, CARRY)                     \
  static void NAME(PetscInt n, KEY a[], PetscInt b[])                    \
  {                                                                      \
    PetscInt64 moves = 0;                                                \
    for (PetscInt i = 1; i < n; i++) {                                   \
      const KEY      ka = a[i];                                          \
      const PetscInt kb = CARRY ? b[i] : 0;                              \
      PetscInt       j  = i - 1;                                         \
      while (j >= 0 && a[j] > ka) {                                      \
        a[j + 1] = a[j];                                                 \
        if (CARRY) b[j + 1] = b[j];                                      \
        j--;                                                             \
      }                                                                  \
      a[j + 1] = ka;                                                     \
      if (CARRY) b[j + 1] = kb;                                          \
      moves += i - 1 - j;                                                \
      if (moves > 16 * (PetscInt64)n + 64) break;                        \
    }                                                                    \
    if (moves <= 16 * (PetscInt64)n + 64) return;                        \
    for (PetscInt start = n / 2 - 1, end = n;;) { /* heap sort */        \
      PetscInt root;                                                     \
      if (start >= 0) root = start--;                                    \
      else {                                                             \
        if (--end <= 0) break;                                           \
        SPALL_NEARLY_SORTED_SWAP(KEY, CARRY, 0, end);                    \
        root = 0;                                                        \
      }                                                                  \
      for (PetscInt child; (child = 2 * root + 1) < end; root = child) { \
        if (child + 1 < end && a[child + 1] > a[child]) child++;         \
        if (a[root] >= a[child]) break;                                  \
        SPALL_NEARLY_SORTED_SWAP(KEY, CARRY, root, child);               \
      }                                                                  \
    }                                                                    \
  }
#define SPALL_NEARLY_SORTED_SWAP(KEY, CARRY, p, q) \
  do {                                             \
    const KEY t = a[p];                            \
    a[p]        = a[q];                            \
    a[q]        = t;                               \
    if (CARRY) {                                   \
      const PetscInt u = b[p];                     \
      b[p]             = b[q];                     \
      b[q]             = u;                        \
    }                                              \
  } while (0)

SPALL_DEFINE_NEARLY_SORTED(SpallSortPairs_Private, unsigned long long, 1) /* keys with their slots */
SPALL_DEFINE_NEARLY_SORTED(SpallSortInt_Private, PetscInt, 0)             /* a list of ranks */

/* rank[i] = the position of key[i] in ascending order of the (distinct) keys of [0, n), byrank its inverse: LSD radix
   sort by 11-bit digits over the bits that the largest key uses */
static PetscErrorCode SpallRankKeys_Private(PetscInt n, const unsigned long long key[], PetscInt rank[], PetscInt byrank[])
{
  unsigned long long kmax = 0;
  PetscInt          *tmp, *cnt, *src, *dst;
  int                bits = 0;

  PetscFunctionBegin;
  PetscCall(PetscMalloc2(n + 1, &tmp, 2049, &cnt));
  for (PetscInt i = 0; i < n; i++) {
    kmax      = PetscMax(kmax, key[i]);
    byrank[i] = i;
  }
  while (bits < 64 && (kmax >> bits)) bits += 11;
  src = byrank;
  dst = tmp;
  for (int sh = 0; sh < bits; sh += 11) {
    PetscCall(PetscArrayzero(cnt, 2049));
    for (PetscInt i = 0; i < n; i++) cnt[((key[i] >> sh) & 2047) + 1]++;
    for (PetscInt d = 0; d < 2048; d++) cnt[d + 1] += cnt[d];
    for (PetscInt i = 0; i < n; i++) {
      const PetscInt j                  = src[i];
      dst[cnt[(key[j] >> sh) & 2047]++] = j;
    }
    {
      PetscInt *t = src;
      src         = dst;
      dst         = t;
    }
  }
  if (src != byrank) PetscCall(PetscArraycpy(byrank, src, n));
  for (PetscInt r = 0; r < n; r++) rank[byrank[r]] = r;
  PetscCall(PetscFree2(tmp, cnt));
  PetscFunctionReturn(0);
}

/* monotone map of a double to an unsigned integer (for sorting by x) */
static inline unsigned long long SpallRealOrderKey(PetscReal x)
{
  union {
    PetscReal          d;
    unsigned long long u;
  } v;
  v.d = x;
  return (v.u >> 63) ? ~v.u : (v.u | 0x8000000000000000ULL);
}

typedef struct {
  PetscInt64 L, c1, c2;
  PetscInt   row, hint; /* row (-1: absent) and the window start of the last scan */
} SpallRowCache;

typedef struct {
  const PetscReal *slot;   /* per slot (row order): x[dim], R */
  const PetscInt  *srank;  /* rank (in (global id, image) order) of the particle of each slot */
  const PetscInt  *rstart; /* slots of row r: [rstart[r], rstart[r + 1]) */
  SpallNHash      *H;
  SpallRowCache   *cache;
  const PetscReal *rmaxL;
  PetscInt         Lmin, Lmax;
  PetscReal        c0;
  PetscInt        *rrow, *rhint, rcap; /* rows of one level's scan: row, cache entry, then reach^2 - d^2 and its root */
  PetscReal       *rrem;
  PetscInt        *buf, bcap; /* the lists of the members of a group, SPALL_NB_GROUP x bcap */
} SpallNbrGrid;

#define SPALL_NB_GROUP 4 /* owned particles scanned together (consecutive, one row of their level, close in x); the dispatch in SpallNeighboursBuild has a case per size */

/* Listed neighbours b (by rank) of the GM owned particles of a group (m < GM: position xg[m], radius Rg[m], rank
   rg[m]; r_ab < (R_a + R_b)/2), appended to buf[m * bcap + cnt[m] ...] in the order of the scan. The group scans the
   rows within reach of its bounding box [bmin, bmax] once and tests every slot of the x window against each of its
   members; DIM and GM are constants at every call so that the loops unroll. The bounds of the scan carry a relative
   margin of 1e-10 so that rounding never drops a pair; the exact test, the same expression for every pair, decides,
   so the lists are those of a scan per particle. Per level, a first pass collects the rows within reach (their
   look-ups and reach^2 - d^2 across them), a second takes the square roots, a third walks the x windows. */
#if defined(__GNUC__)
#define SPALL_NB_INLINE static inline __attribute__((always_inline)) /* one copy per (DIM, GM): the loops unroll */
#else
#define SPALL_NB_INLINE static inline
#endif
SPALL_NB_INLINE PetscErrorCode SpallNbrScanGroup_Private(const PetscInt DIM, const PetscInt GM, SpallNbrGrid *G, const PetscReal xg[][3], const PetscReal Rg[], const PetscInt rg[], const PetscReal bmin[], const PetscReal bmax[], PetscInt cnt[])
{
  const PetscReal *slot  = G->slot;
  const PetscInt  *srank = G->srank, *rstart = G->rstart;
  PetscReal        Rmax = Rg[0];

  PetscFunctionBegin;
  for (PetscInt m = 1; m < GM; m++) Rmax = PetscMax(Rmax, Rg[m]);
  for (PetscInt L = G->Lmin; L <= G->Lmax; L++) {
    const PetscReal rmax = G->rmaxL[L - G->Lmin];
    PetscReal       cl, s, reach, reach2;
    PetscInt64      lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, blo[3] = {0, 0, 0}, bhi[3] = {0, 0, 0}, c[3];
    PetscInt        nr = 0, need;
    if (rmax == 0) continue;
    cl     = ldexp(G->c0, (int)L);
    s      = cl / SPALL_NB_BANDS;
    reach  = 0.5 * (Rmax + rmax) * (1.0 + 1e-10);
    reach2 = reach * reach;
    for (PetscInt d = 1; d < DIM; d++) {
      lo[d]  = (PetscInt64)PetscFloorReal((bmin[d] - reach) / s);
      hi[d]  = (PetscInt64)PetscFloorReal((bmax[d] + reach) / s);
      blo[d] = (PetscInt64)PetscFloorReal(bmin[d] / s);
      bhi[d] = (PetscInt64)PetscFloorReal(bmax[d] / s);
    }
    {
      const PetscInt64 cells = (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1);
      PetscCheck(cells < PETSC_MAX_INT / 2, PETSC_COMM_SELF, PETSC_ERR_SUP, "Neighbour search: %" PetscInt64_FMT " rows within reach of one particle (smoothing lengths too different)", cells);
      need = (PetscInt)cells;
    }
    if (need > G->rcap) {
      PetscCall(PetscFree3(G->rrow, G->rhint, G->rrem));
      G->rcap = 2 * need;
      PetscCall(PetscMalloc3(G->rcap, &G->rrow, G->rcap, &G->rhint, G->rcap, &G->rrem));
    }
    for (c[2] = lo[2]; c[2] <= hi[2]; c[2]++) {
      PetscReal bz = 0;
      if (DIM > 2) {
        if (c[2] < blo[2]) bz = SpallSqr(bmin[2] - (PetscReal)(c[2] + 1) * s);
        else if (c[2] > bhi[2]) bz = SpallSqr((PetscReal)c[2] * s - bmax[2]);
        if (bz >= reach2) continue;
      }
      for (c[1] = lo[1]; c[1] <= hi[1]; c[1]++) {
        PetscReal      by = 0, bd2;
        SpallRowCache *e;
        if (DIM > 1) {
          if (c[1] < blo[1]) by = SpallSqr(bmin[1] - (PetscReal)(c[1] + 1) * s);
          else if (c[1] > bhi[1]) by = SpallSqr((PetscReal)c[1] * s - bmax[1]);
        }
        bd2 = by + bz;
        if (bd2 >= reach2) continue;
        { /* the row through the cache */
          const unsigned long long hk = ((unsigned long long)c[1] * 0x9E3779B97F4A7C15ULL) ^ ((unsigned long long)c[2] * 0xC2B2AE3D27D4EB4FULL) ^ ((unsigned long long)L * 0x165667B19E3779F9ULL);
          e                           = G->cache + ((hk >> 37) & (SPALL_ROWCACHE - 1));
          if (e->row == -2 || e->L != L || e->c1 != c[1] || e->c2 != c[2]) {
            SpallNKey key = {{L, c[1], c[2], 0}};
            e->L          = L;
            e->c1         = c[1];
            e->c2         = c[2];
            e->row        = SpallNHashFind(G->H, &key);
            e->hint       = e->row >= 0 ? rstart[e->row] : 0;
          }
        }
        if (e->row < 0) continue;
        G->rrow[nr]  = e->row;
        G->rhint[nr] = (PetscInt)(e - G->cache);
        G->rrem[nr]  = reach2 - bd2;
        nr++;
      }
    }
    for (PetscInt j = 0; j < nr; j++) G->rrem[j] = PetscSqrtReal(G->rrem[j]);
    for (PetscInt j = 0; j < nr; j++) {
      const PetscInt  r = G->rrow[j], qb = rstart[r], qe = rstart[r + 1];
      const PetscReal xlo = bmin[0] - G->rrem[j], xhi = bmax[0] + G->rrem[j];
      SpallRowCache  *e = G->cache + G->rhint[j];
      PetscInt        q = e->row == r ? e->hint : qb, q0; /* the entry may have been taken by another row of this pass */
      if (q > qb && slot[(q - 1) * (DIM + 1)] >= xlo) {   /* moved back: binary search in [qb, q) */
        PetscInt h = q;
        q          = qb;
        while (q < h) {
          const PetscInt mid = q + (h - q) / 2;
          if (slot[mid * (DIM + 1)] < xlo) q = mid + 1;
          else h = mid;
        }
      } else
        while (q < qe && slot[q * (DIM + 1)] < xlo) q++;
      if (e->row == r) e->hint = q;
      q0 = q;
      while (q < qe && slot[q * (DIM + 1)] <= xhi) q++;
      if (q > q0) {
        PetscInt cmax = cnt[0];
        for (PetscInt m = 1; m < GM; m++) cmax = PetscMax(cmax, cnt[m]);
        if (cmax + (q - q0) > G->bcap) { /* grow the members' buffers */
          const PetscInt bcap = 2 * (cmax + (q - q0)) + 256;
          PetscInt      *nbuf;
          PetscCall(PetscMalloc1((size_t)SPALL_NB_GROUP * bcap, &nbuf));
          for (PetscInt m = 0; m < SPALL_NB_GROUP; m++) PetscCall(PetscArraycpy(nbuf + m * bcap, G->buf + m * G->bcap, m < GM ? cnt[m] : 0));
          PetscCall(PetscFree(G->buf));
          G->buf  = nbuf;
          G->bcap = bcap;
        }
      }
      { /* branch-free append: the slot is written, kept if listed; the counts in registers */
        PetscInt *restrict bp = G->buf;
        const PetscInt bc     = G->bcap;
        PetscInt       kk[SPALL_NB_GROUP];
        for (PetscInt m = 0; m < GM; m++) kk[m] = cnt[m];
        for (PetscInt t = q0; t < q; t++) {
          const PetscReal *sb = slot + t * (DIM + 1);
          const PetscInt   b  = srank[t];
          for (PetscInt m = 0; m < GM; m++) {
            const PetscReal lim = 0.5 * (Rg[m] + sb[DIM]);
            PetscReal       r2  = 0;
            for (PetscInt d = 0; d < DIM; d++) r2 += SpallSqr(xg[m][d] - sb[d]);
            bp[m * bc + kk[m]] = b;
            kk[m] += (r2 < lim * lim) & (b != rg[m]);
          }
        }
        for (PetscInt m = 0; m < GM; m++) cnt[m] = kk[m];
      }
    }
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SpallNeighboursBuild(SpallSim sim)
{
  SpallParticles     *P   = &sim->P;
  SpallNeighbours    *nb  = &sim->nb;
  const PetscInt      dim = sim->dim, n = P->n, nt = P->n + P->ng;
  PetscReal          *R, *rmaxL, c0, *slot;
  PetscInt           *level, *rowof, *rstart, *sidx, *fill, *rank, *byrank, *srank, nrow = 0, Lmin = PETSC_MAX_INT, Lmax = PETSC_MIN_INT, nL, maxrow = 0;
  unsigned long long *key;
  PetscInt64          nnz = 0;
  SpallNHash          H;
  SpallRowCache      *cache;
  SpallNbrGrid        G;

  PetscFunctionBegin;
  PetscCall(PetscLogEventBegin(SPALL_NeighbourSearch, 0, 0, 0, 0));
  PetscCall(PetscMalloc3(nt + 1, &R, nt + 1, &level, nt + 1, &rowof));
  for (PetscInt i = 0; i < nt; i++) {
    R[i] = SpallSearchRadiusOf(sim, P->h[i], P->skin[i]); /* kappa h (1 + skin_i) */
    PetscCheck(R[i] > 0 && R[i] < PETSC_MAX_REAL, PETSC_COMM_SELF, PETSC_ERR_FP, "Particle %" PetscInt64_FMT " has non-positive or invalid smoothing length %g", P->id[i], (double)P->h[i]);
  }
  PetscCall(SpallNeighboursLevelSize_Private(sim, n ? n : nt, P->h, P->skin, &c0));
  for (PetscInt i = 0; i < nt; i++) {
    /* the level of the previous particle when R falls in its range (c0 2^(L-1), c0 2^L], as usual */
    if (i && level[i - 1] > -60 && level[i - 1] < 60 && ldexp(c0, (int)level[i - 1]) >= R[i] && ldexp(c0, (int)level[i - 1] - 1) < R[i]) level[i] = level[i - 1];
    else level[i] = SpallNeighboursLevel(c0, R[i]);
    Lmin = PetscMin(Lmin, level[i]);
    Lmax = PetscMax(Lmax, level[i]);
  }
  if (!nt) Lmin = Lmax = 0;
  nL = Lmax - Lmin + 1;
  PetscCall(PetscCalloc1(nL, &rmaxL)); /* largest search radius per level (0: empty level) */
  for (PetscInt i = 0; i < nt; i++) rmaxL[level[i] - Lmin] = PetscMax(rmaxL[level[i] - Lmin], R[i]);

  /* Rows: the bands (L, iy, iz) of width c0 2^L / SPALL_NB_BANDS along x, found through the hash table; a row
     holds its particles contiguously, sorted by x, with copies of their positions and radii. */
  H.cap = 16;
  while (H.cap < 2 * nt + 2) H.cap *= 2;
  H.n = 0;
  PetscCall(PetscMalloc2(H.cap, &H.keys, H.cap, &H.vals));
  for (PetscInt i = 0; i < H.cap; i++) H.vals[i] = -1;
  {
    SpallNKey last    = {{PETSC_MIN_INT, 0, 0, 0}}; /* consecutive particles mostly share their row */
    PetscInt  lastrow = -1, lastL = PETSC_MIN_INT;
    PetscReal s = 0;
    for (PetscInt i = 0; i < nt; i++) {
      SpallNKey k = {{level[i], 0, 0, 0}};
      if (level[i] != lastL) {
        lastL = level[i];
        s     = ldexp(c0, (int)level[i]) / SPALL_NB_BANDS;
      }
      for (PetscInt d = 1; d < dim; d++) k.c[d] = (PetscInt64)PetscFloorReal(P->x[i * dim + d] / s);
      if (lastrow >= 0 && SpallNKeyEqual(&k, &last)) rowof[i] = lastrow;
      else {
        rowof[i] = SpallNHashInsert(&H, &k, nrow);
        if (rowof[i] == nrow) nrow++;
        last    = k;
        lastrow = rowof[i];
      }
    }
  }
  /* counting sort by row (stable), then by x within the row */
  PetscCall(PetscMalloc1(nt + 1, &key));
  PetscCall(PetscCalloc2(nrow + 1, &rstart, nrow + 1, &fill));
  PetscCall(PetscMalloc2(nt + 1, &sidx, (size_t)(dim + 1) * (nt + 1), &slot));
  for (PetscInt i = 0; i < nt; i++) rstart[rowof[i] + 1]++;
  for (PetscInt r = 0; r < nrow; r++) rstart[r + 1] += rstart[r];
  PetscCall(PetscArraycpy(fill, rstart, nrow));
  for (PetscInt i = 0; i < nt; i++) {
    const PetscInt q = fill[rowof[i]]++;
    sidx[q]          = i;
    key[q]           = SpallRealOrderKey(P->x[i * dim]);
  }
  for (PetscInt r = 0; r < nrow; r++) SpallSortPairs_Private(rstart[r + 1] - rstart[r], key + rstart[r], sidx + rstart[r]);
  for (PetscInt q = 0; q < nt; q++) {
    const PetscInt i = sidx[q];
    for (PetscInt d = 0; d < dim; d++) slot[q * (dim + 1) + d] = P->x[i * dim + d];
    slot[q * (dim + 1) + dim] = R[i];
  }
  /* the order of a row: (global id, image code), as the rank of each particle in that order */
  for (PetscInt i = 0; i < nt; i++) {
    const PetscInt img = i < n ? 0 : sim->ghosts.image[i - n];
    PetscCheck(P->id[i] >= 0 && P->id[i] < ((PetscInt64)1 << 54), PETSC_COMM_SELF, PETSC_ERR_SUP, "Particle id %" PetscInt64_FMT " out of range", P->id[i]);
    key[i] = ((unsigned long long)P->id[i] << 9) | (unsigned long long)img;
  }
  PetscCall(PetscMalloc3(nt + 1, &rank, nt + 1, &byrank, nt + 1, &srank));
  PetscCall(SpallRankKeys_Private(nt, key, rank, byrank));
  for (PetscInt q = 0; q < nt; q++) srank[q] = rank[sidx[q]];

  /* Rows of the owned particles, in their (local) order, each complete from its own scan over all levels.
     Ghosts do not search. */
  PetscCall(PetscFree(nb->offset));
  PetscCall(PetscMalloc1(n + 1, &nb->offset));
  nb->offset[0] = 0;
  if (!nb->list || nb->cap < 16) {
    PetscCall(PetscFree(nb->list));
    nb->cap = PetscMax(16, (PetscInt)PetscMin(1.1 * (nb->nnz + 1) + 1024, (PetscReal)PETSC_MAX_INT));
    PetscCall(PetscMalloc1(nb->cap, &nb->list));
  }
  PetscCall(PetscMalloc1(SPALL_ROWCACHE, &cache));
  for (PetscInt i = 0; i < SPALL_ROWCACHE; i++) cache[i].row = -2;
  G.slot   = slot;
  G.srank  = srank;
  G.rstart = rstart;
  G.H      = &H;
  G.cache  = cache;
  G.rmaxL  = rmaxL;
  G.Lmin   = Lmin;
  G.Lmax   = Lmax;
  G.c0     = c0;
  G.rcap   = 0;
  G.rrow = G.rhint = NULL;
  G.rrem           = NULL;
  G.bcap           = 256;
  PetscCall(PetscMalloc1(SPALL_NB_GROUP * G.bcap, &G.buf));
  for (PetscInt a0 = 0; a0 < n;) {
    PetscReal  xg[SPALL_NB_GROUP][3], Rg[SPALL_NB_GROUP], bmin[3] = {0, 0, 0}, bmax[3] = {0, 0, 0}, cl, s;
    PetscInt   rg[SPALL_NB_GROUP], cnt[SPALL_NB_GROUP] = {0}, gm = 1;
    PetscInt64 band[3] = {0, 0, 0};
    /* the group: the next owned particles of a0's level and row, within 1.25 cells of it in x */
    cl = ldexp(c0, (int)level[a0]);
    s  = cl / SPALL_NB_BANDS;
    for (PetscInt d = 0; d < dim; d++) {
      bmin[d] = bmax[d] = P->x[a0 * dim + d];
      if (d) band[d] = (PetscInt64)PetscFloorReal(P->x[a0 * dim + d] / s);
    }
    for (; gm < SPALL_NB_GROUP && a0 + gm < n && level[a0 + gm] == level[a0]; gm++) {
      const PetscReal *xb   = P->x + (a0 + gm) * dim;
      PetscBool        same = (PetscBool)(PetscMax(bmax[0], xb[0]) - PetscMin(bmin[0], xb[0]) <= 1.25 * cl);
      for (PetscInt d = 1; d < dim; d++) same = (PetscBool)(same && (PetscInt64)PetscFloorReal(xb[d] / s) == band[d]);
      if (!same) break;
      for (PetscInt d = 0; d < dim; d++) {
        bmin[d] = PetscMin(bmin[d], xb[d]);
        bmax[d] = PetscMax(bmax[d], xb[d]);
      }
    }
    for (PetscInt m = 0; m < gm; m++) {
      for (PetscInt d = 0; d < 3; d++) xg[m][d] = d < dim ? P->x[(a0 + m) * dim + d] : 0;
      Rg[m] = R[a0 + m];
      rg[m] = rank[a0 + m];
    }
#define SPALL_NB_SCAN(D, M) PetscCall(SpallNbrScanGroup_Private(D, M, &G, (const PetscReal(*)[3])xg, Rg, rg, bmin, bmax, cnt))
#define SPALL_NB_SCAN_D(D)              \
  do {                                  \
    switch (gm) {                       \
    case 4: SPALL_NB_SCAN(D, 4); break; \
    case 3: SPALL_NB_SCAN(D, 3); break; \
    case 2: SPALL_NB_SCAN(D, 2); break; \
    default: SPALL_NB_SCAN(D, 1);       \
    }                                   \
  } while (0)
    if (dim == 3) SPALL_NB_SCAN_D(3);
    else if (dim == 2) SPALL_NB_SCAN_D(2);
    else SPALL_NB_SCAN_D(1);
#undef SPALL_NB_SCAN_D
#undef SPALL_NB_SCAN
    for (PetscInt m = 0; m < gm; m++) { /* each row in (id, image) order: sort the ranks, then back to particles */
      PetscInt *row = G.buf + m * G.bcap, len = cnt[m];
      if (nnz + len > nb->cap) {
        PetscCheck(nb->cap < PETSC_MAX_INT / 2, PETSC_COMM_SELF, PETSC_ERR_SUP, "More than %d neighbour pairs on one rank: use more ranks", PETSC_MAX_INT / 2);
        nb->cap = (PetscInt)PetscMin(1.25 * nb->cap + len + 1024, (PetscReal)PETSC_MAX_INT);
        PetscCall(PetscRealloc(sizeof(PetscInt) * nb->cap, &nb->list));
      }
      SpallSortInt_Private(len, row, NULL);
      for (PetscInt p = 0; p < len; p++) nb->list[nnz + p] = byrank[row[p]];
      nnz += len;
      maxrow                 = PetscMax(maxrow, len);
      nb->offset[a0 + m + 1] = (PetscInt)nnz;
    }
    a0 += gm;
  }
  PetscCall(PetscFree(G.buf));
  PetscCall(PetscFree3(G.rrow, G.rhint, G.rrem));
  PetscCall(PetscFree(cache));
  PetscCall(PetscFree2(H.keys, H.vals));
  PetscCall(PetscFree2(rstart, fill));
  PetscCall(PetscFree2(sidx, slot));
  PetscCall(PetscFree(key));
  PetscCall(PetscFree3(rank, byrank, srank));
  PetscCall(PetscFree(rmaxL));
  PetscCall(PetscFree3(R, level, rowof));
  if (nb->cap > 1.2 * nnz + 4096) { /* keep the list near its size */
    nb->cap = (PetscInt)(1.05 * nnz) + 1024;
    PetscCall(PetscRealloc(sizeof(PetscInt) * nb->cap, &nb->list));
  }
  nb->nnz = nnz;
  nb->nbuilds++;
  nb->skin_init = PETSC_TRUE;
  nb->nlevels   = nL;
  nb->maxrow    = maxrow;

  /* reference state for the Verlet criterion */
  PetscCall(PetscArraycpy(P->xref, P->x, n * dim));
  PetscCall(PetscArraycpy(P->href, P->h, n));
  PetscCall(PetscLogEventEnd(SPALL_NeighbourSearch, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

/* The lists stay valid while, for every particle, |x - x_ref| + kappa max(0, h - h_ref)/2 < s_i kappa h_ref / 2:
   a pair not listed had r >= (R_i + R_j)/2 with R = kappa h_ref (1 + s); each of the two can have closed the gap
   by at most its own term, so r >= kappa (h_i + h_j)/2 still holds: no interacting pair is missing.
   Adaptive per-particle skin: u_i = (|x - x_ref| + kappa max(0, h - h_ref)/2) / (kappa h_ref / 2) is the skin
   particle i has used; the lists are rebuilt when some u_i >= s_i. At a rebuild after k steps each particle's
   next skin is -neighbour_skin_target_steps times its own measured rate u_i / k, within [-neighbour_skin,
   -neighbour_skin_max] (a DMSwarm field that migrates with the particle and reaches the ghosts): particles in an
   expanding flow (h growing every step) or moving fast get a skin that lasts, the quiet bulk keeps the small
   one, so the lists do not grow where nothing happens. The u_i are bitwise rank-invariant values and the
   decision a global OR, so rebuild times and skins are the same on any number of ranks; and since the lists are
   supersets of the interacting pairs and every sum skips the others, the results do not depend on the skins or
   on when rebuilds happen (bitwise). */
PetscErrorCode SpallNeighboursNeedRebuild(SpallSim sim, Vec X, PetscBool *rebuild)
{
  SpallParticles    *P  = &sim->P;
  SpallNeighbours   *nb = &sim->nb;
  const PetscInt     n = sim->nlocal, dim = sim->dim;
  const PetscReal    kappa = sim->kernel->support;
  const PetscScalar *x;
  PetscReal         *u;
  PetscBool          loc = PETSC_FALSE;

  PetscFunctionBegin;
  PetscCall(SpallScratchReal(sim, 3, (size_t)n + 1, &u));
  PetscCall(VecGetArrayRead(X, &x));
  {
    const PetscScalar *xp = x + (size_t)n * sim->field[sim->f_position].xoff;
    const PetscScalar *hp = NULL, *rp = NULL;
    if (sim->field[sim->f_h].evolved) hp = x + (size_t)n * sim->field[sim->f_h].xoff;
    else if (sim->sph.hmode == SPALL_H_DENSITY) rp = x + (size_t)n * sim->field[sim->f_density].xoff;
    for (PetscInt i = 0; i < n; i++) {
      PetscReal d2 = 0, h = P->href[i];
      for (PetscInt d = 0; d < dim; d++) d2 += SpallSqr(xp[i * dim + d] - P->xref[i * dim + d]);
      if (hp) h = SpallSPHBoundH(&sim->sph, hp[i]);
      else if (rp) h = SpallSPHHFromDensity(sim, P->m[i], rp[i], xp + i * dim);
      u[i] = (PetscSqrtReal(d2) + 0.5 * kappa * PetscMax(0.0, h - P->href[i])) / (0.5 * kappa * P->href[i]);
      if (!(u[i] <= PETSC_MAX_REAL)) u[i] = PETSC_MAX_REAL; /* NaN: rebuild (the state check has stopped the run before) */
      if (!(u[i] < PetscMax(P->skin[i], nb->skin_min))) loc = PETSC_TRUE;
    }
  }
  PetscCall(VecRestoreArrayRead(X, &x));
  PetscCallMPI(MPI_Allreduce(&loc, rebuild, 1, MPIU_BOOL, MPI_LOR, sim->comm));
  nb->steps_since++;
  if (*rebuild) {
    PetscReal *sk, smax = 0;
    /* the swarm is in the order of the work arrays until the migration of this rebuild */
    PetscCall(DMSwarmGetField(sim->sw, "skin", NULL, NULL, (void **)&sk));
    for (PetscInt i = 0; i < n; i++) {
      sk[i] = PetscMin(nb->skin_max, PetscMax(nb->skin_min, nb->target_steps * PetscMin(u[i], nb->skin_max) / nb->steps_since));
      smax  = PetscMax(smax, sk[i]);
    }
    PetscCall(DMSwarmRestoreField(sim->sw, "skin", NULL, NULL, (void **)&sk));
    PetscCallMPI(MPI_Allreduce(&smax, &nb->skin, 1, MPIU_REAL, MPI_MAX, sim->comm));
    nb->steps_since = 0;
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SpallNeighboursDestroy(SpallSim sim)
{
  PetscFunctionBegin;
  PetscCall(PetscFree(sim->nb.offset));
  PetscCall(PetscFree(sim->nb.list));
  sim->nb.cap = 0;
  PetscFunctionReturn(0);
}
