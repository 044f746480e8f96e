#include <spall/private/strengthimpl.h>
#include <spall/private/utilimpl.h>

PetscFunctionList SpallStrengthList = NULL;

PetscErrorCode SpallStrengthRegister(const char name[], PetscErrorCode (*create)(SpallStrength))
{
  PetscFunctionBegin;
  PetscCall(PetscFunctionListAdd(&SpallStrengthList, name, create));
  PetscFunctionReturn(0);
}

PetscErrorCode SpallStrengthCreate(MPI_Comm comm, const char prefix[], SpallStrength *str)
{
  SpallStrength s;

  PetscFunctionBegin;
  PetscCall(PetscNew(&s));
  s->comm            = comm;
  s->troom           = 293.15;
  s->rate_plastic    = PETSC_TRUE;
  s->rate_consistent = PETSC_TRUE; /* converges in dt (examples/taylor_bar/README.md, "One-factor study") */
  PetscCall(PetscStrncpy(s->prefix, prefix ? prefix : "", sizeof(s->prefix)));
  *str = s;
  PetscFunctionReturn(0);
}

PetscErrorCode SpallStrengthSetType(SpallStrength s, SpallStrengthType type)
{
  PetscErrorCode (*create)(SpallStrength) = NULL;
  char list[512];

  PetscFunctionBegin;
  PetscCall(PetscFunctionListFind(SpallStrengthList, type, &create));
  if (!create) PetscCall(SpallFunctionListNames(SpallStrengthList, list, sizeof(list)));
  PetscCheck(create, s->comm, PETSC_ERR_ARG_UNKNOWN_TYPE, "Unknown strength model -%sstrength_type %s (known: none, %s)", s->prefix, type, list);
  if (s->ops.destroy) PetscCall((*s->ops.destroy)(s));
  PetscCall(PetscMemzero(&s->ops, sizeof(s->ops)));
  s->data      = NULL;
  s->plastic   = PETSC_FALSE;
  s->hardening = PETSC_FALSE;
  PetscCall(PetscStrncpy(s->type_name, type, sizeof(s->type_name)));
  PetscCall((*create)(s));
  PetscFunctionReturn(0);
}

/* Common options (shear modulus, specific heat) then the model's own. */
PetscErrorCode SpallStrengthSetFromOptions(SpallStrength s)
{
  PetscBool set;

  PetscFunctionBegin;
  PetscOptionsBegin(s->comm, s->prefix, "Strength", "SpallStrength");
  PetscCall(PetscOptionsReal("-shear_modulus", "Shear modulus G (Pa)", "", s->G, &s->G, &set));
  PetscCall(PetscOptionsReal("-specific_heat", "Specific heat c_v (J/kg/K) for the temperature T = T_room + e/c_v", "", s->cv, &s->cv, NULL));
  PetscCall(PetscOptionsReal("-room_temperature", "Temperature of the material at e = 0 (K)", "", s->troom, &s->troom, NULL));
  {
    const char *measures[] = {"plastic", "total", "consistent", "SpallStrainRateMeasure", "", NULL};
    PetscInt    im         = s->rate_consistent ? 2 : (s->rate_plastic ? 0 : 1);
    PetscCall(PetscOptionsEList("-strain_rate_measure", "Strain rate seen by a rate-dependent yield stress: consistent (default: plastic strain rate of the step itself, solved with the return; converges in dt), plastic (equivalent plastic strain rate of the previous step: does not converge in dt) or total (equivalent deviatoric strain rate)", "", measures, 3, measures[im], &im, NULL));
    s->rate_plastic    = im != 1 ? PETSC_TRUE : PETSC_FALSE;
    s->rate_consistent = im == 2 ? PETSC_TRUE : PETSC_FALSE;
  }
  if (s->ops.setfromoptions) PetscCall((*s->ops.setfromoptions)(s, PetscOptionsObject));
  PetscOptionsEnd();
  PetscCheck(set, s->comm, PETSC_ERR_ARG_WRONG, "Missing -%sshear_modulus for strength model %s", s->prefix, s->type_name);
  PetscCheck(s->G > 0, s->comm, PETSC_ERR_ARG_OUTOFRANGE, "Non-physical -%sshear_modulus %g: must be > 0", s->prefix, (double)s->G);
  PetscCheck(s->cv >= 0, s->comm, PETSC_ERR_ARG_OUTOFRANGE, "Non-physical -%sspecific_heat %g: must be > 0", s->prefix, (double)s->cv);
  PetscFunctionReturn(0);
}

PetscErrorCode SpallStrengthView(SpallStrength s, PetscViewer viewer)
{
  PetscFunctionBegin;
  PetscCall(PetscViewerASCIIPrintf(viewer, "strength %s: G = %g Pa%s\n", s->type_name, (double)s->G, s->plastic ? "" : " (no yield)"));
  if (s->ops.view) {
    PetscCall(PetscViewerASCIIPushTab(viewer));
    PetscCall((*s->ops.view)(s, viewer));
    PetscCall(PetscViewerASCIIPopTab(viewer));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SpallStrengthDestroy(SpallStrength *s)
{
  PetscFunctionBegin;
  if (!*s) PetscFunctionReturn(0);
  if ((*s)->ops.destroy) PetscCall(((*s)->ops.destroy)(*s));
  PetscCall(PetscFree((*s)->data));
  PetscCall(PetscFree(*s));
  PetscFunctionReturn(0);
}

PetscErrorCode SpallStrengthGetShearModulus(SpallStrength s, PetscReal *G)
{
  PetscFunctionBegin;
  *G = s->G;
  PetscFunctionReturn(0);
}

PetscErrorCode SpallStrengthYield(SpallStrength s, PetscInt n, const PetscReal epsp[], const PetscReal epsdot[], const PetscReal T[], PetscReal Y[])
{
  PetscFunctionBegin;
  if (s->ops.yield) PetscCall((*s->ops.yield)(s, n, epsp, epsdot, T, Y));
  else
    for (PetscInt i = 0; i < n; i++) Y[i] = PETSC_MAX_REAL;
  PetscFunctionReturn(0);
}

PetscErrorCode SpallStrengthTemperature(SpallStrength s, PetscInt n, const PetscReal e[], PetscReal T[])
{
  PetscFunctionBegin;
  for (PetscInt i = 0; i < n; i++) T[i] = s->cv > 0 ? s->troom + e[i] / s->cv : s->troom;
  PetscFunctionReturn(0);
}
