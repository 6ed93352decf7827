// kessler: hybrid particle-element hypervelocity impact simulation (Fahrenthold & Horban).
static const char help[] =
    "kessler: 3-D hypervelocity impact simulation with Hamiltonian particles.\n"
    "Usage: kessler -options_file runs/default.opts [options]; kessler -help lists the options.\n";

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <new>
#include <sstream>
#include <string>

#include "kessler/app.hpp"

namespace {

// Exit codes: 0 success, 2 bad input (nothing written), 3 numerical trouble (outputs kept).
constexpr int kExitInputError = 2;

// Rank 0 of an MPI launch, before MPI is initialized (launchers export the rank).
bool first_rank() {
  for (const char* var : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK", "MV2_COMM_WORLD_RANK"})
    if (const char* v = std::getenv(var)) return std::atoi(v) == 0;
  return true;
}

// An options file as PETSc reads it: per line, '#' starts a comment, the first token is an
// option name ("-name") or "alias" with two more tokens; a nested -options_file names another
// file. Returns the first problem found, naming the file and line ("" if none).
std::string options_file_problem(const std::string& file, int depth) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) return "-options_file " + file + ": cannot read the options file (it is a directory)";
  std::ifstream in(file);
  if (!in) return "-options_file " + file + ": cannot open the options file (" + std::strerror(errno) + ")";
  if (depth > 16) return "-options_file " + file + ": options files nest more than 16 deep (does one include itself?)";
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream tokens(line);
    std::string first, second, third;
    if (!(tokens >> first)) continue;
    const std::string where = file + " line " + std::to_string(number);
    if (first == "alias") {
      if (!(tokens >> second >> third)) return "options file " + where + ": 'alias' needs two names";
      continue;
    }
    if (first[0] != '-' || first.size() < 2)
      return "options file " + where + ": '" + first + "' is not an option (option lines start with -name)";
    if (first == "-options_file") {
      if (!(tokens >> second)) return "options file " + where + ": -options_file is given without a file name";
      const std::string problem = options_file_problem(second, depth + 1);
      if (!problem.empty()) return problem.find(" (from ") == std::string::npos ? problem + " (from " + where + ")" : problem;
    }
  }
  return "";
}

// Every -options_file FILE of the command line, and every file they include, must be readable
// and well formed. PETSc would stop inside PetscInitialize with a traceback; this gives one line
// naming the file (and line) instead.
bool check_options_files(int argc, char** argv) {
  for (int k = 1; k < argc; ++k) {
    if (std::strcmp(argv[k], "-options_file") != 0) continue;
    std::string problem;
    if (k + 1 >= argc || argv[k + 1][0] == '\0' || argv[k + 1][0] == '-')
      problem = "-options_file is given without a file name";
    else
      problem = options_file_problem(argv[++k], 0);
    if (!problem.empty()) {
      if (first_rank()) std::fprintf(stderr, "kessler: error: %s\n", problem.c_str());
      return false;
    }
  }
  return true;
}

// The output directory (or its topmost ancestor) that a run would create. On an input error
// it is removed again if it did not exist before the run, so bad input leaves nothing behind.
class OutputGuard {
 public:
  void arm(const std::string& dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path p = fs::absolute(dir, ec).lexically_normal();
    if (ec || p.empty()) return;
    if (!p.has_filename()) p = p.parent_path();  // trailing '/'
    if (fs::exists(p, ec)) return;               // existed before: never removed
    while (p.has_parent_path() && p.parent_path() != p && !fs::exists(p.parent_path(), ec)) p = p.parent_path();
    created_ = p;
  }
  void remove_created(MPI_Comm comm) const {
    if (created_.empty()) return;
    PetscMPIInt rank = 0;
    MPI_Comm_rank(comm, &rank);
    MPI_Barrier(comm);
    std::error_code ec;
    if (rank == 0 && std::filesystem::exists(created_, ec)) std::filesystem::remove_all(created_, ec);
  }

 private:
  std::filesystem::path created_;
};

}  // namespace

int main(int argc, char** argv) {
  using namespace kessler;
  if (!check_options_files(argc, argv)) return kExitInputError;
  PetscCall(PetscInitialize(&argc, &argv, nullptr, help));
  int status = 0;
  {
    AppCtx ctx;
    OutputGuard output;
    std::string error;
    try {
      PetscCall(ProcessOptions(PETSC_COMM_WORLD, &ctx));
      if (ctx.config.help) {
        std::ostringstream s;
        ctx.options.print_help(s);
        PetscCall(PetscPrintf(PETSC_COMM_WORLD, "%s", s.str().c_str()));
      } else {
        output.arm(ctx.config.output_dir);
        PetscCall(RegisterLogEvents(&ctx));
        PetscCall(CreateScene(&ctx));
        PetscCall(CreateTimeStepper(&ctx));
        PetscCall(RunSimulation(&ctx));
        status = ctx.exit_status;
      }
    } catch (const InputError& e) {
      error = e.what();
    } catch (const std::bad_alloc&) {
      error = "out of memory while building the run: the scene is too large for this machine (increase the -<body>_spacing options)";
    }
    if (!error.empty()) {
      PetscCall(PetscFPrintf(PETSC_COMM_WORLD, PETSC_STDERR, "kessler: error: %s\n", error.c_str()));
      status = kExitInputError;
    }
    PetscCall(DestroyApp(&ctx));
    if (status == kExitInputError) output.remove_created(PETSC_COMM_WORLD);
  }
  PetscCall(PetscFinalize());
  return status;
}
