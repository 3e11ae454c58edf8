#pragma once
/// @file Reading a user's input file with a bound on its size, so a hostile
/// path (a directory, /dev/zero, a FIFO, a huge file) gives a clear error,
/// never a hang or an out-of-memory.

#include <cstddef>
#include <istream>
#include <string>

namespace mdle::automata {

/// The largest input file any mdle loader reads: 64 MiB.
inline constexpr std::size_t kMaxInputBytes = std::size_t{64} << 20;

/// Reads a whole file, at most `max_bytes`.
/// @throws InputError naming the file: cannot open, is a directory, larger
///   than the limit, cannot read.
std::string ReadInputFile(const std::string& path, std::size_t max_bytes = kMaxInputBytes);

/// Reads a whole stream (e.g. standard input), at most `max_bytes`.
/// @throws InputError naming `name` past the limit or on a read error.
std::string ReadInputStream(std::istream& in, const std::string& name,
                            std::size_t max_bytes = kMaxInputBytes);

}  // namespace mdle::automata
