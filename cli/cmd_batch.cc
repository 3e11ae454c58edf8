// `mdle batch LIST [--jobs N] [--shard i/n]`: many items on all cores, one
// JSON line per item, in list order, so shards merge by concatenation.
#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "automata/error.h"
#include "cli/common.h"

extern char** environ;

namespace mdle::cli {
namespace {

struct Item {
  int index = 0;       // 0-based position among the list's items
  int line = 0;        // line in the list file
  std::string text;    // the line as written
  std::vector<std::string> args;  // mdle arguments
};

struct ChildResult {
  int exit_code = -1;
  std::string out, err;
  double wall_ms = 0;
};

std::vector<std::string> SplitWords(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream ss(line);
  std::string w;
  while (ss >> w) words.push_back(w);
  return words;
}

bool IsCommand(const std::string& w) {
  static const char* kCommands[] = {"run", "exec", "verify", "optimise", "check",
                                    "sense", "compile", "recheck"};
  for (const char* c : kCommands)
    if (w == c) return true;
  return false;
}

// What a bare path means: a case runs the planner, a plan executes, a
// certificate is re-checked.
std::vector<std::string> ArgsForPath(const std::string& path, const SourceLocation& where) {
  std::string text;
  try {
    text = ReadFile(path);
  } catch (const InputError&) {
    throw InputError(where, "cannot open '" + path + "'");
  }
  const auto format_at = text.find("\"format\"");
  std::string format;
  if (format_at != std::string::npos) {
    const auto q1 = text.find('"', text.find(':', format_at) + 1);
    const auto q2 = q1 == std::string::npos ? q1 : text.find('"', q1 + 1);
    if (q2 != std::string::npos) format = text.substr(q1 + 1, q2 - q1 - 1);
  }
  if (format == "mdle-case/1") return {"run", path, "--json"};
  if (format == "mdle-cert/1" || format == "mdle-cert/2") return {"recheck", path, "--json"};
  if (format == "mdle-plan/1" || format.empty()) return {"exec", path, "--json"};
  throw InputError(where, "'" + path + "' holds '" + format +
                              "': batch runs cases, plans and certificates");
}

std::vector<Item> ReadList(const std::string& list_path) {
  const std::string text = ReadFile(list_path);
  const std::filesystem::path base = std::filesystem::path(list_path).parent_path();
  auto resolve = [&](const std::string& p) {
    const std::filesystem::path fp(p);
    return fp.is_absolute() || base.empty() ? p : (base / fp).string();
  };
  std::vector<Item> items;
  std::istringstream ss(text);
  std::string line;
  int number = 0;
  while (std::getline(ss, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    SourceLocation where{list_path, number, static_cast<int>(first) + 1, ""};
    std::vector<std::string> words = SplitWords(line);
    Item item;
    item.index = static_cast<int>(items.size());
    item.line = number;
    item.text = line.substr(first);
    if (IsCommand(words[0])) {
      // An explicit command: paths (words not starting with '-' that name
      // existing files relative to the list) are resolved against the list.
      item.args.push_back(words[0]);
      for (std::size_t i = 1; i < words.size(); ++i) {
        const std::string& w = words[i];
        if (w.size() > 0 && w[0] != '-' && std::filesystem::exists(resolve(w)))
          item.args.push_back(resolve(w));
        else
          item.args.push_back(w);
      }
    } else {
      MDLE_THROW_UNLESS(words.size() == 1, where,
                        "expected a file or a command (run, exec, verify, ...), got '" +
                            item.text + "'");
      item.args = ArgsForPath(resolve(words[0]), where);
    }
    items.push_back(std::move(item));
  }
  return items;
}

std::string SelfPath() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("mdle") : p.string();
}

ChildResult RunChild(const std::string& exe, const std::vector<std::string>& args) {
  ChildResult r;
  const auto start = std::chrono::steady_clock::now();
  int out_pipe[2], err_pipe[2];
  if (pipe2(out_pipe, O_CLOEXEC) != 0 || pipe2(err_pipe, O_CLOEXEC) != 0) {
    r.err = "cannot create pipes";
    return r;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(out_pipe[1]);
  close(err_pipe[1]);
  if (rc != 0) {
    close(out_pipe[0]);
    close(err_pipe[0]);
    r.err = std::string("cannot start mdle: ") + std::strerror(rc);
    return r;
  }
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  int open_fds = 2;
  char buf[65536];
  while (open_fds > 0) {
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || !(fds[k].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = read(fds[k].fd, buf, sizeof buf);
      if (n > 0) {
        (k == 0 ? r.out : r.err).append(buf, static_cast<std::size_t>(n));
      } else {
        close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                  .count();
  return r;
}

nlohmann::ordered_json ResultLine(const Item& item, const ChildResult& r) {
  nlohmann::ordered_json j;
  j["item"] = item.index;
  j["line"] = item.line;
  j["command"] = item.args;
  j["exit"] = r.exit_code;
  nlohmann::ordered_json result = nullptr;
  if (!r.out.empty()) {
    result = nlohmann::ordered_json::parse(r.out, nullptr, false);
    if (result.is_discarded()) result = r.out;  // a command without --json output
  }
  // The planner's trajectory can be long; a sweep wants the figures.
  if (result.is_object() && result.contains("trajectory")) result.erase("trajectory");
  j["result"] = result;
  if (!r.err.empty()) j["stderr"] = r.err.substr(0, 4000);
  j["wall_ms"] = r.wall_ms;
  return j;
}

int RunBatch(const std::string& list, int jobs, const std::string& shard) {
  int shard_index = 0, shard_count = 1;
  if (!shard.empty()) {
    SourceLocation where;
    where.field = "--shard";
    const auto slash = shard.find('/');
    try {
      MDLE_THROW_UNLESS(slash != std::string::npos, where, "expects i/n");
      std::size_t used = 0;
      shard_index = std::stoi(shard.substr(0, slash), &used);
      MDLE_THROW_UNLESS(used == slash, where, "expects i/n");
      shard_count = std::stoi(shard.substr(slash + 1), &used);
      MDLE_THROW_UNLESS(used == shard.size() - slash - 1, where, "expects i/n");
    } catch (const std::logic_error&) {
      throw InputError(where, "expects i/n with whole numbers, got '" + shard + "'");
    }
    MDLE_THROW_UNLESS(shard_count >= 1 && shard_index >= 0 && shard_index < shard_count, where,
                      "expects 0 <= i < n, got '" + shard + "'");
  }
  if (shard.empty()) {
    // A Slurm job array: task i of n runs shard i/n (--shard wins).
    const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
    const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
    if (id != nullptr && count != nullptr && *id != '\0' && *count != '\0') {
      SourceLocation where;
      where.field = "SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT";
      const std::string text = std::string(id) + "/" + count;
      try {
        std::size_t used_id = 0, used_count = 0;
        shard_index = std::stoi(id, &used_id);
        shard_count = std::stoi(count, &used_count);
        MDLE_THROW_UNLESS(used_id == std::strlen(id) && used_count == std::strlen(count), where,
                          "expects whole numbers, got '" + text + "'");
      } catch (const std::logic_error&) {
        throw InputError(where, "expects whole numbers, got '" + text + "'");
      }
      // Slurm numbers tasks from the array's first index, 0 by default (--array=0-N).
      MDLE_THROW_UNLESS(shard_count >= 1 && shard_index >= 0 && shard_index < shard_count, where,
                        "expects 0 <= id < count, got '" + text +
                            "' (submit the array as --array=0-" + std::to_string(shard_count - 1) + ")");
    }
  }
  std::vector<Item> all = ReadList(list);
  std::vector<Item> items;
  for (auto& it : all)
    if (it.index % shard_count == shard_index) items.push_back(std::move(it));
  if (jobs <= 0) jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::string exe = SelfPath();

  std::mutex mu;
  std::condition_variable cv;
  std::map<std::size_t, std::string> done;  // finished lines not yet printed
  std::atomic<std::size_t> next{0};
  std::size_t printed = 0;
  int worst = 0;
  auto worker = [&]() {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= items.size()) return;
      const ChildResult r = RunChild(exe, items[k].args);
      const std::string line = Dump(ResultLine(items[k], r));
      std::lock_guard<std::mutex> lock(mu);
      done[k] = line;
      if (r.exit_code == kBadInput || r.exit_code > kInconclusive) worst = kNotReached;
      // Print in list order as soon as the prefix is complete.
      while (done.count(printed)) {
        std::cout << done[printed] << "\n";
        done.erase(printed);
        ++printed;
      }
      std::cout.flush();
      if (StderrIsTerminal())
        std::cerr << "\rbatch: " << printed << "/" << items.size() << std::flush;
    }
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < std::min<int>(jobs, static_cast<int>(items.size())); ++i)
    pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (StderrIsTerminal() && !items.empty()) std::cerr << "\n";
  return worst;
}

}  // namespace

void RegisterBatchCommand(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "batch", "Run a list of cases, plans or commands on all cores, one JSON line per item");
  sub->footer(
      "LIST holds one item a line ('#' comments): a case file (runs `mdle run CASE --json`), a\n"
      "plan (`mdle exec PLAN --json`), a certificate (`mdle recheck`), or an explicit command\n"
      "such as `verify plan.json --disks disks.json --json`. Paths are relative to LIST.\n"
      "Each output line: {\"item\",\"line\",\"command\",\"exit\",\"result\",\"stderr\",\"wall_ms\"}\n"
      "in list order. --shard i/n keeps items with index % n == i (0 <= i < n), so the outputs\n"
      "of shards 0..n-1 merge by concatenation. Without --shard, a Slurm job array task runs\n"
      "shard SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT (submit with --array=0-N).\n"
      "Exit 0 when every item ran (whatever its own exit code), 1 if an item failed to run\n"
      "or had bad input, 2 for a bad LIST.\n"
      "Example: mdle batch sweep.txt --jobs 2 --shard 0/4 > part0.jsonl");
  auto list = std::make_shared<std::string>();
  auto jobs = std::make_shared<int>(0);
  auto shard = std::make_shared<std::string>();
  sub->add_option("LIST", *list, "file listing the items")->required();
  sub->add_option("--jobs,-j", *jobs, "parallel jobs (default: all cores)");
  sub->add_option("--shard", *shard,
                  "run only shard i of n (0-based): i/n (default: SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT when set)");
  SetAction(sub, [=]() { return RunBatch(*list, *jobs, *shard); });
}

}  // namespace mdle::cli
