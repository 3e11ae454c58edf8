#pragma once
// Runs the built `mdle` binary (MDLE_CLI_PATH) as a user would and captures
// its exit code, standard output and standard error.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace mdle::cli_test {

struct CliResult {
  int exit_code = -1;  ///< the process's exit status; 128 + signal if killed
  std::string out, err;
};

inline std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// A fresh scratch directory, removed when the object goes.
class ScratchDir {
 public:
  ScratchDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "mdle_cli_XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) std::abort();
    path_ = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::permissions(path_, std::filesystem::perms::owner_all,
                                 std::filesystem::perm_options::add, ec);
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  [[nodiscard]] std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// Single-quotes a word for /bin/sh.
inline std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

/// Runs `mdle` with `args` (each one word); `stdin_file` feeds standard input
/// (empty: /dev/null). `timeout_s` bounds the run (coreutils timeout): a hang
/// shows as exit code 124.
inline CliResult RunCli(const std::vector<std::string>& args, const std::string& stdin_file = "",
                        int timeout_s = 300, const std::string& prefix = "") {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const auto out_path = dir / ("mdle_cli_out_" + tag);
  const auto err_path = dir / ("mdle_cli_err_" + tag);
  std::string cmd = prefix + "timeout " + std::to_string(timeout_s) + " " + ShellQuote(MDLE_CLI_PATH);
  for (const auto& a : args) cmd += " " + ShellQuote(a);
  cmd += " <" + ShellQuote(stdin_file.empty() ? "/dev/null" : stdin_file);
  cmd += " >" + ShellQuote(out_path.string()) + " 2>" + ShellQuote(err_path.string());
  const int status = std::system(cmd.c_str());
  CliResult r;
  if (WIFEXITED(status))
    r.exit_code = WEXITSTATUS(status);
  else if (WIFSIGNALED(status))
    r.exit_code = 128 + WTERMSIG(status);
  r.out = ReadAll(out_path);
  r.err = ReadAll(err_path);
  std::error_code ec;
  std::filesystem::remove(out_path, ec);
  std::filesystem::remove(err_path, ec);
  return r;
}

/// Whether `mdle CMD --help` works, i.e. the command is built in.
inline bool HasCommand(const std::string& cmd) { return RunCli({cmd, "--help"}, "", 60).exit_code == 0; }

}  // namespace mdle::cli_test
