#include "output_file.h"

#include <atomic>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace aam::output {

namespace {

bool copyString(char* out, std::size_t outSize, const char* text)
{
    const std::size_t n = std::strlen(text);
    if (n >= outSize)
        return false;
    std::memcpy(out, text, n + 1);
    return true;
}

// The folder part of `path` including its slash ("" for a bare name).
std::size_t folderLength(const char* path)
{
    const char* slash = std::strrchr(path, '/');
    return slash ? std::size_t(slash - path + 1) : 0;
}

}  // namespace

bool resolveSymlinks(const char* path, char* out, std::size_t outSize)
{
    if (!copyString(out, outSize, path)) {
        errno = ENAMETOOLONG;
        return false;
    }
    for (int hops = 0; hops < 40; ++hops) {
        struct stat st {};
        if (lstat(out, &st) != 0)
            return errno == ENOENT;  // a new file (or a dangling link's target): created there
        if (!S_ISLNK(st.st_mode))
            return true;
        char link[PATH_MAX];
        const ssize_t n = readlink(out, link, sizeof link - 1);
        if (n < 0)
            return false;
        link[n] = 0;
        // A relative link is relative to the folder holding the link.
        const std::size_t keep = link[0] == '/' ? 0 : folderLength(out);
        if (keep + std::size_t(n) >= outSize) {
            errno = ENAMETOOLONG;
            return false;
        }
        std::memcpy(out + keep, link, std::size_t(n) + 1);
    }
    errno = ELOOP;
    return false;
}

OutputFile::~OutputFile()
{
    abandon();
}

bool OutputFile::fail(const char* what, int err)
{
    errno_ = err;
    // Bounded precisions: a path of any length still leaves room for the reason.
    reasonAt_ = std::snprintf(error_, sizeof error_, "%.4000s: ", stdout_ ? "stdout" : path_);
    std::snprintf(error_ + reasonAt_, sizeof error_ - std::size_t(reasonAt_), "%.200s%s%.200s", what, err ? ": " : "",
                  err ? std::strerror(err) : "");
    return false;
}

bool OutputFile::open(const char* path)
{
    abandon();
    written_ = 0;
    stdout_ = false;
    error_[0] = temp_[0] = 0;
    if (!copyString(path_, sizeof path_, path)) {
        path_[0] = 0;
        return fail("path too long", ENAMETOOLONG);
    }
    if (!std::strcmp(path, "-")) {
        stdout_ = true;
        mode_ = WriteMode::Through;
        copyString(target_, sizeof target_, "stdout");
        fd_ = STDOUT_FILENO;
        return true;
    }
    stdout_ = false;
    // What the path names, links followed by the kernel (also /proc/self/fd/N and /dev/stdout,
    // whose link text is no path): a device or FIFO is opened by the name given. A file replaced
    // between the two looks (another writer's rename: the annotator's concurrent saves) is
    // looked at again; a link whose target has no name (a deleted file) stays refused.
    struct stat st {};
    bool exists = false;
    for (int look = 0;; ++look) {
        exists = stat(path, &st) == 0;
        if (exists) {
            if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
                copyString(target_, sizeof target_, path);
                return openThrough();
            }
            if (S_ISDIR(st.st_mode))
                return fail("is a folder, not a file", 0);
            if (!S_ISREG(st.st_mode))
                return fail("is neither a regular file, a character device nor a FIFO (not written)", 0);
        } else if (errno == ENOTDIR) {  // a file where its folder should be
            return failToCreate(errno, path, folderLength(path));
        } else if (errno != ENOENT) {
            return fail("cannot look at the output", errno);
        }
        // A file, or a name still to be made: replaced by renaming onto the link's final target.
        if (!resolveSymlinks(path, target_, sizeof target_))
            return fail("cannot follow the link", errno);
        struct stat resolved {};
        if (!exists || (stat(target_, &resolved) == 0 && resolved.st_ino == st.st_ino && resolved.st_dev == st.st_dev))
            break;
        if (look == 9)
            return fail("links to a file that has no name to replace it by (not written)", 0);
    }
    return openReplace(exists ? int(st.st_mode & 07777) : -1);
}

