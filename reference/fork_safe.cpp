#include "reference/fork_safe.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>

namespace shadecheck::reference::fork_safe {

namespace {

/// The directory entries of `fd`, a buffer at a time (getdents64).
/// struct linux_dirent64 (getdents64(2)): u64 d_ino, s64 d_off, u16 d_reclen,
/// u8 d_type, then the name, NUL-terminated.
struct LinuxDirent64 {
    ino64_t d_ino;
    off64_t d_off;
    unsigned short d_reclen;
};
constexpr std::size_t kNameOffset = 8 + 8 + 2 + 1;

const char* name_of(const LinuxDirent64* d) {
    return reinterpret_cast<const char*>(d) + kNameOffset;
}

char* append_number(char* p, long n) {
    char digits[24];
    int k = 0;
    do {
        digits[k++] = char('0' + n % 10);
        n /= 10;
    } while (n > 0);
    while (k > 0) *p++ = digits[--k];
    return p;
}

long parse_number(const char* s) {
    long n = 0;
    for (; *s >= '0' && *s <= '9'; ++s) n = n * 10 + (*s - '0');
    return n;
}

bool all_digits(const char* s) {
    if (!*s) return false;
    for (; *s; ++s)
        if (*s < '0' || *s > '9') return false;
    return true;
}

/// The parent pid field of /proc/PID/stat, or −1.
long parent_of(const char* pid) {
    char path[96] = "/proc/";
    std::strncat(path, pid, 40);
    std::strcat(path, "/stat");
    const int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) return -1;
    char buf[512];
    const ssize_t n = read(fd, buf, sizeof buf - 1);
    close(fd);
    if (n <= 0) return -1;
    buf[n] = 0;
    const char* p = std::strrchr(buf, ')');  // the name may hold spaces and parentheses
    if (!p || p[1] != ' ' || !p[2] || p[3] != ' ') return -1;
    return parse_number(p + 4);  // ") S PPID ..."
}

bool remove_in(int dir_fd, int depth) {
    if (depth > 64) return false;
    char buf[4096];
    // A listing can miss entries removed under it: list again while a pass removes something.
    for (int pass = 0; pass < 4; ++pass) {
        int removed = 0, left = 0;
        lseek(dir_fd, 0, SEEK_SET);
        for (;;) {
            const long n = syscall(SYS_getdents64, dir_fd, buf, sizeof buf);
            if (n <= 0) break;
            for (long off = 0; off < n;) {
                const auto* d = reinterpret_cast<const LinuxDirent64*>(buf + off);
                off += d->d_reclen;
                if (!std::strcmp(name_of(d), ".") || !std::strcmp(name_of(d), "..")) continue;
                if (unlinkat(dir_fd, name_of(d), 0) == 0) {
                    ++removed;
                    continue;
                }
                const int sub =
                    openat(dir_fd, name_of(d), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
                if (sub >= 0) {
                    remove_in(sub, depth + 1);
                    close(sub);
                }
                if (unlinkat(dir_fd, name_of(d), AT_REMOVEDIR) == 0)
                    ++removed;
                else
                    ++left;
            }
        }
        if (left == 0 && removed == 0) return true;
        if (removed == 0) return false;
    }
    return false;
}

}  // namespace

void proc_path(char* buf, pid_t pid, const char* tail) {
    std::strcpy(buf, "/proc/");
    char* p = append_number(buf + 6, long(pid));
    *p++ = '/';
    std::strcpy(p, tail);
}

int signal_children(int sig) {
    const pid_t self = getpid();
    char path[128];
    proc_path(path, self, "task/");
    char* p = append_number(path + std::strlen(path), long(self));
    std::strcpy(p, "/children");
    if (const int fd = open(path, O_RDONLY | O_CLOEXEC); fd >= 0) {
        char buf[8192];
        ssize_t used = 0, n = 0;
        while (used < ssize_t(sizeof buf) - 1 &&
               (n = read(fd, buf + used, sizeof buf - 1 - std::size_t(used))) > 0)
            used += n;
        close(fd);
        buf[used] = 0;
        if (used < ssize_t(sizeof buf) - 1) {  // the whole list: signal it
            int found = 0;
            for (char* q = buf; *q;) {
                while (*q == ' ' || *q == '\n') ++q;
                if (*q < '0' || *q > '9') break;
                const long pid = parse_number(q);
                while (*q >= '0' && *q <= '9') ++q;
                if (pid > 1) kill(pid_t(pid), sig), ++found;
            }
            return found;
        }
    }
    return signal_children_of(self, sig);  // no children file, or too many to list
}

int signal_children_of(pid_t parent, int sig) {
    const int proc = open("/proc", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (proc < 0) return 0;
    int found = 0;
    char buf[8192];
    for (;;) {
        const long n = syscall(SYS_getdents64, proc, buf, sizeof buf);
        if (n <= 0) break;
        for (long off = 0; off < n;) {
            const auto* d = reinterpret_cast<const LinuxDirent64*>(buf + off);
            off += d->d_reclen;
            if (!all_digits(name_of(d)) || parent_of(name_of(d)) != long(parent)) continue;
            kill(pid_t(parse_number(name_of(d))), sig);
            ++found;
        }
    }
    close(proc);
    return found;
}

bool remove_tree(const char* path) {
    struct stat st {};
    if (lstat(path, &st) != 0) return errno == ENOENT;
    if (!S_ISDIR(st.st_mode)) return unlink(path) == 0;
    const int fd = open(path, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0) return false;
    remove_in(fd, 0);
    close(fd);
    return rmdir(path) == 0 || errno == ENOENT;
}

}  // namespace shadecheck::reference::fork_safe
