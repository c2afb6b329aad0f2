#include "file_io.h"

#include "error.h"
#include "output_file.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace aam {

std::vector<std::uint8_t> readFileBytes(const std::string& path, std::size_t max_bytes)
{
    std::error_code ec;
    // A folder opens as a stream and fails at the first read with a message naming no file.
    if (std::filesystem::is_directory(path, ec))
        failAt(path, 0, "is a folder, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in)
        failAt(path, 0, std::string("cannot open: ") + std::strerror(errno));
    std::vector<std::uint8_t> bytes;
    // A regular file's size is the buffer's at once; a pipe's grows as it comes.
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (!ec)
        bytes.reserve(std::size_t(std::min<std::uintmax_t>(size, max_bytes)));
    char chunk[1 << 16];
    while (bytes.size() < max_bytes && in) {
        in.read(chunk, std::streamsize(std::min(sizeof chunk, max_bytes - bytes.size())));
        bytes.insert(bytes.end(), chunk, chunk + in.gcount());
    }
    if (in.bad())
        failAt(path, 0, "read error");
    return bytes;
}

std::string readFileText(const std::string& path)
{
    auto bytes = readFileBytes(path);
    return std::string(bytes.begin(), bytes.end());
}

namespace {

// Whether `path` (links followed) is written straight through rather than replaced: "-", a
// character device or a FIFO (output/output_file.h).
bool writtenThrough(const std::string& path)
{
    struct stat st {};
    return path == "-" || (::stat(path.c_str(), &st) == 0 && (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)));
}

}  // namespace

void checkWritable(const std::string& path)
{
    if (writtenThrough(path))
        return;
    // A link is replaced at its target: the temporary goes beside that.
    std::error_code ec;
    const std::string target = std::filesystem::is_symlink(path, ec) && std::filesystem::exists(path, ec)
                                   ? std::filesystem::canonical(path, ec).string()
                                   : path;
    std::string tmp = target + ".tmp-XXXXXX";
    int fd = ::mkstemp(tmp.data());
    if (fd < 0)
        failAt(path, 0, std::string("cannot write here: ") + std::strerror(errno));
    ::close(fd);
    ::unlink(tmp.c_str());
}

void writeFileAtomic(const std::string& path, const void* data, std::size_t size)
{
    output::OutputFile out;
    if (!out.open(path.c_str()) || !out.write(data, size) || !out.commit())
        failAt(path, 0, out.reason());
}

}  // namespace aam