bool OutputFile::openReplace(int existingMode)
{
    mode_ = WriteMode::Replace;
    const std::size_t folder = folderLength(target_);
    // The process id and a count of this process's temporaries: two threads writing the same
    // file (the annotator's saves) each get their own; O_EXCL, so a leftover is never shared.
    static std::atomic<unsigned> made{0};
    for (int attempt = 0; attempt < 100; ++attempt) {
        const int n = std::snprintf(temp_, sizeof temp_, "%.*s.%s.tmp-%ld-%u", int(folder), target_,
                                    target_ + folder, long(getpid()), made.fetch_add(1));
        if (n < 0 || std::size_t(n) >= sizeof temp_) {
            temp_[0] = 0;
            return fail("path too long for a temporary beside it", ENAMETOOLONG);
        }
        // O_NOFOLLOW: never write through a link someone placed under the temporary's name.
        fd_ = ::open(temp_, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd_ >= 0 || errno != EEXIST)
            break;
    }
    if (fd_ < 0) {
        const int err = errno;
        temp_[0] = 0;
        return failToCreate(err, target_, folder);
    }
    // A replaced file keeps its permissions (the umask applied to the new one only).
    if (existingMode >= 0 && fchmod(fd_, mode_t(existingMode)) != 0) {
        const int err = errno;
        abandon();
        return fail("cannot keep the file's permissions", err);
    }
    return true;
}

// Why the temporary could not be made, in the words a person needs: a folder that is missing
// or is not one is named as such (its temporary is only how the file is written).
bool OutputFile::failToCreate(int err, const char* path, std::size_t folder)
{
    if (err != ENOENT && err != ENOTDIR)
        return fail("cannot create a temporary beside it", err);
    char what[PATH_MAX + 64];
    const char* name = folder ? path : ".";
    const int length = folder > 1 ? int(folder - 1) : 1;  // without its last slash, but "/" stays
    std::snprintf(what, sizeof what, err == ENOENT ? "the folder %.*s does not exist" : "%.*s is not a folder",
                  length, name);
    return fail(what, 0);
}

bool OutputFile::openThrough()
{
    mode_ = WriteMode::Through;
    fd_ = ::open(target_, O_WRONLY | O_CLOEXEC);  // a FIFO: waits here for its reader
    if (fd_ < 0)
        return fail("cannot open", errno);
    return true;
}

bool OutputFile::write(const void* data, std::size_t size)
{
    if (fd_ < 0)
        return fail("not open for writing", 0);
    const auto* bytes = static_cast<const unsigned char*>(data);
    std::size_t done = 0;
    while (done < size) {
        const ssize_t n = ::write(fd_, bytes + done, size - done);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            return fail("write error", errno);
        if (n == 0)
            return fail("write error (no progress)", EIO);
        done += std::size_t(n);
        written_ += std::uint64_t(n);
    }
    return true;
}

bool OutputFile::truncate(std::uint64_t size)
{
    if (fd_ < 0 || mode_ != WriteMode::Replace)
        return fail("cannot take back what was written", 0);
    if (ftruncate(fd_, off_t(size)) != 0 || lseek(fd_, off_t(size), SEEK_SET) < 0)
        return fail("cannot cut the file back", errno);
    written_ = size;
    return true;
}

void OutputFile::closeFd()
{
    if (fd_ >= 0 && !stdout_)
        ::close(fd_);
    fd_ = -1;
}

bool OutputFile::commit()
{
    if (fd_ < 0)
        return fail("not open for writing", 0);
    if (mode_ == WriteMode::Through) {
        const int fd = fd_;
        fd_ = -1;
        // stdout stays open for the program; a device or FIFO reports late errors at close.
        if (!stdout_ && ::close(fd) != 0)
            return fail("write error", errno);
        return true;
    }
    if (fsync(fd_) != 0) {
        const int err = errno;
        abandon();
        return fail("write error (fsync)", err);
    }
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) {  // NFS and some FUSE file systems report a full disk only here
        const int err = errno;
        ::unlink(temp_);
        temp_[0] = 0;
        return fail("write error (close)", err);
    }
    if (std::rename(temp_, target_) != 0) {
        const int err = errno;
        ::unlink(temp_);
        temp_[0] = 0;
        return fail("cannot rename the temporary into place", err);
    }
    temp_[0] = 0;
    return true;
}

void OutputFile::abandon()
{
    const bool hadTemporary = fd_ >= 0 && mode_ == WriteMode::Replace && temp_[0];
    closeFd();
    if (hadTemporary)
        ::unlink(temp_);
    temp_[0] = 0;
}

bool writeFile(const char* path, const void* data, std::size_t size, char* error, std::size_t errorSize)
{
    OutputFile file;
    const bool ok = file.open(path) && file.write(data, size) && file.commit();
    if (!ok && error && errorSize)
        std::snprintf(error, errorSize, "%s", file.error());
    return ok;
}

}  // namespace aam::output
