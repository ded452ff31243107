// Ctrl-C: the first SIGINT (or SIGTERM) only sets a flag, which long loops
// poll at safe points (between behaviour steps, per lattice slab, between
// swarms, before an output is renamed into place) through their Session
// (core/session.h), which also stops when its own interrupt() is called, and
// answer by throwing ErrorKind::Interrupted; the top level exits 130.
// Unwinding removes the temporary files, so no output is left half-written.
// A second signal restores the default action and ends the process at once.
//
// The flag is the one piece of process-wide state: a signal reaches the
// process, not a session, and its handler can only set a sig_atomic_t.
#pragma once

namespace vf {

// Installs the handlers (the command-line tool does; the library never does).
void installInterruptHandler();
// Whether a SIGINT or SIGTERM has arrived since the handler was installed.
bool signalled();
// Throws Error(Interrupted) naming `during` when signalled(): for the few
// places below any session (a reader child, an output's final rename).
void throwIfSignalled(const char* during);
// For tests: sets or clears the flag as a signal would.
void setSignalled(bool on);

}  // namespace vf
