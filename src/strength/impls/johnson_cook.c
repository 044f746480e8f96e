/* Johnson-Cook flow stress (Johnson & Cook 1983, eq. 1):
     Y = (A + B eps_p^n) (1 + C ln(epsdot/epsdot0)) (1 - T*^m),  T* = (T - T_room)/(T_melt - T_room)
   with the rate term only for epsdot > epsdot0 (no softening below the reference rate) and Y = 0 at and above
   melt (T* >= 1): the material is then a fluid. */
#include <spall/private/strengthimpl.h>

typedef struct {
  PetscReal A, B, n, C, m, tmelt, epsdot0;
} Strength_JC;

static PetscErrorCode SpallStrengthYield_JohnsonCook(SpallStrength s, PetscInt npart, const PetscReal epsp[], const PetscReal epsdot[], const PetscReal T[], PetscReal Y[])
{
  const Strength_JC *jc = (Strength_JC *)s->data;
  const PetscReal    dT = jc->tmelt - s->troom;

  PetscFunctionBegin;
  for (PetscInt i = 0; i < npart; i++) {
    const PetscReal ep    = epsp[i] > 0 ? epsp[i] : 0.0;
    const PetscReal rate  = epsdot[i] > jc->epsdot0 ? 1.0 + jc->C * PetscLogReal(epsdot[i] / jc->epsdot0) : 1.0;
    const PetscReal tstar = (T[i] - s->troom) / dT;
    PetscReal       therm;
    if (tstar <= 0) therm = 1.0;
    else if (tstar >= 1) therm = 0.0;
    else therm = 1.0 - PetscPowReal(tstar, jc->m);
    Y[i] = (jc->A + (ep > 0 ? jc->B * PetscPowReal(ep, jc->n) : 0.0)) * rate * therm;
  }
  PetscFunctionReturn(0);
}

static PetscErrorCode SpallStrengthSetFromOptions_JohnsonCook(SpallStrength s, PetscOptionItems *PetscOptionsObject)
{
  Strength_JC *jc = (Strength_JC *)s->data;
  PetscBool    set;

  PetscFunctionBegin;
  PetscCall(PetscOptionsReal("-jc_a", "Johnson-Cook A: initial yield stress (Pa)", "", jc->A, &jc->A, &set));
  PetscCheck(set, s->comm, PETSC_ERR_ARG_WRONG, "Missing -%sjc_a for strength model johnson_cook", s->prefix);
  PetscCall(PetscOptionsReal("-jc_b", "Johnson-Cook B: strain hardening modulus (Pa)", "", jc->B, &jc->B, NULL));
  PetscCall(PetscOptionsReal("-jc_n", "Johnson-Cook n: strain hardening exponent", "", jc->n, &jc->n, NULL));
  PetscCall(PetscOptionsReal("-jc_c", "Johnson-Cook C: strain-rate coefficient", "", jc->C, &jc->C, NULL));
  PetscCall(PetscOptionsReal("-jc_m", "Johnson-Cook m: thermal softening exponent", "", jc->m, &jc->m, NULL));
  PetscCall(PetscOptionsReal("-jc_melt_temperature", "Johnson-Cook melt temperature (K)", "", jc->tmelt, &jc->tmelt, &set));
  PetscCheck(set, s->comm, PETSC_ERR_ARG_WRONG, "Missing -%sjc_melt_temperature for strength model johnson_cook", s->prefix);
  PetscCall(PetscOptionsReal("-jc_reference_strain_rate", "Johnson-Cook reference strain rate (1/s)", "", jc->epsdot0, &jc->epsdot0, NULL));
  PetscCheck(jc->A >= 0 && jc->B >= 0 && jc->n > 0 && jc->C >= 0 && jc->m > 0, s->comm, PETSC_ERR_ARG_OUTOFRANGE, "Non-physical Johnson-Cook constants -%sjc_{a,b,n,c,m} = %g %g %g %g %g", s->prefix, (double)jc->A, (double)jc->B, (double)jc->n, (double)jc->C, (double)jc->m);
  PetscCheck(jc->tmelt > s->troom, s->comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sjc_melt_temperature %g must exceed -%sroom_temperature %g", s->prefix, (double)jc->tmelt, s->prefix, (double)s->troom);
  PetscCheck(jc->epsdot0 > 0, s->comm, PETSC_ERR_ARG_OUTOFRANGE, "-%sjc_reference_strain_rate %g must be > 0", s->prefix, (double)jc->epsdot0);
  PetscFunctionReturn(0);
}

static PetscErrorCode SpallStrengthView_JohnsonCook(SpallStrength s, PetscViewer viewer)
{
  Strength_JC *jc = (Strength_JC *)s->data;

  PetscFunctionBegin;
  PetscCall(PetscViewerASCIIPrintf(viewer, "A %g Pa, B %g Pa, n %g, C %g, m %g, T_melt %g K, T_room %g K, rate0 %g 1/s, c_v %g J/kg/K\n", (double)jc->A, (double)jc->B, (double)jc->n, (double)jc->C, (double)jc->m, (double)jc->tmelt, (double)s->troom, (double)jc->epsdot0, (double)s->cv));
  PetscFunctionReturn(0);
}

PetscErrorCode SpallStrengthCreate_JohnsonCook(SpallStrength s)
{
  Strength_JC *jc;

  PetscFunctionBegin;
  PetscCall(PetscNew(&jc));
  jc->n                 = 1.0;
  jc->m                 = 1.0;
  jc->epsdot0           = 1.0;
  s->data               = jc;
  s->plastic            = PETSC_TRUE;
  s->hardening          = PETSC_TRUE;
  s->ops.yield          = SpallStrengthYield_JohnsonCook;
  s->ops.setfromoptions = SpallStrengthSetFromOptions_JohnsonCook;
  s->ops.view           = SpallStrengthView_JohnsonCook;
  PetscFunctionReturn(0);
}
