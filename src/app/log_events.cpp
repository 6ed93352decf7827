// PETSc log events for the phases of a run, so that -log_view shows where the time goes: the
// model's phases (thermodynamics, neighbour search, pair forces, element forces, the
// once-per-step element update) and the application's output.
#include "kessler/app.hpp"

namespace kessler {

PetscErrorCode RegisterLogEvents(AppCtx* ctx) {
  PetscClassId id;
  PetscFunctionBeginUser;
  PetscCall(PetscClassIdRegister("kessler", &id));
  LogEvents& ev = ctx->log_events;
  PetscCall(PetscLogEventRegister("KesThermo", id, &ev.phase[static_cast<int>(Phase::thermo)]));
  PetscCall(PetscLogEventRegister("KesNeighbours", id, &ev.phase[static_cast<int>(Phase::neighbours)]));
  PetscCall(PetscLogEventRegister("KesPairForces", id, &ev.phase[static_cast<int>(Phase::pair_forces)]));
  PetscCall(PetscLogEventRegister("KesElemForces", id, &ev.phase[static_cast<int>(Phase::element_forces)]));
  PetscCall(PetscLogEventRegister("KesElemUpdate", id, &ev.phase[static_cast<int>(Phase::element_update)]));
  PetscCall(PetscLogEventRegister("KesOutput", id, &ev.output));
  PetscCall(PetscLogEventRegister("KesHistory", id, &ev.history));
  PetscCall(PetscLogEventRegister("KesHalo", id, &ev.halo));
  PetscCall(PetscLogEventRegister("KesMigrate", id, &ev.migration));
  PetscCall(PetscLogEventRegister("KesPartition", id, &ev.partition));
  ev.registered = true;
  if (ctx->model) ctx->model->set_phase_observer(&ev);
  PetscFunctionReturn(0);
}

void LogEvents::begin(Phase p) {
  if (registered) PetscCallVoid(PetscLogEventBegin(phase[static_cast<int>(p)], 0, 0, 0, 0));
}

void LogEvents::end(Phase p) {
  if (registered) PetscCallVoid(PetscLogEventEnd(phase[static_cast<int>(p)], 0, 0, 0, 0));
}

}  // namespace kessler
