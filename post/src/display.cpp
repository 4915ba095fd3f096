// The X display that the pictures render on. Debian's VTK 9.1 renders through X only (no EGL,
// no OSMesa), so even off-screen pictures need an X server; VTK aborts the process on a DISPLAY
// it cannot connect to, so the connection is made here first.
//
// - A DISPLAY that is reachable and has GLX is used. Its connection is kept open until the
//   process ends and handed to VTK's windows: a server that resets when its last client leaves
//   (plain `xvfb-run -a`) would otherwise reset between a probe and VTK's own connection, and
//   VTK connecting during the reset aborts or crashes.
// - Otherwise a private Xvfb is started for the process (`-noreset -nolisten tcp`, the display
//   number chosen by the server itself through -displayfd, so that two processes never pick the
//   same one), when one is installed. It is stopped at exit, and dies with the process
//   (PR_SET_PDEATHSIG) when that ends by a signal.
// - Otherwise the pictures are skipped with the reason (renderDisplay().reason).
#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vtkRenderWindow.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <thread>

#include "post_internal.hpp"

namespace shiprk::post {

namespace {

using OpenDisplay = void* (*)(const char*);
using CloseDisplay = int (*)(void*);
using QueryExtension = int (*)(void*, const char*, int*, int*, int*);

struct X11 {
  void* lib = nullptr;
  OpenDisplay open = nullptr;
  CloseDisplay close = nullptr;
  QueryExtension query = nullptr;
  X11() {
    // libX11 is loaded by VTK's X render window anyway: this is the same copy.
    lib = dlopen("libX11.so.6", RTLD_LAZY | RTLD_LOCAL);
    if (lib == nullptr) return;
    open = reinterpret_cast<OpenDisplay>(dlsym(lib, "XOpenDisplay"));
    close = reinterpret_cast<CloseDisplay>(dlsym(lib, "XCloseDisplay"));
    query = reinterpret_cast<QueryExtension>(dlsym(lib, "XQueryExtension"));
  }
  bool ok() const { return open != nullptr && close != nullptr && query != nullptr; }
};

X11& x11() {
  static X11 x;  // never unloaded: the connection below outlives any destructor order
  return x;
}

/// Connects to `name`; empty problem and an open connection if it can be rendered on.
void* connect(const std::string& name, std::string& problem) {
  X11& x = x11();
  if (!x.ok()) {
    problem = "libX11 cannot be loaded";
    return nullptr;
  }
  void* c = x.open(name.c_str());
  if (c == nullptr) {
    problem = "DISPLAY=" + name + " is not reachable";
    return nullptr;
  }
  int op = 0, event = 0, error = 0;
  if (x.query(c, "GLX", &op, &event, &error) == 0) {
    x.close(c);
    problem = "DISPLAY=" + name + " has no GLX (OpenGL) extension";
    return nullptr;
  }
  problem.clear();
  return c;
}

std::string findXvfb() {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (dir.empty()) continue;
    const std::string candidate = dir + "/Xvfb";
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

class Display {
 public:
  Display() {
    const char* env = std::getenv("DISPLAY");
    std::string given;
    if (env != nullptr && env[0] != '\0') {
      connection_ = connect(env, given);
      if (connection_ != nullptr) {
        state_.usable = true;
        state_.name = env;
        return;
      }
    } else {
      given = "no X display (DISPLAY unset)";
    }
    const std::string xvfb = findXvfb();
    if (xvfb.empty()) {
      state_.reason = given +
                      " and no Xvfb to start one (Debian package xvfb); this VTK renders "
                      "through X only: install xvfb or run under `xvfb-run -a`";
      return;
    }
    std::string why;
    if (startXvfb(xvfb, why)) {
      state_.usable = true;
      state_.privateServer = true;
      setenv("DISPLAY", state_.name.c_str(), 1);  // for any X connection VTK makes itself
      return;
    }
    state_.reason = given + ", and the private X server failed: " + why;
  }

  ~Display() {
    if (connection_ != nullptr) x11().close(connection_);
    connection_ = nullptr;
    stopXvfb();
  }

  const DisplayState& state() const { return state_; }
  void* connection() const { return connection_; }

 private:
  bool startXvfb(const std::string& xvfb, std::string& why) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) {
      why = std::string("pipe: ") + std::strerror(errno);
      return false;
    }
    const int devnull = open("/dev/null", O_RDWR | O_CLOEXEC);
    const pid_t parent = getpid();
    const char* argv[] = {xvfb.c_str(),   "-displayfd", "3",         "-screen", "0",
                          "1600x1200x24", "-noreset",   "-nolisten", "tcp",     nullptr};
    const pid_t pid = fork();
    if (pid == 0) {  // only async-signal-safe calls until exec
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (getppid() != parent) _exit(127);
      if (devnull >= 0) {
        dup2(devnull, 0);
        dup2(devnull, 1);
        dup2(devnull, 2);
      }
      if (dup2(fds[1], 3) < 0) _exit(127);
      // Nothing else inherited: a pipe the caller reads our output from must close with us.
      for (int fd = 4; fd < 1024; ++fd) close(fd);
      execv(argv[0], const_cast<char* const*>(argv));
      _exit(127);
    }
    close(fds[1]);
    if (devnull >= 0) close(devnull);
    if (pid < 0) {
      close(fds[0]);
      why = std::string("fork: ") + std::strerror(errno);
      return false;
    }
    pid_ = pid;
    // The server writes its display number when it accepts connections.
    std::string number;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (number.find('\n') == std::string::npos) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                            deadline - std::chrono::steady_clock::now())
                            .count();
      if (left <= 0) break;
      pollfd p{fds[0], POLLIN, 0};
      const int r = poll(&p, 1, static_cast<int>(left));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) break;
      char buf[32];
      const ssize_t n = read(fds[0], buf, sizeof buf);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      number.append(buf, static_cast<std::size_t>(n));
    }
    close(fds[0]);
    const std::size_t end = number.find('\n');
    if (end == std::string::npos || end == 0) {
      why = xvfb + " did not report a display within 20 s";
      stopXvfb();
      return false;
    }
    number.resize(end);
    state_.name.assign(1, ':');  // not ":" + …: GCC 12 warns falsely (-Wrestrict) on that
    state_.name.append(number);
    std::string problem;
    connection_ = connect(state_.name, problem);
    if (connection_ == nullptr) {
      why = problem;
      stopXvfb();
      return false;
    }
    return true;
  }

  void stopXvfb() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 300; ++i) {  // up to 3 s: it removes its lock file and socket
      if (waitpid(pid_, &status, WNOHANG) != 0) {
        pid_ = 0;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, &status, 0);
    pid_ = 0;
  }

  DisplayState state_;
  void* connection_ = nullptr;
  pid_t pid_ = 0;
};

Display& display() {
  static Display d;  // set up on first use, stopped at exit
  return d;
}

}  // namespace

const DisplayState& renderDisplay() { return display().state(); }

bool canRender() { return renderDisplay().usable; }

void useDisplay(vtkRenderWindow* window) {
  if (void* c = display().connection(); c != nullptr) window->SetDisplayId(c);
}

std::string displayProblem(const std::string& name) {
  std::string problem;
  if (void* c = connect(name, problem); c != nullptr) x11().close(c);
  return problem;
}

}  // namespace shiprk::post
