/* Fidelity presets: -sph_fidelity draft|standard|high selects a named set of numerical options kept in
   share/presets/<regime>_<dim>d_<fidelity>.opts, or share/presets/<regime>_<fidelity>.opts where there is no
   file for the scene's dimension (-dim as the scene or command line gives it, else Spall's default 3); each
   directory of -presets_path is searched for the first name, then the second, before the next directory.
   The regime follows from the materials of the scene's bodies:
     fracture  some material has a damage model (-material_<m>_damage_type)
     solid     some material has a strength model (-material_<m>_strength_type), none has damage
     gas       otherwise
   so the same -sph_fidelity standard may set other numerics in a solid scene than in a gas scene, and in a
   1D gas scene than in a 2D or 3D one. A preset is applied below the scene and the command line: only keys
   that are not set yet are inserted (as the material library does), so every option the user gives still
   wins. It runs before any SPH option is read; the materials are peeked at by loading their library files
   early (which inserts library keys that are not set, exactly what the later material set-up would insert). */
#include <spall/private/simimpl.h>
#include <spall/private/utilimpl.h>
#include <string.h>
#include <ctype.h>

static const char *const SpallFidelities[] = {"none", "draft", "standard", "high", "SpallFidelity", "SPALL_FIDELITY_", NULL};

/* Read an options file on rank 0 and broadcast it; "key value" pairs (value may be empty) with comments
   removed, as one string "k1 v1\nk2\n..." per line. found = PETSC_FALSE if the file cannot be read. */
static PetscErrorCode SpallPresetRead_Private(MPI_Comm comm, const char path[], char **pairs, PetscBool *found)
{
  PetscMPIInt rank;
  char       *buf = NULL, *out, *tok, *save = NULL;
  long        len = 0;
  size_t      olen;

  PetscFunctionBegin;
  *pairs = NULL;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  if (rank == 0) {
    FILE *fp = fopen(path, "r");
    if (fp) {
      fseek(fp, 0, SEEK_END);
      len = ftell(fp);
      fseek(fp, 0, SEEK_SET);
      PetscCall(PetscMalloc1(len + 1, &buf));
      if (fread(buf, 1, (size_t)len, fp) != (size_t)len) len = -1;
      else buf[len] = 0;
      fclose(fp);
    } else len = -1;
  }
  PetscCallMPI(MPI_Bcast(&len, 1, MPI_LONG, 0, comm));
  *found = (PetscBool)(len >= 0);
  if (len < 0) {
    PetscCall(PetscFree(buf));
    PetscFunctionReturn(0);
  }
  if (rank) PetscCall(PetscMalloc1(len + 1, &buf));
  PetscCallMPI(MPI_Bcast(buf, (int)len + 1, MPI_CHAR, 0, comm));
  for (long i = 0; i < len; i++) {
    if (buf[i] == '#')
      while (i < len && buf[i] != '\n') buf[i++] = ' ';
    if (buf[i] == '\n' || buf[i] == '\r' || buf[i] == '\t') buf[i] = ' ';
  }
  olen = (size_t)len + 2;
  PetscCall(PetscCalloc1(olen, &out));
  tok = strtok_r(buf, " ", &save);
  while (tok) {
    char     *next    = strtok_r(NULL, " ", &save);
    PetscBool iskey   = (PetscBool)(tok[0] == '-' && isalpha((unsigned char)tok[1]));
    PetscBool nextkey = (PetscBool)(next && next[0] == '-' && isalpha((unsigned char)next[1]));
    if (iskey) {
      PetscCall(PetscStrlcat(out, tok, olen));
      if (next && !nextkey) {
        PetscCall(PetscStrlcat(out, " ", olen));
        PetscCall(PetscStrlcat(out, next, olen));
        next = strtok_r(NULL, " ", &save);
      }
      PetscCall(PetscStrlcat(out, "\n", olen));
    }
    tok = next;
  }
  PetscCall(PetscFree(buf));
  *pairs = out;
  PetscFunctionReturn(0);
}

