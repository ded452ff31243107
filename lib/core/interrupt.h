// Ctrl-C: the first SIGINT (or SIGTERM) only sets a flag, which long loops
// poll at safe points (between behaviour steps, per lattice slab, between
// swarms, before an output is renamed into place) and answer by throwing
// ErrorKind::Interrupted; the top level exits 130. Unwinding removes the
// temporary files, so no output is left half-written. A second signal
// restores the default action and ends the process at once.
#pragma once

namespace vf {

// Installs the handlers (the command-line tool does; the library never does).
void installInterruptHandler();
bool interrupted();
// Throws Error(Interrupted) naming `during` when a signal has arrived.
void throwIfInterrupted(const char* during);
// For tests: sets or clears the flag as a signal would.
void setInterrupted(bool on);

}  // namespace vf
