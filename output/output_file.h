// Writing a program's output file without ever leaving half a file, and without replacing
// what is not a file:
//   - a regular file, or a name that does not exist yet, is written to a hidden temporary
//     beside it (".NAME.tmp-PID-N", same folder, so the rename is atomic), synced and renamed over
//     it only when complete; an existing file keeps its permission bits;
//   - a symlink is followed (through any chain) and its target replaced the same way, so the
//     link stays a link;
//   - a character device (/dev/null, a tty) or a FIFO, also behind a link (/dev/stdout, whose
//     /proc/self/fd target may be "pipe:[N]", no path), is opened and written straight through
//     (renaming over it as root would replace the device node with a regular file);
//   - "-" is stdout, written straight through;
//   - anything else (a folder, a block device, a socket) is refused.
// No allocation and no exceptions: fixed buffers, failures returned as false with a message
// naming the file and the problem (error()).
#pragma once

#include <climits>
#include <cstddef>
#include <cstdint>

namespace aam::output {

enum class WriteMode {
    Replace,  // temporary, then rename over the target
    Through,  // written as it comes (character device, FIFO, stdout)
};

class OutputFile {
public:
    OutputFile() = default;
    ~OutputFile();  // an uncommitted file is abandoned
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;

    bool open(const char* path);
    // Every byte or false (a full disk, a closed pipe); retries short writes and EINTR.
    bool write(const void* data, std::size_t size);
    // Replace: cuts the temporary back to `size` bytes (what was complete before a failed
    // write) so that commit() keeps only that. False in Through mode, where nothing can be
    // taken back.
    bool truncate(std::uint64_t size);
    // Replace: fsync, close, rename into place. Through: close (stdout: only checked).
    bool commit();
    // Replace: removes the temporary, the target keeps what it had. Through: closes.
    void abandon();

    bool isOpen() const { return fd_ >= 0; }
    WriteMode mode() const { return mode_; }
    std::uint64_t bytesWritten() const { return written_; }
    const char* path() const { return path_; }          // as given
    const char* target() const { return target_; }      // after following symlinks
    const char* temporary() const { return temp_; }     // empty unless Replace
    const char* error() const { return error_; }
    int errorNumber() const { return errno_; }  // the system error behind error(), or 0
    const char* reason() const { return error_ + reasonAt_; }  // error() without "PATH: "

private:
    bool fail(const char* what, int err);
    bool openReplace(int existingMode);
    bool openThrough();
    bool failToCreate(int err, const char* path, std::size_t folder);
    void closeFd();

    int fd_ = -1;
    int errno_ = 0;
    int reasonAt_ = 0;
    bool stdout_ = false;
    WriteMode mode_ = WriteMode::Replace;
    std::uint64_t written_ = 0;
    char path_[PATH_MAX] = {};
    char target_[PATH_MAX] = {};
    char temp_[PATH_MAX + 32] = {};
    char error_[2 * PATH_MAX + 256] = {};
};

// open, write, commit for bytes held in memory; on failure `error` (when given) holds the message.
bool writeFile(const char* path, const void* data, std::size_t size, char* error = nullptr,
               std::size_t errorSize = 0);

// Follows `path` through symlinks (at most 40) to what it names, which need not exist yet.
// False with errno set (ELOOP, ENAMETOOLONG, or lstat's error other than ENOENT).
bool resolveSymlinks(const char* path, char* out, std::size_t outSize);

}  // namespace aam::output
