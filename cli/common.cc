#include "cli/common.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "automata/error.h"
#include "automata/input_file.h"

namespace mdle::cli {

Action& PendingAction() {
  static Action action;
  return action;
}

void SetAction(CLI::App* sub, Action action) {
  sub->callback([action = std::move(action)]() { PendingAction() = action; });
}

std::string ReadFile(const std::string& path) { return automata::ReadInputFile(path); }

void WriteFileAtomically(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path tmp = target.string() + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(SourceLocation{path}, "cannot write file");
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw InputError(SourceLocation{path}, "cannot write file");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(SourceLocation{path}, "cannot write file");
  }
}

void WriteFilesAtomically(const std::vector<std::pair<std::string, std::string>>& files) {
  namespace fs = std::filesystem;
  std::vector<fs::path> staged;
  auto unstage = [&staged] {
    std::error_code ec;
    for (const auto& t : staged) fs::remove(t, ec);
  };
  for (const auto& [path, text] : files) {
    std::error_code dir_ec;
    if (fs::is_directory(path, dir_ec)) {  // the rename would fail: before any lands
      unstage();
      throw InputError(SourceLocation{path}, "cannot write file: it is a directory");
    }
    const fs::path tmp = path + ".tmp" + std::to_string(::getpid());
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (out) staged.push_back(tmp);
    if (out) out << text;
    if (out) out.flush();
    if (!out) {
      unstage();
      throw InputError(SourceLocation{path}, "cannot write file");
    }
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::error_code ec;
    fs::rename(staged[i], files[i].first, ec);
    if (ec) {
      staged.erase(staged.begin(), staged.begin() + static_cast<std::ptrdiff_t>(i));
      unstage();
      throw InputError(SourceLocation{files[i].first}, "cannot write file");
    }
  }
}

std::vector<double> ParseNumberList(const std::string& text, const std::string& option,
                                    std::size_t min, std::size_t max) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string part;
  SourceLocation where;
  where.field = option;
  while (std::getline(ss, part, ',')) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(part, &used);
    } catch (...) {
      used = 0;
    }
    while (used < part.size() && std::isspace(static_cast<unsigned char>(part[used]))) ++used;
    if (part.empty() || used != part.size() || !std::isfinite(v))
      throw InputError(where, "'" + part + "' is not a finite number");
    out.push_back(v);
  }
  if (!text.empty() && text.back() == ',') throw InputError(where, "trailing ','");
  if (out.size() < min || out.size() > max) {
    const std::string want =
        min == max ? std::to_string(min) : std::to_string(min) + " to " + std::to_string(max);
    throw InputError(where, "expects " + want + " comma-separated numbers, got " +
                                std::to_string(out.size()));
  }
  return out;
}

namespace {
nlohmann::ordered_json Sanitize(const nlohmann::ordered_json& j) {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) return nullptr;
  if (j.is_array() || j.is_object()) {
    nlohmann::ordered_json out = j;
    for (auto& v : out) v = Sanitize(v);
    return out;
  }
  return j;
}
}  // namespace

std::string Dump(const nlohmann::ordered_json& j, int indent) {
  return Sanitize(j).dump(indent);
}

bool StderrIsTerminal() { return ::isatty(2) != 0; }

}  // namespace mdle::cli
