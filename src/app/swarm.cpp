// The particles on PETSc: a DMSwarm (BASIC) whose blocked "state" field is the TS state.
#include "kessler/app.hpp"

namespace kessler {

namespace {
const char* const kConstantFields[] = {"mass", "h0", "material", "body", "flags", "gid", "corners"};
constexpr int kConstantFieldCount = 7;
}

PetscErrorCode CreateSwarm(AppCtx* ctx, const ParticleSet& particles) {
  PetscFunctionBeginUser;
  DM sw;
  PetscCall(DMCreate(ctx->comm, &sw));
  PetscCall(DMSetType(sw, DMSWARM));
  PetscCall(DMSetDimension(sw, 3));
  PetscCall(DMSwarmSetType(sw, DMSWARM_BASIC));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw, "state", state::block, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw, "mass", 1, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw, "h0", 1, PETSC_REAL));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw, "material", 1, PETSC_INT));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw, "body", 1, PETSC_INT));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw, "flags", 1, PETSC_INT));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw, "gid", 1, PETSC_INT));
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw, "corners", 8, PETSC_INT));
  // Where the particle was, and its radius, when the neighbour list was built (many ranks).
  PetscCall(DMSwarmRegisterPetscDatatypeField(sw, "list_ref", 4, PETSC_REAL));
  PetscCall(DMSwarmFinalizeFieldRegister(sw));
  const PetscInt n = static_cast<PetscInt>(particles.size());
  PetscCall(DMSwarmSetLocalSizes(sw, n, 16));

  PetscReal *st, *mass, *h0;
  PetscInt *mat, *body, *flags, *gid, *corners;
  PetscCall(DMSwarmGetField(sw, "state", nullptr, nullptr, (void**)&st));
  PetscCall(DMSwarmGetField(sw, "mass", nullptr, nullptr, (void**)&mass));
  PetscCall(DMSwarmGetField(sw, "h0", nullptr, nullptr, (void**)&h0));
  PetscCall(DMSwarmGetField(sw, "material", nullptr, nullptr, (void**)&mat));
  PetscCall(DMSwarmGetField(sw, "body", nullptr, nullptr, (void**)&body));
  PetscCall(DMSwarmGetField(sw, "flags", nullptr, nullptr, (void**)&flags));
  PetscCall(DMSwarmGetField(sw, "gid", nullptr, nullptr, (void**)&gid));
  PetscCall(DMSwarmGetField(sw, "corners", nullptr, nullptr, (void**)&corners));
  for (PetscInt i = 0; i < n; ++i) {
    for (int b = 0; b < state::block; ++b) st[i * state::block + b] = particles.state[i * state::block + b];
    mass[i] = particles.mass[i];
    h0[i] = particles.h0[i];
    mat[i] = particles.material[i];
    body[i] = particles.body[i];
    flags[i] = particles.flags[i];
    gid[i] = particles.id[i];
    for (int a = 0; a < 8; ++a) corners[8 * i + a] = particles.corners[8 * i + a];
  }
  PetscCall(DMSwarmRestoreField(sw, "corners", nullptr, nullptr, (void**)&corners));
  PetscCall(DMSwarmRestoreField(sw, "gid", nullptr, nullptr, (void**)&gid));
  PetscCall(DMSwarmRestoreField(sw, "flags", nullptr, nullptr, (void**)&flags));
  PetscCall(DMSwarmRestoreField(sw, "body", nullptr, nullptr, (void**)&body));
  PetscCall(DMSwarmRestoreField(sw, "material", nullptr, nullptr, (void**)&mat));
  PetscCall(DMSwarmRestoreField(sw, "h0", nullptr, nullptr, (void**)&h0));
  PetscCall(DMSwarmRestoreField(sw, "mass", nullptr, nullptr, (void**)&mass));
  PetscCall(DMSwarmRestoreField(sw, "state", nullptr, nullptr, (void**)&st));
  ctx->swarm = sw;
  PetscCall(DMSwarmCreateGlobalVectorFromField(sw, "state", &ctx->X));
  PetscFunctionReturn(0);
}

PetscErrorCode LocalParticleCount(AppCtx* ctx, PetscInt* n) {
  PetscFunctionBeginUser;
  PetscCall(DMSwarmGetLocalSize(ctx->swarm, n));
  PetscFunctionReturn(0);
}

