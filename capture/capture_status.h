// The result of a capture step: success, the end of a finite source, or an error with a message
// that names the device or file and the problem. Capture code runs on the board as well as on
// the desktop, so it reports failures as values (like libcamera's negative errno returns) and
// leaves printing and the exit code to the program's main.
#pragma once

#include <string>
#include <utility>

namespace aam::capture {

class Status {
public:
    enum class Kind { Ok, EndOfStream, Interrupted, Error };

    Status() = default;
    static Status ok() { return {}; }
    static Status endOfStream() { return Status(Kind::EndOfStream, 0, "end of stream"); }
    static Status interrupted() { return Status(Kind::Interrupted, 0, "interrupted"); }
    // `errnoValue` is the system error behind the failure, or 0 when there is none.
    static Status error(std::string message, int errnoValue = 0)
    {
        return Status(Kind::Error, errnoValue, std::move(message));
    }

    bool isOk() const { return kind_ == Kind::Ok; }
    bool isEnd() const { return kind_ == Kind::EndOfStream; }
    bool isInterrupted() const { return kind_ == Kind::Interrupted; }
    bool isError() const { return kind_ == Kind::Error; }
    Kind kind() const { return kind_; }
    int errnoValue() const { return errno_; }
    const std::string& message() const { return message_; }

private:
    Status(Kind kind, int errnoValue, std::string message)
        : kind_(kind), errno_(errnoValue), message_(std::move(message))
    {
    }

    Kind kind_ = Kind::Ok;
    int errno_ = 0;
    std::string message_;
};

// "what: strerror(err)" for messages about failed system calls.
std::string withErrno(const std::string& what, int err);

}  // namespace aam::capture
