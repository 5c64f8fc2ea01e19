#pragma once
// PETSc for the minimisers: initialised once, after MPI, on first use; finalised when MPI is
// (from MPI_COMM_SELF's attribute destructor, which MPI_Finalize runs first). PETSc reads no
// command line, no ~/.petscrc, ./.petscrc or ./petscrc and no PETSC_OPTIONS or
// PETSC_OPTIONS_YAML (unset at initialisation): its options come from the job file only
// (set_options), and PETSc installs no signal handlers (the run's checkpoint-on-SIGTERM stays).
#include <petscsys.h>

#include <exception>
#include <string>
#include <vector>

namespace pardem::minimize {

void ensure_petsc();
// Which of PETSC_OPTIONS and PETSC_OPTIONS_YAML the environment set (non-empty) when this was
// first called (by ensure_petsc at the latest): PETSc does not see them.
const std::vector<std::string>& ignored_petsc_environment();

// Replaces PETSc's whole options database by `options` ("-key value ..."); `where` names the
// job-file key they came from, for error messages.
void set_options(const std::string& options, const std::string& where);
// Options of the database that nothing queried since set_options (typing errors, usually).
std::vector<std::string> unused_options();

// Throws pardem::Error naming `what` if a PETSc call failed (rethrowing an exception that one
// of our callbacks kept while PETSc was on the stack).
void check(PetscErrorCode ierr, const char* what);
// Callbacks called from PETSc keep their exception here instead of unwinding through C.
void keep_exception(std::exception_ptr e);
void rethrow_kept_exception();

// Runs f for PETSc (a C library: no exception may unwind through it); returns PETSc's error code.
template <class F>
PetscErrorCode guarded(F&& f) {
  try {
    f();
    return 0;
  } catch (...) {
    keep_exception(std::current_exception());
    return PETSC_ERR_LIB;
  }
}

}  // namespace pardem::minimize