/* gas, solid or fracture from the materials of the bodies; known = PETSC_FALSE without -bodies */
static PetscErrorCode SpallPresetRegime_Private(SpallSim sim, char regime[], size_t len, PetscBool *known)
{
  char      list[4096] = "", names[SPALL_MAX_BODIES][SPALL_MAX_NAME];
  PetscInt  nb         = 0;
  PetscBool set, strength = PETSC_FALSE, damage = PETSC_FALSE;

  PetscFunctionBegin;
  PetscCall(PetscStrncpy(regime, "gas", len));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-bodies", list, sizeof(list), &set));
  *known = set;
  if (!set) PetscFunctionReturn(0);
  PetscCall(SpallParseNameList(sim->comm, "-bodies", list, SPALL_MAX_BODIES, &nb, names));
  for (PetscInt b = 0; b < nb; b++) {
    char opt[2 * SPALL_MAX_NAME + 16], mname[SPALL_MAX_NAME], key[2 * SPALL_MAX_NAME + 32], type[SPALL_MAX_NAME];
    PetscCall(PetscSNPrintf(opt, sizeof(opt), "-body_%s_material", names[b]));
    PetscCall(PetscOptionsGetString(NULL, NULL, opt, mname, sizeof(mname), &set));
    if (!set || !mname[0]) continue; /* reported later by the body set-up */
    PetscCall(SpallMaterialLoadLibrary(sim, mname, opt));
    PetscCall(PetscSNPrintf(key, sizeof(key), "-material_%s_strength_type", mname));
    PetscCall(PetscOptionsGetString(NULL, NULL, key, type, sizeof(type), &set));
    if (set && strcmp(type, "none")) strength = PETSC_TRUE;
    PetscCall(PetscSNPrintf(key, sizeof(key), "-material_%s_damage_type", mname));
    PetscCall(PetscOptionsGetString(NULL, NULL, key, type, sizeof(type), &set));
    if (set && strcmp(type, "none")) damage = PETSC_TRUE;
  }
  PetscCall(PetscStrncpy(regime, damage ? "fracture" : (strength ? "solid" : "gas"), len));
  PetscFunctionReturn(0);
}

/* the first file <dir>/<regime>_<dim>d_<fidelity>.opts or <dir>/<regime>_<fidelity>.opts found on the
   ':'-separated path, both names tried in each directory before the next one */
static PetscErrorCode SpallPresetFind_Private(SpallSim sim, const char path[], const char regime[], PetscInt dim, const char fidelity[], char file[], size_t flen, char **pairs)
{
  char      p[4 * PETSC_MAX_PATH_LEN], *s, *e;
  PetscBool found = PETSC_FALSE;

  PetscFunctionBegin;
  *pairs = NULL;
  PetscCall(PetscStrncpy(p, path, sizeof(p)));
  s = p;
  while (s && *s && !found) {
    e = strchr(s, ':');
    if (e) *e = 0;
    PetscCall(PetscSNPrintf(file, flen, "%s/%s_%" PetscInt_FMT "d_%s.opts", s, regime, dim, fidelity));
    PetscCall(SpallPresetRead_Private(sim->comm, file, pairs, &found));
    if (!found) {
      PetscCall(PetscSNPrintf(file, flen, "%s/%s_%s.opts", s, regime, fidelity));
      PetscCall(SpallPresetRead_Private(sim->comm, file, pairs, &found));
    }
    s = e ? e + 1 : NULL;
  }
  if (!found) file[0] = 0;
  PetscFunctionReturn(0);
}