// The constant fields stay out while a segment runs, so the RHS reads them without copies.
PetscErrorCode HoldConstantFields(AppCtx* ctx) {
  PetscFunctionBeginUser;
  if (ctx->fields_held) PetscFunctionReturn(0);
  PetscInt n;
  void* ptr[kConstantFieldCount];
  PetscCall(DMSwarmGetLocalSize(ctx->swarm, &n));
  for (int k = 0; k < kConstantFieldCount; ++k)
    PetscCall(DMSwarmGetField(ctx->swarm, kConstantFields[k], nullptr, nullptr, &ptr[k]));
  static_assert(sizeof(PetscInt) == sizeof(int), "kessler expects 32-bit PetscInt");
  ctx->view = ParticleView{static_cast<std::size_t>(n), (const double*)ptr[0], (const double*)ptr[1],
                           (const int*)ptr[2], (const int*)ptr[3], (const int*)ptr[4], (const int*)ptr[5],
                           (const int*)ptr[6]};
  ctx->fields_held = true;
  PetscFunctionReturn(0);
}

PetscErrorCode ReleaseConstantFields(AppCtx* ctx) {
  PetscFunctionBeginUser;
  if (!ctx->fields_held) PetscFunctionReturn(0);
  void* ptr[kConstantFieldCount] = {(void*)ctx->view.mass,  (void*)ctx->view.h0,    (void*)ctx->view.material,
                                    (void*)ctx->view.body,  (void*)ctx->view.flags, (void*)ctx->view.id,
                                    (void*)ctx->view.corners};
  for (int k = kConstantFieldCount - 1; k >= 0; --k) PetscCall(DMSwarmRestoreField(ctx->swarm, kConstantFields[k], nullptr, nullptr, &ptr[k]));
  ctx->fields_held = false;
  ctx->view = ParticleView{};
  PetscFunctionReturn(0);
}

// Change the points between steps (deletion, migration): the resize recipe of a
// swarm-field state Vec under TS (TSReset, new Vec, cleared DM vectors, TSRestartStep).
PetscErrorCode ResizeSwarm(AppCtx* ctx, const std::function<PetscErrorCode()>& change) {
  PetscFunctionBeginUser;
  PetscCall(ReleaseConstantFields(ctx));
  if (ctx->ts) PetscCall(TSReset(ctx->ts));
  PetscCall(DMSwarmDestroyGlobalVectorFromField(ctx->swarm, "state", &ctx->X));
  PetscCall(VecDestroy(&ctx->work));
  PetscCall(change());
  PetscCall(DMSwarmCreateGlobalVectorFromField(ctx->swarm, "state", &ctx->X));
  ctx->model->invalidate_neighbours();
  if (ctx->ts) {
    DM tsdm;
    PetscCall(TSSetSolution(ctx->ts, ctx->X));
    PetscCall(TSGetDM(ctx->ts, &tsdm));
    PetscCall(DMClearGlobalVectors(tsdm));
    PetscCall(TSRestartStep(ctx->ts));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode RemoveParticles(AppCtx* ctx, const std::vector<char>& remove) {
  PetscFunctionBeginUser;
  PetscCall(ResizeSwarm(ctx, [&]() -> PetscErrorCode {
    PetscFunctionBeginUser;
    // Remove from the back: DMSwarmRemovePointAtIndex moves the last point into the hole.
    for (PetscInt i = static_cast<PetscInt>(remove.size()) - 1; i >= 0; --i)
      if (remove[i]) PetscCall(DMSwarmRemovePointAtIndex(ctx->swarm, i));
    PetscFunctionReturn(0);
  }));
  // Many ranks: the ghosts of the deleted particles go too.
  if (ctx->halo.active) PetscCall(Decompose(ctx, false));
  PetscFunctionReturn(0);
}

PetscErrorCode DestroyApp(AppCtx* ctx) {
  PetscFunctionBeginUser;
  PetscCall(ReleaseConstantFields(ctx));
  PetscCall(TSDestroy(&ctx->ts));
  PetscCall(VecDestroy(&ctx->work));
  if (ctx->X) PetscCall(DMSwarmDestroyGlobalVectorFromField(ctx->swarm, "state", &ctx->X));
  PetscCall(DMDestroy(&ctx->swarm));
  PetscCall(DestroyHalo(ctx));
  ctx->particle_output.reset();
  ctx->history.reset();
  PetscFunctionReturn(0);
}

}  // namespace kessler
