#include "output_files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace site_decider {
namespace {
std::string os_error(int err) { return std::strerror(err); }

std::string dir_of(const std::string& p) {
  const auto slash = p.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : p.substr(0, slash);
}
std::string base_of(const std::string& p) {
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? p : p.substr(slash + 1);
}

// Follows symlinks (also dangling ones, whose target is created) to the real destination.
bool resolve(const std::string& path, std::string& real, std::string& error) {
  std::string p = path;
  for (int depth = 0; depth < 40; ++depth) {
    struct stat st {};
    if (lstat(p.c_str(), &st) != 0) {
      if (errno != ENOENT) return error = os_error(errno), false;
      char buf[PATH_MAX];
      if (!realpath(dir_of(p).c_str(), buf)) return error = os_error(errno), false;
      real = std::string(buf) + "/" + base_of(p);
      return true;
    }
    if (!S_ISLNK(st.st_mode)) {
      char buf[PATH_MAX];
      if (!realpath(p.c_str(), buf)) return error = os_error(errno), false;
      real = buf;
      return true;
    }
    char link[PATH_MAX];
    const ssize_t n = readlink(p.c_str(), link, sizeof link - 1);
    if (n < 0) return error = os_error(errno), false;
    link[n] = '\0';
    p = link[0] == '/' ? std::string(link) : dir_of(p) + "/" + link;
  }
  error = os_error(ELOOP);
  return false;
}

bool write_fd(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

mode_t new_file_mode() {
  const mode_t m = umask(0);
  umask(m);
  return 0666 & ~m;
}
}  // namespace

int prepare_outputs(std::vector<Output>& outs, std::string& error) {
  std::vector<std::string> keys;  // destination identity, per output
  struct stat out_st {};
  const std::string stdout_key = fstat(STDOUT_FILENO, &out_st) == 0
                                     ? "dev:" + std::to_string(out_st.st_dev) + ":" + std::to_string(out_st.st_ino)
                                     : std::string("-");
  for (Output& o : outs) {
    std::string key;
    struct stat st {};
    if (o.path == "-") {
      o.kind = Output::kStdout;
      o.is_stdout = true;
      key = stdout_key;
    } else if (o.path.rfind("/dev/", 0) == 0 || o.path.rfind("/proc/", 0) == 0 ||
               (stat(o.path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))) {
      o.kind = Output::kStream;
      if (stat(o.path.c_str(), &st) != 0 || S_ISDIR(st.st_mode) || access(o.path.c_str(), W_OK) != 0) {
        error = "cannot write " + o.flag + " '" + o.path + "': " + os_error(S_ISDIR(st.st_mode) ? EISDIR : errno);
        return 5;
      }
      key = "dev:" + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
      o.is_stdout = key == stdout_key;
    } else {
      o.kind = Output::kFile;
      std::string why;
      if (!resolve(o.path, o.real, why)) {
        error = "cannot write " + o.flag + " '" + o.path + "': " + why;
        return 5;
      }
      const std::string dir = dir_of(o.real);
      if (access(dir.c_str(), W_OK | X_OK) != 0) {
        error = "cannot write " + o.flag + " '" + o.path + "': " + os_error(errno) + " (directory '" + dir + "')";
        return 5;
      }
      if (stat(o.real.c_str(), &st) == 0 && access(o.real.c_str(), W_OK) != 0) {
        error = "cannot write " + o.flag + " '" + o.path + "': " + os_error(errno);
        return 5;
      }
      key = o.real;
      if (stat(o.real.c_str(), &st) == 0) key = "dev:" + std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
    }
    for (std::size_t j = 0; j < keys.size(); ++j)
      if (keys[j] == key) {
        error = outs[j].flag + " and " + o.flag + " name the same destination ('" + o.path + "')";
        return 1;
      }
    keys.push_back(key);
  }
  return 0;
}

int check_outputs_spare_inputs(const std::vector<Output>& outs, const std::vector<Input>& inputs, std::string& error) {
  for (const Output& o : outs) {
    struct stat os {};
    const bool exists = o.kind == Output::kStdout ? fstat(STDOUT_FILENO, &os) == 0
                        : o.kind == Output::kFile ? stat(o.real.c_str(), &os) == 0
                                                  : stat(o.path.c_str(), &os) == 0;
    if (!exists) continue;  // a new file is no input
    for (const Input& in : inputs) {
      struct stat is {};
      if (in.path.empty() || in.path == "-" || stat(in.path.c_str(), &is) != 0) continue;
      if (is.st_dev == os.st_dev && is.st_ino == os.st_ino) {
        error = o.flag + " '" + o.path + "'" + (o.kind == Output::kStdout ? " (stdout)" : "") + " is " + in.what +
                (in.path == o.path ? "" : " ('" + in.path + "')") + ": writing it would overwrite an input";
        return 1;
      }
    }
  }
  return 0;
}

bool write_outputs(const std::vector<Output>& outs, std::string& error) {
  std::vector<std::string> temps(outs.size());
  auto discard = [&] {
    for (const auto& t : temps)
      if (!t.empty()) std::remove(t.c_str());
  };
  // 1. Every regular file to a temporary file beside its real location.
  for (std::size_t i = 0; i < outs.size(); ++i) {
    const Output& o = outs[i];
    if (o.kind != Output::kFile) continue;
    std::string tmpl = dir_of(o.real) + "/." + base_of(o.real) + ".XXXXXX";
    const int fd = mkstemp(tmpl.data());
    if (fd < 0) {
      error = "cannot write " + o.flag + " '" + o.path + "': " + os_error(errno);
      discard();
      return false;
    }
    temps[i] = tmpl;
    struct stat st {};
    const mode_t mode = stat(o.real.c_str(), &st) == 0 ? (st.st_mode & 07777) : new_file_mode();
    const bool ok = fchmod(fd, mode) == 0 && write_fd(fd, o.text) && fsync(fd) == 0;
    const int err = errno;
    if (close(fd) != 0 || !ok) {
      error = "cannot write " + o.flag + " '" + o.path + "': " + os_error(ok ? errno : err);
      discard();
      return false;
    }
  }
  // 2. Rename them into place.
  for (std::size_t i = 0; i < outs.size(); ++i) {
    if (temps[i].empty()) continue;
    if (std::rename(temps[i].c_str(), outs[i].real.c_str()) != 0) {
      error = "cannot write " + outs[i].flag + " '" + outs[i].path + "': " + os_error(errno);
      discard();
      return false;
    }
    temps[i].clear();
  }
  // 3. Streams and stdout, written straight through.
  for (const Output& o : outs) {
    if (o.kind == Output::kFile) continue;
    const int fd = o.kind == Output::kStdout ? STDOUT_FILENO : ::open(o.path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd < 0 || !write_fd(fd, o.text)) {
      error = "cannot write " + o.flag + " '" + o.path + "': " + os_error(errno);
      if (fd >= 0 && fd != STDOUT_FILENO) close(fd);
      return false;
    }
    if (fd != STDOUT_FILENO) close(fd);
  }
  return true;
}

}  // namespace site_decider
