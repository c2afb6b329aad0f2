#include "file_write.h"

#include <cerrno>
#include <fcntl.h>
#include <unistd.h>

namespace aam::capture {

std::string temporaryPathFor(const std::string& path)
{
    const std::size_t slash = path.rfind('/');
    const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
    const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
    return dir + "." + name + ".tmp-" + std::to_string(::getpid());
}

Status writeAll(int fd, const void* data, std::size_t size, const std::string& name)
{
    const auto* bytes = static_cast<const unsigned char*>(data);
    std::size_t done = 0;
    while (done < size) {
        const ssize_t n = ::write(fd, bytes + done, size - done);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            return Status::error(withErrno("write to " + name + " failed", errno), errno);
        if (n == 0)
            return Status::error("write to " + name + " made no progress", EIO);
        done += std::size_t(n);
    }
    return Status::ok();
}

Status commitTemporary(int fd, const std::string& tempPath, const std::string& finalPath)
{
    auto fail = [&](const std::string& what, int err) {
        ::unlink(tempPath.c_str());
        return Status::error(withErrno(what, err), err);
    };
    if (::fsync(fd) != 0 && errno != EINVAL) {  // EINVAL: a file that cannot be synced (a pipe)
        const int err = errno;
        ::close(fd);
        return fail("fsync of " + tempPath + " failed", err);
    }
    if (::close(fd) != 0)  // NFS and some FUSE file systems report a full disk only here
        return fail("close of " + tempPath + " failed", errno);
    if (::rename(tempPath.c_str(), finalPath.c_str()) != 0)
        return fail("rename of " + tempPath + " to " + finalPath + " failed", errno);
    return Status::ok();
}

Status writeFileAtomically(const std::string& path, const void* data, std::size_t size)
{
    const std::string temp = temporaryPathFor(path);
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0)
        return Status::error(withErrno("cannot create " + temp, errno), errno);
    if (Status s = writeAll(fd, data, size, path); !s.isOk()) {
        ::close(fd);
        ::unlink(temp.c_str());
        return s;
    }
    return commitTemporary(fd, temp, path);
}

}  // namespace aam::capture
