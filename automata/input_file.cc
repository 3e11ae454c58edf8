#include "automata/input_file.h"

#include <filesystem>
#include <fstream>
#include <system_error>

#include "automata/error.h"

namespace mdle::automata {
namespace {

std::string TooLarge(std::size_t max_bytes) {
  if (max_bytes % (std::size_t{1} << 20) == 0)
    return "file larger than " + std::to_string(max_bytes >> 20) + " MiB (the input size limit)";
  return "file larger than " + std::to_string(max_bytes) + " bytes (the input size limit)";
}

}  // namespace

std::string ReadInputStream(std::istream& in, const std::string& name, std::size_t max_bytes) {
  const SourceLocation at{name};
  std::string text;
  char buffer[1 << 16];
  // Read in chunks: a stream's size is unknown (pipes, devices), so the bound
  // is checked as it grows, not trusted from a seek.
  while (in) {
    in.read(buffer, sizeof buffer);
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes) throw InputError(at, TooLarge(max_bytes));
  }
  if (in.bad()) throw InputError(at, "cannot read file");
  return text;
}

std::string ReadInputFile(const std::string& path, std::size_t max_bytes) {
  namespace fs = std::filesystem;
  const SourceLocation at{path};
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!ec && fs::is_directory(status)) throw InputError(at, "is a directory, not a file");
  if (!ec && fs::is_regular_file(status)) {
    const auto size = fs::file_size(path, ec);
    if (!ec && size > max_bytes) throw InputError(at, TooLarge(max_bytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(at, "cannot open file");
  return ReadInputStream(in, path, max_bytes);
}

}  // namespace mdle::automata
