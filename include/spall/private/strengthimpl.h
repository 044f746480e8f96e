#ifndef SPALLSTRENGTHIMPL_H
#define SPALLSTRENGTHIMPL_H

#include <spall/spallstrength.h>

typedef struct {
  PetscErrorCode (*setfromoptions)(SpallStrength, PetscOptionItems *);
  PetscErrorCode (*yield)(SpallStrength, PetscInt, const PetscReal[], const PetscReal[], const PetscReal[], PetscReal[]);
  PetscErrorCode (*view)(SpallStrength, PetscViewer);
  PetscErrorCode (*destroy)(SpallStrength);
} SpallStrengthOps;

struct _p_SpallStrength {
  MPI_Comm         comm;
  char             type_name[SPALL_MAX_NAME];
  char             prefix[2 * SPALL_MAX_NAME]; /* "material_<m>_" */
  SpallStrengthOps ops;
  PetscReal        G;               /* shear modulus */
  PetscReal        cv, troom;       /* specific heat and reference temperature for T = troom + e/cv */
  PetscBool        plastic;         /* has a yield surface */
  PetscBool        rate_plastic;    /* rate-dependent yield sees the equivalent plastic strain rate (else the total) */
  PetscBool        rate_consistent; /* ... of the step itself, solved with the return (else of the previous step) */
  PetscBool        hardening;       /* the yield stress depends on eps_p or the rate: the consistent return solves for d (set by the implementation) */
  void            *data;
};

PETSC_EXTERN PetscErrorCode SpallStrengthCreate_Elastic(SpallStrength);
PETSC_EXTERN PetscErrorCode SpallStrengthCreate_VonMises(SpallStrength);
PETSC_EXTERN PetscErrorCode SpallStrengthCreate_JohnsonCook(SpallStrength);

#endif