/* "k1 v1; k2 v2" from the pairs string, for -help and the report */
static PetscErrorCode SpallPresetFormat_Private(const char pairs[], char out[], size_t len)
{
  PetscFunctionBegin;
  out[0] = 0;
  for (const char *c = pairs; c && *c; c++) {
    char ch[2] = {*c == '\n' ? 0 : *c, 0};
    if (*c == '\n') {
      if (c[1]) PetscCall(PetscStrlcat(out, ", ", len));
    } else PetscCall(PetscStrlcat(out, ch, len));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode SpallPresetsApply(SpallSim sim)
{
  SpallPreset *pr  = &sim->preset;
  PetscEnum    fid = (PetscEnum)0;
  PetscBool    help, known = PETSC_FALSE;
  PetscInt     dim = sim->dim;
  char         path[4 * PETSC_MAX_PATH_LEN], helptext[8192], regime[16];
  char        *pairs[4] = {NULL, NULL, NULL, NULL}, files[4][PETSC_MAX_PATH_LEN];

  PetscFunctionBegin;
  PetscCall(PetscMemzero(pr, sizeof(*pr)));
  PetscCall(PetscOptionsHasName(NULL, NULL, "-help", &help));
  PetscCall(PetscStrncpy(path, SPALL_SOURCE_SHARE_DIR "/presets:" SPALL_SHARE_DIR "/presets", sizeof(path)));
  PetscCall(PetscOptionsGetString(NULL, NULL, "-presets_path", path, sizeof(path), NULL));
  PetscCall(PetscOptionsGetEnum(NULL, NULL, "-sph_fidelity", SpallFidelities, &fid, NULL));
  if (!fid && !help) { /* no preset: only register the options, so they show as used and in -help */
    PetscOptionsBegin(sim->comm, NULL, "Fidelity presets", "SpallSim");
    PetscCall(PetscOptionsEnum("-sph_fidelity", "Numerics preset (share/presets/<regime>_<dim>d_<fidelity>.opts, else <regime>_<fidelity>.opts), below the scene and command line", "", SpallFidelities, fid, &fid, NULL));
    PetscCall(PetscOptionsString("-presets_path", "':'-separated directories of the preset files", "", path, path, sizeof(path), NULL));
    PetscOptionsEnd();
    PetscFunctionReturn(0);
  }
  PetscCall(SpallPresetRegime_Private(sim, regime, sizeof(regime), &known));
  PetscCall(PetscStrncpy(pr->regime, regime, sizeof(pr->regime)));
  PetscCall(PetscOptionsGetInt(NULL, NULL, "-dim", &dim, NULL)); /* read again (and checked) by the scene set-up */
  /* the three presets of this regime (for -help), or only the chosen one */
  for (PetscInt f = 1; f <= 3; f++) {
    char *file = files[f];
    if (!help && f != (PetscInt)fid) continue;
    PetscCall(SpallPresetFind_Private(sim, path, regime, dim, SpallFidelities[f], file, sizeof(files[f]), &pairs[f]));
    if (f == (PetscInt)fid) {
      PetscCheck(pairs[f], sim->comm, PETSC_ERR_FILE_OPEN, "-sph_fidelity %s: no preset file %s_%s.opts (nor %s_%" PetscInt_FMT "d_%s.opts) for the %s regime of this %" PetscInt_FMT "D scene on -presets_path %s", SpallFidelities[f], regime, SpallFidelities[f], regime, dim, SpallFidelities[f], regime, dim, path);
      PetscCall(PetscStrncpy(pr->file, file, sizeof(pr->file)));
    }
  }
  PetscCall(PetscSNPrintf(helptext, sizeof(helptext), "Numerics preset for the %s regime of this %" PetscInt_FMT "D scene%s, applied below the scene and the command line (their options win):", regime, dim, known ? " (from its materials)" : " (no -bodies: gas assumed)"));
  for (PetscInt f = 1; f <= 3; f++) {
    char line[2048];
    if (!pairs[f]) continue;
    PetscCall(SpallPresetFormat_Private(pairs[f], line, sizeof(line)));
    PetscCall(PetscStrlcat(helptext, " ", sizeof(helptext)));
    PetscCall(PetscStrlcat(helptext, SpallFidelities[f], sizeof(helptext)));
    PetscCall(PetscStrlcat(helptext, " = ", sizeof(helptext)));
    PetscCall(PetscStrlcat(helptext, line, sizeof(helptext)));
    {
      const char *base = strrchr(files[f], '/');
      PetscCall(PetscStrlcat(helptext, " (", sizeof(helptext)));
      PetscCall(PetscStrlcat(helptext, base ? base + 1 : files[f], sizeof(helptext)));
      PetscCall(PetscStrlcat(helptext, ")", sizeof(helptext)));
    }
    if (f < 3 && pairs[f + 1]) PetscCall(PetscStrlcat(helptext, ";", sizeof(helptext)));
  }
  PetscOptionsBegin(sim->comm, NULL, "Fidelity presets", "SpallSim");
  PetscCall(PetscOptionsEnum("-sph_fidelity", helptext, "", SpallFidelities, fid, &fid, NULL));
  PetscCall(PetscOptionsString("-presets_path", "':'-separated directories of the preset files <regime>_<dim>d_<fidelity>.opts and <regime>_<fidelity>.opts", "", path, path, sizeof(path), NULL));
  PetscOptionsEnd();
  pr->fidelity = (PetscInt)fid;
  if (fid) { /* insert the keys that are not set yet */
    char *save = NULL, *line;
    for (line = strtok_r(pairs[fid], "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
      char     *sp = strchr(line, ' ');
      PetscBool has;
      if (sp) *sp = 0;
      PetscCall(PetscOptionsHasName(NULL, NULL, line, &has));
      if (has) {
        if (pr->kept[0]) PetscCall(PetscStrlcat(pr->kept, " ", sizeof(pr->kept)));
        PetscCall(PetscStrlcat(pr->kept, line, sizeof(pr->kept)));
      } else {
        PetscCall(PetscOptionsSetValue(NULL, line, sp ? sp + 1 : NULL));
        if (pr->applied[0]) PetscCall(PetscStrlcat(pr->applied, " ", sizeof(pr->applied)));
        PetscCall(PetscStrlcat(pr->applied, line, sizeof(pr->applied)));
        if (sp) {
          PetscCall(PetscStrlcat(pr->applied, " ", sizeof(pr->applied)));
          PetscCall(PetscStrlcat(pr->applied, sp + 1, sizeof(pr->applied)));
        }
      }
    }
    PetscCall(PetscInfo(NULL, "-sph_fidelity %s (%s): set %s; kept %s\n", SpallFidelities[fid], pr->file, pr->applied, pr->kept));
  }
  for (PetscInt f = 0; f < 4; f++) PetscCall(PetscFree(pairs[f]));
  PetscFunctionReturn(0);
}

const char *SpallPresetFidelityName(PetscInt f)
{
  return (f >= 0 && f <= 3) ? SpallFidelities[f] : "?";
}
