#pragma once
// The one way pshield reads an input file (scenarios, maps, .scen files,
// policies, traces, certificates, floor plans): only regular files, never
// more than a bounded number of bytes, and without blocking on a FIFO.

#include <cstddef>
#include <filesystem>
#include <string>

namespace pshield {

// Every input file is limited to this many bytes (512 MiB).
inline constexpr std::size_t kMaxInputBytes = std::size_t{1} << 29;

// Reads a whole file. Throws pshield.io.E002 when the path is not a regular
// file (a directory, a device such as /dev/zero, a FIFO, a socket), and
// pshield.io.E001 when it cannot be opened or read or holds more than
// `limit` bytes. The size the file system reports is not trusted: at most
// limit + 1 bytes are ever read.
[[nodiscard]] std::string read_input_file(const std::filesystem::path& path, std::size_t limit = kMaxInputBytes);

}  // namespace pshield
