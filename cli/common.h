#pragma once
/// @file What every `mdle` command shares: exit codes, actions, files, output.

#include <CLI/CLI.hpp>

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace mdle::cli {

/// Exit codes (DESIGN.md, "The command line").
enum ExitCode : int {
  kDone = 0,          ///< done / reached / certified
  kNotReached = 1,    ///< not reached / violated / infeasible
  kBadInput = 2,      ///< bad usage or input
  kInconclusive = 3,  ///< unknown
};

/// A command's body; returns the exit code. An mdle::InputError thrown from it
/// is printed as "mdle: <file:line:col>: <message>" and gives exit code 2.
using Action = std::function<int()>;

/// Makes `sub` run `action` once the command line is parsed.
void SetAction(CLI::App* sub, Action action);

/// Reads a whole file. @throws InputError naming the file if unreadable.
std::string ReadFile(const std::string& path);

/// Writes a file whole or not at all (temporary file, then rename).
/// @throws InputError naming the file if it cannot be written.
void WriteFileAtomically(const std::string& path, const std::string& text);
/// Writes several files all or nothing: every file is staged beside its
/// target first; if one cannot be written, none is (the staged ones are
/// removed) and InputError names it; then each is renamed into place.
void WriteFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files);

/// Parses "a,b[,c]" into `min`..`max` finite numbers.
/// @throws InputError naming `option` otherwise.
std::vector<double> ParseNumberList(const std::string& text, const std::string& option,
                                    std::size_t min, std::size_t max);

/// The JSON the CLI prints: compact keys in insertion order, shortest
/// round-trip numbers, non-finite numbers as null. Deterministic.
std::string Dump(const nlohmann::ordered_json& j, int indent = -1);

/// Whether stderr is a terminal (progress is shown only then).
bool StderrIsTerminal();

// Registration, one function per command file.
void RegisterLanguageCommands(CLI::App& app);  // check, fmt, convert (cmd_language.cc)
void RegisterExecCommand(CLI::App& app);       // exec (cmd_exec.cc)
void RegisterSenseCommand(CLI::App& app);      // sense (cmd_sense.cc)
void RegisterRunCommand(CLI::App& app);        // run (cmd_run.cc)
void RegisterOptimiseCommand(CLI::App& app);   // optimise (cmd_optimise.cc)
void RegisterCompileCommand(CLI::App& app);    // compile (cmd_compile.cc)
void RegisterVerifyCommands(CLI::App& app);    // verify, recheck (cmd_verify.cc)
void RegisterBatchCommand(CLI::App& app);      // batch (cmd_batch.cc)

}  // namespace mdle::cli
