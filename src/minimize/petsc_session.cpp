#include "pardem/minimize/petsc_session.hpp"

#include <mpi.h>

#include <cstdlib>

#include "pardem/core/error.hpp"

namespace pardem::minimize {

namespace {

std::exception_ptr g_kept;
std::string g_where;

int finalize_petsc(MPI_Comm, int, void*, void*) {
  PetscBool done = PETSC_FALSE;
  PetscFinalized(&done);
  if (!done) PetscFinalize();
  return MPI_SUCCESS;
}

}  // namespace

void ensure_petsc() {
  PetscBool up = PETSC_FALSE;
  PetscInitialized(&up);
  if (up) return;
  int mpi_up = 0;
  MPI_Initialized(&mpi_up);
  if (!mpi_up) throw Error("PETSc: MPI must be initialised first");
  // PetscInitialize reads PETSC_OPTIONS, PETSC_OPTIONS_YAML, ~/.petscrc, ./.petscrc and ./petscrc
  // into the options database, and acts on some of them at once (-history, -log_view,
  // -start_in_debugger): none may reach it behind the job's back (issue 34). -skip_petscrc counts
  // only among the arguments, and there -no_signal_handler governs PetscInitialize itself.
  ignored_petsc_environment();  // (noted for the start-up report before it is cleared)
  unsetenv("PETSC_OPTIONS");
  unsetenv("PETSC_OPTIONS_YAML");
  static char name[] = "pardem-mpi", skip[] = "-skip_petscrc", no_handler[] = "-no_signal_handler";
  static char* args[] = {name, skip, no_handler, nullptr};
  int argc = 3;
  char** argv = args;
  if (PetscInitialize(&argc, &argv, nullptr, nullptr)) throw Error("PETSc: PetscInitialize failed");
  // Errors come back as codes (turned into exceptions by check), without PETSc's traceback.
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
  int key = MPI_KEYVAL_INVALID;
  MPI_Comm_create_keyval(MPI_COMM_NULL_COPY_FN, finalize_petsc, &key, nullptr);
  MPI_Comm_set_attr(MPI_COMM_SELF, key, nullptr);
  set_options("", "");
}

const std::vector<std::string>& ignored_petsc_environment() {
  static const std::vector<std::string> set = [] {
    std::vector<std::string> v;
    for (const char* name : {"PETSC_OPTIONS", "PETSC_OPTIONS_YAML"})
      if (const char* value = std::getenv(name); value && *value) v.emplace_back(name);
    return v;
  }();
  return set;
}

void set_options(const std::string& options, const std::string& where) {
  ensure_petsc();
  check(PetscOptionsClear(nullptr), "PetscOptionsClear");
  g_where = where;
  if (PetscOptionsInsertString(nullptr, options.c_str()))
    throw JobError(where + ": PETSc cannot read the options \"" + options + "\"");
}

std::vector<std::string> unused_options() {
  PetscInt n = 0;
  char** names = nullptr;
  char** values = nullptr;
  std::vector<std::string> out;
  if (PetscOptionsLeftGet(nullptr, &n, &names, &values)) return out;
  for (PetscInt i = 0; i < n; ++i) out.push_back(std::string("-") + names[i]);
  PetscOptionsLeftRestore(nullptr, &n, &names, &values);
  return out;
}

void keep_exception(std::exception_ptr e) {
  if (!g_kept) g_kept = e;
}

void rethrow_kept_exception() {
  if (!g_kept) return;
  std::exception_ptr e = g_kept;
  g_kept = nullptr;
  std::rethrow_exception(e);
}

void check(PetscErrorCode ierr, const char* what) {
  if (!ierr) return;
  rethrow_kept_exception();
  const char* text = nullptr;
  PetscErrorMessage(ierr, &text, nullptr);
  throw Error(std::string("PETSc: ") + what + " failed (" + (text ? text : "?") + ")");
}

}  // namespace pardem::minimize
