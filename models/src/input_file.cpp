#include "pshield/models/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "pshield/models/error.hpp"

namespace pshield {

namespace {

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  return "not a regular file";
}

[[noreturn]] void not_regular(const std::string& name, mode_t mode) {
  throw Error(errc::io_not_regular, {name, {}, 0, 0},
              std::string("is ") + kind_of(mode) + ", not a regular file; give the path of a file");
}

[[noreturn]] void too_large(const std::string& name, std::size_t limit) {
  throw Error(errc::io_read, {name, {}, 0, 0},
              "the file has more than " + std::to_string(limit) + " bytes, the limit for an input file");
}

// Closes the descriptor on every path out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string read_input_file(const std::filesystem::path& path, std::size_t limit) {
  const std::string name = path.string();
  // stat first: opening a FIFO for reading would block until a writer comes.
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw Error(errc::io_read, {name, {}, 0, 0},
                errno == ENOENT ? "no such file" : std::string("cannot open the file: ") + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) not_regular(name, st.st_mode);
  // O_NONBLOCK: should the path be swapped for a FIFO after the stat, the
  // open still returns at once, and the fstat below refuses it.
  const Fd in{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY)};
  if (in.fd < 0)
    throw Error(errc::io_read, {name, {}, 0, 0}, std::string("cannot open the file: ") + std::strerror(errno));
  if (::fstat(in.fd, &st) != 0) throw Error(errc::io_read, {name, {}, 0, 0}, "cannot read the file");
  if (!S_ISREG(st.st_mode)) not_regular(name, st.st_mode);
  if (st.st_size > 0 && static_cast<std::uintmax_t>(st.st_size) > limit) too_large(name, limit);

  // The reported size is a hint for the first allocation only: the file may
  // grow while it is read, so the loop stops after limit + 1 bytes.
  std::string text;
  text.resize(std::min<std::size_t>(static_cast<std::size_t>(std::max<off_t>(st.st_size, 0)), limit) + 1);
  std::size_t used = 0;
  for (;;) {
    if (used == text.size()) {
      if (used > limit) too_large(name, limit);
      text.resize(std::min(limit + 1, std::max<std::size_t>(used * 2, 4096)));
    }
    const ssize_t got = ::read(in.fd, text.data() + used, text.size() - used);
    if (got < 0) {
      if (errno == EINTR) continue;
      throw Error(errc::io_read, {name, {}, 0, 0}, std::string("cannot read the file: ") + std::strerror(errno));
    }
    if (got == 0) break;
    used += static_cast<std::size_t>(got);
    if (used > limit) too_large(name, limit);
  }
  text.resize(used);
  return text;
}

}  // namespace pshield
