// kessler: hybrid particle-element hypervelocity impact simulation (Fahrenthold & Horban).
static const char help[] =
    "kessler: 3-D hypervelocity impact simulation with Hamiltonian particles.\n"
    "Usage: kessler -options_file runs/default.opts [options]; kessler -help lists the options.\n";

#include <iostream>
#include <sstream>

#include "kessler/app.hpp"

int main(int argc, char** argv) {
  using namespace kessler;
  PetscCall(PetscInitialize(&argc, &argv, nullptr, help));
  int status = 0;
  {
    AppCtx ctx;
    try {
      PetscCall(ProcessOptions(PETSC_COMM_WORLD, &ctx));
      if (ctx.config.help) {
        std::ostringstream s;
        ctx.options.print_help(s);
        PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s", s.str().c_str()));
      } else {
        PetscCall(CreateScene(&ctx));
        PetscCall(CreateTimeStepper(&ctx));
        PetscCall(RunSimulation(&ctx));
        status = ctx.exit_status;
      }
    } catch (const InputError& e) {
      PetscCall(PetscPrintf(PETSC_COMM_WORLD, "kessler: error: %s\n", e.what()));
      status = 2;
    }
    PetscCall(DestroyApp(&ctx));
  }
  PetscCall(PetscFinalize());
  return status;
}
