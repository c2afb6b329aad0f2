#include "file_io.h"

#include "error.h"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace aam {

std::vector<std::uint8_t> readFileBytes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        failAt(path, 0, std::string("cannot open: ") + std::strerror(errno));
    std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad())
        failAt(path, 0, "read error");
    return bytes;
}

std::string readFileText(const std::string& path)
{
    auto bytes = readFileBytes(path);
    return std::string(bytes.begin(), bytes.end());
}

void checkWritable(const std::string& path)
{
    std::string tmp = path + ".tmp-XXXXXX";
    int fd = ::mkstemp(tmp.data());
    if (fd < 0)
        failAt(path, 0, std::string("cannot write here: ") + std::strerror(errno));
    ::close(fd);
    ::unlink(tmp.c_str());
}

void writeFileAtomic(const std::string& path, const void* data, std::size_t size)
{
    std::string tmp = path + ".tmp-XXXXXX";
    int fd = ::mkstemp(tmp.data());
    if (fd < 0)
        failAt(path, 0, std::string("cannot create a temporary file beside it: ") + std::strerror(errno));
    const auto* p = static_cast<const char*>(data);
    std::size_t left = size;
    while (left > 0) {
        ssize_t n = ::write(fd, p, left);
        if (n < 0 && errno == EINTR)
            continue;
        if (n <= 0) {
            int err = errno;
            ::close(fd);
            ::unlink(tmp.c_str());
            failAt(path, 0, std::string("write failed: ") + std::strerror(err));
        }
        p += n;
        left -= static_cast<std::size_t>(n);
    }
    // mkstemp makes the file 0600; a saved model or picture should be readable like any file.
    ::fchmod(fd, 0644);
    bool flushed = ::fsync(fd) == 0;
    int err = errno;
    if (::close(fd) != 0 && flushed) {
        flushed = false;
        err = errno;
    }
    if (!flushed) {
        ::unlink(tmp.c_str());
        failAt(path, 0, std::string("write failed: ") + std::strerror(err));
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        err = errno;
        ::unlink(tmp.c_str());
        failAt(path, 0, std::string("cannot rename the temporary file into place: ") + std::strerror(err));
    }
}

}  // namespace aam
