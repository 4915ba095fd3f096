// Runs the built `shiprk` binary for the CLI tests and captures what it prints.
#pragma once

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern char** environ;

namespace shiprk::testing {

struct Outcome {
  int status = -1;
  std::string output;  ///< stdout and stderr together (stdout alone for runShiprkStdout)
  std::string errors;  ///< stderr, for runShiprkStdout
};

/// Runs a shell command line and collects its standard output and exit status (-1 if it did
/// not exit normally).
inline Outcome runCommand(const std::string& cmd) {
  Outcome o;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return o;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), buf.size(), p)) o.output += buf.data();
  const int rc = pclose(p);
  o.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return o;
}

/// `shiprk ARGS`, stdout and stderr together. ENV: assignments for the shell to put before the
/// command ("OMP_NUM_THREADS=2").
inline Outcome runShiprk(const std::string& args, const std::string& env = "") {
  return runCommand(env + " " + std::string(SHIPRK_BINARY) + " " + args + " 2>&1");
}

/// `shiprk ARGS` with stdout and stderr apart: for commands whose stdout is a document
/// (`--json`) while warnings go to stderr.
inline Outcome runShiprkStdout(const std::string& args) {
  const auto err = std::filesystem::temp_directory_path() /
                   ("shiprk_cli_stderr_" + std::to_string(::getpid()) + ".txt");
  Outcome o = runCommand(std::string(SHIPRK_BINARY) + " " + args + " 2>" + err.string());
  if (std::ifstream e{err}) o.errors.assign(std::istreambuf_iterator<char>(e), {});
  std::filesystem::remove(err);
  return o;
}

/// An empty directory under the system's temporary directory.
inline std::filesystem::path freshDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("shiprk_cli_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// A `shiprk` started in the background, stdout and stderr into LOG; its PID (-1 on failure).
/// EXTRAENV: "NAME=value" entries added to this process's environment for the child.
inline pid_t spawnShiprk(const std::vector<std::string>& args, const std::filesystem::path& log,
                         const std::vector<std::string>& extraEnv = {}) {
  std::vector<std::string> argv{SHIPRK_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) env.emplace_back(*e);
  env.insert(env.end(), extraEnv.begin(), extraEnv.end());
  std::vector<char*> cenv;
  for (auto& e : env) cenv.push_back(e.data());
  cenv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  if (posix_spawn(&pid, SHIPRK_BINARY, &fa, nullptr, cargv.data(), cenv.data()) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

/// Exit status of a spawned shiprk, or 128 + signal if a signal ended it.
inline int waitShiprk(pid_t pid) {
  int st = 0;
  if (waitpid(pid, &st, 0) != pid) return -1;
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

}  // namespace shiprk::testing
