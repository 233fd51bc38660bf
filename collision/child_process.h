// Running a piece of work in a fork()ed child process, so that a crash, an abort or a hang in
// it (e.g. in assimp reading a malformed file) cannot take the calling program down.
#pragma once

#include <functional>
#include <string>

namespace droplet::collision {

// What became of the child.
struct ChildOutcome {
  enum class End { exited, signalled, timed_out };
  End end = End::exited;
  int code = 0;      // exit status (exited) or signal number (signalled)
  std::string data;  // everything the child wrote to its pipe before it ended
};

// Forks; the child calls work(fd) with the write end of a pipe and then _exit(0) (_exit(2)
// when work throws), without running atexit handlers or destructors of the parent's objects.
// The parent reads the pipe until the child closes it, waits for the child, and kills it
// (SIGKILL) once `timeout_seconds` have passed. Throws std::runtime_error when the pipe or the
// child cannot be made.
ChildOutcome run_in_child(const std::function<void(int fd)>& work, double timeout_seconds);

// Writes all of `bytes` to fd (retrying on EINTR and short writes); false on an error.
bool write_all(int fd, const std::string& bytes);

// "SIGSEGV", "SIGABRT", ... or "signal N".
std::string signal_name(int signal);

}  // namespace droplet::collision
